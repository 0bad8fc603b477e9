package org.volmr.volume;

import org.volmr.config.Echo;
import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.io.InputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.Set;

/**
 * Reads MetaImage volumes (ITK's MetaIO): {@code .mha} with the voxels after the header
 * ({@code ElementDataFile = LOCAL}) and {@code .mhd} whose {@code ElementDataFile} names a data
 * file, a {@code LIST} of slice files (one z-slice each) or a {@code printf} pattern with first,
 * last and step ({@code slice%03d.raw 1 94 1}); names resolve against the header's folder.
 *
 * <p>The header is {@code Key = Value} lines up to {@code ElementDataFile}, the last field, as
 * MetaIO reads it. Understood: {@code ObjectType} ({@code Image}), {@code NDims} (3, or 2: one
 * slice), {@code DimSize}, {@code ElementType} ({@code MET_CHAR}, {@code MET_UCHAR},
 * {@code MET_SHORT}, {@code MET_USHORT}, {@code MET_INT}, {@code MET_UINT}, MetaIO's 4-byte
 * {@code MET_LONG} and {@code MET_ULONG}, {@code MET_FLOAT}, {@code MET_DOUBLE}),
 * {@code ElementNumberOfChannels} (1), {@code ElementSpacing} (else {@code ElementSize}, as MetaIO
 * falls back to it; else 1), {@code BinaryDataByteOrderMSB} / {@code ElementByteOrderMSB},
 * {@code CompressedData} (zlib, or gzip, told by the stream's first bytes, as MetaIO's inflate
 * accepts both) with {@code CompressedDataSize} (0 or absent: the rest of the file),
 * {@code HeaderSize} (bytes before the data, counted from the start of the data file; -1: the
 * data is the file's last bytes), {@code TransformMatrix} (or {@code Rotation},
 * {@code Orientation}), {@code Offset} (or {@code Position}, {@code Origin}) and
 * {@code AnatomicalOrientation}, kept as a {@link SourceOrientation} in LPS. Other fields are
 * ignored as MetaIO keeps them as user fields, and {@code ElementToIntensityFunctionSlope/Offset}
 * are not applied, as ITK does not; a field given twice is refused. The voxels are streamed
 * (compressed data inflated as read), one slice file open at a time.
 */
public final class MetaImageReader {
  private static final int MAX_LINE_BYTES = 1 << 20;
  private static final int MAX_HEADER_BYTES = 16 << 20;
  /** MetaObject's and MetaImage's field names: a first line naming none of them is no MetaImage header. */
  private static final Set<String> KNOWN = Set.of("Comment", "ObjectType", "ObjectSubType", "TransformType", "NDims",
      "Name", "ID", "ParentID", "CompressedData", "CompressedDataSize", "BinaryData", "BinaryDataByteOrderMSB",
      "ElementByteOrderMSB", "Color", "Position", "Offset", "Origin", "Orientation", "Rotation", "TransformMatrix",
      "CenterOfRotation", "DistanceUnits", "AnatomicalOrientation", "ElementSpacing", "DimSize", "HeaderSize",
      "HeaderSizePerSlice", "Modality", "SequenceID", "ElementMin", "ElementMax", "ElementNumberOfChannels",
      "ElementSize", "ElementNBits", "ElementToIntensityFunctionSlope", "ElementToIntensityFunctionOffset",
      "ElementType", "ElementDataFile", "AcquisitionDate", "FileName");

  private MetaImageReader() {}

