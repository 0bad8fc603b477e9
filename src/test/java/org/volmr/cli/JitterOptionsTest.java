package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.FrameWriter;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;

/**
 * {@code render --jitter} and {@code --jitter-seed N} (scene fields {@code jitter} and
 * {@code jitterSeed}): they change the image, the same seed gives the same bytes, another seed
 * another image; a bad seed is one line and exit 2 with nothing written; slices warn that jitter
 * does not apply, and a seed without {@code --jitter} warns that it applies to jitter only.
 */
class JitterOptionsTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static String ml;

  @BeforeAll
  static void volume() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    String nrrd = tmp.resolve("ml.nrrd").toString();
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "24,22,20", "--dtype", "float32", "--out", nrrd)
        .ok();
    ml = tmp.resolve("ml").toString();
    CliRunner.run(conf, "import", nrrd, "--brick", "12", "--out", ml).ok();
  }

  private static CliRunner.Result render(String name, String... flags) throws Exception {
    List<String> a = new ArrayList<>(List.of("render", ml, "--view", "30,20", "--size", "32x32", "--step", "2", "--out",
        tmp.resolve(name).toString()));
    a.addAll(List.of(flags));
    return CliRunner.run(conf, a.toArray(new String[0]));
  }

  private static float[] pfm(String name) throws Exception {
    return CliRunner.readPfm(tmp.resolve(name).resolve(FrameWriter.stem(0) + ".pfm")).data;
  }

  @Test
  void jitterChangesTheImageReproduciblyPerSeed() throws Exception {
    render("plain", "--projection", "dvr").ok();
    render("j0", "--projection", "dvr", "--jitter").ok();
    render("j0again", "--projection", "dvr", "--jitter", "--jitter-seed", "0").ok();
    render("j5", "--projection", "dvr", "--jitter", "--jitter-seed", "5").ok();
    assertTrue(Images.maxAbsDiff(pfm("plain"), pfm("j0")) > 1e-3, "--jitter changes the image");
    assertEquals(0, Images.countDiff(pfm("j0"), pfm("j0again")), "seed 0 is the default, the same bytes");
    assertTrue(Images.maxAbsDiff(pfm("j0"), pfm("j5")) > 1e-3, "another seed, another image");
  }

  @Test
  void theSceneFileFieldsAreTheFlags() throws Exception {
    Path scene = tmp.resolve("jit.json");
    Files.writeString(scene, "{\"projection\": \"mip\", \"jitter\": true, \"jitterSeed\": 5}");
    render("file", "--scene", scene.toString()).ok();
    render("flags", "--projection", "mip", "--jitter", "--jitter-seed", "5").ok();
    assertEquals(0, Images.countDiff(pfm("file"), pfm("flags")));
  }

  @Test
  void badSeedsAreOneLineAndExit2() throws Exception {
    for (String seed : new String[] {"-1", "1.5", "abc", "3000000000"}) {
      String name = "bad" + seed.replace('.', '_').replace('-', 'm');
      CliRunner.Result r = render(name, "--jitter", "--jitter-seed", seed);
      assertEquals(2, r.exit, r.describe());
      assertEquals(1, r.errLines().size(), r.describe());
      assertTrue(r.err.contains("--jitter-seed"), r.describe());
      assertFalse(Files.exists(tmp.resolve(name)), "nothing written for " + seed);
    }
    String[][] fields = {{"\"jitterSeed\": 1.5", "is not an integer"}, {"\"jitterSeed\": -3", "0..2147483647"},
        {"\"jitterSeed\": 1e12", "beyond the integers"}, {"\"jitter\": \"yes\"", "expected true or false"}};
    for (int i = 0; i < fields.length; i++) {
      Path scene = tmp.resolve("bad" + i + ".json");
      Files.writeString(scene, "{" + (fields[i][0].contains("jitterSeed") ? "\"jitter\": true, " : "") + fields[i][0] + "}");
      CliRunner.Result r = render("badfile" + i, "--scene", scene.toString());
      assertEquals(2, r.exit, r.describe());
      assertEquals(1, r.errLines().size(), r.describe());
      assertTrue(r.err.contains(fields[i][1]) && r.err.contains("jitter"), r.describe());
      assertFalse(Files.exists(tmp.resolve("badfile" + i)));
    }
  }

  @Test
  void slicesAndSeedsWithoutJitterWarn() throws Exception {
    CliRunner.Result slice = render("slice", "--projection", "slice", "--jitter").ok();
    assertTrue(slice.err.contains("--jitter does not apply to --projection slice and is ignored"), slice.err);
    render("slicePlain", "--projection", "slice").ok();
    assertEquals(0, Images.countDiff(pfm("slice"), pfm("slicePlain")), "a slice is one plane: the same image");
    CliRunner.Result seed = render("seedOnly", "--projection", "mip", "--jitter-seed", "4").ok();
    assertTrue(seed.err.contains("--jitter-seed applies to --jitter only and is ignored"), seed.err);
    render("mipPlain", "--projection", "mip").ok();
    assertEquals(0, Images.countDiff(pfm("seedOnly"), pfm("mipPlain")), "a seed alone changes nothing");
  }
}
