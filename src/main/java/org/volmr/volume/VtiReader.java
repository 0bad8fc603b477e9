package org.volmr.volume;

import org.volmr.config.Echo;
import java.io.IOException;
import java.io.InputStream;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.Locale;
import javax.xml.stream.XMLInputFactory;
import javax.xml.stream.XMLStreamConstants;
import javax.xml.stream.XMLStreamException;
import javax.xml.stream.XMLStreamReader;
import org.volmr.volume.VtiData.AsciiValues;
import org.volmr.volume.VtiData.Base64Stream;
import org.volmr.volume.VtiData.Blocks;
import org.volmr.volume.VtiData.ElementText;
import org.volmr.volume.VtiData.XmlPart;

/**
 * Reads VTK XML image data ({@code .vti}, {@code <VTKFile type="ImageData">}) as VTK's
 * vtkXMLImageDataReader does: {@code byte_order} ({@code LittleEndian}, {@code BigEndian}),
 * {@code header_type} ({@code UInt32}, the default, or {@code UInt64}), {@code compressor}
 * ({@code vtkZLibDataCompressor} or none); {@code <ImageData WholeExtent Origin Spacing Direction>}
 * with one {@code <Piece>} covering the whole extent; a point-data {@code <DataArray>} of one
 * component, of type Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32 or Float64, in
 * {@code format="ascii"} (numbers), {@code "binary"} (base64, after its byte-count or block header)
 * or {@code "appended"} (at its {@code offset} in {@code <AppendedData encoding="raw">} after the
 * {@code _}, or {@code "base64"}). The array is the only point-data array, or the one named by
 * {@code array} where there are several. Zlib data is inflated block by block, base64 decoded as
 * it is read ({@link VtiData}): memory holds one compressed and one inflated block (32 KiB each as VTK writes them;
 * a header may ask for up to {@value #MAX_BLOCK} bytes) besides the importer's layer of bricks.
 *
 * <p>The XML part is read with the JDK's streaming XML parser, no DTD or external entity
 * allowed; raw appended data is not XML, so the parser reads only up to {@code <AppendedData>}
 * and the voxels are then read by offset. Inline data ({@code ascii}, {@code binary}) is read by a
 * second pass of the parser that stops in the chosen array. {@code Origin} and {@code Direction}
 * are kept as given in a {@link SourceOrientation} (VTK's world; the matrix's columns are the axes).
 */
public final class VtiReader {
  /** Largest zlib block (uncompressed) a header may ask for. */
  static final int MAX_BLOCK = 1 << 26;

  private VtiReader() {}

  /** One DataArray's attributes. */
  private record ArrayInfo(String name, String type, String format, int components, long offset, int ordinal) {}

