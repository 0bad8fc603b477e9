package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertInstanceOf;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Random;
import java.util.zip.DeflaterOutputStream;
import java.util.zip.GZIPOutputStream;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.CsvSource;

/** MetaImage files written here with known voxels, read back byte for byte. */
class MetaImageReaderTest {
  @TempDir
  Path dir;

  static final int X = 3;
  static final int Y = 2;
  static final int Z = 4;

  /** Random little-endian voxels of {@code t} (any bit pattern: the reader copies, never interprets). */
  static byte[] voxels(DType t, long seed) {
    byte[] b = new byte[X * Y * Z * t.bytes()];
    new Random(seed).nextBytes(b);
    return b;
  }

  static byte[] swapped(byte[] le, int size) {
    byte[] b = le.clone();
    for (int o = 0; o < b.length; o += size) {
      for (int i = 0; i < size; i++) {
        b[o + i] = le[o + size - 1 - i];
      }
    }
    return b;
  }

  static byte[] concat(byte[]... parts) {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    for (byte[] p : parts) {
      b.writeBytes(p);
    }
    return b.toByteArray();
  }

  static byte[] ascii(String s) {
    return s.getBytes(StandardCharsets.ISO_8859_1);
  }

  static byte[] zlib(byte[] data) throws IOException {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    try (DeflaterOutputStream z = new DeflaterOutputStream(b)) {
      z.write(data);
    }
    return b.toByteArray();
  }

  static byte[] gzip(byte[] data) throws IOException {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    try (GZIPOutputStream z = new GZIPOutputStream(b)) {
      z.write(data);
    }
    return b.toByteArray();
  }

  static String header(String type, String extra) {
    return "ObjectType = Image\nNDims = 3\nBinaryData = True\n" + extra + "DimSize = " + X + " " + Y + " " + Z
        + "\nElementType = " + type + "\n";
  }

  /** Every voxel of {@code s}, read two slices and then the rest, as the importer reads layers. */
  static byte[] readAll(VolumeSource s) throws IOException {
    int[] d = s.dims();
    int slice = (int) s.sliceBytes();
    byte[] out = new byte[slice * d[2]];
    int first = Math.min(2, d[2]);
    s.readSlices(first, out, 0);
    s.readSlices(d[2] - first, out, first * slice);
    return out;
  }

  static byte[] read(Path p) throws IOException {
    try (VolumeSource s = VolumeSources.open(p, null, null, null)) {
      return readAll(s);
    }
  }

  @ParameterizedTest
  @CsvSource({"MET_CHAR, int8", "MET_UCHAR, uint8", "MET_SHORT, int16", "MET_USHORT, uint16", "MET_INT, int32",
      "MET_UINT, uint32", "MET_LONG, int32", "MET_ULONG, uint32", "MET_FLOAT, float32", "MET_DOUBLE, float64"})
  void everyElementTypeInBothByteOrdersReadsTheVoxels(String type, String dtype) throws IOException {
    DType t = DType.parse(dtype);
    for (boolean msb : new boolean[] {false, true}) {
      byte[] v = voxels(t, type.hashCode() + (msb ? 1 : 0));
      Path f = dir.resolve(type + msb + ".mha");
      String order = (msb ? "BinaryDataByteOrderMSB = True\n" : "ElementByteOrderMSB = False\n");
      Files.write(f, concat(ascii(header(type, order + "ElementSpacing = 0.5 0.75 2\n") + "ElementDataFile = LOCAL\n"),
          msb ? swapped(v, t.bytes()) : v));
      try (VolumeSource s = VolumeSources.open(f, null, null, null)) {
        assertEquals(t, s.dtype(), type);
        assertArrayEquals(new int[] {X, Y, Z}, s.dims());
        assertArrayEquals(new double[] {0.5, 0.75, 2}, s.spacing());
        assertArrayEquals(v, readAll(s), type + (msb ? " MSB" : " LSB"));
      }
    }
  }

