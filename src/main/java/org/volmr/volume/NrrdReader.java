package org.volmr.volume;

import org.volmr.config.Echo;
import java.io.ByteArrayOutputStream;
import java.io.EOFException;
import java.io.IOException;
import java.io.InputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Path;
import java.util.HashMap;
import java.util.Locale;
import java.util.Map;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import java.util.zip.GZIPInputStream;
import java.util.zip.ZipException;

/**
 * Reads 3-D scalar NRRD volumes (NRRD0001 to NRRD0005): {@code .nrrd} with attached data and
 * {@code .nhdr} with a detached {@code data file} (resolved against the header's folder).
 *
 * <p>Understood fields: {@code type} (the usual C, stdint and short spellings of 8-, 16- and
 * 32-bit integers, {@code float}, {@code double}), {@code dimension} (must be 3), {@code sizes},
 * {@code encoding} ({@code raw} or {@code gzip}/{@code gz}), {@code endian} ({@code little} or
 * {@code big}; big-endian data is delivered little-endian), {@code spacings} or
 * {@code space directions} (spacing is the length of each axis vector; 1 where absent; with
 * {@code space} and {@code space origin} also the source's {@link Affine}),
 * {@code byte skip} ({@code -1} allowed for raw: data at the end of the file; for gzip it is
 * applied to the decompressed data), {@code line skip} (applied to the data file as stored) and
 * {@code data file}. Comments ({@code #}), key/value pairs ({@code :=}) and other fields are
 * ignored; a field given twice is refused, as teem refuses it. Space directions that turn or flip
 * the axes (and negative spacings) give a warning: world views render stored order. The voxel data
 * must be exactly what the sizes and type give: a data file (or a gzip stream's decompressed data)
 * shorter or longer is refused, except that {@code byte skip: -1} reads the last bytes of a longer
 * raw file. The voxel data is streamed: nothing beyond the header is read at open.
 */
public final class NrrdReader {
  private static final int MAX_LINE_BYTES = 1 << 20;
  private static final int MAX_HEADER_BYTES = 16 << 20;
  private static final Pattern VECTOR = Pattern.compile("none|\\(([^)]*)\\)");

  private NrrdReader() {}

  /**
   * Opens a NRRD file ({@code .nrrd} or {@code .nhdr}).
   *
   * @return a source delivering the voxels little-endian in the stored type
   * @throws VolumeFormatException naming the file and the fault: missing file, bad magic,
   *     unknown type, unsupported dimension or encoding, missing fields, truncated data
   */
  public static VolumeSource open(Path file) throws IOException {
    FourDSource all = openTimesteps(file);
    if (all.count() > 1) {
      IOException e = new BadContentException(file.toString(), "dimension is 4 (" + all.count() + " timesteps): only "
          + "3-dimensional scalar volumes are read here ('volmr import' imports a 4-D file as the timesteps of a series)");
      RawReader.closeSuppressing(all, e);
      throw e;
    }
    return all.next();
  }

  /**
   * Opens a NRRD file as its timesteps: {@code dimension 4} gives one volume per index of the last
   * (slowest) axis, whose {@code space directions} entry is {@code none} where given; a 3-D file is a
   * series of one.
   */
  public static FourDSource openTimesteps(Path file) throws IOException {
    String name = file.toString();
    InputStream in = RawReader.openFile(file);
    try {
      return open(file, name, in);
    } catch (IOException | RuntimeException | Error e) {
      RawReader.closeSuppressing(in, e);
      throw e;
    }
  }

