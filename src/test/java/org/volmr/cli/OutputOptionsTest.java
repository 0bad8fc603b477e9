package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.awt.image.BufferedImage;
import java.awt.image.Raster;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import javax.imageio.ImageIO;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.PfmReader;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.render.Resample;

/**
 * Output options through the CLI: 16-bit PNG, transparent background, DVR background colour, the
 * isosurface depth image, and scene files with flags overriding their fields.
 */
class OutputOptionsTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static String vol;

  @BeforeAll
  static void volume() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    String nrrd = tmp.resolve("ml.nrrd").toString();
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "30,28,26", "--dtype", "uint16", "--out", nrrd).ok();
    vol = tmp.resolve("vol").toString();
    CliRunner.run(conf, "import", nrrd, "--brick", "12", "--ghost", "2", "--out", vol).ok();
  }

  private static Path render(String name, String... flags) throws Exception {
    String[] args = new String[flags.length + 4];
    args[0] = "render";
    args[1] = vol;
    System.arraycopy(flags, 0, args, 2, flags.length);
    args[flags.length + 2] = "--out";
    args[flags.length + 3] = tmp.resolve(name).toString();
    CliRunner.run(conf, args).ok();
    return tmp.resolve(name);
  }

  @Test
  void png16HoldsTheFullPrecisionOfTheValueMapping() throws Exception {
    Path out = render("mip16", "--projection", "mip", "--view", "+z", "--png16");
    BufferedImage png = ImageIO.read(out.resolve("frame-00000.png").toFile());
    Raster r = png.getRaster();
    assertEquals(16, r.getSampleModel().getSampleSize(0), "16 bits per sample");
    assertEquals(1, r.getNumBands());
    PfmReader pfm = CliRunner.readPfm(out.resolve("frame-00000.pfm"));
    org.volmr.volume.VolumeMeta meta = org.volmr.store.VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(vol));
    double lo = meta.valueRange[0];
    double hi = meta.valueRange[1];
    // 8-bit values widened to 16 bits would all be multiples of 257
    long finer = java.util.Arrays.stream(r.getSamples(0, 0, 30, 28, 0, (int[]) null)).filter(v -> v % 257 != 0).count();
    assertTrue(finer > 100, "levels finer than 8 bits: " + finer);
    for (int y = 0; y < 28; y++) {
      for (int x = 0; x < 30; x++) {
        double unit = (pfm.data[y * 30 + x] - lo) / (hi - lo);
        assertEquals(Math.round(Math.max(0, Math.min(1, unit)) * 65535), r.getSample(x, y, 0), 1, "pixel " + x + "," + y);
      }
    }
  }

  @Test
  void transparentDvrHasOpacityAsAlphaAndBackgroundColourOtherwise() throws Exception {
    Path clear = render("dvr-alpha", "--projection", "dvr", "--view", "30,20", "--size", "40x40", "--transparent");
    Path white = render("dvr-white", "--projection", "dvr", "--view", "30,20", "--size", "40x40", "--background", "1,1,1");
    Path black = render("dvr-black", "--projection", "dvr", "--view", "30,20", "--size", "40x40");
    BufferedImage png = ImageIO.read(clear.resolve("frame-00000.png").toFile());
    assertEquals(4, png.getRaster().getNumBands(), "RGBA");
    PfmReader w = CliRunner.readPfm(white.resolve("frame-00000.pfm"));
    PfmReader b = CliRunner.readPfm(black.resolve("frame-00000.pfm"));
    int opaque = 0;
    for (int p = 0; p < 40 * 40; p++) {
      // over white minus over black = (1 - alpha) on every channel
      double alpha = 1 - (w.data[3 * p] - b.data[3 * p]);
      assertEquals(alpha * 255, png.getRaster().getSample(p % 40, p / 40, 3), 1.01, "alpha at pixel " + p);
      if (alpha > 0.5) {
        opaque++;
      }
    }
    assertTrue(opaque > 0, "some pixels are mostly opaque");
    // corner pixels miss the volume: fully transparent, and pure background in the other two
    assertEquals(0, png.getRaster().getSample(0, 0, 3));
    assertEquals(1f, w.data[0], 0f);
    assertEquals(0f, b.data[0], 0f);
  }

  @Test
  void isosurfaceWritesShadingAndDepth() throws Exception {
    Path out = render("iso", "--projection", "iso", "--iso", "30000", "--view", "30,20", "--size", "40x40");
    PfmReader shade = CliRunner.readPfm(out.resolve("frame-00000.pfm"));
    PfmReader depth = CliRunner.readPfm(out.resolve("frame-00000-depth.pfm"));
    int hits = 0;
    for (int p = 0; p < 40 * 40; p++) {
      boolean hit = depth.data[p] != 0;
      if (hit) {
        hits++;
        assertTrue(shade.data[p] >= 0.15f && shade.data[p] <= 1f, "shade in [ambient, 1]: " + shade.data[p]);
      } else {
        assertEquals(0f, shade.data[p], "no hit, no shade");
      }
    }
    assertTrue(hits > 100, "the surface is visible: " + hits);
  }

  @Test
  void sceneFileWithFlagsOverridingItsFields() throws Exception {
    Path scene = tmp.resolve("scene.json");
    Files.writeString(scene, "{\"projection\": \"minip\", \"view\": \"+x\", \"interpolation\": \"nearest\", \"step\": 0.5}",
        StandardCharsets.UTF_8);
    Path fromFile = render("scene-file", "--scene", scene.toString());
    Path overridden = render("scene-override", "--scene", scene.toString(), "--view", "+y");
    PfmReader a = CliRunner.readPfm(fromFile.resolve("frame-00000.pfm"));
    PfmReader b = CliRunner.readPfm(overridden.resolve("frame-00000.pfm"));
    assertEquals(28, a.width, "+x view: columns along y");
    assertEquals(30, b.width, "+y view: columns along x (the flag won)");
    Files.writeString(scene, "{\"projection\": \"minip\", \"veiw\": \"+x\"}", StandardCharsets.UTF_8);
    CliRunner.Result bad = CliRunner.run(conf, "render", vol, "--scene", scene.toString(), "--out", tmp.resolve("bad").toString());
    assertEquals(2, bad.exit);
    assertTrue(bad.errLines().get(0).contains("veiw") && bad.errLines().get(0).contains("scene.json"), bad.describe());
    assertTrue(!Files.exists(tmp.resolve("bad")), "no output for a bad scene");
  }

  @Test
  void scaleRendersAtLowerResolutionAndScalesUp() throws Exception {
    Path scaled = render("scaled", "--projection", "mip", "--view", "30,20", "--size", "40x36", "--scale", "2");
    Path small = render("small", "--projection", "mip", "--view", "30,20", "--size", "20x18");
    PfmReader big = CliRunner.readPfm(scaled.resolve("frame-00000.pfm"));
    PfmReader low = CliRunner.readPfm(small.resolve("frame-00000.pfm"));
    assertEquals(40, big.width);
    assertEquals(36, big.height);
    float[] up = org.volmr.render.Resample.bilinear(low.data, 20, 18, 1, 40, 36);
    for (int p = 0; p < up.length; p++) {
      assertEquals(up[p], big.data[p], 1e-3, "pixel " + p + " is the 20x18 render scaled up");
    }
  }

  @Test
  void onlyTheRequestedOutputsAreWritten() throws Exception {
    Path out = render("pfm-only", "--projection", "iso", "--iso", "30000", "--view", "+z", "--outputs", "pfm");
    try (java.util.stream.Stream<Path> files = Files.list(out)) {
      assertEquals(java.util.Set.of("frame-00000.pfm", "_SUCCESS"),
          files.map(f -> f.getFileName().toString()).filter(n -> !n.startsWith(".")).collect(java.util.stream.Collectors.toSet()));
    }
    CliRunner.Result bad = CliRunner.run(conf, "render", vol, "--outputs", "png,webm", "--out", tmp.resolve("webm").toString());
    assertEquals(2, bad.exit);
    assertTrue(bad.errLines().get(0).contains("'webm'") && bad.errLines().get(0).contains("sheet or mp4"), bad.describe());
    assertFalse(Files.exists(tmp.resolve("webm")));
  }

  @Test
  void tooFewGhostVoxelsFailNamingTheGhostWidthNeeded() throws Exception {
    // this volume has 2 ghost voxels: enough for cubic or for isosurfaces, not for both
    CliRunner.Result r = CliRunner.run(conf, "render", vol, "--projection", "iso", "--interpolation", "cubic", "--out",
        tmp.resolve("ghost").toString());
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    assertTrue(r.errLines().get(0).contains("--ghost 3"), r.describe());
    assertTrue(!Files.exists(tmp.resolve("ghost")), "no output directory");
  }
}
