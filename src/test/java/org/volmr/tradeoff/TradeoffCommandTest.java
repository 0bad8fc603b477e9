package org.volmr.tradeoff;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.awt.image.BufferedImage;
import java.io.InputStream;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.HashSet;
import java.util.List;
import java.util.Map;
import java.util.Set;
import javax.imageio.ImageIO;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.cl.ClContext;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;

/**
 * {@code volmr tradeoff} through the command line on a small Marschner-Lobb volume: one CSV row
 * per setting with the documented columns, errors that fall as the step shrinks, a Pareto front,
 * a plot, and the knobs that depend on the volume (cubic with ghost 2) and the projection (ERT for DVR).
 */
class TradeoffCommandTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path vol1;
  static Path vol2;

  @BeforeAll
  static void volumes() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("ml.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "24,24,24", "--dtype", "float32",
        "--out", nrrd.toString()).ok();
    vol1 = tmp.resolve("vol1");
    vol2 = tmp.resolve("vol2");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "12", "--ghost", "1", "--out", vol1.toString()).ok();
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "12", "--ghost", "2", "--out", vol2.toString()).ok();
  }

  static List<Map<String, String>> csv(Path dir) throws Exception {
    try (InputStream in = Files.newInputStream(dir.resolve("tradeoff.csv"))) {
      return Tradeoff.readCsv(in);
    }
  }

  static Map<String, String> row(List<Map<String, String>> rows, String name) {
    for (Map<String, String> r : rows) {
      if (r.get("setting").equals(name)) {
        return r;
      }
    }
    throw new AssertionError("no row '" + name + "' in " + rows);
  }

  /** A scene file that names its volume stands for DIR; one that names none fails with one line. */
  @Test
  void sceneFileNamingItsVolume() throws Exception {
    Path scene = tmp.resolve("tradeoff-scene.json");
    Files.writeString(scene, "{\"volume\": \"" + vol1.toString().replace("\\", "/") + "\", \"projection\": \"minip\", "
        + "\"view\": \"+y\", \"width\": 24, \"height\": 20}");
    Path out = tmp.resolve("from-scene");
    CliRunner.run(conf, "tradeoff", scene.toString(), "--repeats", "1", "--out", out.toString()).ok();
    assertTrue(row(csv(out), "base") != null);
    Path noVolume = tmp.resolve("no-volume.json");
    Files.writeString(noVolume, "{\"projection\": \"minip\"}");
    CliRunner.Result bad = CliRunner.run(conf, "tradeoff", noVolume.toString(), "--out", tmp.resolve("nv").toString());
    assertEquals(2, bad.exit, bad.describe());
    assertTrue(bad.errLines().get(0).contains("names no volume"), bad.describe());
  }

  /**
   * DVR sweeps pre-integration beside post-classification: with a transfer function of thin shells,
   * pre-integrated rows at a step of 1 and 0.5 voxel lie closer to the reference than post-classified
   * ones at the same steps; a volume with one ghost voxel (too few for pre-integration) gets none.
   */
  @Test
  void dvrSweepsPreIntegrationAndItWinsOnThinShells() throws Exception {
    Path tf = tmp.resolve("shells.json");
    Files.writeString(tf, "{\"space\": \"normalized\", \"points\": ["
        + "{\"value\": 0.0, \"color\": [0, 0, 0], \"opacity\": 0},"
        + "{\"value\": 0.40, \"color\": [0, 0, 0], \"opacity\": 0},"
        + "{\"value\": 0.41, \"color\": [1, 0.6, 0.2], \"opacity\": 0.8},"
        + "{\"value\": 0.42, \"color\": [0, 0, 0], \"opacity\": 0},"
        + "{\"value\": 0.70, \"color\": [0, 0, 0], \"opacity\": 0},"
        + "{\"value\": 0.71, \"color\": [0.2, 0.5, 1], \"opacity\": 0.6},"
        + "{\"value\": 0.72, \"color\": [0, 0, 0], \"opacity\": 0}]}");
    Path out = tmp.resolve("preint");
    CliRunner.run(conf, "tradeoff", vol2.toString(), "--projection", "dvr", "--tf", tf.toString(), "--view", "30,20",
        "--size", "40x40", "--repeats", "1", "--out", out.toString()).ok();
    List<Map<String, String>> rows = csv(out);
    // (against the reference, a fine post-classified cubic render, trilinear rows also pay for their
    // interpolation; measured 2026-12-16: rmse 0.078 and 0.050 at a step of 1, 0.061 and 0.045 at 0.5)
    for (String step : new String[] {"1", "0.5"}) {
      double ePost = rmse(rows, step, "post");
      double ePre = rmse(rows, step, "preintegrated");
      assertTrue(ePre < 0.85 * ePost, "step " + step + ": pre-integrated rmse " + ePre + " against post-classified " + ePost);
    }
    assertTrue(rmse(rows, "1", "preintegrated") < rmse(rows, "0.5", "post"),
        "pre-integrated at a step of 1 beats post-classified at 0.5");
    // the reference stays post-classified (the fine step's truth) when the base is pre-integrated
    org.volmr.scene.SceneSpec pb = new org.volmr.scene.SceneSpec();
    pb.projection = "dvr";
    pb.transferFunction = org.volmr.scene.TransferFunction.defaultRamp();
    pb.transferFunction.integration = org.volmr.scene.TransferFunction.PREINTEGRATED;
    org.volmr.volume.VolumeMeta m2 = org.volmr.store.VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(vol2.toUri()));
    assertTrue(pb.build().preIntegrated());
    org.volmr.scene.Scene ref = Tradeoff.referenceScene(pb.build(), m2, 0.0625);
    assertTrue(!ref.preIntegrated() && ref.step == 0.0625, "a post-classified reference at the fine step");
    Path thin = tmp.resolve("preint-ghost1");
    CliRunner.run(conf, "tradeoff", vol1.toString(), "--projection", "dvr", "--tf", tf.toString(), "--view", "30,20",
        "--size", "24x24", "--repeats", "1", "--out", thin.toString()).ok();
    for (Map<String, String> r : csv(thin)) {
      assertEquals("post", r.get("integration"), r.get("setting") + ": one ghost voxel allows no pre-integration");
    }
  }

  /** The rmse of the trilinear row of full size, ray casting and no requantisation at {@code step} and {@code integration}. */
  static double rmse(List<Map<String, String>> rows, String step, String integration) {
    for (Map<String, String> r : rows) {
      if (r.get("step").equals(step) && r.get("integration").equals(integration) && r.get("interpolation").equals("trilinear")
          && r.get("scale").equals("1") && r.get("algorithm").equals("raycast") && r.get("sampler").equals("buffer")
          && r.get("precision").equals("stored") && r.get("ert").equals("0.999")) {
        return Tradeoff.number(r.get("rmse"));
      }
    }
    throw new AssertionError("no trilinear row at step " + step + " with " + integration + " in " + rows);
  }

  /** --requantize adds the base at 16 and 8 bits per voxel: less storage, more error, about the same samples. */
  @Test
  void requantizedPrecisionsCostAccuracy() throws Exception {
    Path out = tmp.resolve("requant");
    CliRunner.run(conf, "tradeoff", vol1.toString(), "--view", "30,20", "--size", "40x40", "--repeats", "1", "--requantize",
        "--out", out.toString()).ok();
    List<Map<String, String>> rows = csv(out);
    Map<String, String> base = row(rows, "base");
    Map<String, String> u16 = row(rows, "precision=uint16");
    Map<String, String> u8 = row(rows, "precision=uint8");
    assertEquals("stored", base.get("precision"));
    assertEquals("4", base.get("voxel_bytes"), "float32 as imported");
    assertEquals("2", u16.get("voxel_bytes"));
    assertEquals("1", u8.get("voxel_bytes"));
    // the same rays and lattice; the samples evaluated may differ by the few that empty-space
    // skipping leaps in one and not the other (the requantised values move the cells' ranges)
    double samples = Tradeoff.number(base.get("samples"));
    assertEquals(samples, Tradeoff.number(u8.get("samples")), 0.01 * samples, "about the same samples");
    assertTrue(Tradeoff.number(u8.get("rmse")) > 0 && Tradeoff.number(u16.get("rmse")) > 0);
    // the requantisation itself: a nearest MIP moves by at most half a level, and does move
    org.volmr.local.LocalRenderer r = new org.volmr.local.LocalRenderer(conf, new org.apache.hadoop.fs.Path(vol1.toUri()));
    org.volmr.scene.SceneSpec sc = new org.volmr.scene.SceneSpec();
    sc.interpolation = "nearest";
    sc.view = "30,20";
    sc.width = 40;
    sc.height = 40;
    float[] stored = r.renderFrame(sc.build(), 0, 16).raw;
    double range = r.meta().valueRange[1] - r.meta().valueRange[0];
    for (org.volmr.volume.DType t : new org.volmr.volume.DType[] {org.volmr.volume.DType.UINT16, org.volmr.volume.DType.UINT8}) {
      float[] q = r.requantized(t).renderFrame(sc.build(), 0, 16).raw;
      double half = range / (t.max() - t.min()) / 2;
      double max = 0;
      for (int i = 0; i < q.length; i++) {
        assertEquals(Float.isInfinite(stored[i]), Float.isInfinite(q[i]), "the same pixels miss the volume");
        if (!Float.isInfinite(stored[i])) {
          max = Math.max(max, Math.abs(q[i] - stored[i]));
        }
      }
      assertTrue(max > 0 && max <= half * (1 + 1e-5) + 1e-6 * range, t + ": MIP moved by " + max + ", half a level is " + half);
    }
  }

  @Test
  void mipSweepWritesTableAndPlot() throws Exception {
    Path out = tmp.resolve("mip");
    CliRunner.Result res = CliRunner.run(conf, "tradeoff", vol1.toString(), "--view", "30,20", "--size", "40x40",
        "--repeats", "1", "--out", out.toString()).ok();
    List<Map<String, String>> rows = csv(out);
    assertEquals(Tradeoff.COLUMNS, new ArrayList<>(rows.get(0).keySet()));
    Set<String> expected = new HashSet<>(List.of("base", "step=2", "step=1", "step=0.25", "interpolation=nearest",
        "scale=2", "algorithm=planecut", "fastest", "fast", "fine-nearest", "jitter=on", "jitter=on,step=2", "jitter=on,step=1",
        "jitter=on,step=0.25"));
    if (ClContext.shared("", "auto").supportsImages()) {
      expected.add("sampler=image");
    }
    Set<String> names = new HashSet<>();
    for (Map<String, String> r : rows) {
      assertTrue(names.add(r.get("setting")), "one row per setting: " + r.get("setting"));
    }
    assertEquals(expected, names, res.out);
    // ghost 1: no cubic row, and MIP has no ERT
    for (Map<String, String> r : rows) {
      assertFalse(r.get("interpolation").equals("cubic"));
      assertEquals("", r.get("ert"));
      assertTrue(Double.parseDouble(r.get("time_s")) > 0);
      assertTrue(Long.parseLong(r.get("samples")) > 0);
    }
    Map<String, String> coarse = row(rows, "step=2");
    Map<String, String> fine = row(rows, "step=0.25");
    assertEquals("trilinear", coarse.get("interpolation"));
    assertEquals("trilinear", fine.get("interpolation"));
    double rc = Tradeoff.number(coarse.get("rmse"));
    double rf = Tradeoff.number(fine.get("rmse"));
    assertTrue(rf < rc, "rmse at step 0.25 (" + rf + ") below rmse at step 2 (" + rc + ")");
    assertTrue(Tradeoff.number(fine.get("ssim")) > Tradeoff.number(coarse.get("ssim")));
    assertTrue(Tradeoff.number(fine.get("psnr")) > Tradeoff.number(coarse.get("psnr")));
    assertTrue(Long.parseLong(fine.get("samples")) > 6 * Long.parseLong(coarse.get("samples")),
        "8x the step count gives about 8x the samples");
    // the jitter knob: on in its rows alone, at the step each names, and it moves the samples
    for (Map<String, String> r : rows) {
      assertEquals(Boolean.toString(r.get("setting").startsWith("jitter=on")), r.get("jitter"), r.get("setting"));
    }
    assertEquals("2", row(rows, "jitter=on,step=2").get("step"));
    assertFalse(row(rows, "jitter=on,step=2").get("rmse").equals(coarse.get("rmse")), "jitter changes the error at step 2");
    // orthographic: plane cutting takes the very same samples as ray casting
    assertEquals(row(rows, "base").get("rmse"), row(rows, "algorithm=planecut").get("rmse"));
    // scale 2 renders a quarter of the rays
    assertTrue(Long.parseLong(row(rows, "scale=2").get("samples")) < Long.parseLong(row(rows, "base").get("samples")) / 3);
    // the Pareto column agrees with its definition
    int pareto = 0;
    for (Map<String, String> r : rows) {
      boolean dominated = false;
      for (Map<String, String> o : rows) {
        if (Double.parseDouble(o.get("time_s")) < Double.parseDouble(r.get("time_s"))
            && Tradeoff.number(o.get("rmse")) < Tradeoff.number(r.get("rmse"))) {
          dominated = true;
        }
      }
      assertEquals(!dominated, Boolean.parseBoolean(r.get("pareto")), r.toString());
      pareto += dominated ? 0 : 1;
    }
    assertTrue(pareto >= 1);
    BufferedImage png = ImageIO.read(out.resolve("tradeoff.png").toFile());
    assertNotNull(png, "tradeoff.png is a PNG");
    assertTrue(png.getWidth() >= 400 && png.getWidth() <= 4000 && png.getHeight() >= 300 && png.getHeight() <= 4000,
        png.getWidth() + "x" + png.getHeight());
    // not a blank canvas: the plot has several colours
    Set<Integer> colours = new HashSet<>();
    for (int y = 0; y < png.getHeight(); y += 7) {
      for (int x = 0; x < png.getWidth(); x += 7) {
        colours.add(png.getRGB(x, y));
      }
    }
    assertTrue(colours.size() > 3, "colours in the plot: " + colours.size());
  }

  @Test
  void dvrWithGhostTwoSweepsCubicAndEarlyTermination() throws Exception {
    Path out = tmp.resolve("dvr");
    CliRunner.run(conf, "tradeoff", vol2.toString(), "--projection", "dvr", "--view", "30,20", "--size", "24x24",
        "--repeats", "1", "--out", out.toString()).ok();
    List<Map<String, String>> rows = csv(out);
    assertEquals("cubic", row(rows, "interpolation=cubic").get("interpolation"));
    assertEquals("cubic", row(rows, "finest").get("interpolation"));
    for (String e : List.of("1", "0.99", "0.95")) {
      assertEquals(e, row(rows, "ert=" + e).get("ert"));
    }
    // a lower threshold stops rays sooner: fewer samples, and the error it adds is bounded by 1 - T per channel
    Map<String, String> off = row(rows, "ert=1");
    Map<String, String> t95 = row(rows, "ert=0.95");
    assertTrue(Long.parseLong(t95.get("samples")) <= Long.parseLong(off.get("samples")));
    assertTrue(Tradeoff.number(t95.get("max_abs")) <= Tradeoff.number(off.get("max_abs")) + 0.05 + 1e-5);
    for (Map<String, String> r : rows) {
      double ssim = Tradeoff.number(r.get("ssim"));
      assertTrue(ssim > -1 && ssim <= 1 + 1e-9, r.toString());
    }
  }

  @Test
  void existingOutputIsRefusedAndBadRepeatsLeaveNothing() throws Exception {
    Path exists = Files.createDirectories(tmp.resolve("exists"));
    CliRunner.Result r = CliRunner.run(conf, "tradeoff", vol1.toString(), "--out", exists.toString());
    assertEquals(2, r.exit, r.describe());
    Path bad = tmp.resolve("bad");
    r = CliRunner.run(conf, "tradeoff", vol1.toString(), "--repeats", "0", "--out", bad.toString());
    assertEquals(2, r.exit, r.describe());
    assertFalse(Files.exists(bad));
    // a failure after the directory was made (cubic needs ghost 2) removes it
    r = CliRunner.run(conf, "tradeoff", vol1.toString(), "--interpolation", "cubic", "--out", bad.toString());
    assertEquals(2, r.exit, r.describe());
    assertFalse(Files.exists(bad));
  }
}