  /** Parses the header from {@code in}; on success the returned source owns the data stream. */
  private static FourDSource open(Path file, String name, InputStream in) throws IOException {
    long[] pos = {0};
    String magic = readLine(in, pos, name, 64);
    if (magic == null || !magic.startsWith("NRRD")) {
      throw new BadContentException(name, "not a NRRD file: first line is '"
          + preview(magic) + "', expected NRRD0001 to NRRD0005");
    }
    if (!magic.matches("NRRD000[1-5]")) {
      throw new BadContentException(name, "unsupported NRRD version '" + preview(magic)
          + "': expected NRRD0001 to NRRD0005");
    }
    Map<String, String> fields = new HashMap<>();
    Map<String, Integer> lineOf = new HashMap<>();
    int lineNumber = 1;
    while (true) {
      String line = readLine(in, pos, name, MAX_LINE_BYTES);
      lineNumber++;
      if (line == null || line.isEmpty()) {
        break;
      }
      if (pos[0] > MAX_HEADER_BYTES) {
        throw new BadContentException(name, "header is longer than " + MAX_HEADER_BYTES
            + " bytes without the blank line that ends it");
      }
      if (line.startsWith("#")) {
        continue;
      }
      int colon = line.indexOf(':');
      if (colon < 0) {
        throw new BadContentException(name, "malformed header line '" + preview(line)
            + "': expected 'field: value', 'key:=value' or a '#' comment");
      }
      if (colon + 1 < line.length() && line.charAt(colon + 1) == '=') {
        continue; // key/value pair
      }
      String field = line.substring(0, colon).replaceAll("\\s+", "").toLowerCase(Locale.ROOT);
      Integer first = lineOf.putIfAbsent(field, lineNumber);
      if (first != null) {
        // as teem: a field is set once; which value was meant cannot be known
        throw new BadContentException(name, "field " + Echo.quote(line.substring(0, colon).trim()) + " is given twice, on header lines "
            + first + " and " + lineNumber + "; keep one of them");
      }
      fields.put(field, line.substring(colon + 1).trim());
    }
    java.util.List<String> warnings = new java.util.ArrayList<>();

    DType dtype = parseType(name, require(name, fields, "type"));
    int dimension = parseInt(name, "dimension", require(name, fields, "dimension"));
    int timesteps = 1;
    if (dimension == 4) {
      timesteps = lastAxisAsTime(name, fields);
    } else if (dimension != 3) {
      throw new BadContentException(name, "dimension is " + dimension
          + ": only 3-dimensional scalar volumes and their time series (dimension 4, time the last axis) are supported");
    }
    int[] dims = parseSizes(name, require(name, fields, "sizes"));
    double[] spacing = parseSpacing(name, fields, warnings);
    Affine affine = parseAffine(name, fields);
    String encoding = fields.getOrDefault("encoding", "");
    boolean gzip;
    switch (encoding.toLowerCase(Locale.ROOT)) {
      case "raw":
        gzip = false;
        break;
      case "gzip":
      case "gz":
        gzip = true;
        break;
      default:
        if (!fields.containsKey("encoding")) {
          throw new BadContentException(name, "missing 'encoding' field: expected raw or gzip");
        }
        throw new BadContentException(name, "unsupported encoding " + Echo.quote(encoding) + ": expected raw or gzip");
    }
    boolean bigEndian = false;
    String endian = fields.get("endian");
    if (endian != null) {
      switch (endian.toLowerCase(Locale.ROOT)) {
        case "little":
          break;
        case "big":
          bigEndian = true;
          break;
        default:
          throw new BadContentException(name, "unknown endian " + Echo.quote(endian) + ": expected little or big");
      }
    } else if (dtype.bytes() > 1) {
      throw new BadContentException(name, "missing 'endian' field, needed for " + dtype.bytes()
          + "-byte type " + dtype);
    }
    long lineSkip = fields.containsKey("lineskip") ? parseLong(name, "line skip", fields.get("lineskip")) : 0;
    if (lineSkip < 0) {
      throw new BadContentException(name, "line skip is " + lineSkip + ": expected a count of at least 0");
    }
    long byteSkip = fields.containsKey("byteskip") ? parseLong(name, "byte skip", fields.get("byteskip")) : 0;
    if (byteSkip < -1 || (byteSkip == -1 && gzip)) {
      throw new BadContentException(name, "byte skip is " + byteSkip
          + (gzip ? ": expected at least 0 with gzip encoding" : ": expected -1 or at least 0"));
    }
    long expected = (long) dims[0] * dims[1] * dims[2] * dtype.bytes() * timesteps;

    // Locate the data: attached after the blank line, or in a detached file.
    InputStream data = in;
    String dataName = name;
    long dataPos = pos[0];
    long dataSize;
    String dataFile = fields.get("datafile");
    if (dataFile != null) {
      Path dataPath = dataFile(file, name, dataFile);
      dataName = dataPath.toString();
      dataSize = RawReader.fileSize(dataPath);
      in.close();
      data = RawReader.openFile(dataPath);
      dataPos = 0;
    } else {
      dataSize = RawReader.fileSize(file);
    }
    try {
      for (long i = 0; i < lineSkip; i++) {
        long n = skipLine(data);
        if (n < 0) {
          throw new VolumeFormatException(dataName, "truncated: line skip " + lineSkip
              + " passes the end of the file after " + i + " lines; expected " + expected
              + " bytes of voxel data, found 0");
        }
        dataPos += n;
      }
      if (gzip) {
        InputStream z;
        try {
          z = new GZIPInputStream(data, RawReader.BUFFER_BYTES);
        } catch (EOFException e) {
          throw new VolumeFormatException(name, "truncated: expected " + expected
              + " bytes of voxel data, found 0 (no gzip data in " + dataName + ")", e);
        } catch (ZipException e) {
          throw new VolumeFormatException(name, "encoding is gzip but " + dataName
              + " holds no gzip data at byte " + dataPos + ": " + e.getMessage(), e);
        }
        data = z;
        long skipped;
        try {
          skipped = RawReader.skipFully(data, byteSkip);
        } catch (EOFException e) {
          skipped = -1;
        }
        if (skipped != byteSkip) {
          throw new VolumeFormatException(name, "truncated: gzip data of " + dataName
              + " ends inside the byte skip of " + byteSkip + "; expected " + expected
              + " bytes of voxel data, found 0");
        }
      } else {
        long skip = byteSkip == -1 ? dataSize - expected - dataPos : byteSkip;
        long found = Math.max(0, dataSize - dataPos - Math.max(0, skip));
        String of = dataName.equals(name) ? "" : " (data file of " + name + ")";
        if (skip < 0 || found < expected) {
          throw new VolumeFormatException(dataName, "truncated: expected " + expected
              + " bytes of voxel data, found " + found + of);
        }
        if (found > expected) {
          // teem reads the first bytes and warns that the file is not at its end: which bytes were meant cannot be known
          throw new VolumeFormatException(dataName, "longer than its header says: expected " + expected
              + " bytes of voxel data (sizes and type), found " + found + of + "; byte skip: -1 reads the last bytes");
        }
        if (RawReader.skipFully(data, skip) != skip) {
          throw new VolumeFormatException(dataName, "truncated: ended inside the byte skip of " + skip);
        }
      }
      int[] all = {dims[0], dims[1], Math.multiplyExact(dims[2], timesteps)};
      return new FourDSource(new RawReader.StreamSource(name, data, all, spacing, dtype, bigEndian, false, 1, 0).warn(warnings)
          .affine(affine), dims, timesteps);
    } catch (IOException | RuntimeException | Error e) {
      if (data != in) {
        RawReader.closeSuppressing(data, e);
      }
      throw e;
    }
  }