  /**
   * Opens a VTK XML image file.
   *
   * @param array the point-data array to read, or {@code null} for the only one
   * @throws VolumeFormatException naming the file and the fault ({@link BadContentException} for
   *     content VolMR refuses, such as several arrays and no {@code array})
   */
  public static VolumeSource open(Path file, String array) throws IOException {
    String name = file.toString();
    RawReader.fileSize(file);
    Structure s = new Structure(name);
    try (InputStream in = RawReader.openFile(file)) {
      XmlPart part = new XmlPart(in);
      s.parse(xml(name, part));
      s.appendedAt = part.end;
    }
    ArrayInfo a = s.choose(array);
    DType dtype = dtype(name, a);
    RawReader.checkSlice(name, s.dims, dtype); // before any size is computed from them
    long expected = (long) s.dims[0] * s.dims[1] * s.dims[2] * dtype.bytes();
    String what = "point-data array " + Echo.quote(a.name);
    InputStream data;
    boolean decoded; // whether data is already little-endian voxels
    InputStream file0 = RawReader.openFile(file);
    try {
      switch (a.format) {
        case "appended" -> {
          if (s.appendedEncoding == null) {
            throw new BadContentException(name, what + " is appended but the file has no <AppendedData> section");
          }
          if (a.offset < 0) {
            throw new BadContentException(name, what + " is appended but has no offset (or a negative one)");
          }
          long start = underscore(name, file0, s.appendedAt);
          if (RawReader.skipFully(file0, a.offset) != a.offset) {
            throw new VolumeFormatException(name, "truncated: " + what + " starts at offset " + a.offset
                + " of the appended data, past the end of the file (appended data starts at byte " + start + ")");
          }
          InputStream payload = s.appendedEncoding.equals("raw") ? file0
              : new Base64Stream(name, new java.io.InputStreamReader(file0, java.nio.charset.StandardCharsets.ISO_8859_1), what);
          data = payload(name, what, payload, s, expected);
          decoded = false;
        }
        case "binary" -> {
          Base64Stream text = new Base64Stream(name, ElementText.at(name, file0, a.ordinal), what);
          data = whole(name, what, payload(name, what, text, s, expected), text, expected);
          decoded = false;
        }
        case "ascii" -> {
          data = new AsciiValues(name, what, ElementText.at(name, file0, a.ordinal), dtype, expected / dtype.bytes());
          decoded = true;
        }
        default -> throw new BadContentException(name, what + " has format " + Echo.quote(a.format)
            + ": expected ascii, binary or appended");
      }
    } catch (IOException | RuntimeException | Error e) {
      RawReader.closeSuppressing(file0, e);
      throw e;
    }
    List<String> warnings = new ArrayList<>();
    if (!s.identityDirection()) {
      warnings.add(name + ": Direction " + s.directionText + " turns or flips the axes; " + Affine.STORED_ORDER);
    }
    return new RawReader.StreamSource(name, data, s.dims, s.spacing, dtype, s.bigEndian && !decoded, false, 1, 0)
        .warn(warnings).oriented(s.orientation());
  }

  static XMLStreamReader xml(String name, InputStream in) throws VolumeFormatException {
    XMLInputFactory f = XMLInputFactory.newDefaultFactory(); // the JDK's own, whatever else is on the class path
    f.setProperty(XMLInputFactory.SUPPORT_DTD, false);
    f.setProperty(XMLInputFactory.IS_SUPPORTING_EXTERNAL_ENTITIES, false);
    f.setProperty(XMLInputFactory.IS_COALESCING, false);
    try {
      // decoded here, not by the parser, which reports a malformed byte on stderr too; one that is
      // not UTF-8 becomes U+FFFD, refused wherever a number or keyword is expected
      return f.createXMLStreamReader(new java.io.InputStreamReader(in, java.nio.charset.StandardCharsets.UTF_8));
    } catch (XMLStreamException e) {
      throw notXml(name, e);
    }
  }

  /** A parse fault as one line: where, and the parser's reason without its own framing. */
  static VolumeFormatException notXml(String name, XMLStreamException e) {
    String msg = String.valueOf(e.getMessage());
    int m = msg.indexOf("Message:");
    msg = (m >= 0 ? msg.substring(m + 8) : msg).replaceAll("\\s+", " ").trim();
    javax.xml.stream.Location loc = e.getLocation();
    String at = loc == null || loc.getLineNumber() < 0 ? "" : " at line " + loc.getLineNumber() + ", column "
        + loc.getColumnNumber();
    return new VolumeFormatException(name, "is not a well-formed VTK XML file" + at + ": " + Echo.clip(msg), e);
  }

  /** The file's structure from its XML part. */
  private static final class Structure {
    final String name;
    String type;
    boolean bigEndian;
    boolean uint64;
    boolean zlib;
    int[] whole;
    int[] dims;
    double[] spacing = {1, 1, 1};
    double[] origin = {0, 0, 0};
    double[] direction = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    String directionText;
    int pieces;
    int[] pieceExtent;
    String scalars;
    final List<ArrayInfo> point = new ArrayList<>();
    int cellArrays;
    String appendedEncoding;
    long appendedAt;

    Structure(String name) {
      this.name = name;
    }

