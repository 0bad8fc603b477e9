package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.zip.GZIPOutputStream;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.CsvSource;

class NrrdReaderTest {
  @TempDir
  Path dir;

  private static byte[] ascii(String s) {
    return s.getBytes(StandardCharsets.US_ASCII);
  }

  private static byte[] concat(byte[]... parts) {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    for (byte[] p : parts) {
      b.writeBytes(p);
    }
    return b.toByteArray();
  }

  private static byte[] gzip(byte[] data) throws IOException {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    try (GZIPOutputStream z = new GZIPOutputStream(b)) {
      z.write(data);
    }
    return b.toByteArray();
  }

  private static byte[] shorts(ByteOrder order, int... v) {
    ByteBuffer b = ByteBuffer.allocate(2 * v.length).order(order);
    for (int x : v) {
      b.putShort((short) x);
    }
    return b.array();
  }

  private static byte[] floats(ByteOrder order, float... v) {
    ByteBuffer b = ByteBuffer.allocate(4 * v.length).order(order);
    for (float x : v) {
      b.putFloat(x);
    }
    return b.array();
  }

  private Path file(String name, byte[] content) throws IOException {
    Path p = dir.resolve(name);
    Files.createDirectories(p.getParent());
    Files.write(p, content);
    return p;
  }

  private static String header(String type, String sizes, String encoding, String endian, String extra) {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: " + sizes + "\nencoding: " + encoding + "\n"
        + (endian == null ? "" : "endian: " + endian + "\n") + extra + "\n";
  }

  private static double[] values(VolumeSource src) throws IOException {
    byte[] all = VolumeFiles.readAll(src);
    double[] v = new double[all.length / src.dtype().bytes()];
    for (int i = 0; i < v.length; i++) {
      v[i] = src.dtype().get(all, i);
    }
    return v;
  }

  @Test
  void convertsBigEndianShortsToLittleEndian() throws IOException {
    int[] v = {1, -2, 300, -32768, 32767, 0x1234, 7, 8, -9, 10, 11, 12};
    Path f = file("be.nrrd", concat(ascii(header("short", "3 2 2", "raw", "big", "")),
        shorts(ByteOrder.BIG_ENDIAN, v)));
    try (VolumeSource src = NrrdReader.open(f)) {
      assertSame(DType.INT16, src.dtype());
      assertArrayEquals(new int[] {3, 2, 2}, src.dims());
      byte[] all = VolumeFiles.readAll(src);
      assertArrayEquals(shorts(ByteOrder.LITTLE_ENDIAN, v), all);
      assertEquals(-32768, DType.INT16.get(all, 3));
    }
  }

  @Test
  void convertsBigEndianGzipFloats() throws IOException {
    float[] v = {1.5f, -2.25f, 1e-30f, Float.MAX_VALUE, -0f, 3, 4, 5};
    Path f = file("bef.nrrd", concat(ascii(header("float", "2 2 2", "gz", "big", "")),
        gzip(floats(ByteOrder.BIG_ENDIAN, v))));
    try (VolumeSource src = NrrdReader.open(f)) {
      assertSame(DType.FLOAT32, src.dtype());
      assertArrayEquals(floats(ByteOrder.LITTLE_ENDIAN, v), VolumeFiles.readAll(src));
    }
  }

  @Test
  void readsDetachedDataRelativeToTheHeaderFolderWithSkips() throws IOException {
    byte[] data = shorts(ByteOrder.LITTLE_ENDIAN, 10, 20, 30, 40, 50, 60);
    file("hdr/data/vol.raw", concat(ascii("first line\nsecond line\n"), new byte[] {9, 9, 9}, data));
    Path h = file("hdr/vol.nhdr", ascii(header("ushort", "3 1 2", "raw", "little",
        "data file: data/vol.raw\nline skip: 2\nbyte skip: 3\n")));
    try (VolumeSource src = NrrdReader.open(h)) {
      assertSame(DType.UINT16, src.dtype());
      assertArrayEquals(new double[] {10, 20, 30, 40, 50, 60}, values(src));
      assertEquals(h.toString(), src.name());
    }
  }