  /**
   * A 4-D header's last axis taken as time: {@code sizes}, {@code spacings} and {@code space
   * directions} rewritten to their first three axes (the time axis's direction must be
   * {@code none}, its spacing is dropped); returns the last axis's size, the timesteps.
   */
  private static int lastAxisAsTime(String name, Map<String, String> fields) throws VolumeFormatException {
    String sizes = require(name, fields, "sizes");
    String[] tokens = sizes.trim().split("\\s+");
    if (tokens.length != 4) {
      throw new BadContentException(name, "sizes " + Echo.quote(sizes) + ": expected 4 sizes for dimension 4");
    }
    long t = parseLong(name, "sizes", tokens[3]);
    if (t < 1 || t > VolumeMeta.MAX_TIMESTEPS) {
      throw new BadContentException(name, "sizes " + Echo.quote(sizes) + ": the last (time) axis must hold 1 to "
          + VolumeMeta.MAX_TIMESTEPS + " timesteps");
    }
    fields.put("sizes", tokens[0] + " " + tokens[1] + " " + tokens[2]);
    String spacings = fields.get("spacings");
    if (spacings != null) {
      String[] sp = spacings.trim().split("\\s+");
      if (sp.length != 4) {
        throw new BadContentException(name, "spacings " + Echo.quote(spacings) + ": expected 4 values for dimension 4");
      }
      fields.put("spacings", sp[0] + " " + sp[1] + " " + sp[2]);
    }
    String dirs = fields.get("spacedirections");
    if (dirs != null) {
      Matcher m = VECTOR.matcher(dirs);
      int last = -1;
      int n = 0;
      while (m.find()) {
        n++;
        last = m.start();
        if (n == 4 && m.group(1) != null) {
          throw new BadContentException(name, "space directions " + Echo.quote(dirs) + ": the last axis of a 4-D file is "
              + "read as time, so its direction must be none (a file whose time axis comes first is not supported)");
        }
      }
      if (n != 4) {
        throw new BadContentException(name, "space directions " + Echo.quote(dirs) + ": expected 4 entries for dimension 4, "
            + "the last one none");
      }
      fields.put("spacedirections", dirs.substring(0, last).trim());
    }
    return (int) t;
  }

