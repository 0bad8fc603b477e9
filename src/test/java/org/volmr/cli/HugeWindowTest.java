package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.awt.image.BufferedImage;
import java.nio.file.Files;
import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;

/**
 * Transfer-function points and {@code --window} bounds at +-1e308, beyond float's range and with
 * spans beyond double's: DVR renders as the double-precision reference does (before, the kernel's
 * float points became infinite and every ray came out black), and a grey projection's PNG maps the
 * window as it says (before, 1 / (hi - lo) was 0 and every pixel black).
 */
class HugeWindowTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path vol;

  @BeforeAll
  static void volume() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("ml.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "20,18,16", "--dtype", "float32", "--encoding", "raw",
        "--out", nrrd.toString()).ok();
    vol = tmp.resolve("vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", vol.toString()).ok();
  }

  private static float[] render(String cmd, String out, String... scene) throws Exception {
    String[] args = new String[scene.length + 4];
    args[0] = cmd;
    args[1] = vol.toString();
    System.arraycopy(scene, 0, args, 2, scene.length);
    args[scene.length + 2] = "--out";
    args[scene.length + 3] = tmp.resolve(out).toString();
    CliRunner.run(conf, args).ok();
    return CliRunner.readPfm(tmp.resolve(out).resolve("frame-00000.pfm")).data;
  }

  private static void assertLikeReference(float[] ref, float[] cl, String what) {
    assertEquals(ref.length, cl.length, what);
    double err = 0;
    double mean = 0;
    for (int i = 0; i < ref.length; i++) {
      assertTrue(Float.isFinite(cl[i]), what + ": finite pixels");
      err = Math.max(err, Math.abs(ref[i] - cl[i]));
      mean += cl[i] / ref.length;
    }
    assertTrue(err <= 1e-5, what + ": within 1e-5 of the reference, error " + err);
    assertTrue(mean > 0.05, what + ": not black, mean " + mean);
  }

  @Test
  void transferFunctionPointsAtPlusMinus1e308RenderAsTheReference() throws Exception {
    Path tf = tmp.resolve("huge-tf.json");
    Files.writeString(tf, "{\"space\": \"value\", \"points\": [{\"value\": -1e308, \"color\": [0, 0, 1], \"opacity\": 0},"
        + " {\"value\": 0, \"color\": [1, 0.5, 0], \"opacity\": 0.2}, {\"value\": 1e308, \"color\": [1, 1, 1], \"opacity\": 1}]}");
    String[] scene = {"--projection", "dvr", "--tf", tf.toString(), "--view", "30,40", "--size", "24x24", "--ert", "1"};
    assertLikeReference(render("reference", "tf-ref", scene), render("render", "tf-cl", scene), "DVR, points at +-1e308");
  }

  @Test
  void windowAtPlusMinus1e308MapsAsItSays() throws Exception {
    // DVR: the default (normalized) transfer function spread over the window puts every value at its middle
    String[] dvr = {"--projection", "dvr", "--window=-1e308,1e308", "--view", "30,40", "--size", "24x24", "--ert", "1"};
    assertLikeReference(render("reference", "w-ref", dvr), render("render", "w-cl", dvr), "DVR, --window +-1e308");
    // a grey MIP: values near 0 in a window of +-1e308 are mid-grey
    render("render", "w-mip", "--projection", "mip", "--window=-1e308,1e308", "--view", "+z");
    BufferedImage png = javax.imageio.ImageIO.read(tmp.resolve("w-mip").resolve("frame-00000.png").toFile());
    for (int y = 0; y < png.getHeight(); y++) {
      for (int x = 0; x < png.getWidth(); x++) {
        int grey = png.getRaster().getSample(x, y, 0);
        assertTrue(grey == 127 || grey == 128, "pixel (" + x + "," + y + ") is mid-grey: " + grey);
      }
    }
  }
}