    void parse(XMLStreamReader x) throws VolumeFormatException {
      int ordinal = 0;
      List<String> path = new ArrayList<>();
      try {
        while (x.hasNext()) {
          int ev = x.next();
          if (ev == XMLStreamConstants.END_ELEMENT) {
            path.remove(path.size() - 1);
            continue;
          }
          if (ev != XMLStreamConstants.START_ELEMENT) {
            continue;
          }
          String el = x.getLocalName();
          String parent = path.isEmpty() ? null : path.get(path.size() - 1);
          path.add(el);
          if (parent == null) {
            root(x, el);
          } else if (el.equals("ImageData") && parent.equals("VTKFile")) {
            whole = ints(x, "WholeExtent", 6, null);
            spacing = doubles(x, "Spacing", 3, spacing);
            origin = doubles(x, "Origin", 3, origin);
            directionText = x.getAttributeValue(null, "Direction");
            direction = doubles(x, "Direction", 9, direction);
          } else if (el.equals("Piece") && parent.equals("ImageData")) {
            pieces++;
            if (pieces > 1) {
              throw new BadContentException(name, "holds several pieces: only a file of one piece is read; save the image"
                  + " as one piece (ParaView: File > Save Data; VTK: vtkXMLImageDataWriter with SetNumberOfPieces(1))");
            }
            pieceExtent = ints(x, "Extent", 6, null);
          } else if (el.equals("PointData") && parent.equals("Piece")) {
            scalars = x.getAttributeValue(null, "Scalars");
          } else if (el.equals("DataArray")) {
            if ("PointData".equals(parent)) {
              String comps = x.getAttributeValue(null, "NumberOfComponents");
              String off = x.getAttributeValue(null, "offset");
              point.add(new ArrayInfo(String.valueOf(x.getAttributeValue(null, "Name")), attr(x, "type"),
                  String.valueOf(x.getAttributeValue(null, "format")).toLowerCase(Locale.ROOT),
                  comps == null ? 1 : (int) integer("NumberOfComponents", comps, 1, Integer.MAX_VALUE),
                  off == null ? -1 : integer("offset", off, 0, Long.MAX_VALUE), ordinal));
            } else if ("CellData".equals(parent)) {
              cellArrays++;
            }
            ordinal++;
          } else if (el.equals("AppendedData") && parent.equals("VTKFile")) {
            String enc = x.getAttributeValue(null, "encoding");
            appendedEncoding = enc == null ? "" : enc;
            if (!appendedEncoding.equals("raw") && !appendedEncoding.equals("base64")) {
              throw new BadContentException(name, "AppendedData encoding " + Echo.quote(enc) + ": expected raw or base64");
            }
            return; // the rest is not XML when raw
          }
        }
      } catch (XMLStreamException e) {
        throw notXml(name, e);
      }
      if (type == null) {
        throw new VolumeFormatException(name, "is not a VTK XML file: no <VTKFile> element");
      }
    }

    private void root(XMLStreamReader x, String el) throws VolumeFormatException {
      if (!el.equals("VTKFile")) {
        throw new BadContentException(name, "is not a VTK XML file: its root element is <" + Echo.clip(el) + ">, expected"
            + " <VTKFile type=\"ImageData\">");
      }
      type = String.valueOf(x.getAttributeValue(null, "type"));
      if (!type.equals("ImageData")) {
        throw new BadContentException(name, "VTKFile type is " + Echo.quote(type) + ": only ImageData (a regular grid)"
            + " is a volume");
      }
      String bo = x.getAttributeValue(null, "byte_order");
      if (bo != null && !bo.equals("LittleEndian") && !bo.equals("BigEndian")) {
        throw new BadContentException(name, "byte_order " + Echo.quote(bo) + ": expected LittleEndian or BigEndian");
      }
      bigEndian = "BigEndian".equals(bo);
      String ht = x.getAttributeValue(null, "header_type");
      if (ht != null && !ht.equals("UInt32") && !ht.equals("UInt64")) {
        throw new BadContentException(name, "header_type " + Echo.quote(ht) + ": expected UInt32 or UInt64");
      }
      uint64 = "UInt64".equals(ht);
      String c = x.getAttributeValue(null, "compressor");
      if (c != null && !c.isEmpty() && !c.equals("vtkZLibDataCompressor")) {
        throw new BadContentException(name, "compressor " + Echo.quote(c) + " is not read: only zlib"
            + " (vtkZLibDataCompressor) or uncompressed data; save with zlib or no compression");
      }
      zlib = c != null && !c.isEmpty();
    }