  private static Path dataFile(Path header, String name, String value) throws VolumeFormatException {
    String[] tokens = value.trim().split("\\s+");
    if (value.trim().isEmpty()) {
      throw new BadContentException(name, "'data file' field is empty");
    }
    if (tokens[0].equals("LIST") || (tokens.length >= 4 && tokens[0].contains("%"))) {
      throw new BadContentException(name, "data file '" + preview(value)
          + "': volumes split over several data files are not supported; expected one file name");
    }
    Path folder = header.toAbsolutePath().getParent();
    Path p;
    try {
      p = Path.of(value.trim());
    } catch (java.nio.file.InvalidPathException e) {
      throw new BadContentException(name, "data file '" + preview(value) + "' is not a file name: " + e.getReason());
    }
    Path resolved = p.isAbsolute() || folder == null ? p : folder.resolve(p);
    if (java.nio.file.Files.isDirectory(resolved)) {
      throw new BadContentException(name, "data file '" + preview(value) + "' names the folder " + resolved
          + ", not a file; give the name of the file that holds the voxels");
    }
    return resolved;
  }

  /** Maps a NRRD type name (any of its spellings) to a DType. */
  static DType parseType(String name, String type) throws VolumeFormatException {
    String t = type.trim().toLowerCase(Locale.ROOT).replaceAll("\\s+", " ");
    switch (t) {
      case "signed char":
      case "int8":
      case "int8_t":
        return DType.INT8;
      case "uchar":
      case "unsigned char":
      case "uint8":
      case "uint8_t":
        return DType.UINT8;
      case "short":
      case "short int":
      case "signed short":
      case "signed short int":
      case "int16":
      case "int16_t":
        return DType.INT16;
      case "ushort":
      case "unsigned short":
      case "unsigned short int":
      case "uint16":
      case "uint16_t":
        return DType.UINT16;
      case "int":
      case "signed int":
      case "int32":
      case "int32_t":
        return DType.INT32;
      case "uint":
      case "unsigned int":
      case "uint32":
      case "uint32_t":
        return DType.UINT32;
      case "float":
        return DType.FLOAT32;
      case "double":
        return DType.FLOAT64;
      case "longlong":
      case "long long":
      case "long long int":
      case "signed long long":
      case "signed long long int":
      case "int64":
      case "int64_t":
      case "ulonglong":
      case "unsigned long long":
      case "unsigned long long int":
      case "uint64":
      case "uint64_t":
        throw new BadContentException(name, "NRRD type '" + type
            + "' is not supported: 64-bit integers have no voxel type here; convert to float or double");
      default:
        throw new BadContentException(name, "unknown NRRD type " + Echo.quote(type)
            + ": expected an 8-, 16- or 32-bit integer type, float or double");
    }
  }

  private static int[] parseSizes(String name, String value) throws VolumeFormatException {
    String[] tokens = value.trim().split("\\s+");
    if (tokens.length != 3) {
      throw new BadContentException(name, "sizes " + Echo.quote(value) + ": expected 3 sizes for dimension 3");
    }
    int[] dims = new int[3];
    for (int i = 0; i < 3; i++) {
      long v = parseLong(name, "sizes", tokens[i]);
      if (v < 1 || v > Integer.MAX_VALUE) {
        throw new BadContentException(name, "sizes " + Echo.quote(value) + ": each size must be between 1 and "
            + Integer.MAX_VALUE);
      }
      dims[i] = (int) v;
    }
    return dims;
  }