  /**
   * Opens a MetaImage header ({@code .mha} or {@code .mhd}).
   *
   * @return a source delivering the voxels little-endian in the stored type, with the file's
   *     orientation
   * @throws VolumeFormatException naming the file and the fault ({@link BadContentException} for a
   *     header VolMR refuses)
   */
  public static VolumeSource open(Path file) throws IOException {
    String name = file.toString();
    long fileSize = RawReader.fileSize(file);
    InputStream in = RawReader.openFile(file);
    InputStream data = null;
    try {
      long[] pos = {0};
      Map<String, String> f = header(name, in, pos);
      Header h = new Header(name, f);
      List<String> warnings = new ArrayList<>(h.warnings);
      String where = f.get("ElementDataFile");
      String[] tokens = where.split("\\s+");
      if (where.equalsIgnoreCase("LOCAL")) {
        long[] r = region(name, name, fileSize, pos[0], h, h.bytes);
        RawReader.skipFully(in, r[0] - pos[0]);
        data = h.compressed ? new InflatedStream(name, InflatedStream.bounded(in, r[1]), h.bytes) : in;
      } else if (tokens[0].equalsIgnoreCase("LIST") || (tokens.length == 4 && tokens[0].contains("%"))) {
        List<Path> slices = tokens[0].equalsIgnoreCase("LIST") ? list(file, name, in, tokens, h) : pattern(file, name, tokens, h);
        in.close();
        data = new SliceFiles(name, slices, h);
      } else {
        Path p = resolve(file, name, where);
        in.close();
        long size = dataFileSize(name, p);
        long[] r = region(name, p.toString(), size, 0, h, h.bytes);
        InputStream d = RawReader.openFile(p);
        data = d;
        RawReader.skipFully(d, r[0]);
        data = h.compressed ? new InflatedStream(p.toString(), InflatedStream.bounded(d, r[1]), h.bytes) : d;
      }
      return new RawReader.StreamSource(name, data, h.dims, h.spacing, h.dtype, h.msb, false, 1, 0).warn(warnings)
          .oriented(h.orientation);
    } catch (IOException | RuntimeException | Error e) {
      RawReader.closeSuppressing(data, e);
      RawReader.closeSuppressing(in, e);
      throw e;
    }
  }

  /** The header's fields, in order, up to and including {@code ElementDataFile}; {@code pos[0]}: the byte after its line. */
  private static Map<String, String> header(String name, InputStream in, long[] pos) throws IOException {
    Map<String, String> fields = new LinkedHashMap<>();
    Map<String, Integer> lineOf = new LinkedHashMap<>();
    int lineNumber = 0;
    while (true) {
      String line = readLine(in, pos, name);
      lineNumber++;
      if (line == null) {
        if (fields.isEmpty()) {
          throw new BadContentException(name, "is empty: expected a MetaImage header ('ObjectType = Image', 'NDims = 3', ...)");
        }
        throw new BadContentException(name, "the header ends without 'ElementDataFile', its last field, which says"
            + " where the voxels are (LOCAL: after the header)");
      }
      if (pos[0] > MAX_HEADER_BYTES) {
        throw new BadContentException(name, "header is longer than " + MAX_HEADER_BYTES + " bytes without 'ElementDataFile'");
      }
      if (line.isBlank()) {
        continue;
      }
      int eq = line.indexOf('=');
      String key = eq < 0 ? "" : line.substring(0, eq).trim();
      if (fields.isEmpty() && !KNOWN.contains(key)) {
        throw new BadContentException(name, "not a MetaImage header: first line is " + Echo.quote(Echo.clip(line))
            + ", expected a field such as 'ObjectType = Image' or 'NDims = 3'");
      }
      if (eq < 0 || key.isEmpty()) {
        throw new BadContentException(name, "malformed header line " + lineNumber + " " + Echo.quote(Echo.clip(line))
            + ": expected 'Field = value'");
      }
      Integer first = lineOf.putIfAbsent(key, lineNumber);
      if (first != null) {
        throw new BadContentException(name, "field " + Echo.quote(key) + " is given twice, on header lines " + first
            + " and " + lineNumber + "; keep one of them");
      }
      fields.put(key, line.substring(eq + 1).trim());
      if (key.equals("ElementDataFile")) {
        return fields;
      }
    }
  }

  /** The header's meaning, checked. */
  private static final class Header {
    final int[] dims = new int[3];
    final double[] spacing;
    final DType dtype;
    final boolean msb;
    final boolean compressed;
    final long compressedSize;
    final long headerSize;
    final long bytes;
    final int nDims;
    final SourceOrientation orientation;
    final List<String> warnings = new ArrayList<>();

