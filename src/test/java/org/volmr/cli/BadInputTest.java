package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.RandomAccessFile;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.Locale;
import java.util.stream.Collectors;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.ValueSource;
import org.volmr.image.FrameWriter;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.Corrupt;

/**
 * Invariant 6 at the command line: each bad input exits non-zero (2 for a bad parameter or a header
 * VolMR refuses, 1 for bad data: the table in docs/usage.md, "Exit codes"), prints exactly one line
 * on stderr naming the file or option and the fault, and leaves no output: no {@code _SUCCESS}, and no output directory at all (an existing one is left exactly as
 * it was). A missing or unreadable input file counts as bad data (an I/O fault, exit 1); a value
 * the command does not accept (dtype, projection, size, an existing output) as a bad parameter.
 */
class BadInputTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  /** A good bricked volume for the render cases. */
  static Path volume;
  /** A good NRRD file. */
  static Path nrrd;

  @BeforeAll
  static void goodVolume() throws Exception {
    conf = CliRunner.localConf(tmp);
    nrrd = tmp.resolve("good.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "20,18,16", "--encoding", "raw", "--out", nrrd.toString()).ok();
    volume = tmp.resolve("good-vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", volume.toString()).ok();
  }

  // ---- import: bad data (exit 1) ----

  @Test
  void importOfMissingFile() throws Exception {
    Path missing = tmp.resolve("no-such-volume.nrrd");
    Path out = tmp.resolve("missing-out");
    String line = fails(1, out, "import", missing.toString(), "--brick", "8", "--out", out.toString());
    assertTrue(line.contains(missing.toString()) && line.contains("not found"), line);
  }

  @Test
  void importOfTruncatedRawNrrd() throws Exception {
    Path cut = tmp.resolve("cut-raw.nrrd");
    CliRunner.run(conf, "generate", "--shape", "noise", "--dims", "20,20,20", "--encoding", "raw", "--out", cut.toString()).ok();
    truncate(cut, Files.size(cut) - 123);
    Path out = tmp.resolve("cut-raw-out");
    String line = fails(1, out, "import", cut.toString(), "--brick", "8", "--out", out.toString());
    assertTrue(line.contains(cut.toString()) && line.contains("truncated"), line);
    assertTrue(line.contains("8000") && line.contains("7877"), "expected and found byte counts: " + line);
  }

  @Test
  void importOfTruncatedGzipNrrd() throws Exception {
    Path cut = tmp.resolve("cut-gzip.nrrd");
    // noise does not compress: the cut lands in the voxel data, past the first bricks' slices
    CliRunner.run(conf, "generate", "--shape", "noise", "--dims", "20,20,20", "--encoding", "gzip", "--out", cut.toString()).ok();
    truncate(cut, Files.size(cut) * 3 / 4);
    Path out = tmp.resolve("cut-gzip-out");
    String line = fails(1, out, "import", cut.toString(), "--brick", "8", "--out", out.toString());
    assertTrue(line.contains(cut.toString()) && line.contains("truncated"), line);
  }

  /**
   * Voxel data longer than the header gives (a byte inserted into a raw NRRD's data; gzip NRRD and
   * .nii.gz data that decompresses to one byte more) is bad data: one line with both sizes, exit 1,
   * no output.
   */
  @Test
  void importOfNrrdAndNiftiLongerThanTheirHeaders() throws Exception {
    byte[] good = Files.readAllBytes(nrrd);
    int data = new String(good, StandardCharsets.ISO_8859_1).indexOf("\n\n") + 2;
    int voxels = good.length - data; // 20 x 18 x 16 uint8
    byte[] inserted = new byte[good.length + 1];
    System.arraycopy(good, 0, inserted, 0, data + 100);
    System.arraycopy(good, data + 100, inserted, data + 101, voxels - 100);
    Path raw = Files.write(tmp.resolve("inserted.nrrd"), inserted);
    byte[] plusOne = java.util.Arrays.copyOfRange(inserted, data, inserted.length);
    java.io.ByteArrayOutputStream z = new java.io.ByteArrayOutputStream();
    try (java.util.zip.GZIPOutputStream g = new java.util.zip.GZIPOutputStream(z)) {
      g.write(plusOne);
    }
    String header = new String(good, 0, data, StandardCharsets.ISO_8859_1).replace("encoding: raw", "encoding: gzip");
    java.io.ByteArrayOutputStream gz = new java.io.ByteArrayOutputStream();
    gz.writeBytes(header.getBytes(StandardCharsets.ISO_8859_1));
    gz.writeBytes(z.toByteArray());
    Path gzip = Files.write(tmp.resolve("longer-gzip.nrrd"), gz.toByteArray());
    java.nio.ByteBuffer nii = java.nio.ByteBuffer.allocate(352 + plusOne.length).order(java.nio.ByteOrder.LITTLE_ENDIAN);
    nii.putInt(0, 348).putShort(40, (short) 3).putShort(42, (short) 20).putShort(44, (short) 18).putShort(46, (short) 16)
        .putShort(70, (short) 2).putShort(72, (short) 8).putFloat(108, 352f);
    nii.put(344, (byte) 'n').put(345, (byte) '+').put(346, (byte) '1');
    nii.position(352);
    nii.put(plusOne);
    Path nifti = Files.write(tmp.resolve("longer.nii"), nii.array());
    for (Path f : new Path[] {raw, gzip, nifti}) {
      Path out = tmp.resolve(f.getFileName() + "-out");
      String line = fails(1, out, "import", f.toString(), "--brick", "8", "--out", out.toString());
      assertTrue(line.contains(f + ": longer than its header says") && line.contains(String.valueOf(voxels))
          && line.contains(String.valueOf(voxels + 1)), line);
    }
  }

  @Test
  void importOfRawWhoseSizeDisagreesWithDimsAndDtype() throws Exception {
    Path raw = tmp.resolve("short.raw");
    Files.write(raw, new byte[10 * 10 * 10 * 2 - 1]);
    Path out = tmp.resolve("short-out");
    String line = fails(1, out, "import", raw.toString(), "--dims", "10,10,10", "--dtype", "uint16", "--brick", "8",
        "--out", out.toString());
    assertTrue(line.contains(raw.toString()) && line.contains("2000") && line.contains("1999"), line);
  }

  @Test
  void importOfADirectoryNamedLikeAVolumeSaysSo() throws Exception {
    Path d = Files.createDirectories(tmp.resolve("folder.nrrd"));
    Path out = tmp.resolve("folder-out");
    String line = fails(1, out, "import", d.toString(), "--brick", "8", "--out", out.toString());
    assertTrue(line.contains(d + ": is a directory, not a volume file"), line);
  }

  // ---- import: bad parameters or file content (exit 2) ----

  @Test
  void importOfNrrdWithUnknownType() throws Exception {
    Path bad = tmp.resolve("complex.nrrd");
    byte[] header = ("NRRD0004\ntype: complex\ndimension: 3\nsizes: 4 4 4\nencoding: raw\nendian: little\n\n")
        .getBytes(StandardCharsets.US_ASCII);
    byte[] file = new byte[header.length + 4 * 4 * 4 * 8];
    System.arraycopy(header, 0, file, 0, header.length);
    Files.write(bad, file);
    Path out = tmp.resolve("complex-out");
    String line = fails(2, out, "import", bad.toString(), "--brick", "8", "--out", out.toString());
    assertTrue(line.contains(bad.toString()) && line.contains("'complex'"), line);
  }
  @Test
  void importOfNrrdWithSpacingOutsideWhatRendersNamesTheFieldAndTheBound() throws Exception {
    for (String sp : new String[] {"1 1 1e-300", "1 1 0", "1 Infinity 1", "-1 1 0"}) {
      Path bad = tmp.resolve("sp-" + Math.abs(sp.hashCode()) + ".nrrd");
      Files.write(bad, nrrdBytes("spacings: " + sp + "\n"));
      Path out = tmp.resolve("sp-out-" + Math.abs(sp.hashCode()));
      String line = fails(2, out, "import", bad.toString(), "--brick", "8", "--out", out.toString());
      assertTrue(line.contains(bad + ": spacings '" + sp + "': the "), line);
    }
  }

  @Test
  void importOfObliqueNrrdWarnsOnceThatOrientationIsNotApplied() throws Exception {
    Path oblique = tmp.resolve("oblique.nrrd");
    Files.write(oblique, nrrdBytes("space: left-posterior-superior\nspace directions: (0,1,0) (1,0,0) (0,0,2)\n"));
    Path out = tmp.resolve("oblique-out");
    CliRunner.Result r = CliRunner.run(conf, "import", oblique.toString(), "--brick", "8", "--quiet", "--out", out.toString()).ok();
    assertEquals(List.of("volmr: warning: " + oblique + ": space directions '(0,1,0) (1,0,0) (0,0,2)' turn or flip the axes;"
        + " " + org.volmr.volume.Affine.STORED_ORDER + ", spaced by the length of each axis vector"),
        r.errLines(), r.describe());
    assertArrayEquals(new double[] {1, 1, 2}, VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(out.toUri())).spacing);
  }


  @ParameterizedTest
  @ValueSource(strings = {"1,1,1e-6", "1,1,1e-9", "1,1,1e300", "1e300,1e300,1e300", "1e-13,1e-13,1e-13"})
  void importOfRawWithSpacingOutsideWhatRendersIsRefused(String sp) throws Exception {
    Path raw = tmp.resolve("cube32.raw");
    if (!Files.exists(raw)) {
      Files.write(raw, new byte[32 * 32 * 32]);
    }
    Path out = tmp.resolve("spacing-out-" + Math.abs(sp.hashCode()));
    String line = fails(2, out, "import", raw.toString(), "--dims", "32,32,32", "--dtype", "uint8", "--spacing", sp,
        "--brick", "16", "--out", out.toString());
    assertTrue(line.contains(raw + ": --spacing " + sp + ": the "), line);
    assertTrue(line.contains("times the smallest") || line.contains("lies outside 1e-9..1e9"), line);
  }

  @Test
  void importWithGhostZeroIsRefusedWithTheMinimum() throws Exception {
    Path out = tmp.resolve("ghost0-out");
    String line = fails(2, out, "import", nrrd.toString(), "--brick", "8", "--ghost", "0", "--out", out.toString());
    assertTrue(line.contains("--ghost must lie in 1..8, got 0") && line.contains("a render needs at least 1"), line);
  }

  @Test
  void importWithAnUnknownBrickOrderIsRefused() throws Exception {
    Path out = tmp.resolve("brick-order-out");
    String line = fails(2, out, "import", nrrd.toString(), "--brick", "8", "--brick-order", "hilbert", "--out", out.toString());
    assertTrue(line.contains("--brick-order 'hilbert': expected raster or morton"), line);
  }

  @Test
  void rawOnlyFlagsForNrrdOrNiftiAreRefused() throws Exception {
    Path nii = tmp.resolve("tiny.nii");
    byte[] h = new byte[352 + 8];
    java.nio.ByteBuffer b = java.nio.ByteBuffer.wrap(h).order(java.nio.ByteOrder.LITTLE_ENDIAN);
    b.putInt(0, 348).putShort(40, (short) 3).putShort(42, (short) 2).putShort(44, (short) 2).putShort(46, (short) 2);
    b.putShort(70, (short) 2).putFloat(80, 1).putFloat(84, 1).putFloat(88, 1).putFloat(108, 352);
    h[344] = 'n';
    h[345] = '+';
    h[346] = '1';
    Files.write(nii, h);
    String[][] cases = {{nrrd.toString(), "--dims", "20,18,16"}, {nrrd.toString(), "--dtype", "uint8"},
        {nii.toString(), "--spacing", "1,1,2"}, {nii.toString(), "--big-endian"}};
    for (String[] c : cases) {
      Path out = tmp.resolve("rawflag-out-" + c[1].substring(2));
      List<String> args = new java.util.ArrayList<>(List.of("import"));
      args.addAll(List.of(c));
      args.addAll(List.of("--brick", "8", "--out", out.toString()));
      String line = fails(2, out, args.toArray(new String[0]));
      assertTrue(line.contains(c[0] + ": " + c[1] + " applies to raw volumes") && line.contains("header gives"), line);
    }
  }

  @ParameterizedTest
  @ValueSource(strings = {"5,5", "9,5"})
  void requantizeWithAnEmptyOrInvertedRangeIsRefused(String range) throws Exception {
    Path out = tmp.resolve("range-out-" + range.charAt(0));
    String line = fails(2, out, "import", nrrd.toString(), "--brick", "8", "--requantize", "uint8", "--range", range,
        "--out", out.toString());
    assertTrue(line.contains("--range " + range + ": an " + (range.equals("5,5") ? "empty" : "inverted") + " range")
        && line.contains("LO below HI"), line);
  }

  @Test
  void importOfRawWithUnknownDtype() throws Exception {
    Path raw = tmp.resolve("any.raw");
    Files.write(raw, new byte[64]);
    Path out = tmp.resolve("foo-out");
    String line = fails(2, out, "import", raw.toString(), "--dims", "4,4,4", "--dtype", "foo", "--brick", "8",
        "--out", out.toString());
    assertTrue(line.contains("dtype") && line.contains("'foo'"), line);
  }

  @Test
  void importIntoExistingDirectoryLeavesItUntouched() throws Exception {
    Path out = existingDirectory("import-existing");
    String line = fails(2, null, "import", nrrd.toString(), "--brick", "8", "--out", out.toString());
    assertTrue(line.contains(out.toString()) && line.contains("already exists"), line);
    assertUntouched(out);
  }

  // ---- render: bad data (exit 1) ----

  @Test
  void renderOfCorruptBrickNamesFileBrickAndChecksum() throws Exception {
    // the mapper opens its OpenCL context before it reads the first brick
    ClAssume.openClAvailable();
    Path vol = tmp.resolve("corrupt-vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", vol.toString()).ok();
    VolumeMeta meta = VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(vol.toUri()));
    Corrupt.flipVoxelByte(vol, meta, meta.bricks.get(5), 0x5a);
    Path out = tmp.resolve("corrupt-out");
    String line = fails(1, out, "render", vol.toString(), "--out", out.toString());
    assertTrue(line.contains(VolumeMeta.BRICKS_FILE) && line.contains("brick 5 ") && line.contains("CRC32C"), line);
    // the reference renderer checks the same checksums
    Path refOut = tmp.resolve("corrupt-ref-out");
    String refLine = fails(1, refOut, "reference", vol.toString(), "--out", refOut.toString());
    assertTrue(refLine.contains(VolumeMeta.BRICKS_FILE) && refLine.contains("brick 5 ") && refLine.contains("CRC32C"), refLine);
  }

  // ---- render: bad parameters (exit 2) ----

  @Test
  void renderIntoExistingDirectoryLeavesItUntouched() throws Exception {
    Path out = existingDirectory("render-existing");
    String line = fails(2, null, "render", volume.toString(), "--out", out.toString());
    assertTrue(line.contains(out.toString()) && line.contains("already exists"), line);
    assertUntouched(out);
  }

  @Test
  void renderWithUnknownProjection() throws Exception {
    Path out = tmp.resolve("projection-out");
    String line = fails(2, out, "render", volume.toString(), "--projection", "xray", "--out", out.toString());
    assertTrue(line.contains("projection") && line.contains("'xray'"), line);
  }

  @ParameterizedTest
  @ValueSource(strings = {"64", "64y64", "0x64", "64x-1", "ax64"})
  void renderWithBadSize(String size) throws Exception {
    Path out = tmp.resolve("size-out-" + Math.abs(size.hashCode()));
    String line = fails(2, out, "render", volume.toString(), "--size", size, "--out", out.toString());
    assertTrue(line.contains("--size") && line.contains("'" + size + "'"), line);
  }

  // ---- scene, transfer-function and keyframe files: every fault of their content is exit 2 ----

  /** Writes {@code content} to a new file and returns its path. */
  private static Path file(String content) throws Exception {
    Path f = tmp.resolve("file-" + Math.abs((long) content.hashCode()) + "-" + content.length() + ".json");
    Files.writeString(f, content, StandardCharsets.UTF_8);
    return f;
  }

  @ParameterizedTest
  @ValueSource(strings = {"{\"frames\": ", "{\"frames\": \"many\"}", "{\"zoom\": NaN}", "{\"width\": 12.7, \"height\": 9}",
      "[1, 2]", "", "{\"frames\": 2, \"frames\": 2}", "{\"stepp\": 1}", "{\"frames\": 0}", "{\"transparent\": 1}",
      "{\"sweep\": {\"parameter\": \"iso\", \"from\": [1e400], \"to\": [1]}}", "{\"keyframes\": []}", "null"})
  void everyFaultOfASceneFileExits2NamingIt(String json) throws Exception {
    Path f = file(json);
    Path out = tmp.resolve("scene-out-" + f.getFileName());
    String line = fails(2, out, "render", volume.toString(), "--scene", f.toString(), "--out", out.toString());
    assertTrue(line.contains(f.toString() + ": "), line);
  }

  /**
   * JSON files are UTF-8 text: four NUL bytes first (which a byte-sniffing parser takes for UTF-32)
   * and bytes that are not UTF-8 are one line naming the file, exit 2; a byte order mark is allowed.
   */
  @Test
  void aSceneFileThatIsNotUtf8Exits2NamingItAndAByteOrderMarkIsAllowed() throws Exception {
    byte[] body = "{\"frames\": 1}".getBytes(StandardCharsets.UTF_8);
    for (byte[] head : new byte[][] {{0, 0, 0, 0}, {(byte) 0xff, (byte) 0xfe, 0x7b}}) {
      Path f = Files.createTempFile(tmp, "enc", ".json");
      byte[] b = java.util.Arrays.copyOf(head, head.length + body.length);
      System.arraycopy(body, 0, b, head.length, body.length);
      Files.write(f, b);
      Path out = tmp.resolve("enc-out-" + f.getFileName());
      String line = fails(2, out, "render", volume.toString(), "--scene", f.toString(), "--out", out.toString());
      assertTrue(line.contains(f.toString() + ": "), line);
    }
    Path bom = Files.createTempFile(tmp, "bom", ".json");
    byte[] b = new byte[body.length + 3];
    b[0] = (byte) 0xef;
    b[1] = (byte) 0xbb;
    b[2] = (byte) 0xbf;
    System.arraycopy(body, 0, b, 3, body.length);
    Files.write(bom, b);
    CliRunner.run(conf, "render", volume.toString(), "--scene", bom.toString(), "--size", "8x8", "--out",
        tmp.resolve("bom-out").toString()).ok();
  }

  @ParameterizedTest
  @ValueSource(strings = {"{\"points\": [", "{\"points\": \"many\"}", "{\"unitDistance\": Infinity, \"points\": []}",
      "{\"points\": []}", "{\"points\": [{\"value\": 0, \"color\": [0, 0, 0], \"opacity\": \"x\"}]}",
      "{\"points\": [{\"value\": 0, \"color\": [0, 0, 0], \"opacity\": 2}]}", "{\"pointz\": []}"})
  void everyFaultOfATransferFunctionFileExits2NamingIt(String json) throws Exception {
    Path f = file(json);
    Path out = tmp.resolve("tf-out-" + f.getFileName());
    String line = fails(2, out, "render", volume.toString(), "--projection", "dvr", "--tf", f.toString(), "--out",
        out.toString());
    assertTrue(line.contains(f.toString() + ": "), line);
  }

  @ParameterizedTest
  @ValueSource(strings = {"[", "{\"frame\": 0}", "[{\"frame\": 0.5, \"eye\": [0, 0, 40]}]", "[null]", "[{\"frame\": 0}]",
      "[{\"frame\": 0, \"eye\": [0, 0, 40], \"bogus\": 1}]", "[{\"frame\": 0, \"eye\": [0, 0, NaN]}]",
      "[{\"frame\": 3, \"eye\": [0, 0, 40]}, {\"frame\": 2, \"eye\": [0, 0, 40]}]"})
  void everyFaultOfAKeyframeFileExits2NamingIt(String json) throws Exception {
    Path f = file(json);
    Path out = tmp.resolve("keys-out-" + f.getFileName());
    String line = fails(2, out, "render", volume.toString(), "--keyframes", f.toString(), "--out", out.toString());
    assertTrue(line.contains(f.toString() + ": "), line);
  }

  @Test
  void anEmptyOrEndlessKeyframeListIsOneLineNamingTheFile() throws Exception {
    // an empty list gave "Index -1 out of bounds for length 0"
    Path empty = file("[]");
    Path out = tmp.resolve("keys-empty-out");
    String line = fails(2, out, "render", volume.toString(), "--keyframes", empty.toString(), "--out", out.toString());
    assertEquals("volmr render: error: " + empty + ": the keyframe list is empty: give at least one key camera, as "
        + "[{\"frame\": 0, \"eye\": [x, y, z]}, ...]", line);
    // a last key at the largest int made the frame count overflow
    Path endless = file("[{\"frame\": 2147483647, \"eye\": [0, 0, 40]}]");
    line = fails(2, out, "render", volume.toString(), "--keyframes", endless.toString(), "--out", out.toString());
    assertTrue(line.contains(endless + ": frames must be between 1 and 100000, got 2147483648 (the last key's frame + 1)"),
        line);
    // a file that cannot be read is an I/O fault
    line = fails(1, out, "render", volume.toString(), "--keyframes", tmp.resolve("no-keys.json").toString(), "--out",
        out.toString());
    assertTrue(line.contains("keyframe file not found"), line);
    line = fails(1, out, "render", volume.toString(), "--scene", tmp.resolve("no-scene.json").toString(), "--out",
        out.toString());
    assertTrue(line.contains("scene file not found"), line);
  }

  @ParameterizedTest
  @ValueSource(strings = {"iso:NaN:1", "iso:0.1:Infinity", "slice:-Infinity:0", "window:0,1:1,NaN", "iso:0.1:x"})
  void aSweepTakesFiniteNumbersOnly(String sweep) throws Exception {
    // NaN and Infinity once rendered blank frames, where --iso NaN was refused
    Path out = tmp.resolve("sweep-out-" + Math.abs(sweep.hashCode()));
    String line = fails(2, out, "render", volume.toString(), "--projection", "iso", "--frames", "2", "--sweep", sweep,
        "--out", out.toString());
    assertTrue(line.contains("--sweep") && line.contains("'" + sweep + "'"), line);
  }

  // ---- crop box and clip planes: every bad value is one line naming the flag or the file's field, exit 2 ----

  @ParameterizedTest
  @ValueSource(strings = {"1:2,3:4", "1:2,3:4,5", "a:2,0:1,0:1", "2:1,0:5,0:5", "NaN:1,0:1,0:1", "0:Infinity,0:1,0:1",
      "0:1:2,0:1,0:1", "30:40,0:5,0:5", "0:5,-9:-1.5,0:5", ""})
  void aBadCropIsOneLineNamingIt(String crop) throws Exception {
    Path out = tmp.resolve("crop-out-" + Math.abs((long) crop.hashCode()));
    String line = fails(2, out, "render", volume.toString(), "--crop", crop, "--out", out.toString());
    assertTrue(line.contains("--crop"), line);
  }

  @ParameterizedTest
  @ValueSource(strings = {"1,0,0", "1,0,0,2,3", "0,0,0,5", "1,0,NaN,2", "1,x,0,2", "1,0,0,-5", "-1,-1,-1,-60", ""})
  void aBadClipPlaneIsOneLineNamingIt(String plane) throws Exception {
    Path out = tmp.resolve("clip-out-" + Math.abs((long) plane.hashCode()));
    String line = fails(2, out, "render", volume.toString(), "--clip", plane, "--out", out.toString());
    assertTrue(line.contains("--clip"), line);
  }

  @Test
  void moreThanSixClipPlanesOrPlanesThatKeepNothingTogetherAreRefused() throws Exception {
    Path out = tmp.resolve("clip-seven-out");
    java.util.List<String> args = new java.util.ArrayList<>(List.of("render", volume.toString(), "--out", out.toString()));
    for (int i = 0; i < 7; i++) {
      args.add("--clip");
      args.add("1,0,0," + (10 + i));
    }
    String line = fails(2, out, args.toArray(new String[0]));
    assertTrue(line.contains("--clip") && line.contains("7") && line.contains("6"), line);
    // each plane alone keeps half the volume, together nothing (x <= 8 and x >= 9)
    line = fails(2, out, "render", volume.toString(), "--clip", "1,0,0,8", "--clip", "-1,0,0,-9", "--out", out.toString());
    assertTrue(line.contains("--clip") && line.contains("nothing"), line);
    // a crop and a plane that each keep something, but not together
    line = fails(2, out, "render", volume.toString(), "--crop", "0:5,0:17,0:15", "--clip", "-1,0,0,-7", "--out", out.toString());
    assertTrue(line.contains("--clip") && line.contains("cropped"), line);
  }

  @ParameterizedTest
  @ValueSource(strings = {"{\"crop\": [[0, 1], [0, 1]]}", "{\"crop\": [[2, 1], [0, 1], [0, 1]]}", "{\"crop\": [[0, 1], null, [0, 1]]}",
      "{\"crop\": [[0, 1, 2], [0, 1], [0, 1]]}", "{\"crop\": [[100, 200], [0, 1], [0, 1]]}", "{\"crop\": 5}",
      "{\"clipPlanes\": [[0, 0, 0, 1]]}", "{\"clipPlanes\": [[1, 2, 3]]}", "{\"clipPlanes\": [null]}",
      "{\"clipPlanes\": [[1, 0, 0, -3]]}", "{\"clipPlanes\": [[1, 0, 0, 1e400]]}",
      "{\"clipPlanes\": [[1,0,0,1],[1,0,0,2],[1,0,0,3],[1,0,0,4],[1,0,0,5],[1,0,0,6],[1,0,0,7]]}"})
  void aBadCropOrClipPlaneInASceneFileNamesTheFileAndField(String json) throws Exception {
    Path f = file(json);
    Path out = tmp.resolve("cut-scene-out-" + f.getFileName());
    String line = fails(2, out, "render", volume.toString(), "--scene", f.toString(), "--out", out.toString());
    assertTrue(line.contains(f.toString() + ": "), line);
    assertTrue(line.contains(json.contains("crop") ? "crop" : "clipPlanes"), line);
  }

  // ---- helpers ----

  /**
   * Runs {@code volmr args}, expects exit code {@code exit} and exactly one stderr line of the form
   * {@code volmr COMMAND: error: ...}; when {@code out} is given, expects it not to exist.
   *
   * @return the stderr line
   */
  private static String fails(int exit, Path out, String... args) throws Exception {
    CliRunner.Result r = CliRunner.run(conf, args);
    assertEquals(exit, r.exit, "exit code: " + r.describe());
    List<String> lines = r.errLines();
    assertEquals(1, lines.size(), "one line on stderr: " + r.describe());
    String line = lines.get(0);
    assertTrue(line.startsWith("volmr " + args[0] + ": error: "), line);
    assertFalse(line.contains("Exception"), "a message, not an exception name: " + line);
    if (out != null) {
      assertFalse(Files.exists(out), out + " must not exist after a failure: " + r.describe());
    }
    return line;
  }

  /** An existing output directory holding one file. */
  private static Path existingDirectory(String name) throws Exception {
    Path d = Files.createDirectory(tmp.resolve(name));
    Files.writeString(d.resolve("keep.txt"), "precious\n", StandardCharsets.UTF_8);
    return d;
  }

  private static void assertUntouched(Path d) throws Exception {
    List<String> names;
    try (Stream<Path> s = Files.list(d)) {
      names = s.map(p -> p.getFileName().toString()).sorted().collect(Collectors.toList());
    }
    assertEquals(List.of("keep.txt"), names, d + " is left as it was (no " + FrameWriter.SUCCESS + ", nothing added)");
    assertArrayEquals("precious\n".getBytes(StandardCharsets.UTF_8), Files.readAllBytes(d.resolve("keep.txt")));
  }

  /** A 2x2x2 uint8 NRRD with the extra header lines {@code extra}. */
  private static byte[] nrrdBytes(String extra) {
    byte[] header = ("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n" + extra + "\n")
        .getBytes(StandardCharsets.US_ASCII);
    byte[] file = new byte[header.length + 8];
    System.arraycopy(header, 0, file, 0, header.length);
    return file;
  }

  private static void truncate(Path file, long size) throws Exception {
    try (RandomAccessFile f = new RandomAccessFile(file.toFile(), "rw")) {
      f.setLength(size);
    }
    assertEquals(size, Files.size(file), String.format(Locale.ROOT, "%s cut to %d bytes", file, size));
  }
}
