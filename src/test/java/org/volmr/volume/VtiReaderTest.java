package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;
import static org.volmr.volume.MetaImageReaderTest.concat;
import static org.volmr.volume.MetaImageReaderTest.readAll;
import static org.volmr.volume.MetaImageReaderTest.swapped;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.Base64;
import java.util.Random;
import java.util.zip.Deflater;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.CsvSource;
import org.junit.jupiter.params.provider.ValueSource;

/**
 * VTK XML images: files VTK's own writer made (scripts/make_vtk_fixtures.py, the oracle) and files
 * written here in every encoding, type and byte order, read back byte for byte; and the faults.
 */
class VtiReaderTest {
  @TempDir
  Path dir;

  static final int NX = 5;
  static final int NY = 4;
  static final int NZ = 3;

  /** The fixtures' arrays, little-endian: density int16 = x + 10y + 100z - 150, speed float32 = 0.5x - y + z^2. */
  static byte[] fixture(String array) {
    ByteBuffer b = ByteBuffer.allocate(NX * NY * NZ * (array.equals("density") ? 2 : 4)).order(ByteOrder.LITTLE_ENDIAN);
    for (int z = 0; z < NZ; z++) {
      for (int y = 0; y < NY; y++) {
        for (int x = 0; x < NX; x++) {
          if (array.equals("density")) {
            b.putShort((short) (x + 10 * y + 100 * z - 150));
          } else {
            b.putFloat((float) (0.5 * x - y + z * z));
          }
        }
      }
    }
    return b.array();
  }

  static Path resource(String name) throws Exception {
    return Path.of(VtiReaderTest.class.getResource("vtk/" + name).toURI());
  }

  static byte[] read(Path f, String array) throws IOException {
    try (VolumeSource s = VolumeSources.open(f, null, null, null, array)) {
      return readAll(s);
    }
  }

  @ParameterizedTest
  @ValueSource(strings = {"ascii.vti", "binary.vti", "binary-zlib.vti", "appended-raw.vti", "appended-base64.vti",
      "appended-zlib-uint64.vti", "appended-raw-bigendian.vti"})
  void filesVtkWroteReadAsVtkWroteThem(String name) throws Exception {
    Path f = resource(name);
    for (String array : new String[] {"density", "speed"}) {
      try (VolumeSource s = VolumeSources.open(f, null, null, null, array)) {
        assertEquals(array.equals("density") ? DType.INT16 : DType.FLOAT32, s.dtype());
        assertArrayEquals(new int[] {NX, NY, NZ}, s.dims());
        assertArrayEquals(new double[] {0.5, 0.75, 2}, s.spacing());
        assertArrayEquals(new double[] {1, 2, 3}, s.orientation().origin());
        assertArrayEquals(new double[] {0, 1, 0}, s.orientation().axis(1));
        assertEquals("VTK world", s.orientation().space());
        assertTrue(s.warnings().isEmpty(), s.warnings().toString());
        assertArrayEquals(fixture(array), readAll(s), name + " " + array);
      }
    }
    BadContentException e = assertThrows(BadContentException.class, () -> read(f, null));
    assertTrue(e.getMessage().contains("holds 2 point-data arrays, 'density', 'speed' (active scalars 'density');"
        + " choose one with --array NAME"), e.getMessage());
    e = assertThrows(BadContentException.class, () -> read(f, "pressure"));
    assertTrue(e.getMessage().contains("has no point-data array 'pressure' (--array); it holds 'density', 'speed'"),
        e.getMessage());
  }

  @Test
  void theOnlyArrayNeedsNoFlagAndVtkMetaImagesRead() throws Exception {
    assertArrayEquals(fixture("density"), read(resource("density-only.vti"), null));
    for (String n : new String[] {"density.mhd", "density-zlib.mhd"}) {
      try (VolumeSource s = VolumeSources.open(resource(n), null, null, null)) {
        assertEquals(DType.INT16, s.dtype());
        assertArrayEquals(new double[] {0.5, 0.75, 2}, s.spacing());
        assertArrayEquals(new double[] {1, 2, 3}, s.orientation().origin());
        assertNull(s.orientation().anatomical(), "'???' is unknown");
        assertArrayEquals(fixture("density"), readAll(s), n);
      }
    }
  }