    ArrayInfo choose(String wanted) throws VolumeFormatException {
      if (whole == null) {
        throw new BadContentException(name, "has no <ImageData WholeExtent=...> element");
      }
      dims = new int[3];
      for (int a = 0; a < 3; a++) {
        long n = (long) whole[2 * a + 1] - whole[2 * a] + 1;
        if (n < 1 || n > Integer.MAX_VALUE) {
          throw new BadContentException(name, "WholeExtent " + extent(whole) + ": the " + "xyz".charAt(a)
              + " extent is empty or too large; expected pairs of first and last index, first <= last");
        }
        dims[a] = (int) n;
      }
      if (pieces == 0) {
        throw new BadContentException(name, "has no <Piece>: the image holds no data");
      }
      if (!java.util.Arrays.equals(pieceExtent, whole)) {
        throw new BadContentException(name, "the Piece's Extent " + extent(pieceExtent) + " is not the WholeExtent "
            + extent(whole) + ": only a piece covering the whole image is read");
      }
      spacing = Spacing.checkHeader(name, "Spacing " + Spacing.list(spacing), spacing);
      if (point.isEmpty()) {
        throw new BadContentException(name, cellArrays > 0 ? "holds cell data only (" + cellArrays + " arrays): a volume"
            + " needs point data, a value at each grid point; convert it (ParaView: Cell Data to Point Data)"
            : "holds no point-data array: no voxel values");
      }
      List<String> names = new ArrayList<>();
      for (ArrayInfo a : point) {
        names.add(a.name);
      }
      if (wanted != null) {
        for (ArrayInfo a : point) {
          if (a.name.equals(wanted)) {
            return a;
          }
        }
        throw new BadContentException(name, "has no point-data array " + Echo.quote(wanted) + " (--array); it holds "
            + list(names));
      }
      if (point.size() > 1) {
        throw new BadContentException(name, "holds " + point.size() + " point-data arrays, " + list(names)
            + (scalars == null ? "" : " (active scalars " + Echo.quote(scalars) + ")") + "; choose one with --array NAME");
      }
      return point.get(0);
    }

    private String list(List<String> names) {
      StringBuilder b = new StringBuilder();
      for (String n : names) {
        b.append(b.length() == 0 ? "" : ", ").append(Echo.quote(n));
      }
      return Echo.clip(b.toString());
    }

    boolean identityDirection() {
      for (int i = 0; i < 9; i++) {
        if (direction[i] != (i % 4 == 0 ? 1 : 0)) {
          return false;
        }
      }
      return true;
    }