    Header(String name, Map<String, String> f) throws VolumeFormatException {
      String type = f.get("ObjectType");
      if (type != null && !type.equalsIgnoreCase("Image")) {
        throw new BadContentException(name, "ObjectType is " + Echo.quote(type) + ": only an Image holds a volume");
      }
      nDims = (int) integer(name, f, "NDims", -1, 1, 10);
      if (nDims == -1) {
        throw missing(name, "NDims");
      }
      int channels = (int) integer(name, f, "ElementNumberOfChannels", 1, 1, Integer.MAX_VALUE);
      if (channels != 1) {
        throw new BadContentException(name, "ElementNumberOfChannels is " + channels + ": only scalar images (one value a"
            + " voxel) are volumes; save one channel (ITK: VectorIndexSelectionCastImageFilter)");
      }
      if (nDims != 2 && nDims != 3) {
        throw new BadContentException(name, "NDims is " + nDims + ": only 3-dimensional images (and 2-dimensional ones,"
            + " read as one slice) are volumes");
      }
      double[] ds = numbers(name, f, "DimSize", nDims);
      if (ds == null) {
        throw missing(name, "DimSize");
      }
      dims[2] = 1;
      for (int i = 0; i < nDims; i++) {
        if (ds[i] != Math.rint(ds[i]) || ds[i] < 1 || ds[i] > Integer.MAX_VALUE) {
          throw new BadContentException(name, "DimSize " + Echo.quote(f.get("DimSize")) + ": each size must be a whole"
              + " number between 1 and " + Integer.MAX_VALUE);
        }
        dims[i] = (int) ds[i];
      }
      String et = f.get("ElementType");
      if (et == null) {
        throw missing(name, "ElementType");
      }
      dtype = elementType(name, et);
      RawReader.checkSlice(name, dims, dtype); // before any size is computed from them
      bytes = (long) dims[0] * dims[1] * dims[2] * dtype.bytes();
      if (f.containsKey("BinaryData") && !bool(name, f, "BinaryData")) {
        throw new BadContentException(name, "BinaryData is False (voxels written as text): only binary voxel data is read;"
            + " write the image with BinaryData = True");
      }
      String a = f.get("BinaryDataByteOrderMSB");
      String b = f.get("ElementByteOrderMSB");
      boolean ma = a != null && bool(name, f, "BinaryDataByteOrderMSB");
      boolean mb = b != null && bool(name, f, "ElementByteOrderMSB");
      if (a != null && b != null && ma != mb) {
        throw new BadContentException(name, "BinaryDataByteOrderMSB is " + a + " but ElementByteOrderMSB is " + b
            + ": two byte orders for the voxels; keep one of them");
      }
      msb = ma || mb;
      compressed = f.containsKey("CompressedData") && bool(name, f, "CompressedData");
      compressedSize = integer(name, f, "CompressedDataSize", 0, 0, Long.MAX_VALUE);
      headerSize = integer(name, f, "HeaderSize", 0, -1, Long.MAX_VALUE);
      if (headerSize == -1 && compressed) {
        throw new BadContentException(name, "HeaderSize is -1 (the voxels are the last bytes of the data file) with"
            + " CompressedData = True, whose size is not the voxels'; give HeaderSize as a byte count");
      }
      spacing = spacing(name, f);
      orientation = orientation(name, f);
      String slope = f.get("ElementToIntensityFunctionSlope");
      String offset = f.get("ElementToIntensityFunctionOffset");
      if ((slope != null && number(name, "ElementToIntensityFunctionSlope", slope) != 1)
          || (offset != null && number(name, "ElementToIntensityFunctionOffset", offset) != 0)) {
        warnings.add(name + ": ElementToIntensityFunctionSlope/Offset are not applied (ITK does not apply them either):"
            + " the stored values are imported");
      }
      double[][] ax = orientation.axes();
      boolean identity = true;
      for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
          identity &= ax[i][j] == (i == j ? 1 : 0);
        }
      }
      if (!identity) {
        warnings.add(name + ": TransformMatrix " + f.get(transformKey(name, f)) + " turns or flips the axes; "
            + Affine.STORED_ORDER);
      }
    }

    private double[] spacing(String name, Map<String, String> f) throws VolumeFormatException {
      String key = f.containsKey("ElementSpacing") ? "ElementSpacing" : f.containsKey("ElementSize") ? "ElementSize" : null;
      double[] s = {1, 1, 1};
      if (key == null) {
        return s;
      }
      double[] v = numbers(name, f, key, nDims);
      System.arraycopy(v, 0, s, 0, nDims);
      if (nDims == 2) {
        s[2] = Math.min(Math.abs(s[0]), Math.abs(s[1])); // one slice: its thickness as its finer pixel
      }
      return Spacing.checkHeader(name, key + " " + Echo.quote(f.get(key)), s);
    }

    private SourceOrientation orientation(String name, Map<String, String> f) throws VolumeFormatException {
      double[][] axes = SourceOrientation.identity();
      String tk = transformKey(name, f);
      if (tk != null) {
        double[] m = numbers(name, f, tk, nDims * nDims);
        for (int i = 0; i < nDims; i++) {
          for (int j = 0; j < nDims; j++) {
            axes[i][j] = m[i * nDims + j]; // as ITK: the i-th group of NDims numbers is axis i's direction
          }
        }
      }
      double[] origin = {0, 0, 0};
      String ok = null;
      for (String k : new String[] {"Offset", "Position", "Origin"}) {
        if (f.containsKey(k)) {
          if (ok != null) {
            throw new BadContentException(name, "both " + ok + " and " + k + " are given, two origins; keep one of them");
          }
          ok = k;
          System.arraycopy(numbers(name, f, k, nDims), 0, origin, 0, nDims);
        }
      }
      String ao = f.get("AnatomicalOrientation");
      // '???' (or empty): unknown, as vtkMetaImageWriter and MetaIO write it
      return new SourceOrientation("LPS", axes, origin, ao == null || ao.matches("\\?*") ? null : ao);
    }
  }

  /** The one of TransformMatrix, Rotation, Orientation that is given, or null; two of them are refused. */
  private static String transformKey(String name, Map<String, String> f) throws VolumeFormatException {
    String found = null;
    for (String k : new String[] {"TransformMatrix", "Rotation", "Orientation"}) {
      if (f.containsKey(k)) {
        if (found != null) {
          throw new BadContentException(name, "both " + found + " and " + k + " are given, two directions for the axes; keep one of them");
        }
        found = k;
      }
    }
    return found;
  }

  /** MetaIO's type names; its MET_LONG and MET_ULONG are 4 bytes (metaTypes.h). */
  static DType elementType(String name, String t) throws VolumeFormatException {
    switch (t.trim()) {
      case "MET_CHAR":
        return DType.INT8;
      case "MET_UCHAR":
        return DType.UINT8;
      case "MET_SHORT":
        return DType.INT16;
      case "MET_USHORT":
        return DType.UINT16;
      case "MET_INT":
      case "MET_LONG":
        return DType.INT32;
      case "MET_UINT":
      case "MET_ULONG":
        return DType.UINT32;
      case "MET_FLOAT":
        return DType.FLOAT32;
      case "MET_DOUBLE":
        return DType.FLOAT64;
      case "MET_LONG_LONG":
      case "MET_ULONG_LONG":
        throw new BadContentException(name, "ElementType " + t.trim() + " is not supported: 64-bit integers have no voxel"
            + " type here; convert to MET_FLOAT or MET_DOUBLE");
      default:
        if (t.trim().endsWith("_ARRAY") || t.trim().endsWith("_MATRIX")) {
          throw new BadContentException(name, "ElementType " + Echo.quote(t.trim()) + " holds several values a voxel:"
              + " only scalar images are volumes");
        }
        throw new BadContentException(name, "unknown ElementType " + Echo.quote(t.trim()) + ": expected MET_CHAR,"
            + " MET_UCHAR, MET_SHORT, MET_USHORT, MET_INT, MET_UINT, MET_LONG, MET_ULONG, MET_FLOAT or MET_DOUBLE");
    }
  }

  /**
   * Where the voxels lie in a data file of {@code size} bytes whose own header ends at
   * {@code from}: {start, length}. HeaderSize counts from the file's start, as MetaIO seeks; -1
   * puts the voxels at the end; uncompressed data must fill the rest of the file exactly.
   */
  private static long[] region(String name, String dataName, long size, long from, Header h, long expected)
      throws VolumeFormatException {
    String of = dataName.equals(name) ? "" : " (data file of " + name + ")";
    long start;
    if (h.headerSize > 0) {
      if (h.headerSize < from) {
        throw new BadContentException(name, "HeaderSize " + h.headerSize + " points inside the header, which ends at byte "
            + from + "; give 0 for data right after it");
      }
      start = h.headerSize;
    } else if (h.headerSize == -1) {
      start = size - expected;
    } else {
      start = from;
    }
    if (h.compressed) {
      long avail = Math.max(0, size - start);
      long len = h.compressedSize > 0 ? h.compressedSize : avail;
      if (start > size || len > avail) {
        throw new VolumeFormatException(dataName, "truncated: CompressedDataSize is " + len + " bytes but " + avail
            + " follow the header" + of);
      }
      return new long[] {start, len};
    }
    long found = Math.max(0, size - Math.max(start, from));
    if (start < from || found < expected) {
      throw new VolumeFormatException(dataName, "truncated: expected " + expected + " bytes of voxel data, found " + found + of);
    }
    if (found > expected) {
      throw new VolumeFormatException(dataName, (found - expected) + " bytes follow the " + expected
          + " bytes of voxel data that DimSize and ElementType give" + of + "; the file is longer than its header says"
          + " (HeaderSize = -1 reads the last bytes)");
    }
    return new long[] {start, expected};
  }

  /** The slice files of {@code LIST}: one a line after the header. */
  private static List<Path> list(Path file, String name, InputStream in, String[] tokens, Header h) throws IOException {
    if (tokens.length > 2 || (tokens.length == 2 && !tokens[1].equalsIgnoreCase("2D"))) {
      throw new BadContentException(name, "ElementDataFile " + Echo.quote(String.join(" ", tokens)) + ": only LIST or"
          + " LIST 2D (one z-slice a file) is read");
    }
    List<Path> out = new ArrayList<>();
    long[] pos = {0};
    while (out.size() < h.dims[2]) {
      String line = readLine(in, pos, name);
      if (line == null) {
        throw new BadContentException(name, "ElementDataFile LIST names " + out.size() + " slice files, DimSize needs "
            + h.dims[2] + " (one file a line after it)");
      }
      if (!line.isBlank()) {
        out.add(resolve(file, name, line.trim()));
      }
    }
    return out;
  }

  /** The slice files of a {@code printf} pattern with first, last and step. */
  private static List<Path> pattern(Path file, String name, String[] tokens, Header h) throws VolumeFormatException {
    long[] v = new long[3];
    for (int i = 0; i < 3; i++) {
      try {
        v[i] = Long.parseLong(tokens[i + 1]);
      } catch (NumberFormatException e) {
        throw new BadContentException(name, "ElementDataFile " + Echo.quote(String.join(" ", tokens)) + ": expected a"
            + " file name pattern with first, last and step numbers");
      }
    }
    if (v[2] == 0 || (v[1] - v[0]) / v[2] + 1 != h.dims[2] || (v[1] - v[0]) % v[2] != 0) {
      throw new BadContentException(name, "ElementDataFile " + Echo.quote(String.join(" ", tokens)) + " names "
          + (v[2] == 0 || (v[1] - v[0]) / v[2] < 0 ? 0 : (v[1] - v[0]) / v[2] + 1) + " slice files, DimSize needs " + h.dims[2]);
    }
    List<Path> out = new ArrayList<>();
    for (long i = v[0]; out.size() < h.dims[2]; i += v[2]) {
      String n;
      try {
        n = String.format(Locale.ROOT, tokens[0], i);
      } catch (java.util.IllegalFormatException e) {
        throw new BadContentException(name, "ElementDataFile pattern " + Echo.quote(tokens[0]) + ": expected one"
            + " integer conversion such as %03d");
      }
      out.add(resolve(file, name, n));
    }
    return out;
  }

  private static Path resolve(Path header, String name, String value) throws VolumeFormatException {
    Path p;
    try {
      p = Path.of(value);
    } catch (java.nio.file.InvalidPathException e) {
      throw new BadContentException(name, "ElementDataFile " + Echo.quote(value) + " is not a file name: " + e.getReason());
    }
    Path folder = header.toAbsolutePath().getParent();
    return p.isAbsolute() || folder == null ? p : folder.resolve(p);
  }

  /** The slice files of a LIST or pattern, one after another, each checked as it is reached. */
  private static final class SliceFiles extends InputStream {
    private final String name;
    private final List<Path> files;
    private final Header h;
    private final long sliceBytes;
    private int next;
    private InputStream current;

    SliceFiles(String name, List<Path> files, Header h) throws IOException {
      this.name = name;
      this.files = files;
      this.h = h;
      this.sliceBytes = (long) h.dims[0] * h.dims[1] * h.dtype.bytes();
      for (Path p : files) {
        region(name, p.toString(), dataFileSize(name, p), 0, h, sliceBytes); // every file there and of its size
      }
    }

    private boolean advance() throws IOException {
      if (current != null) {
        current.close();
        current = null;
      }
      if (next >= files.size()) {
        return false;
      }
      Path p = files.get(next++);
      long[] r = region(name, p.toString(), RawReader.fileSize(p), 0, h, sliceBytes);
      InputStream in = RawReader.openFile(p);
      try {
        RawReader.skipFully(in, r[0]);
        current = h.compressed ? new InflatedStream(p.toString(), InflatedStream.bounded(in, r[1]), sliceBytes)
            : InflatedStream.bounded(in, r[1]);
      } catch (IOException | RuntimeException e) {
        RawReader.closeSuppressing(in, e);
        throw e;
      }
      return true;
    }

    @Override
    public int read() throws IOException {
      byte[] b = new byte[1];
      return read(b, 0, 1) < 0 ? -1 : b[0] & 0xff;
    }

    @Override
    public int read(byte[] b, int off, int len) throws IOException {
      while (true) {
        if (current == null && !advance()) {
          return -1;
        }
        int k = current.read(b, off, len);
        if (k >= 0 || len == 0) {
          return k;
        }
        if (!advance()) {
          return -1;
        }
      }
    }

    @Override
    public void close() throws IOException {
      if (current != null) {
        current.close();
      }
    }
  }

  /** A data file's size; a missing or unreadable one named with the header that names it. */
  private static long dataFileSize(String name, Path p) throws VolumeFormatException {
    try {
      return RawReader.fileSize(p);
    } catch (VolumeFormatException e) {
      throw new VolumeFormatException(name, "ElementDataFile: " + e.getMessage(), e);
    } catch (IOException e) {
      throw new VolumeFormatException(name, "ElementDataFile: " + p + ": cannot be read", e);
    }
  }

  private static VolumeFormatException missing(String name, String field) {
    return new BadContentException(name, "missing '" + field + "' field in the MetaImage header");
  }

  private static long integer(String name, Map<String, String> f, String key, long dflt, long min, long max)
      throws VolumeFormatException {
    String v = f.get(key);
    if (v == null) {
      return dflt;
    }
    long x;
    try {
      x = Long.parseLong(v.trim());
    } catch (NumberFormatException e) {
      throw new BadContentException(name, key + " " + Echo.quote(v) + ": expected a whole number");
    }
    if (x < min || x > max) {
      throw new BadContentException(name, key + " " + Echo.quote(v) + ": expected " + (max == Long.MAX_VALUE
          ? "at least " + min : min + " to " + max));
    }
    return x;
  }

  private static double[] numbers(String name, Map<String, String> f, String key, int n) throws VolumeFormatException {
    String v = f.get(key);
    if (v == null) {
      return null;
    }
    String[] t = v.trim().split("\\s+");
    if (t.length != n) {
      throw new BadContentException(name, key + " " + Echo.quote(v) + ": expected " + n + " numbers for NDims "
          + (key.equals("TransformMatrix") || key.equals("Rotation") || key.equals("Orientation") ? (int) Math.sqrt(n) : n));
    }
    double[] out = new double[n];
    for (int i = 0; i < n; i++) {
      out[i] = number(name, key, t[i]);
    }
    return out;
  }

  private static double number(String name, String key, String t) throws VolumeFormatException {
    String s = t.trim();
    if (!s.matches("[-+]?(\\d+\\.?\\d*|\\.\\d+)([eE][-+]?\\d+)?")) {
      throw new BadContentException(name, key + " holds " + Echo.quote(s) + ": expected finite numbers");
    }
    double d = Double.parseDouble(s);
    if (!Double.isFinite(d)) {
      throw new BadContentException(name, key + " holds " + Echo.quote(s) + ": expected finite numbers");
    }
    return d;
  }

  /** MetaIO's booleans: True or False (also true, false, 1, 0). */
  private static boolean bool(String name, Map<String, String> f, String key) throws VolumeFormatException {
    String v = f.get(key).trim();
    switch (v) {
      case "True":
      case "true":
      case "TRUE":
      case "1":
        return true;
      case "False":
      case "false":
      case "FALSE":
      case "0":
        return false;
      default:
        throw new BadContentException(name, key + " " + Echo.quote(v) + ": expected True or False");
    }
  }

  /** One line ending in LF (a CR before it dropped); null at the end of the stream. */
  private static String readLine(InputStream in, long[] pos, String name) throws IOException {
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
      if (line.size() >= MAX_LINE_BYTES) {
        throw new BadContentException(name, "header line longer than " + MAX_LINE_BYTES + " bytes: not a MetaImage header");
      }
      line.write(b);
      b = in.read();
    }
    String s = line.toString(StandardCharsets.UTF_8);
    return s.endsWith("\r") ? s.substring(0, s.length() - 1) : s;
  }
}