  @Test
  void directionIsReadAsVtkMapsIndicesToTheWorld() throws Exception {
    // the script checked with VTK that index (1, 0, 0) lies at origin + 0.5 * (0, 1, 0)
    try (VolumeSource s = VolumeSources.open(resource("direction.vti"), null, null, null, null)) {
      assertArrayEquals(new double[] {0, 1, 0}, s.orientation().axis(0));
      assertArrayEquals(new double[] {-1, 0, 0}, s.orientation().axis(1));
      assertArrayEquals(new double[] {0, 0, 1}, s.orientation().axis(2));
      assertTrue(s.warnings().get(0).contains("Direction 0 -1 0 1 0 0 0 0 1 turns or flips the axes"),
          s.warnings().toString());
      assertArrayEquals(fixture("density"), readAll(s));
    }
  }

  // ---- files written here ----

  /** How a test file stores its array. */
  record Layout(String format, boolean big, boolean uint64, int zlibBlock) {}

  static byte[] header(long v, Layout l) {
    ByteBuffer b = ByteBuffer.allocate(l.uint64 ? 8 : 4).order(l.big ? ByteOrder.BIG_ENDIAN : ByteOrder.LITTLE_ENDIAN);
    if (l.uint64) {
      b.putLong(v);
    } else {
      b.putInt((int) v);
    }
    return b.array();
  }

  /** The encoded payload: byte count and data, or VTK's zlib header and blocks (header, blocks as VTK separates them). */
  static byte[][] payload(byte[] data, Layout l) {
    if (l.zlibBlock == 0) {
      return new byte[][] {concat(header(data.length, l), data)};
    }
    int n = (data.length + l.zlibBlock - 1) / l.zlibBlock;
    ByteArrayOutputStream blocks = new ByteArrayOutputStream();
    ByteArrayOutputStream head = new ByteArrayOutputStream();
    head.writeBytes(header(n, l));
    head.writeBytes(header(l.zlibBlock, l));
    head.writeBytes(header(data.length % l.zlibBlock, l));
    for (int i = 0; i < n; i++) {
      Deflater d = new Deflater();
      d.setInput(data, i * l.zlibBlock, Math.min(l.zlibBlock, data.length - i * l.zlibBlock));
      d.finish();
      byte[] buf = new byte[l.zlibBlock * 2 + 64];
      int k = d.deflate(buf);
      d.end();
      head.writeBytes(header(k, l));
      blocks.write(buf, 0, k);
    }
    return new byte[][] {head.toByteArray(), blocks.toByteArray()};
  }

  static String b64(byte[][] parts) {
    StringBuilder s = new StringBuilder();
    for (byte[] p : parts) {
      s.append(Base64.getEncoder().encodeToString(p));
    }
    return s.toString();
  }

  /** A .vti of one array {@code data} (file byte order) of {@code type}, dims 3 x 2 x 4. */
  static byte[] vti(String type, byte[] data, Layout l, String extraImage) {
    String root = "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\""
        + (l.big ? "BigEndian" : "LittleEndian") + "\" header_type=\"" + (l.uint64 ? "UInt64" : "UInt32") + "\""
        + (l.zlibBlock > 0 ? " compressor=\"vtkZLibDataCompressor\"" : "") + ">\n"
        + "<ImageData WholeExtent=\"0 2 0 1 0 3\" Origin=\"0 0 0\" Spacing=\"1 1 1\"" + extraImage + ">\n"
        + "<Piece Extent=\"0 2 0 1 0 3\"><PointData Scalars=\"v\">\n";
    byte[][] p = payload(data, l);
    String array = "<DataArray type=\"" + type + "\" Name=\"v\" format=\"";
    String tail = "</PointData><CellData></CellData></Piece>\n</ImageData>\n";
    switch (l.format) {
      case "binary":
        return (root + array + "binary\">\n  " + b64(p) + "\n</DataArray>" + tail + "</VTKFile>\n")
            .getBytes(StandardCharsets.US_ASCII);
      case "raw":
        return concat((root + array + "appended\" offset=\"0\"/>" + tail + "<AppendedData encoding=\"raw\">\n   _")
            .getBytes(StandardCharsets.US_ASCII), concat(p), "\n</AppendedData>\n</VTKFile>\n".getBytes(StandardCharsets.US_ASCII));
      case "base64":
        return (root + array + "appended\" offset=\"0\"/>" + tail + "<AppendedData encoding=\"base64\">\n   _" + b64(p)
            + "\n</AppendedData>\n</VTKFile>\n").getBytes(StandardCharsets.US_ASCII);
      default:
        throw new AssertionError(l.format);
    }
  }