  @Test
  void detachedRawGzipZlibAndHeaderSizeReadTheSameVoxels() throws IOException {
    DType t = DType.UINT16;
    byte[] v = voxels(t, 7);
    Files.write(dir.resolve("a.raw"), v);
    Files.write(dir.resolve("a.mhd"), ascii(header("MET_USHORT", "") + "ElementDataFile = a.raw\n"));
    assertArrayEquals(v, read(dir.resolve("a.mhd")), ".mhd + .raw");

    Files.write(dir.resolve("FullHead.raw.gz"), gzip(v));
    Files.write(dir.resolve("g.mhd"), ascii(header("MET_USHORT", "CompressedData = True\n") + "ElementDataFile = FullHead.raw.gz\n"));
    assertArrayEquals(v, read(dir.resolve("g.mhd")), ".mhd + .raw.gz");

    byte[] z = zlib(v);
    Files.write(dir.resolve("z.mha"), concat(ascii(header("MET_USHORT", "CompressedData = True\nCompressedDataSize = "
        + z.length + "\n") + "ElementDataFile = LOCAL\n"), z, ascii("trailing bytes after the compressed size")));
    assertArrayEquals(v, read(dir.resolve("z.mha")), ".mha zlib with CompressedDataSize");
    Files.write(dir.resolve("z2.mha"), concat(ascii(header("MET_USHORT", "CompressedData = True\n")
        + "ElementDataFile = LOCAL\n"), z));
    assertArrayEquals(v, read(dir.resolve("z2.mha")), ".mha zlib to the end of the file");

    Files.write(dir.resolve("end.raw"), concat(ascii("some 23 bytes of header"), v));
    Files.write(dir.resolve("end.mhd"), ascii(header("MET_USHORT", "HeaderSize = -1\n") + "ElementDataFile = end.raw\n"));
    assertArrayEquals(v, read(dir.resolve("end.mhd")), "HeaderSize -1: the last bytes");
    Files.write(dir.resolve("skip.mhd"), ascii(header("MET_USHORT", "HeaderSize = 23\n") + "ElementDataFile = end.raw\n"));
    assertArrayEquals(v, read(dir.resolve("skip.mhd")), "HeaderSize 23");
  }

  @Test
  void listAndPatternOfSliceFilesReadInTheirOrder() throws IOException {
    DType t = DType.INT16;
    byte[] v = voxels(t, 11);
    int slice = X * Y * 2;
    StringBuilder list = new StringBuilder();
    for (int z = 0; z < Z; z++) {
      byte[] s = java.util.Arrays.copyOfRange(v, z * slice, (z + 1) * slice);
      // names that sort differently from the list's order: the list rules
      Files.write(dir.resolve("s" + (Z - z) + ".raw"), s);
      list.append("s").append(Z - z).append(".raw\n");
      Files.write(dir.resolve(String.format("p%03d.zraw", 2 * z + 1)), zlib(s));
    }
    Files.write(dir.resolve("l.mhd"), ascii(header("MET_SHORT", "") + "ElementDataFile = LIST\n" + list));
    assertArrayEquals(v, read(dir.resolve("l.mhd")), "LIST");
    Files.write(dir.resolve("p.mhd"), ascii(header("MET_SHORT", "CompressedData = True\n")
        + "ElementDataFile = p%03d.zraw 1 " + (2 * Z - 1) + " 2\n"));
    assertArrayEquals(v, read(dir.resolve("p.mhd")), "pattern, zlib slices");
  }

  @Test
  void orientationSpacingFallbackAndTwoDimensions() throws IOException {
    byte[] v = voxels(DType.UINT8, 3);
    Path f = dir.resolve("o.mha");
    Files.write(f, concat(ascii("ObjectType = Image\nNDims = 3\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\n"
        + "Offset = -10 20.5 3\nAnatomicalOrientation = RAI\nElementSize = 1 2 3\nDimSize = 3 2 4\n"
        + "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n"), v));
    try (VolumeSource s = VolumeSources.open(f, null, null, null)) {
      assertArrayEquals(new double[] {1, 2, 3}, s.spacing(), "ElementSize stands in for ElementSpacing, as MetaIO");
      SourceOrientation o = s.orientation();
      assertEquals("LPS", o.space());
      assertArrayEquals(new double[] {0, 1, 0}, o.axis(0), "the first three numbers: the x axis, as ITK");
      assertArrayEquals(new double[] {-1, 0, 0}, o.axis(1));
      assertArrayEquals(new double[] {0, 0, 1}, o.axis(2));
      assertArrayEquals(new double[] {-10, 20.5, 3}, o.origin());
      assertEquals("RAI", o.anatomical());
      assertTrue(s.warnings().get(0).contains("render the voxels in stored order"), s.warnings().toString());
      assertArrayEquals(v, readAll(s));
    }
    Path two = dir.resolve("two.mha");
    byte[] w = java.util.Arrays.copyOf(v, 6);
    Files.write(two, concat(ascii("NDims = 2\nDimSize = 3 2\nElementSpacing = 0.5 0.25\nElementType = MET_UCHAR\n"
        + "ElementDataFile = LOCAL\n"), w));
    try (VolumeSource s = VolumeSources.open(two, null, null, null)) {
      assertArrayEquals(new int[] {3, 2, 1}, s.dims());
      assertArrayEquals(new double[] {0.5, 0.25, 0.25}, s.spacing(), "one slice as thick as its finer pixel");
      assertArrayEquals(w, readAll(s));
      assertTrue(s.warnings().isEmpty());
    }
  }

