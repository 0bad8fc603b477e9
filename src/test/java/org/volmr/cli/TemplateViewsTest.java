package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.InputStream;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.zip.GZIPInputStream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.CliRunner;

/**
 * The patient views on mricron-data's ch2 template (RAS sform) and the same brain written LAS (x
 * mirrored, sform x negated, as mricron's LAS templates are): the same image in every patient view,
 * where the world view {@code +y} shows the two mirrored; the posterior view is the anterior one
 * mirrored left to right.
 */
class TemplateViewsTest {
  static final Path CH2 = Path.of("/usr/share/mricron/templates/ch2.nii.gz");

  @TempDir
  static Path tmp;
  static Configuration conf;
  static Path ras;
  static Path las;
  static int renders;

  @BeforeAll
  static void setUp() throws Exception {
    Assumptions.assumeTrue(Files.isReadable(CH2), "mricron-data is not installed");
    conf = CliRunner.localConf(tmp);
    byte[] all;
    try (InputStream in = new GZIPInputStream(Files.newInputStream(CH2))) {
      all = in.readAllBytes();
    }
    ByteBuffer b = ByteBuffer.wrap(all).order(ByteOrder.LITTLE_ENDIAN);
    assertEquals(348, b.getInt(0));
    assertEquals(2, b.getShort(70), "uint8");
    assertEquals(4, b.getShort(254), "ch2 has an sform (MNI)");
    assertEquals(1f, b.getFloat(280), "RAS: srow_x (1, 0, 0, -90)");
    int nx = b.getShort(42);
    int n = nx * b.getShort(44) * b.getShort(46);
    int off = (int) b.getFloat(108);
    byte[] flipped = all.clone();
    for (int row = 0; row < n / nx; row++) {
      for (int i = 0; i < nx; i++) {
        flipped[off + row * nx + i] = all[off + row * nx + nx - 1 - i];
      }
    }
    ByteBuffer f = ByteBuffer.wrap(flipped).order(ByteOrder.LITTLE_ENDIAN);
    // x = srow_x . (i', ...) with i' = nx-1-i: (-1, 0, 0, -90 + (nx - 1))
    f.putFloat(280, -1f);
    f.putFloat(292, b.getFloat(292) + (nx - 1));
    f.putShort(252, (short) 0);
    Path lasFile = tmp.resolve("ch2-las.nii");
    Files.write(lasFile, flipped);
    ras = imported(CH2, "RAS");
    las = imported(lasFile, "LAS");
  }

  static Path imported(Path src, String orientation) throws Exception {
    Path vol = tmp.resolve("vol-" + orientation);
    CliRunner.Result r = CliRunner.run(conf, "import", src.toString(), "--brick", "64", "--out", vol.toString()).ok();
    assertTrue(r.out.contains("orientation " + orientation), r.describe());
    return vol;
  }

  static float[] render(Path vol, String view) throws Exception {
    Path out = tmp.resolve("r" + (renders++));
    CliRunner.run(conf, "reference", vol.toString(), "--projection", "mip", "--view", view, "--size", "48x40", "--out",
        out.toString()).ok();
    return CliRunner.readPfm(out.resolve("frame-00000.pfm")).data;
  }

  static double meanDiff(float[] a, float[] b, boolean mirror) {
    double s = 0;
    for (int r = 0; r < 40; r++) {
      for (int c = 0; c < 48; c++) {
        s += Math.abs(a[r * 48 + c] - b[r * 48 + (mirror ? 47 - c : c)]);
      }
    }
    return s / (48 * 40);
  }

  @Test
  void rasAndLasShowTheSameAnatomy() throws Exception {
    for (String view : new String[] {"anterior", "left", "superior", "anterior:30,15"}) {
      float[] a = render(ras, view);
      assertEquals(0, meanDiff(a, render(las, view), false), view);
    }
    double world = meanDiff(render(ras, "+y"), render(las, "+y"), false);
    assertTrue(world > 5, "the world view +y shows the two files mirrored: " + world);
  }

  @Test
  void posteriorIsAnteriorMirrored() throws Exception {
    float[] ant = render(ras, "anterior");
    float[] post = render(ras, "posterior");
    double mirrored = meanDiff(ant, post, true);
    double same = meanDiff(ant, post, false);
    assertTrue(mirrored < same / 5, "mirrored " + mirrored + ", unmirrored " + same);
  }
}
