package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.awt.image.BufferedImage;
import java.awt.image.Raster;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.TreeSet;
import java.util.stream.Stream;
import javax.imageio.ImageIO;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Counters;
import org.apache.hadoop.mapreduce.Job;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.FrameWriter;
import org.volmr.image.PfmReader;
import org.volmr.mapreduce.RenderCounters;
import org.volmr.mapreduce.RenderJob;
import org.volmr.scene.Scene;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;
import org.volmr.volume.VolumeMeta;
import org.volmr.store.VolumeStore;
import org.volmr.scene.SceneSpec;

/**
 * The whole command line, in-process through ToolRunner with the local job runner on the local
 * file system: {@code generate} (NRRD, gzip and raw) then {@code import} then {@code render},
 * checked against the {@code reference} subcommand's output. Bounds: nearest MIP exact; trilinear
 * MIP within 1e-5 of the value range; DVR with early termination off ({@code --ert 1}) within
 * 1e-5 in colour units. Every output directory must be complete: one PNG and one PFM per frame,
 * {@code _SUCCESS}, and nothing else (no {@code _tiles}, no temporary files).
 */
class EndToEndTest {
  static final double MIP_BOUND = 1e-5;
  static final double DVR_BOUND = 1e-5;

  /** Volume A: noise, uint16, gzip-encoded NRRD; bricks of 12 (3x3x2 bricks, uneven edges). */
  static final int[] DIMS_A = {30, 26, 22};
  /** Volume B: Marschner-Lobb, float32, raw-encoded NRRD; bricks of 10 (3x4x3 bricks). */
  static final int[] DIMS_B = {28, 32, 24};

  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path volA;
  static Path volB;
  static VolumeMeta metaA;
  static VolumeMeta metaB;