  /**
   * The spacing from {@code space directions} (each axis vector's length) or {@code spacings},
   * as teem reads them: refused when both are given, when a vector component is not finite, and
   * when a spacing is 0 or infinite; a {@code nan} spacing is NRRD's "unknown" and reads 1; a
   * negative one (the axis runs the other way) reads its magnitude. Directions other than
   * positive multiples of x, y, z, and negative spacings, add the warning that world views render
   * stored order ({@link Affine#STORED_ORDER}). The result then meets {@link Spacing}'s rule.
   */
  private static double[] parseSpacing(String name, Map<String, String> fields, java.util.List<String> warnings)
      throws VolumeFormatException {
    double[] s = {1, 1, 1};
    String dirs = fields.get("spacedirections");
    String spacings = fields.get("spacings");
    if (dirs != null && spacings != null) {
      throw new BadContentException(name, "both 'spacings' and 'space directions' are given, two spacings for each axis;"
          + " keep one of them");
    }
    boolean oriented = false;
    String what;
    if (dirs != null) {
      what = "space directions " + Echo.quote(dirs);
      Matcher m = VECTOR.matcher(dirs);
      int axis = 0;
      int end = 0;
      while (m.find()) {
        if (!dirs.substring(end, m.start()).isBlank() || axis >= 3) {
          throw new BadContentException(name, what + ": expected 3 vectors like (1,0,0) or 'none'");
        }
        end = m.end();
        if (m.group(1) != null) {
          double sum = 0;
          String[] comps = m.group(1).split(",");
          for (int c = 0; c < comps.length; c++) {
            double v = parseNumber(name, "space directions", comps[c].trim());
            if (!Double.isFinite(v)) {
              throw new BadContentException(name, what + ": the " + "xyz".charAt(axis) + " axis vector holds "
                  + preview(comps[c].trim()) + ", expected finite numbers (or 'none' for the whole vector)");
            }
            sum += v * v;
            oriented |= comps.length != 3 || (c == axis ? v < 0 : v != 0);
          }
          s[axis] = Math.sqrt(sum);
        }
        axis++;
      }
      if (axis != 3 || !dirs.substring(end).isBlank()) {
        throw new BadContentException(name, what + ": expected 3 vectors like (1,0,0) or 'none'");
      }
    } else if (spacings != null) {
      what = "spacings " + Echo.quote(spacings);
      String[] tokens = spacings.trim().split("\\s+");
      if (tokens.length != 3) {
        throw new BadContentException(name, what + ": expected 3 values for dimension 3");
      }
      for (int i = 0; i < 3; i++) {
        double v = parseNumber(name, "spacings", tokens[i]);
        if (Double.isNaN(v)) {
          warnings.add(name + ": spacings gives nan (unknown) for the " + "xyz".charAt(i) + " axis; 1 is used");
          v = 1;
        } else if (v < 0) {
          oriented = true;
          v = -v;
        }
        s[i] = v;
      }
    } else {
      return s;
    }
    Spacing.checkHeader(name, what, s);
    if (oriented) {
      warnings.add(name + ": " + what + " turn or flip the axes; " + Affine.STORED_ORDER
          + ", spaced by the length of each axis vector");
    }
    return s;
  }

  /**
   * The patient's orientation from {@code space}, {@code space directions} and {@code space origin}
   * (absent: 0), or null (unknown) without {@code space directions} or where an axis is
   * {@code none}. The space names the world: {@code right-anterior-superior} (RAS) as given,
   * {@code left-anterior-superior} (LAS) with x negated, {@code left-posterior-superior} (LPS)
   * and every other space (scanner-xyz, 3D-right-handed, 3D-left-handed, or {@code space dimension}
   * alone) with x and y negated, as ITK, and so Slicer, read them as LPS.
   */
  private static Affine parseAffine(String name, Map<String, String> fields) throws VolumeFormatException {
    String dirs = fields.get("spacedirections");
    if (dirs == null) {
      return null;
    }
    double[][] axes = new double[3][];
    Matcher m = VECTOR.matcher(dirs);
    for (int a = 0; a < 3; a++) {
      if (!m.find() || m.group(1) == null) {
        return null;
      }
      axes[a] = vector(name, "space directions", m.group(1));
      if (axes[a] == null) {
        return null;
      }
    }
    double[] origin = {0, 0, 0};
    String o = fields.get("spaceorigin");
    if (o != null) {
      Matcher om = VECTOR.matcher(o.trim());
      origin = om.matches() && om.group(1) != null ? vector(name, "space origin", om.group(1)) : null;
      if (origin == null) {
        throw new BadContentException(name, "space origin " + Echo.quote(o) + ": expected one vector like (0,0,0)");
      }
    }
    String space = fields.getOrDefault("space", "").trim().toLowerCase(Locale.ROOT);
    String what = "space directions and space origin";
    if (space.equals("right-anterior-superior") || space.equals("ras")) {
      return Affine.of(name, what, axes, origin, false);
    }
    if (space.equals("left-anterior-superior") || space.equals("las")) {
      for (double[] v : new double[][] {axes[0], axes[1], axes[2], origin}) {
        v[0] = -v[0];
      }
      return Affine.of(name, what, axes, origin, false);
    }
    return Affine.of(name, what, axes, origin, true);
  }

