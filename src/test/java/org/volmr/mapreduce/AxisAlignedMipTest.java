package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import java.util.SplittableRandom;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.ValueSource;
import org.volmr.image.FrameWriter;
import org.volmr.image.PfmReader;
import org.volmr.scene.Camera;
import org.volmr.scene.Scene;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeMeta;
import org.volmr.scene.SceneSpec;

/**
 * Nearest MIP along each of the six axes, through the render job, at the default (native) size
 * with step 0.5 voxel: every pixel is exactly the maximum of one column of voxels. Pixel (col, row)
 * is mapped to voxel coordinates from the camera's own {@code right} and {@code up} vectors (the
 * documented convention: columns grow along right, rows against up, row 0 at the top), so the
 * test checks both the sampling and the image orientation. The volume has distinct dims
 * (23x17x29) and bricks of 8 that do not divide them.
 */
class AxisAlignedMipTest {
  static final int[] DIMS = {23, 17, 29};
  static final int BRICK = 8;

  @TempDir
  static Path tmp;

  static Configuration conf;
  static org.apache.hadoop.fs.Path volumeDir;
  static VolumeMeta meta;
  /** The voxels, x fastest. */
  static int[] voxels;

  @BeforeAll
  static void importVolume() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    // heavy-tailed uint16 values: column maxima vary widely, so a wrong column shows
    SplittableRandom r = new SplittableRandom(23);
    int n = DIMS[0] * DIMS[1] * DIMS[2];
    voxels = new int[n];
    byte[] b = new byte[2 * n];
    for (int i = 0; i < n; i++) {
      voxels[i] = (int) Math.floor(65535 * Math.pow(r.nextDouble(), 12));
      DType.UINT16.put(b, i, voxels[i]);
    }
    volumeDir = new org.apache.hadoop.fs.Path(tmp.resolve("vol").toUri());
    meta = new BrickImporter(conf).importVolume(new ArraySource(DIMS, new double[] {1, 1, 1}, DType.UINT16, b),
        new int[] {BRICK, BRICK, BRICK}, 1, volumeDir);
    assertEquals(3 * 3 * 4, meta.bricks.size());
  }

  @ParameterizedTest
  @ValueSource(strings = {"+x", "-x", "+y", "-y", "+z", "-z"})
  void nearestMipIsTheColumnMaximum(String view) throws Exception {
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.interpolation = "nearest";
    s.step = 0.5;
    s.view = view;
    Camera cam = s.build().camera(0, meta);
    int[] right = axis(cam.right());
    int[] up = axis(cam.up());
    int[] dir = axis(cam.dir());
    int w = DIMS[right[0]];
    int h = DIMS[up[0]];
    assertEquals(w, cam.pixelsX(), view + ": default width is the dim along right");
    assertEquals(h, cam.pixelsY(), view + ": default height is the dim along up");

    float[] expected = new float[w * h];
    int[] v = new int[3];
    for (int row = 0; row < h; row++) {
      for (int col = 0; col < w; col++) {
        // columns grow along right; row 0 is the top, the far end of up
        v[right[0]] = right[1] > 0 ? col : w - 1 - col;
        v[up[0]] = up[1] > 0 ? h - 1 - row : row;
        int m = Integer.MIN_VALUE;
        for (int k = 0; k < DIMS[dir[0]]; k++) {
          v[dir[0]] = k;
          m = Math.max(m, voxels[v[0] + DIMS[0] * (v[1] + DIMS[1] * v[2])]);
        }
        expected[row * w + col] = m;
      }
    }

    Path out = tmp.resolve("out" + view.replace('+', 'p').replace('-', 'm'));
    int reducers = view.startsWith("-") ? 2 : 1;
    RenderJob.run(conf, volumeDir, s.build(), new org.apache.hadoop.fs.Path(out.toUri()), reducers);
    PfmReader img = CliRunner.readPfm(out.resolve(FrameWriter.stem(0) + ".pfm"));
    assertEquals(w, img.width, view + ": image width");
    assertEquals(h, img.height, view + ": image height");
    assertEquals(1, img.channels);
    assertTrue(Images.spread(expected) > 10000, "column maxima vary");
    int diff = Images.countDiff(expected, img.data);
    assertEquals(0, diff, view + ": " + diff + " of " + w * h + " pixels are not their voxel column's maximum"
        + firstDiff(expected, img.data, w));
  }

  /** (axis, sign) of a unit vector along a coordinate axis. */
  private static int[] axis(double[] u) {
    for (int a = 0; a < 3; a++) {
      if (Math.abs(u[a]) == 1) {
        assertEquals(0.0, Math.abs(u[(a + 1) % 3]) + Math.abs(u[(a + 2) % 3]), "axis vector " + java.util.Arrays.toString(u));
        return new int[] {a, (int) Math.signum(u[a])};
      }
    }
    throw new AssertionError("not an axis vector: " + java.util.Arrays.toString(u));
  }

  private static String firstDiff(float[] a, float[] b, int w) {
    for (int i = 0; i < a.length; i++) {
      if (Float.compare(a[i], b[i]) != 0) {
        return "; first at (col " + (i % w) + ", row " + (i / w) + "): expected " + a[i] + ", got " + b[i];
      }
    }
    return "";
  }
}