  @BeforeAll
  static void generateAndImport() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    Path nrrdA = tmp.resolve("a.nrrd");
    Path nrrdB = tmp.resolve("b.nrrd");
    CliRunner.run(conf, "generate", "--shape", "noise", "--dims", csv(DIMS_A), "--dtype", "uint16",
        "--seed", "7", "--encoding", "gzip", "--out", nrrdA.toString()).ok();
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", csv(DIMS_B), "--dtype", "float32",
        "--encoding", "raw", "--out", nrrdB.toString()).ok();
    assertTrue(header(nrrdA).contains("encoding: gzip"), "volume A is gzip-encoded");
    assertTrue(header(nrrdB).contains("encoding: raw"), "volume B is raw-encoded");
    assertTrue(Files.size(nrrdB) > (long) DIMS_B[0] * DIMS_B[1] * DIMS_B[2] * 4, "raw NRRD holds every voxel");

    volA = tmp.resolve("volA");
    volB = tmp.resolve("volB");
    CliRunner.run(conf, "import", nrrdA.toString(), "--brick", "12", "--out", volA.toString()).ok();
    CliRunner.run(conf, "import", nrrdB.toString(), "--brick", "10", "--out", volB.toString()).ok();
    metaA = VolumeStore.readMeta(conf, hpath(volA));
    metaB = VolumeStore.readMeta(conf, hpath(volB));
    assertTrue(Arrays.equals(DIMS_A, metaA.dims) && "uint16".equals(metaA.dtype), "volume A imported as generated");
    assertTrue(Arrays.equals(DIMS_B, metaB.dims) && "float32".equals(metaB.dtype), "volume B imported as generated");
    assertEquals(18, metaA.bricks.size());
    assertEquals(36, metaB.bricks.size());
  }

  @Test
  void nearestMipOfGzipNrrdEqualsReferenceExactly() throws Exception {
    String[] scene = {"--projection", "mip", "--interpolation", "nearest", "--view", "30,20", "--size", "40x36"};
    PfmReader job = frame(render("mipNearest", volA, scene), 0, 40, 36, 1);
    PfmReader ref = frame(reference("mipNearestRef", volA, scene), 0, 40, 36, 1);
    assertTrue(Images.spread(ref.data) > 1000, "reference image has structure");
    assertEquals(0, Images.countDiff(ref.data, job.data), "nearest MIP differs from the reference");
  }

  @Test
  void trilinearMipOfGzipNrrdWithinBoundOfReference() throws Exception {
    String[] scene = {"--projection", "mip", "--interpolation", "trilinear", "--view", "-65,-40", "--size", "38x42"};
    PfmReader job = frame(render("mipTrilinear", volA, concat(scene, "--reducers", "2")), 0, 38, 42, 1);
    PfmReader ref = frame(reference("mipTrilinearRef", volA, scene), 0, 38, 42, 1);
    double range = metaA.valueRange[1] - metaA.valueRange[0];
    double err = Images.maxAbsDiff(ref.data, job.data);
    assertTrue(Images.spread(ref.data) > 1000, "reference image has structure");
    assertTrue(err <= MIP_BOUND * range, "trilinear MIP error " + err + " > " + MIP_BOUND * range);
  }

  @Test
  void dvrOfRawNrrdWithinBoundOfReference() throws Exception {
    String[] scene = {"--projection", "dvr", "--ert", "1", "--view", "200,-35", "--size", "44x40"};
    PfmReader job = frame(render("dvr", volB, scene), 0, 44, 40, 3);
    PfmReader ref = frame(reference("dvrRef", volB, scene), 0, 44, 40, 3);
    assertTrue(Images.spread(ref.data) > 0.05, "reference image has structure");
    double err = Images.maxAbsDiff(ref.data, job.data);
    assertTrue(err <= DVR_BOUND, "DVR error " + err + " > " + DVR_BOUND);
  }

  @Test
  void multiFrameOrbitReadsEachBrickOnceAndMatchesSingleFrames() throws Exception {
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.interpolation = "nearest";
    s.view = "20,30";
    s.width = 36;
    s.height = 32;
    s.frames = 3;
    s.orbit = 90;
    Path out = tmp.resolve("orbitJob");
    Job job = RenderJob.run(conf, hpath(volA), s.build(), hpath(out), 2);
    Counters c = job.getCounters();
    int bricks = metaA.bricks.size();
    assertEquals(bricks, c.findCounter(RenderCounters.BRICKS_READ).getValue(), "each brick read once, not once per frame");
    assertEquals(3L * bricks, c.findCounter(RenderCounters.BRICK_FRAMES).getValue(), "each brick offered for every frame");
    checkComplete(out, 3);

    CliRunner.Result cli = CliRunner.run(conf, "render", volA.toString(), "--projection", "mip", "--interpolation", "nearest",
        "--view", "20,30", "--size", "36x32", "--frames", "3", "--orbit", "90", "--out", tmp.resolve("orbitCli").toString()).ok();
    assertTrue(cli.out.contains(bricks + " bricks read"), cli.describe());
    checkComplete(tmp.resolve("orbitCli"), 3);

    List<PfmReader> frames = new ArrayList<>();
    for (int i = 0; i < 3; i++) {
      PfmReader f = frame(out, i, 36, 32, 1);
      frames.add(f);
      assertEquals(0, Images.countDiff(f.data, frame(tmp.resolve("orbitCli"), i, 36, 32, 1).data),
          "frame " + i + ": the CLI's --frames/--orbit render differs from RenderJob.run's");
      String view = (20 + i * 30) + ",30";
      PfmReader single = frame(render("orbitSingle" + i, volA, "--projection", "mip", "--interpolation", "nearest",
          "--view", view, "--size", "36x32"), 0, 36, 32, 1);
      assertEquals(0, Images.countDiff(single.data, f.data), "frame " + i + " differs from a single render at view " + view);
    }
    assertTrue(Images.countDiff(frames.get(0).data, frames.get(1).data) > 36 * 32 / 4, "frames 0 and 1 see different views");
    assertTrue(Images.countDiff(frames.get(1).data, frames.get(2).data) > 36 * 32 / 4, "frames 1 and 2 see different views");
  }

  @Test
  void transferFunctionFileIsUsed() throws Exception {
    // pure red: any green or blue in the image would come from another transfer function
    Path tf = tmp.resolve("red.json");
    Files.writeString(tf, "{\"space\": \"normalized\", \"unitDistance\": 1.0, \"points\": ["
        + "{\"value\": 0.3, \"color\": [1, 0, 0], \"opacity\": 0.0},"
        + "{\"value\": 1.0, \"color\": [1, 0, 0], \"opacity\": 0.4}]}", StandardCharsets.UTF_8);
    String[] scene = {"--projection", "dvr", "--ert", "1", "--view", "40,25", "--size", "40x40", "--tf", tf.toString()};
    PfmReader red = frame(render("tfRed", volB, scene), 0, 40, 40, 3);
    PfmReader redRef = frame(reference("tfRedRef", volB, scene), 0, 40, 40, 3);
    PfmReader ramp = frame(render("tfDefault", volB, Arrays.copyOf(scene, scene.length - 2)), 0, 40, 40, 3);
    assertTrue(Images.maxAbsDiff(redRef.data, red.data) <= DVR_BOUND, "DVR with --tf differs from the reference with --tf");
    double maxRed = 0;
    for (int p = 0; p < 40 * 40; p++) {
      maxRed = Math.max(maxRed, red.data[3 * p]);
      assertEquals(0f, red.data[3 * p + 1], "pixel " + p + ": green from a pure-red transfer function");
      assertEquals(0f, red.data[3 * p + 2], "pixel " + p + ": blue from a pure-red transfer function");
    }
    assertTrue(maxRed > 0.2, "the red transfer function shows, max red " + maxRed);
    assertTrue(Images.maxAbsDiff(red.data, ramp.data) > 0.1, "--tf changes the image from the default ramp");
  }

  @Test
  void sizeStepAndInterpolationAreHonoured() throws Exception {
    // default size for an axis view: the two other dims (+z: right = +x, up = -y)
    frame(render("defaultSize", volB, "--projection", "mip", "--view", "+z"), 0, DIMS_B[0], DIMS_B[1], 1);

    PfmReader nearest = frame(render("size50x30n", volB, "--projection", "mip", "--interpolation", "nearest",
        "--view", "10,60", "--size", "50x30"), 0, 50, 30, 1);
    PfmReader trilinear = frame(render("size50x30t", volB, "--projection", "mip", "--interpolation", "trilinear",
        "--view", "10,60", "--size", "50x30"), 0, 50, 30, 1);
    assertTrue(Images.countDiff(nearest.data, trilinear.data) > 50 * 30 / 4, "--interpolation nearest changes a MIP");

    String[] coarse = {"--projection", "dvr", "--ert", "1", "--view", "10,60", "--size", "50x30", "--step", "2"};
    PfmReader step2 = frame(render("step2", volB, coarse), 0, 50, 30, 3);
    PfmReader step2Ref = frame(reference("step2Ref", volB, coarse), 0, 50, 30, 3);
    PfmReader step05 = frame(render("step05", volB, "--projection", "dvr", "--ert", "1", "--view", "10,60", "--size", "50x30",
        "--step", "0.5"), 0, 50, 30, 3);
    assertTrue(Images.maxAbsDiff(step2Ref.data, step2.data) <= DVR_BOUND, "DVR --step 2 differs from the reference");
    assertTrue(Images.maxAbsDiff(step2.data, step05.data) > 1e-3, "--step changes a DVR image");
  }

  // ---- helpers ----

  /** {@code volmr render VOL args --out tmp/name}; checks exit 0 and a complete one-frame output. */
  private static Path render(String name, Path vol, String... args) throws Exception {
    return run("render", name, vol, args);
  }

  /** {@code volmr reference VOL args --out tmp/name}, checked the same way. */
  private static Path reference(String name, Path vol, String... args) throws Exception {
    return run("reference", name, vol, args);
  }

  private static Path run(String command, String name, Path vol, String... args) throws Exception {
    Path out = tmp.resolve(name);
    List<String> a = new ArrayList<>(List.of(command, vol.toString()));
    a.addAll(Arrays.asList(args));
    a.add("--out");
    a.add(out.toString());
    CliRunner.Result r = CliRunner.run(conf, a.toArray(new String[0])).ok();
    assertTrue(r.errLines().stream().allMatch(l -> l.startsWith(command + ": ")),
        "nothing on stderr but the command's own summary: " + r.describe());
    checkComplete(out, 1);
    return out;
  }

  /** The output directory holds exactly frame-NNNNN.png and .pfm for each frame and _SUCCESS. */
  private static void checkComplete(Path out, int frames) throws IOException {
    TreeSet<String> expected = new TreeSet<>();
    for (int f = 0; f < frames; f++) {
      expected.add(FrameWriter.stem(f) + ".png");
      expected.add(FrameWriter.stem(f) + ".pfm");
    }
    expected.add(FrameWriter.SUCCESS);
    TreeSet<String> found = new TreeSet<>();
    try (Stream<Path> s = Files.list(out)) {
      s.forEach(p -> found.add(p.getFileName().toString()));
    }
    assertEquals(expected, found, out + " holds exactly the frames and _SUCCESS (no _tiles, no temporary files)");
    assertFalse(Files.exists(out.resolve(RenderJob.TILES_DIR)));
  }

  /** Reads frame {@code f}'s PNG and PFM, checking their sizes and channels; returns the PFM. */
  private static PfmReader frame(Path out, int f, int w, int h, int channels) throws IOException {
    BufferedImage png = ImageIO.read(out.resolve(FrameWriter.stem(f) + ".png").toFile());
    assertNotNull(png, "PNG readable");
    assertEquals(w, png.getWidth(), "PNG width");
    assertEquals(h, png.getHeight(), "PNG height");
    Raster r = png.getRaster();
    assertEquals(channels, r.getNumBands(), "PNG bands");
    int[] px = r.getPixels(0, 0, w, h, (int[]) null);
    int lo = Arrays.stream(px).min().getAsInt();
    int hi = Arrays.stream(px).max().getAsInt();
    assertTrue(hi > lo, "PNG " + out.resolve(FrameWriter.stem(f) + ".png") + " is not constant");
    PfmReader pfm = CliRunner.readPfm(out.resolve(FrameWriter.stem(f) + ".pfm"));
    assertEquals(w, pfm.width, "PFM width");
    assertEquals(h, pfm.height, "PFM height");
    assertEquals(channels, pfm.channels, "PFM channels");
    assertEquals((long) w * h * channels, pfm.data.length);
    return pfm;
  }

  /** The NRRD header: the text up to the first blank line. */
  private static String header(Path nrrd) throws IOException {
    byte[] b = Files.readAllBytes(nrrd);
    String text = new String(b, 0, Math.min(b.length, 4096), StandardCharsets.ISO_8859_1);
    int end = text.indexOf("\n\n");
    return end < 0 ? text : text.substring(0, end);
  }

  private static org.apache.hadoop.fs.Path hpath(Path p) {
    return new org.apache.hadoop.fs.Path(p.toUri());
  }

  private static String csv(int[] d) {
    return d[0] + "," + d[1] + "," + d[2];
  }

  private static String[] concat(String[] a, String... b) {
    String[] r = Arrays.copyOf(a, a.length + b.length);
    System.arraycopy(b, 0, r, a.length, b.length);
    return r;
  }
}