  @Test
  void readsDetachedGzipDataWithByteSkipAfterDecompression() throws IOException {
    byte[] data = {1, 2, 3, 4, 5, 6, 7, 8};
    file("g.raw.gz", gzip(concat(new byte[] {99, 98}, data)));
    Path h = file("g.nhdr", ascii(header("uint8", "2 2 2", "gzip", null, "datafile: g.raw.gz\nbyte skip: 2\n")));
    try (VolumeSource src = NrrdReader.open(h)) {
      assertArrayEquals(data, VolumeFiles.readAll(src));
    }
  }

  @Test
  void byteSkipMinusOneTakesTheDataFromTheEndOfTheFile() throws IOException {
    byte[] data = {1, 2, 3, 4};
    file("tail.raw", concat(new byte[] {5, 5, 5, 5, 5}, data));
    Path h = file("tail.nhdr", ascii(header("uchar", "4 1 1", "raw", null, "data file: tail.raw\nbyte skip: -1\n")));
    try (VolumeSource src = NrrdReader.open(h)) {
      assertArrayEquals(data, VolumeFiles.readAll(src));
    }
  }

  @Test
  void spacingIsTheLengthOfEachSpaceDirection() throws IOException {
    Path f = file("sd.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null,
        "space: left-posterior-superior\nspace directions: (0.6,0.8,0) (0,0,-2.5) (1.5,0,0)\n"
            + "space origin: (1,2,3)\n")), new byte[] {42}));
    try (VolumeSource src = NrrdReader.open(f)) {
      double[] s = src.spacing();
      assertEquals(1.0, s[0], 1e-12);
      assertEquals(2.5, s[1], 1e-12);
      assertEquals(1.5, s[2], 1e-12);
      assertArrayEquals(new byte[] {42}, VolumeFiles.readAll(src));
      // these directions turn the axes: said once, naming the file
      assertEquals(1, src.warnings().size(), src.warnings().toString());
      String w = src.warnings().get(0);
      assertTrue(w.startsWith(f + ": space directions") && w.contains("render the voxels in stored order"), w);
    }
    Path aligned = file("aligned.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null,
        "space: left-posterior-superior\nspace directions: (0.5,0,0) (0,0.5,0) (0,0,2)\n")), new byte[] {42}));
    try (VolumeSource src = NrrdReader.open(aligned)) {
      assertArrayEquals(new double[] {0.5, 0.5, 2}, src.spacing());
      assertEquals(java.util.List.of(), src.warnings(), "axis-aligned directions need no warning");
    }
  }

  @ParameterizedTest(name = "spacings: {0}")
  @CsvSource(delimiter = '|', value = {
      "1 1 Infinity | the z spacing is Infinity, expected a positive finite number",
      "1 inf 1 | the y spacing is Infinity, expected a positive finite number",
      "1 -INF 1 | the y spacing is Infinity, expected a positive finite number",
      "0 1 1 | the x spacing is 0, expected a positive finite number",
      "1 1 1e-300 | the z spacing 1e-300 lies outside 1e-9..1e9, the range the renderers' single-precision arithmetic holds",
      "1e300 1e300 1e300 | the x spacing 1e300 lies outside",
      "1 1 1e-6 | the largest spacing 1 is 1000000 times the smallest 1e-6, more than the 10000 VolMR renders",
      "1 1 abc | spacings 'abc': expected a number"})
  void badSpacingsAreRefusedWithTheReason(String spacings, String reason) throws IOException {
    Path f = file("bad-sp.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null, "spacings: " + spacings + "\n")),
        new byte[] {1}));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertTrue(e.getMessage().startsWith(f + ": ") && e.getMessage().contains(reason), e.getMessage());
  }

  @ParameterizedTest(name = "space directions: {0}")
  @CsvSource(delimiter = '|', value = {
      "(1,0,0) (0,1,0) (0,0,0) | the z spacing is 0",
      "(1,0,0) (0,nan,0) (0,0,1) | the y axis vector holds nan, expected finite numbers",
      "(1,0,0) (0,1,0) (0,0,1e-7) | 1e7 times the smallest 1e-7"})
  void badSpaceDirectionsAreRefusedWithTheReason(String dirs, String reason) throws IOException {
    Path f = file("bad-sd.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null,
        "space: right-anterior-superior\nspace directions: " + dirs + "\n")), new byte[] {1}));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertTrue(e.getMessage().startsWith(f + ": space directions") && e.getMessage().contains(reason), e.getMessage());
  }

  @Test
  void spacingsAndSpaceDirectionsTogetherAreRefused() throws IOException {
    Path f = file("both.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null,
        "spacings: 1 1 1\nspace directions: (2,0,0) (0,2,0) (0,0,2)\n")), new byte[] {1}));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertTrue(e.getMessage().contains("both 'spacings' and 'space directions'"), e.getMessage());
  }

  @Test
  void aFieldGivenTwiceIsRefusedNamingItAndBothLines() throws IOException {
    // line 1 magic, 2 type, 3 dimension, 4 sizes, 5 encoding, 6 the second sizes
    Path f = file("twice.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null, "sizes: 2 2 2\n")), new byte[8]));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertTrue(e.getMessage().startsWith(f + ": field 'sizes' is given twice, on header lines 4 and 6; keep one"),
        e.getMessage());
    // spelled with other spacing it is the same field
    Path g = file("twice2.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null, "byte skip: 0\nbyteskip: 0\n")),
        new byte[1]));
    e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(g));
    assertTrue(e.getMessage().contains("field 'byteskip' is given twice, on header lines 6 and 7"), e.getMessage());
    // a runaway field name is echoed cut short
    String longName = "x".repeat(5000);
    Path l = file("twice3.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null,
        longName + ": 1\n" + longName + ": 2\n")), new byte[1]));
    e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(l));
    assertTrue(e.getMessage().contains("is given twice, on header lines 6 and 7") && e.getMessage().length() < 400,
        e.getMessage());
    // key/value pairs and comments may repeat
    Path h = file("kv.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null, "# a\n# a\nk:=1\nk:=2\n")), new byte[1]));
    NrrdReader.open(h).close();
  }

  @Test
  void aDataFileThatNamesAFolderIsSaidSo() throws IOException {
    Path h = file("dot.nhdr", ascii(header("uchar", "1 1 1", "raw", null, "data file: .\n")));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(h));
    assertTrue(e.getMessage().startsWith(h + ": data file '.' names the folder ") && e.getMessage().contains("not a file"),
        e.getMessage());
  }

  @Test
  void spacingsFieldAndDefaults() throws IOException {
    Path f = file("sp.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null, "spacings: 0.5 -0.25 nan\n")),
        new byte[] {1}));
    try (VolumeSource src = NrrdReader.open(f)) {
      // as teem: nan is "unknown" (1 here), a negative spacing runs the axis the other way (not applied)
      assertArrayEquals(new double[] {0.5, 0.25, 1}, src.spacing());
      assertEquals(2, src.warnings().size(), src.warnings().toString());
      assertTrue(src.warnings().get(0).equals(f + ": spacings gives nan (unknown) for the z axis; 1 is used"),
          src.warnings().toString());
      assertTrue(src.warnings().get(1).contains("render the voxels in stored order"), src.warnings().toString());
    }
    Path g = file("nosp.nrrd", concat(ascii(header("uint8", "1 1 1", "raw", null, "")), new byte[] {1}));
    try (VolumeSource src = NrrdReader.open(g)) {
      assertArrayEquals(new double[] {1, 1, 1}, src.spacing());
    }
  }

  @Test
  void ignoresCommentsKeyValuePairsAndOtherFieldsAndAcceptsCrLf() throws IOException {
    String h = "NRRD0005\r\n# a comment: type: double\r\ntype: signed char\r\nmy key:=type: float\r\n"
        + "content: test: data\r\ndimension: 3\r\nkinds: domain domain domain\r\nsizes: 2 1 1\r\n"
        + "encoding: raw\r\n\r\n";
    Path f = file("kv.nrrd", concat(ascii(h), new byte[] {-5, 127}));
    try (VolumeSource src = NrrdReader.open(f)) {
      assertSame(DType.INT8, src.dtype());
      assertArrayEquals(new double[] {-5, 127}, values(src));
    }
  }

  @ParameterizedTest
  @CsvSource({"uchar,UINT8", "unsigned char,UINT8", "uint8_t,UINT8", "uint8,UINT8", "signed char,INT8",
      "int8,INT8", "short,INT16", "signed short int,INT16", "int16_t,INT16", "ushort,UINT16",
      "unsigned  short,UINT16", "uint16,UINT16", "int,INT32", "int32_t,INT32", "uint,UINT32",
      "unsigned int,UINT32", "float,FLOAT32", "double,FLOAT64"})
  void understandsTypeSpellings(String spelling, DType expected) throws IOException {
    assertSame(expected, NrrdReader.parseType("f", spelling));
  }

  @Test
  void unknownTypeNamesTheFileAndTheType() throws IOException {
    Path f = file("q.nrrd", concat(ascii(header("quaternion", "1 1 1", "raw", "little", "")), new byte[8]));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertTrue(e.getMessage().startsWith(f.toString() + ": "), e.getMessage());
    assertTrue(e.getMessage().contains("unknown NRRD type 'quaternion'"), e.getMessage());
  }

  @Test
  void truncatedRawFailsAtOpenWithExpectedAndFound() throws IOException {
    Path f = file("t.nrrd", concat(ascii(header("ushort", "4 4 4", "raw", "little", "")), new byte[100]));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertEquals(f + ": truncated: expected 128 bytes of voxel data, found 100", e.getMessage());
  }

  @Test
  void truncatedDetachedRawNamesTheDataFile() throws IOException {
    Path data = file("d.raw", new byte[7]);
    Path h = file("d.nhdr", ascii(header("uchar", "2 2 2", "raw", null, "data file: d.raw\n")));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(h));
    assertTrue(e.getMessage().startsWith(data.toString() + ": truncated: expected 8 bytes of voxel data, found 7"),
        e.getMessage());
    assertTrue(e.getMessage().contains(h.toString()), e.getMessage());
  }

  /**
   * Data longer than the sizes and type give is refused (exit 1: a VolumeFormatException that is no
   * BadContentException), naming the file, the size the header gives and the size found; teem would
   * read the first bytes, but which bytes were meant cannot be known. byte skip -1 still reads the
   * last bytes.
   */
  @Test
  void rawLongerThanTheHeaderSaysIsRefusedWithBothSizes() throws IOException {
    Path f = file("long.nrrd", concat(ascii(header("ushort", "2 2 2", "raw", "little", "")), new byte[17]));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertEquals(f + ": longer than its header says: expected 16 bytes of voxel data (sizes and type), found 17;"
        + " byte skip: -1 reads the last bytes", e.getMessage());
    assertTrue(!(e instanceof BadContentException), "bad data, exit 1");

    Path skipped = file("long-skip.nrrd", concat(ascii(header("uchar", "2 2 1", "raw", null, "byte skip: 3\n")),
        ascii("abc1234x")));
    e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(skipped));
    assertTrue(e.getMessage().startsWith(skipped + ": longer than its header says: expected 4 bytes of voxel data"
        + " (sizes and type), found 5"), e.getMessage());

    Path data = file("dl.raw", ascii("\n12345678\n"));
    Path h = file("dl.nhdr", ascii(header("uchar", "2 2 2", "raw", null, "data file: dl.raw\nline skip: 1\n")));
    e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(h));
    assertEquals(data + ": longer than its header says: expected 8 bytes of voxel data (sizes and type), found 9"
        + " (data file of " + h + "); byte skip: -1 reads the last bytes", e.getMessage());

    Path tail = file("dl-tail.nhdr", ascii(header("uchar", "2 2 2", "raw", null, "data file: dl.raw\nbyte skip: -1\n")));
    try (VolumeSource src = NrrdReader.open(tail)) {
      assertArrayEquals(ascii("2345678\n"), VolumeFiles.readAll(src), "byte skip -1: the last 8 bytes");
    }
  }

  @Test
  void gzipDecompressingToMoreThanTheHeaderSaysIsRefused() throws IOException {
    for (String name : new String[] {"longer.nrrd", "longer.nhdr"}) {
      Path f = name.endsWith(".nrrd")
          ? file(name, concat(ascii(header("uchar", "4 4 2", "gzip", null, "")), gzip(new byte[33])))
          : file(name, ascii(header("uchar", "4 4 2", "gzip", null, "data file: longer.raw.gz\n")));
      if (name.endsWith(".nhdr")) {
        file("longer.raw.gz", gzip(new byte[40]));
      }
      IOException e = assertThrows(IOException.class, () -> {
        try (VolumeSource src = NrrdReader.open(f)) {
          VolumeFiles.readAll(src);
        }
      });
      assertEquals(f + ": longer than its header says: the gzip data decompresses to " + (name.endsWith(".nrrd") ? 33 : 40)
          + " bytes, expected 32 bytes of voxel data (the header's sizes and type)", e.getMessage());
    }
  }

  @Test
  void gzipWithTooLittleDataFailsWhileReadingWithExactCounts() throws IOException {
    Path f = file("tg.nrrd", concat(ascii(header("uchar", "10 10 3", "gzip", null, "")), gzip(new byte[250])));
    try (VolumeSource src = NrrdReader.open(f)) {
      byte[] dst = new byte[300];
      src.readSlices(1, dst, 0);
      src.readSlices(1, dst, 100);
      IOException e = assertThrows(IOException.class, () -> src.readSlices(1, dst, 200));
      assertEquals(f + ": truncated: expected 300 bytes of voxel data, found 250", e.getMessage());
    }
  }

  @Test
  void gzipCutInsideTheCompressedStreamIsTruncated() throws IOException {
    byte[] noisy = new byte[64 * 64 * 8];
    new java.util.SplittableRandom(1).nextBytes(noisy);
    byte[] z = gzip(noisy);
    Path f = file("cut.nrrd", concat(ascii(header("uchar", "64 64 8", "gzip", null, "")),
        Arrays.copyOf(z, z.length / 2)));
    IOException e = assertThrows(IOException.class, () -> {
      try (VolumeSource src = NrrdReader.open(f)) {
        VolumeFiles.readAll(src);
      }
    });
    assertTrue(e.getMessage().startsWith(f + ": truncated: expected 32768 bytes of voxel data, found "),
        e.getMessage());
  }

  @Test
  void unsupportedEncodingIsNamed() throws IOException {
    Path f = file("e.nrrd", ascii(header("uchar", "1 1 1", "bzip2", null, "")));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertEquals(f + ": unsupported encoding 'bzip2': expected raw or gzip", e.getMessage());
  }

  @Test
  void rejectsOtherDimensions() throws IOException {
    Path f = file("d5.nrrd", ascii("NRRD0004\ntype: uchar\ndimension: 5\nsizes: 1 2 2 2 1\nencoding: raw\n\n"));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertTrue(e.getMessage().contains("dimension is 5"), e.getMessage());
    // four dimensions are a series: the single-volume reader refuses them, naming the count
    Path g = file("d4.nrrd", concat(ascii("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 1 2 2 2\nencoding: raw\n\n"),
        new byte[8]));
    e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(g));
    assertTrue(e.getMessage().contains("dimension is 4 (2 timesteps)"), e.getMessage());
  }

  @Test
  void fourDimensionsAreTimestepsAlongTheLastAxis() throws IOException {
    Path f = file("t4.nrrd", concat(ascii("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 2 1 1 3\nspace: RAS\n"
        + "space directions: (2,0,0) (0,1,0) (0,0,1) none\nencoding: raw\n\n"), new byte[] {1, 2, 3, 4, 5, 6}));
    try (FourDSource all = NrrdReader.openTimesteps(f)) {
      assertEquals(3, all.count());
      for (int i = 0; i < 3; i++) {
        try (VolumeSource s = all.next()) {
          assertArrayEquals(new int[] {2, 1, 1}, s.dims());
          assertArrayEquals(new double[] {2, 1, 1}, s.spacing());
          assertArrayEquals(new byte[] {(byte) (2 * i + 1), (byte) (2 * i + 2)}, VolumeFiles.readAll(s));
        }
      }
    }
    Path first = file("tfirst.nrrd", concat(ascii("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 2 1 1\n"
        + "space directions: none (1,0,0) (0,1,0) (0,0,1)\nencoding: raw\n\n"), new byte[6]));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.openTimesteps(first));
    assertTrue(e.getMessage().contains("its direction must be none"), e.getMessage());
  }

  @Test
  void requiresEndianForMultiByteTypes() throws IOException {
    Path f = file("ne.nrrd", concat(ascii(header("short", "1 1 1", "raw", null, "")), new byte[2]));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertTrue(e.getMessage().contains("missing 'endian'"), e.getMessage());
  }

  @Test
  void rejectsFilesThatAreNotNrrd() throws IOException {
    Path f = file("x.nrrd", ascii("P5\n2 2\n255\n...."));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NrrdReader.open(f));
    assertEquals(f + ": not a NRRD file: first line is 'P5', expected NRRD0001 to NRRD0005", e.getMessage());
  }

  @Test
  void missingFilesAreNamed() {
    Path f = dir.resolve("nowhere.nrrd");
    IOException e = assertThrows(IOException.class, () -> NrrdReader.open(f));
    assertTrue(e.getMessage().contains(f.toString()), e.getMessage());
    Path h = dir.resolve("lost.nhdr");
    IOException e2 = assertThrows(IOException.class, () -> {
      Files.write(h, ascii(header("uchar", "1 1 1", "raw", null, "data file: lost.raw\n")));
      NrrdReader.open(h);
    });
    assertTrue(e2.getMessage().contains(dir.resolve("lost.raw").toString()), e2.getMessage());
  }

  @Test
  void readsSlicesInChunksAndRefusesToReadPastTheEnd() throws IOException {
    byte[] data = new byte[24];
    for (int i = 0; i < data.length; i++) {
      data[i] = (byte) i;
    }
    Path f = file("c.nrrd", concat(ascii(header("uchar", "3 2 4", "raw", null, "")), data));
    try (VolumeSource src = NrrdReader.open(f)) {
      assertEquals(6, src.sliceBytes());
      byte[] dst = new byte[30];
      src.readSlices(3, dst, 5);
      assertArrayEquals(Arrays.copyOf(data, 18), Arrays.copyOfRange(dst, 5, 23));
      src.readSlices(1, dst, 0);
      assertArrayEquals(Arrays.copyOfRange(data, 18, 24), Arrays.copyOf(dst, 6));
      assertThrows(IllegalArgumentException.class, () -> src.readSlices(1, dst, 0));
    }
  }

  /** Through the command line: a gzip NRRD with a flipped bit in its data or its CRC32/ISIZE trailer does not import. */
  @Test
  void corruptGzipDataFailsTheImportNamingTheFile() throws Exception {
    org.apache.hadoop.conf.Configuration conf = org.volmr.testutil.CliRunner.localConf(dir);
    Path good = dir.resolve("g.nrrd");
    VolumeGenerator.writeNrrd(VolumeGenerator.Shape.NOISE, new int[] {24, 20, 16}, DType.UINT16, 5, true, good);
    byte[] bytes = Files.readAllBytes(good);
    org.volmr.testutil.CliRunner.run(conf, "import", good.toString(), "--brick", "8", "--out", dir.resolve("ok").toString()).ok();
    for (int at : new int[] {bytes.length - 7, bytes.length - 1, bytes.length - 2000}) {
      byte[] bad = bytes.clone();
      bad[at] ^= 0x04;
      Path f = dir.resolve("bad-" + at + ".nrrd");
      Files.write(f, bad);
      Path out = dir.resolve("out-" + at);
      org.volmr.testutil.CliRunner.Result r = org.volmr.testutil.CliRunner.run(conf, "import", f.toString(), "--brick", "8",
          "--out", out.toString());
      assertEquals(1, r.exit, "byte " + at + ": " + r.describe());
      assertEquals(1, r.errLines().size(), r.describe());
      assertTrue(r.err.contains(f.toString()) && r.err.contains("gzip"), r.describe());
      assertTrue(!Files.exists(out), "nothing half-written: " + out);
    }
  }
}
