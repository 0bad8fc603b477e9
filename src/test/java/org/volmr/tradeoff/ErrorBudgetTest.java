package org.volmr.tradeoff;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.PfmReader;
import org.volmr.local.LocalRenderer;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Scene;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;
import org.volmr.store.VolumeStore;
import org.volmr.scene.SceneSpec;

/**
 * {@code render --error-budget E}: a loose budget picks a cheaper setting than a tight one, the
 * chosen setting measured again (independently of the chooser, over the whole image at the output
 * size) is within the budget, and an impossible budget fails with exit 2 and one line.
 */
class ErrorBudgetTest {
  static final Pattern LINE = Pattern.compile("error budget (\\S+): chose step=(\\S+), interpolation=(\\w+), scale=(\\S+), "
      + "algorithm=(\\w+), sampler=(\\w+) \\(predicted relative RMSE at the (\\d+)x(\\d+) output size at most (\\S+): "
      + "(\\S+) against the reference's settings rendered whole, plus at most (\\S+) between those and the reference, "
      + "bounded from (\\d+) of (\\d+) 8x8 tiles, on frame 0; calibration \\S+ s for the fine renders, \\S+ s for \\d+ "
      + "candidates\\)");

  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path vol;

  @BeforeAll
  static void volume() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("ml.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "32,32,32", "--dtype", "float32",
        "--out", nrrd.toString()).ok();
    vol = tmp.resolve("vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "16", "--out", vol.toString()).ok();
  }

  /** Runs render with a budget and returns the chosen setting; checks the frame was written at full size. */
  static Tradeoff.Setting render(double budget, String name) throws Exception {
    Path out = tmp.resolve(name);
    CliRunner.Result r = CliRunner.run(conf, "render", vol.toString(), "--view", "30,20", "--size", "128x128",
        "--error-budget", String.valueOf(budget), "--out", out.toString()).ok();
    Matcher m = null;
    for (String line : r.out.lines().toList()) {
      Matcher mm = LINE.matcher(line);
      if (mm.matches()) {
        m = mm;
      }
    }
    assertTrue(m != null, "the choice line: " + r.out);
    assertEquals("128", m.group(7), "predicted at the output size");
    assertEquals("128", m.group(8));
    assertTrue(Double.parseDouble(m.group(9)) <= budget, m.group(0));
    assertEquals(Double.parseDouble(m.group(9)), Double.parseDouble(m.group(10)) + Double.parseDouble(m.group(11)),
        2e-4 * budget, "the bound is the two terms' sum: " + m.group(0));
    assertTrue(Double.parseDouble(m.group(11)) < 0.01 * budget, "the kernels agree with the reference: " + m.group(0));
    // 16x16 tiles in 4x4 strata of 4x4 tiles, two drawn in each
    assertEquals("32", m.group(12), m.group(0));
    assertEquals("256", m.group(13), m.group(0));
    PfmReader pfm = CliRunner.readPfm(out.resolve("frame-00000.pfm"));
    assertEquals(128, pfm.width);
    assertEquals(128, pfm.height);
    return new Tradeoff.Setting(name, Double.parseDouble(m.group(2)), m.group(3), 0.999, Double.parseDouble(m.group(4)),
        m.group(5), m.group(6));
  }

  /** The setting's relative RMSE on the whole 128x128 output, measured here from scratch. */
  static double measure(Tradeoff.Setting s) throws Exception {
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(vol.toUri());
    VolumeMeta meta = VolumeStore.readMeta(conf, dir);
    SceneSpec base = new SceneSpec();
    base.view = "30,20";
    base.width = 128;
    base.height = 128;
    SceneSpec ref = base.copy();
    ref.step = 0.0625;
    // the budget's reference (docs/accuracy.md): cubic where the bricks have the ghosts for it, as
    // the default import's 2 do; trilinear otherwise
    ref.interpolation = meta.ghost >= 2 ? "cubic" : "trilinear";
    float[] refImg = new ReferenceRenderer(VolumeStore.readVolume(conf, dir), meta, ref.build()).render(0);
    Scene sc = s.apply(base.build());
    LocalRenderer r = new LocalRenderer(conf, dir);
    float[] img = r.finishAtOutputSize(sc, r.renderFrame(sc, 0, 64));
    return ImageMetrics.rmse(img, refImg, 128, 128, 1) / (meta.valueRange[1] - meta.valueRange[0]);
  }

  @Test
  void looseBudgetIsCheaperAndEachChoiceMeetsItsBudget() throws Exception {
    double loose = 0.08;
    double tight = 0.006;
    Tradeoff.Setting a = render(loose, "loose");
    Tradeoff.Setting b = render(tight, "tight");
    assertTrue(ErrorBudget.cost(a) < ErrorBudget.cost(b), "loose " + a.describe(false) + " vs tight " + b.describe(false));
    double ea = measure(a);
    double eb = measure(b);
    assertTrue(ea <= loose, "loose choice measured again: " + ea);
    assertTrue(eb <= tight, "tight choice measured again: " + eb);
    assertTrue(ea > eb, "the cheaper choice is the less accurate one");
  }

  @Test
  void impossibleBudgetExitsTwoWithOneLine() throws Exception {
    Path out = tmp.resolve("impossible");
    CliRunner.Result r = CliRunner.run(conf, "render", vol.toString(), "--view", "30,20", "--size", "128x128",
        "--error-budget", "1e-12", "--out", out.toString());
    assertEquals(2, r.exit, r.describe());
    List<String> lines = r.errLines();
    assertEquals(1, lines.size(), r.err);
    assertTrue(lines.get(0).contains("best achievable relative RMSE"), lines.get(0));
    assertFalse(Files.exists(out));
  }
}