  @Test
  void filesItkWroteReadWithItsDirections() throws Exception {
    // scripts/make_itk_fixtures.py: SimpleITK's direction rows 0 -1 0 / 1 0 0 / 0 0 1, so index (1, 0, 0)
    // lies at origin + 0.5 * (0, 1, 0), as the script checked with ITK
    byte[] density = VtiReaderTest.fixture("density");
    for (String n : new String[] {"turned.mha", "turned-zlib.mhd", "turned-double.mha"}) {
      Path f = Path.of(MetaImageReaderTest.class.getResource("itk/" + n).toURI());
      try (VolumeSource s = VolumeSources.open(f, null, null, null)) {
        SourceOrientation o = s.orientation();
        assertArrayEquals(new double[] {0, 1, 0}, o.axis(0), n);
        assertArrayEquals(new double[] {-1, 0, 0}, o.axis(1), n);
        assertArrayEquals(new double[] {0, 0, 1}, o.axis(2), n);
        assertArrayEquals(new double[] {1, 2, 3}, o.origin(), n);
        assertEquals("ALI", o.anatomical());
        assertArrayEquals(new double[] {0.5, 0.75, 2}, s.spacing());
        byte[] got = readAll(s);
        if (n.contains("double")) {
          assertEquals(DType.FLOAT64, s.dtype());
          for (int i = 0; i < density.length / 2; i++) {
            assertEquals(DType.INT16.get(density, i), DType.FLOAT64.get(got, i), n + " voxel " + i);
          }
        } else {
          assertEquals(DType.INT16, s.dtype());
          assertArrayEquals(density, got, n);
        }
      }
    }
  }

  /** A header fault: one BadContentException line naming the file and the field. */
  @ParameterizedTest
  @CsvSource(delimiter = '|', value = {
      "NDims = 3\\nElementNumberOfChannels = 3\\nDimSize = 3 2 4\\nElementType = MET_UCHAR\\n| ElementNumberOfChannels is 3",
      "NDims = 4\\nDimSize = 3 2 4 2\\nElementType = MET_UCHAR\\n| NDims is 4",
      "NDims = 3\\nDimSize = 3 2 4\\nElementType = MET_LONG_LONG\\n| ElementType MET_LONG_LONG is not supported",
      "NDims = 3\\nDimSize = 3 2 4\\nElementType = MET_FLOAT_ARRAY\\n| holds several values a voxel",
      "NDims = 3\\nBinaryData = False\\nDimSize = 3 2 4\\nElementType = MET_UCHAR\\n| BinaryData is False",
      "NDims = 3\\nDimSize = 3 2\\nElementType = MET_UCHAR\\n| DimSize '3 2': expected 3 numbers",
      "NDims = 3\\nDimSize = 3 2 4\\nDimSize = 3 2 4\\nElementType = MET_UCHAR\\n| is given twice, on header lines 2 and 3",
      "NDims = 3\\nDimSize = 3 2 4\\nElementSpacing = 1 0 1\\nElementType = MET_UCHAR\\n| the y spacing is 0",
      "NDims = 3\\nDimSize = 3 2 4\\nElementByteOrderMSB = maybe\\nElementType = MET_UCHAR\\n| expected True or False",
      "ObjectType = Mesh\\nNDims = 3\\nDimSize = 3 2 4\\nElementType = MET_UCHAR\\n| only an Image holds a volume",
      "NDims = 3\\nDimSize = 3 2 4\\nElementType = MET_UCHAR\\nTransformMatrix = 1 0 0 0 1 0 0 0 nan\\n| expected finite numbers",
      "P5 3 2 255\\n| not a MetaImage header"})
  void headerFaultsAreOneLineNamingTheField(String head, String expected) throws IOException {
    Path f = dir.resolve("bad.mha");
    Files.write(f, concat(ascii(head.replace("\\n", "\n") + "ElementDataFile = LOCAL\n"), new byte[200]));
    BadContentException e = assertThrows(BadContentException.class, () -> read(f));
    assertTrue(e.getMessage().startsWith(f + ": ") && e.getMessage().contains(expected), e.getMessage());
    assertEquals(1, e.getMessage().lines().count());
  }