    SourceOrientation orientation() {
      double[][] axes = new double[3][3];
      for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
          axes[i][j] = direction[3 * j + i]; // column i of the row-major matrix
        }
      }
      return new SourceOrientation("VTK world", axes, origin, null);
    }

    private String attr(XMLStreamReader x, String a) throws VolumeFormatException {
      String v = x.getAttributeValue(null, a);
      if (v == null) {
        throw new BadContentException(name, "<" + x.getLocalName() + "> has no " + a + " attribute");
      }
      return v;
    }

    private int[] ints(XMLStreamReader x, String a, int n, int[] dflt) throws VolumeFormatException {
      String v = x.getAttributeValue(null, a);
      if (v == null) {
        if (dflt == null) {
          throw new BadContentException(name, "<" + x.getLocalName() + "> has no " + a + " attribute");
        }
        return dflt;
      }
      String[] t = v.trim().split("\\s+");
      if (t.length != n) {
        throw new BadContentException(name, a + " " + Echo.quote(v) + ": expected " + n + " integers");
      }
      int[] out = new int[n];
      for (int i = 0; i < n; i++) {
        out[i] = (int) integer(a, t[i], Integer.MIN_VALUE, Integer.MAX_VALUE);
      }
      return out;
    }

    private double[] doubles(XMLStreamReader x, String a, int n, double[] dflt) throws VolumeFormatException {
      String v = x.getAttributeValue(null, a);
      if (v == null) {
        return dflt;
      }
      String[] t = v.trim().split("\\s+");
      if (t.length != n) {
        throw new BadContentException(name, a + " " + Echo.quote(v) + ": expected " + n + " numbers");
      }
      double[] out = new double[n];
      for (int i = 0; i < n; i++) {
        if (!t[i].matches("[-+]?(\\d+\\.?\\d*|\\.\\d+)([eE][-+]?\\d+)?") || !Double.isFinite(Double.parseDouble(t[i]))) {
          throw new BadContentException(name, a + " " + Echo.quote(v) + ": expected " + n + " finite numbers");
        }
        out[i] = Double.parseDouble(t[i]);
      }
      return out;
    }

    private long integer(String a, String v, long min, long max) throws VolumeFormatException {
      long x;
      try {
        x = Long.parseLong(v.trim());
      } catch (NumberFormatException e) {
        throw new BadContentException(name, a + " " + Echo.quote(v) + ": expected an integer");
      }
      if (x < min || x > max) {
        throw new BadContentException(name, a + " " + Echo.quote(v) + ": out of range");
      }
      return x;
    }
  }

  private static String extent(int[] e) {
    StringBuilder b = new StringBuilder("'");
    for (int i = 0; i < e.length; i++) {
      b.append(i == 0 ? "" : " ").append(e[i]);
    }
    return b.append("'").toString();
  }

  private static DType dtype(String name, ArrayInfo a) throws VolumeFormatException {
    String what = "point-data array " + Echo.quote(a.name);
    if (a.components != 1) {
      throw new BadContentException(name, what + " has " + a.components + " components: only scalar arrays (one value a"
          + " voxel) are volumes; extract one component (ParaView: Calculator) or choose another with --array");
    }
    switch (a.type) {
      case "Int8":
      case "Char":
        return DType.INT8;
      case "UInt8":
        return DType.UINT8;
      case "Int16":
        return DType.INT16;
      case "UInt16":
        return DType.UINT16;
      case "Int32":
        return DType.INT32;
      case "UInt32":
        return DType.UINT32;
      case "Float32":
        return DType.FLOAT32;
      case "Float64":
        return DType.FLOAT64;
      case "Int64":
      case "UInt64":
        throw new BadContentException(name, what + " is " + a.type + ": 64-bit integers have no voxel type here; save it"
            + " as Float32 or Float64");
      default:
        throw new BadContentException(name, what + " has type " + Echo.quote(a.type) + ": expected Int8, UInt8, Int16,"
            + " UInt16, Int32, UInt32, Float32 or Float64");
    }
  }

  /**
   * Skips from the end of the {@code <AppendedData>} start tag (byte {@code at}, where {@code in}
   * stands) past whitespace and the {@code _} that starts the data; returns the data's first byte.
   */
  private static long underscore(String name, InputStream in, long at) throws IOException {
    if (RawReader.skipFully(in, at) != at) {
      throw new VolumeFormatException(name, "truncated inside <AppendedData>");
    }
    long pos = at;
    while (true) {
      int b = in.read();
      pos++;
      if (b == '_') {
        return pos;
      }
      if (b != ' ' && b != '\n' && b != '\r' && b != '\t') {
        throw new VolumeFormatException(name, b < 0 ? "truncated: the file ends before its appended data"
            : "the appended data does not start with '_' (byte " + (pos - 1) + ")");
      }
    }
  }

  /**
   * The voxel bytes (file byte order) of an array's decoded {@code payload}: after its header,
   * either the byte count (which must be {@code expected}) and the bytes, or zlib blocks.
   */
  private static InputStream payload(String name, String what, InputStream payload, Structure s, long expected)
      throws IOException {
    HeaderInts h = new HeaderInts(name, what, payload, s.uint64, s.bigEndian);
    if (!s.zlib) {
      long n = h.next("its byte count");
      if (n != expected) {
        throw new VolumeFormatException(name, what + " holds " + n + " bytes by its header, expected " + expected
            + " for the extent and type");
      }
      return InflatedStream.bounded(payload, expected);
    }
    long blocks = h.next("its block count");
    long blockSize = h.next("its block size");
    long last = h.next("its last block's size");
    if (blocks < 0 || blockSize < 1 || blockSize > MAX_BLOCK || last < 0 || last > blockSize
        || (blocks == 0 && expected != 0)) {
      throw new VolumeFormatException(name, what + " has a corrupt zlib header: " + blocks + " blocks of " + blockSize
          + " bytes, the last of " + last + " (blocks of 1 to " + MAX_BLOCK + " bytes expected)");
    }
    long total = blocks == 0 ? 0 : (blocks - 1) * blockSize + (last == 0 ? blockSize : last);
    if (total != expected) {
      throw new VolumeFormatException(name, what + " holds " + total + " bytes by its zlib header (" + blocks
          + " blocks of " + blockSize + ", the last of " + (last == 0 ? blockSize : last) + "), expected " + expected
          + " for the extent and type");
    }
    long[] sizes = new long[(int) blocks];
    long bound = blockSize + blockSize / 100 + 1024; // zlib's worst expansion is far less
    for (int i = 0; i < blocks; i++) {
      sizes[i] = h.next("the size of block " + (i + 1));
      if (sizes[i] < 1 || sizes[i] > bound) {
        throw new VolumeFormatException(name, what + " has a corrupt zlib header: block " + (i + 1) + " of " + blocks
            + " is " + sizes[i] + " bytes compressed, expected 1 to " + bound + " for blocks of " + blockSize);
      }
    }
    return new Blocks(name, what, payload, sizes, (int) blockSize, last == 0 ? (int) blockSize : (int) last);
  }

  /**
   * An inline array's voxels, whose text must end with them: more data than the header gives is
   * refused (appended data may hold other arrays after it; inline text holds one).
   */
  private static InputStream whole(String name, String what, InputStream data, InputStream text, long expected) {
    return new java.io.FilterInputStream(data) {
      private long left = expected;

      @Override
      public int read() throws IOException {
        byte[] one = new byte[1];
        return read(one, 0, 1) < 0 ? -1 : one[0] & 0xff;
      }

      @Override
      public int read(byte[] b, int off, int n) throws IOException {
        if (left == 0) {
          return -1;
        }
        int k = in.read(b, off, (int) Math.min(n, left));
        if (k > 0) {
          left -= k;
          if (left == 0 && text.read() >= 0) {
            throw new VolumeFormatException(name, what + " holds more data than the " + expected
                + " bytes its header gives");
          }
        }
        return k;
      }
    };
  }

  /** The header's integers, UInt32 or UInt64, in the file's byte order. */
  private static final class HeaderInts {
    private final String name;
    private final String what;
    private final InputStream in;
    private final int size;
    private final boolean big;

    HeaderInts(String name, String what, InputStream in, boolean uint64, boolean big) {
      this.name = name;
      this.what = what;
      this.in = in;
      this.size = uint64 ? 8 : 4;
      this.big = big;
    }

    long next(String field) throws IOException {
      byte[] b = in.readNBytes(size);
      if (b.length < size) {
        throw new VolumeFormatException(name, "truncated: " + what + " ends inside its header, at " + field);
      }
      long v = 0;
      for (int i = 0; i < size; i++) {
        int k = big ? i : size - 1 - i;
        v = (v << 8) | (b[k] & 0xff);
      }
      if (v < 0) {
        throw new VolumeFormatException(name, what + " has a corrupt header: " + field + " is "
            + Long.toUnsignedString(v));
      }
      return v;
    }
  }





}
