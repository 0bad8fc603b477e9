package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.Arrays;
import java.util.List;
import java.util.SplittableRandom;
import org.junit.jupiter.api.Test;
import org.volmr.scene.Camera;
import org.volmr.scene.Scene;
import org.volmr.scene.ViewSpec;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Orthographic depth ranks (DESIGN.md "Depth rank"): along every ray the bricks it crosses, in
 * increasing t, have strictly increasing rank, for grids with smaller edge bricks and anisotropic
 * spacing.
 */
class DepthOrderTest {

  /** Returns how many consecutive brick pairs were checked. */
  private static int assertRaysCrossInRankOrder(VolumeMeta m, Camera cam, SplittableRandom r, String what) {
    int[] rank = DepthOrder.ranks(m, cam.dir());
    int[] sorted = rank.clone();
    Arrays.sort(sorted);
    int[] perm = new int[rank.length];
    Arrays.setAll(perm, i -> i);
    assertArrayEquals(perm, sorted, what + ": ranks are a permutation of 0..n-1");

    FrameGeometry g = new FrameGeometry(cam, m, 0.37 * m.minSpacing());
    double[] o = new double[3];
    double[] d = cam.dir();
    int pairs = 0;
    for (int i = 0; i < 60; i++) {
      if (i % 3 == 2) {
        // through a brick corner, where a ray crosses several bricks at once
        BrickInfo b = m.bricks.get(r.nextInt(m.bricks.size()));
        for (int a = 0; a < 3; a++) {
          o[a] = (b.origin[a] - 0.5) * m.spacing[a] - d[a] * (cam.distance() + 1);
        }
      } else {
        cam.rayOrigin(r.nextInt(cam.pixelsX()), r.nextInt(cam.pixelsY()), o);
      }
      List<long[]> parts = FrameGeometryTest.assertPartition(g, m, o, what);
      for (int p = 1; p < parts.size(); p++) {
        int prev = (int) parts.get(p - 1)[2];
        int next = (int) parts.get(p)[2];
        assertTrue(rank[prev] < rank[next], what + ": ray " + Arrays.toString(o) + " meets brick " + prev + " (rank "
            + rank[prev] + ") before brick " + next + " (rank " + rank[next] + ")");
        pairs++;
      }
    }
    return pairs;
  }

  @Test
  void ranksFollowEveryRayOnUnevenGrids() {
    SplittableRandom r = new SplittableRandom(8);
    int crossing = 0;
    for (int c = 0; c < 60; c++) {
      int[] brick = {2 + r.nextInt(6), 2 + r.nextInt(6), 2 + r.nextInt(6)};
      // dims not divisible by the brick: the last brick along each axis is smaller
      int[] dims = new int[3];
      for (int a = 0; a < 3; a++) {
        dims[a] = brick[a] * (1 + r.nextInt(4)) + 1 + r.nextInt(brick[a] - 1);
      }
      double[] sp = {0.2 + 3 * r.nextDouble(), 0.2 + 3 * r.nextDouble(), 0.2 + 3 * r.nextDouble()};
      VolumeMeta m = TestMetas.of(dims, brick, sp);
      for (int v = 0; v < 6; v++) {
        ViewSpec view = ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 180 - 90);
        Camera cam = Camera.frame(view, Scene.boxLo(m), Scene.boxHi(m), 24, 24, 1);
        crossing += assertRaysCrossInRankOrder(m, cam, r, "dims " + Arrays.toString(dims) + " brick " + Arrays.toString(brick)
            + " spacing " + Arrays.toString(sp) + " view " + view);
      }
    }
    assertTrue(crossing > 20_000, "brick-to-brick crossings checked: " + crossing);
  }

  @Test
  void ranksFollowAxisAndFaceParallelViews() {
    SplittableRandom r = new SplittableRandom(9);
    VolumeMeta m = TestMetas.of(new int[] {11, 7, 9}, new int[] {4, 3, 5}, new double[] {0.7, 2.5, 1.1});
    String[] views = {"+x", "-x", "+y", "-y", "+z", "-z", "45,0", "135,0", "0,45", "90,-60", "180,30", "270,10"};
    for (String v : views) {
      Camera cam = Camera.frame(ViewSpec.parse(v), Scene.boxLo(m), Scene.boxHi(m), 20, 20, 1);
      assertTrue(assertRaysCrossInRankOrder(m, cam, r, "view " + v) > 10, "view " + v + " crosses bricks");
    }
  }
}