  /** Data faults: a VolumeFormatException (exit 1), not a header refusal. */
  @Test
  void truncatedCorruptAndOverlongDataAreRefused() throws IOException {
    byte[] v = voxels(DType.UINT16, 5);
    String h = header("MET_USHORT", "") + "ElementDataFile = LOCAL\n";
    Path f = dir.resolve("t.mha");
    Files.write(f, concat(ascii(h), java.util.Arrays.copyOf(v, v.length - 1)));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> read(f));
    assertTrue(e.getMessage().contains("truncated: expected 48 bytes of voxel data, found 47"), e.getMessage());
    Files.write(f, concat(ascii(h), v, new byte[3]));
    e = assertThrows(VolumeFormatException.class, () -> read(f));
    assertTrue(e.getMessage().contains("3 bytes follow the 48 bytes of voxel data"), e.getMessage());

    byte[] z = zlib(v);
    String hz = header("MET_USHORT", "CompressedData = True\n") + "ElementDataFile = LOCAL\n";
    Files.write(f, concat(ascii(hz), java.util.Arrays.copyOf(z, z.length - 2)));
    e = assertThrows(VolumeFormatException.class, () -> read(f));
    assertTrue(e.getMessage().contains("zlib voxel data"), e.getMessage());
    z[z.length - 1] ^= 1; // the Adler-32 checksum
    Files.write(f, concat(ascii(hz), z));
    e = assertThrows(VolumeFormatException.class, () -> read(f));
    assertTrue(e.getMessage().contains("corrupt zlib voxel data"), e.getMessage());
    Files.write(f, concat(ascii(hz), zlib(concat(v, new byte[1]))));
    e = assertThrows(VolumeFormatException.class, () -> read(f));
    assertTrue(e.getMessage().contains("decompresses to more than the 48 bytes"), e.getMessage());

    Files.write(dir.resolve("l.mhd"), ascii(header("MET_USHORT", "") + "ElementDataFile = LIST\na.raw\nb.raw\n"));
    e = assertThrows(BadContentException.class, () -> read(dir.resolve("l.mhd")));
    assertTrue(e.getMessage().contains("names 2 slice files, DimSize needs 4"), e.getMessage());
    Files.write(dir.resolve("m.mhd"), ascii(header("MET_USHORT", "") + "ElementDataFile = missing.raw\n"));
    e = assertThrows(VolumeFormatException.class, () -> read(dir.resolve("m.mhd")));
    assertTrue(e.getMessage().startsWith(dir.resolve("m.mhd") + ": ElementDataFile: " + dir.resolve("missing.raw")
        + ": file not found"), e.getMessage());
    Files.write(f, ascii("NDims = 3\nDimSize = 2147483647 2147483647 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n"));
    e = assertThrows(VolumeFormatException.class, () -> read(f));
    assertTrue(e.getMessage().contains("one z-slice of 2147483647x2147483647 voxels is 4611686014132420609 bytes, more than a"
        + " Java array holds"), e.getMessage());
    Files.write(f, ascii(header("MET_USHORT", "")));
    e = assertThrows(BadContentException.class, () -> read(f));
    assertTrue(e.getMessage().contains("without 'ElementDataFile'"), e.getMessage());
  }

  @Test
  void nrrdAndOtherSourcesRecordNoOrientation() throws IOException {
    Path f = dir.resolve("r.raw");
    Files.write(f, new byte[8]);
    try (VolumeSource s = RawReader.open(f, new int[] {2, 2, 2}, DType.UINT8, null, false)) {
      assertNull(s.orientation());
    }
    assertInstanceOf(BadContentException.class, assertThrows(IOException.class, () -> MetaImageReader.open(
        Files.write(dir.resolve("e.mha"), new byte[0]))));
  }
}