  @ParameterizedTest
  @CsvSource({"Int8, int8", "UInt8, uint8", "Int16, int16", "UInt16, uint16", "Int32, int32", "UInt32, uint32",
      "Float32, float32", "Float64, float64"})
  void everyTypeEncodingByteOrderHeaderTypeAndCompressionReadsTheVoxels(String type, String dtype) throws IOException {
    DType t = DType.parse(dtype);
    byte[] v = new byte[3 * 2 * 4 * t.bytes()];
    new Random(type.hashCode()).nextBytes(v);
    int n = 0;
    for (String format : new String[] {"binary", "raw", "base64"}) {
      for (boolean big : new boolean[] {false, true}) {
        for (boolean uint64 : new boolean[] {false, true}) {
          for (int block : new int[] {0, 7 * t.bytes(), 1 << 15}) {
            Layout l = new Layout(format, big, uint64, block);
            Path f = dir.resolve("t" + n++ + ".vti");
            Files.write(f, vti(type, big ? swapped(v, t.bytes()) : v, l, ""));
            try (VolumeSource s = VolumeSources.open(f, null, null, null, null)) {
              assertEquals(t, s.dtype());
              assertArrayEquals(v, readAll(s), type + " " + l);
            }
          }
        }
      }
    }
  }

  @Test
  void asciiValuesAndDirectionAreRead() throws IOException {
    Path f = dir.resolve("a.vti");
    StringBuilder vals = new StringBuilder();
    byte[] want = new byte[24 * 4];
    for (int i = 0; i < 24; i++) {
      float x = i * 0.25f - 3;
      vals.append(x).append(i % 5 == 4 ? "\n" : "  ");
      ByteBuffer.wrap(want, 4 * i, 4).order(ByteOrder.LITTLE_ENDIAN).putFloat(x);
    }
    String xml = "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"1 3 5 6 0 3\" Origin=\"-1 2.5 0\" Spacing=\"0.5 0.5 1\""
        + " Direction=\"0 -1 0 1 0 0 0 0 1\"><Piece Extent=\"1 3 5 6 0 3\"><PointData><!-- values -->"
        + "<DataArray type=\"Float32\" Name=\"f\" format=\"ascii\">" + vals + "</DataArray></PointData></Piece>"
        + "</ImageData></VTKFile>";
    Files.writeString(f, xml);
    try (VolumeSource s = VolumeSources.open(f, null, null, null, null)) {
      assertArrayEquals(new int[] {3, 2, 4}, s.dims());
      assertArrayEquals(want, readAll(s));
      assertArrayEquals(new double[] {0, 1, 0}, s.orientation().axis(0), "the matrix's first column: the x axis");
      assertArrayEquals(new double[] {-1, 0, 0}, s.orientation().axis(1));
      assertArrayEquals(new double[] {-1, 2.5, 0}, s.orientation().origin());
      assertTrue(s.warnings().get(0).contains("render the voxels in stored order"), s.warnings().toString());
    }
    Files.writeString(f, xml.replace("<PointData>", "<PointData/><CellData>").replace("</PointData>", "</CellData>"));
    BadContentException c = assertThrows(BadContentException.class, () -> read(f, null));
    assertTrue(c.getMessage().contains("holds cell data only (1 arrays): a volume needs point data"), c.getMessage());
    Files.writeString(f, xml.replace(vals.toString(), vals + " 7"));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> read(f, null));
    assertTrue(e.getMessage().contains("holds more than the 24 values"), e.getMessage());
    Files.writeString(f, xml.replace(vals.toString(), vals.substring(0, vals.indexOf("  ", 20))));
    IOException t = assertThrows(IOException.class, () -> read(f, null));
    assertTrue(t.getMessage().startsWith(f + ": truncated"), t.getMessage());
    Files.writeString(f, xml.replace("Float32", "UInt8").replace(vals.toString(), "1 2 256"));
    e = assertThrows(VolumeFormatException.class, () -> read(f, null));
    assertTrue(e.getMessage().contains("value 3 is 256, outside uint8's range"), e.getMessage());
  }

  /** Content VolMR refuses: one BadContentException line naming the file. */
  @ParameterizedTest
  @CsvSource(delimiter = '|', value = {
      "type=\"UInt8\"|type=\"Int64\"|is Int64: 64-bit integers have no voxel type here",
      "Name=\"v\"|Name=\"v\" NumberOfComponents=\"3\"|has 3 components: only scalar arrays",
      "byte_order|compressor=\"vtkLZ4DataCompressor\" byte_order|compressor 'vtkLZ4DataCompressor' is not read",
      "type=\"ImageData\"|type=\"PolyData\"|VTKFile type is 'PolyData': only ImageData",
      "Spacing=\"1 1 1\"|Spacing=\"1 -1 1\"|the y spacing is -1",
      "<Piece Extent=\"0 2 0 1 0 3\">|<Piece Extent=\"0 2 0 1 0 1\">|the Piece's Extent '0 2 0 1 0 1' is not the WholeExtent",
      "</Piece>|</Piece><Piece Extent=\"0 2 0 1 0 3\"></Piece>|holds several pieces"})
  void refusedContentIsOneLine(String from, String to, String expected) throws IOException {
    Path f = dir.resolve("r.vti");
    String xml = new String(vti("UInt8", new byte[24], new Layout("binary", false, false, 0), ""), StandardCharsets.US_ASCII);
    assertTrue(xml.contains(from), from);
    Files.writeString(f, xml.replaceFirst(java.util.regex.Pattern.quote(from), java.util.regex.Matcher.quoteReplacement(to)));
    BadContentException e = assertThrows(BadContentException.class, () -> read(f, null));
    assertTrue(e.getMessage().startsWith(f + ": ") && e.getMessage().contains(expected), e.getMessage());
    assertEquals(1, e.getMessage().lines().count());
  }

  /** Damaged data: a VolumeFormatException (exit 1) naming the file. */
  @Test
  void truncatedAndCorruptDataAreRefused() throws IOException {
    byte[] v = new byte[24 * 2];
    new Random(1).nextBytes(v);
    Path f = dir.resolve("d.vti");
    byte[] raw = vti("Int16", v, new Layout("raw", false, false, 0), "");
    int data = indexOf(raw, "\n   _") + 5;
    Files.write(f, Arrays.copyOf(raw, data + 30));
    IOException t = assertThrows(IOException.class, () -> read(f, null));
    assertTrue(t.getMessage().startsWith(f + ": truncated: expected 48 bytes of voxel data, found 26"), t.getMessage());
    VolumeFormatException e;
    byte[] wrongCount = raw.clone();
    wrongCount[data] = 47;
    Files.write(f, wrongCount);
    e = assertThrows(VolumeFormatException.class, () -> read(f, null));
    assertTrue(e.getMessage().contains("holds 47 bytes by its header, expected 48"), e.getMessage());

    byte[] z = vti("Int16", v, new Layout("raw", false, false, 16), "");
    int zd = indexOf(z, "\n   _") + 5 + 4 * 6; // after 3 blocks' sizes: the first block
    z[zd + 3] ^= 0x10;
    Files.write(f, z);
    e = assertThrows(VolumeFormatException.class, () -> read(f, null));
    assertTrue(e.getMessage().contains("block 1 of 3 of point-data array 'v' is corrupt"), e.getMessage());

    String b = new String(vti("Int16", v, new Layout("binary", false, false, 0), ""), StandardCharsets.US_ASCII);
    Files.writeString(f, b.replaceFirst("binary\">\n  (.)", "binary\">\n  \\$"));
    e = assertThrows(VolumeFormatException.class, () -> read(f, null));
    assertTrue(e.getMessage().contains("holds the character '$' at its character"), e.getMessage());

    Files.writeString(f, b.replace("\n</DataArray>", "AAAA\n</DataArray>"));
    e = assertThrows(VolumeFormatException.class, () -> read(f, null));
    assertTrue(e.getMessage().contains("point-data array 'v' holds more data than the 48 bytes its header gives"),
        e.getMessage());
    Files.writeString(f, b.substring(0, b.length() / 2));
    e = assertThrows(VolumeFormatException.class, () -> read(f, null));
    assertTrue(e.getMessage().startsWith(f + ": ") && e.getMessage().lines().count() == 1, e.getMessage());
    Files.writeString(f, "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 1 0 1 0 1\"></VTKFile>");
    e = assertThrows(VolumeFormatException.class, () -> read(f, null));
    assertTrue(e.getMessage().contains("is not a well-formed VTK XML file at line 1"), e.getMessage());
  }

  static int indexOf(byte[] hay, String s) {
    byte[] n = s.getBytes(StandardCharsets.US_ASCII);
    outer:
    for (int i = 0; i + n.length <= hay.length; i++) {
      for (int j = 0; j < n.length; j++) {
        if (hay[i + j] != n[j]) {
          continue outer;
        }
      }
      return i;
    }
    return -1;
  }
}