  /** Three comma-separated numbers, or null where there are not three. */
  private static double[] vector(String name, String field, String inner) throws VolumeFormatException {
    String[] comps = inner.split(",");
    if (comps.length != 3) {
      return null;
    }
    double[] v = new double[3];
    for (int c = 0; c < 3; c++) {
      v[c] = parseNumber(name, field, comps[c].trim());
    }
    return v;
  }

  /** A number as teem's parser takes it: decimal, or nan, inf, -inf in any case (also Java's NaN, Infinity). */
  private static double parseNumber(String name, String field, String value) throws VolumeFormatException {
    String t = value.trim().toLowerCase(Locale.ROOT);
    switch (t.startsWith("+") ? t.substring(1) : t) {
      case "nan":
      case "-nan":
        return Double.NaN;
      case "inf":
      case "infinity":
        return Double.POSITIVE_INFINITY;
      case "-inf":
      case "-infinity":
        return Double.NEGATIVE_INFINITY;
      default:
        if (!t.matches("[-+]?(\\d+\\.?\\d*|\\.\\d+)(e[-+]?\\d+)?")) {
          throw new BadContentException(name, field + " " + Echo.quote(value) + ": expected a number");
        }
        return Double.parseDouble(t);
    }
  }

  private static String require(String name, Map<String, String> fields, String field)
      throws VolumeFormatException {
    String v = fields.get(field);
    if (v == null) {
      throw new BadContentException(name, "missing '" + field + "' field in the NRRD header");
    }
    return v;
  }

  private static int parseInt(String name, String field, String value) throws VolumeFormatException {
    long v = parseLong(name, field, value);
    if (v < Integer.MIN_VALUE || v > Integer.MAX_VALUE) {
      throw new BadContentException(name, field + " " + Echo.quote(value) + ": out of range");
    }
    return (int) v;
  }

  private static long parseLong(String name, String field, String value) throws VolumeFormatException {
    try {
      return Long.parseLong(value.trim());
    } catch (NumberFormatException e) {
      throw new BadContentException(name, field + " " + Echo.quote(value) + ": expected an integer");
    }
  }

  /**
   * Reads one line ending in LF (a preceding CR is dropped), advancing {@code pos[0]} by the
   * bytes consumed.
   *
   * @return the line, or {@code null} at the end of the stream before any byte
   */
  private static String readLine(InputStream in, long[] pos, String name, int maxBytes) throws IOException {
    ByteArrayOutputStream line = new ByteArrayOutputStream(80);
    int b = in.read();
    if (b < 0) {
      return null;
    }
    while (b >= 0) {
      pos[0]++;
      if (b == '\n') {
        break;
      }
      if (line.size() >= maxBytes) {
        if (maxBytes < 1024) {
          // the first line: binary data or a different format
          return line.toString(StandardCharsets.ISO_8859_1);
        }
        throw new BadContentException(name, "header line longer than " + maxBytes + " bytes");
      }
      line.write(b);
      b = in.read();
    }
    String s = line.toString(StandardCharsets.UTF_8);
    return s.endsWith("\r") ? s.substring(0, s.length() - 1) : s;
  }

  /** Skips one line of a data file: the bytes consumed including the LF, or -1 at its end. */
  private static long skipLine(InputStream in) throws IOException {
    long n = 0;
    int b;
    while ((b = in.read()) >= 0) {
      n++;
      if (b == '\n') {
        return n;
      }
    }
    return n == 0 ? -1 : n;
  }

  private static String preview(String s) {
    return s == null ? "" : Echo.clip(s);
  }
}
