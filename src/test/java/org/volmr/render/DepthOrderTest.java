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

  /**
   * A volume stored in Morton order is nested by boxes: its ranks too follow every ray (uneven
   * grids, counts that are no power of two), and the group of each level is exactly the aligned box
   * of 2^(level+1) bricks a side holding the brick, its ranks one contiguous run.
   */
  @Test
  void boxOrderRanksFollowEveryRayAndGroupAlignedBoxes() {
    SplittableRandom r = new SplittableRandom(29);
    int crossing = 0;
    for (int c = 0; c < 40; c++) {
      int[] brick = {2 + r.nextInt(3), 2 + r.nextInt(3), 2 + r.nextInt(3)};
      int[] dims = new int[3];
      for (int a = 0; a < 3; a++) {
        dims[a] = brick[a] * (1 + r.nextInt(9)) + r.nextInt(brick[a]);
      }
      double[] sp = {0.2 + 3 * r.nextDouble(), 0.2 + 3 * r.nextDouble(), 0.2 + 3 * r.nextDouble()};
      VolumeMeta m = TestMetas.of(dims, brick, sp);
      m.brickOrder = org.volmr.volume.BrickOrder.MORTON;
      int[] counts = m.grid().counts();
      for (int v = 0; v < 4; v++) {
        ViewSpec view = ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 180 - 90);
        Camera cam = Camera.frame(view, Scene.boxLo(m), Scene.boxHi(m), 24, 24, 1);
        String what = "morton dims " + Arrays.toString(dims) + " brick " + Arrays.toString(brick) + " view " + view;
        crossing += assertRaysCrossInRankOrder(m, cam, r, what);
        CompositeOrder order = DepthOrder.order(m, cam);
        assertTrue(order.levels() == Math.max(1, org.volmr.volume.BrickOrder.bits(counts)), what + ": levels " + order.levels());
        for (int l = 0; l < order.levels(); l++) {
          java.util.Map<Integer, Long> boxOfGroup = new java.util.HashMap<>();
          java.util.Map<Long, Integer> groupOfBox = new java.util.HashMap<>();
          int runs = 0;
          for (int ra = 0; ra < order.bricks(); ra++) {
            int[] g = m.bricks.get(order.brickAt(ra)).grid;
            long box = ((long) (g[0] >> (l + 1)) << 40) | ((long) (g[1] >> (l + 1)) << 20) | (g[2] >> (l + 1));
            int group = order.group(l, ra);
            assertTrue(boxOfGroup.computeIfAbsent(group, x -> box) == box, what + ": level " + l + " group " + group
                + " holds two boxes");
            assertTrue(groupOfBox.computeIfAbsent(box, x -> group) == group, what + ": level " + l + " box in two groups");
            runs += ra == 0 || order.group(l, ra - 1) != group ? 1 : 0;
          }
          assertTrue(runs == groupOfBox.size(), what + ": level " + l + ": " + groupOfBox.size() + " boxes in " + runs
              + " runs of ranks");
        }
      }
    }
    assertTrue(crossing > 10_000, "brick-to-brick crossings checked: " + crossing);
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

  /**
   * Perspective: rays leave the eye in random directions; the bricks each ray samples, in the
   * order it meets them, must have strictly increasing rank. Eyes lie outside the volume, inside
   * it, and inside its smaller edge bricks, where ordering by distance to brick centres fails.
   */
  @Test
  void perspectiveRanksFollowEveryRayFromTheEye() {
    SplittableRandom r = new SplittableRandom(10);
    int crossings = 0;
    for (int c = 0; c < 80; c++) {
      int[] brick = {2 + r.nextInt(6), 2 + r.nextInt(6), 2 + r.nextInt(6)};
      int[] dims = new int[3];
      for (int a = 0; a < 3; a++) {
        dims[a] = brick[a] * (1 + r.nextInt(4)) + 1 + r.nextInt(brick[a] - 1);
      }
      double[] sp = {0.2 + 3 * r.nextDouble(), 0.2 + 3 * r.nextDouble(), 0.2 + 3 * r.nextDouble()};
      VolumeMeta m = TestMetas.of(dims, brick, sp);
      double[] lo = Scene.boxLo(m);
      double[] hi = Scene.boxHi(m);
      double[] eye = new double[3];
      int where = c % 3; // 0 outside, 1 anywhere inside, 2 inside the last (smaller) brick along each axis
      for (int a = 0; a < 3; a++) {
        double ext = hi[a] - lo[a];
        if (where == 0) {
          eye[a] = lo[a] + ext * (r.nextBoolean() ? -0.5 - r.nextDouble() : 1.5 + r.nextDouble());
        } else if (where == 1) {
          eye[a] = lo[a] + ext * r.nextDouble();
        } else {
          double start = (dims[a] - (dims[a] % brick[a] == 0 ? brick[a] : dims[a] % brick[a]) - 0.5) * sp[a];
          eye[a] = start + (hi[a] - start) * r.nextDouble();
        }
      }
      double[] target = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
      if (where != 0) {
        target = new double[] {eye[0] + r.nextDouble() - 0.5, eye[1] + r.nextDouble() - 0.5, eye[2] + 1};
      }
      Camera cam = Camera.lookAt(Camera.Kind.PERSPECTIVE, eye, target, new double[] {0.3, 0.4, 1}, 100, lo, hi, 16, 16, 1);
      int[] rank = DepthOrder.ranks(m, cam);
      FrameGeometry g = new FrameGeometry(cam, m, 0.37 * m.minSpacing());
      double[] o = new double[3];
      double[] d = new double[3];
      long[] range = new long[2];
      for (int px = 0; px < 16 * 16; px += 3) {
        cam.rayOrigin(px % 16, px / 16, o);
        cam.rayDirection(px % 16, px / 16, d);
        java.util.List<long[]> met = new java.util.ArrayList<>();
        for (BrickInfo b : m.bricks) {
          if (g.range(o, d, FrameGeometry.ownedLo(b, sp), FrameGeometry.ownedHi(b, sp), range)) {
            met.add(new long[] {range[0], b.index});
          }
        }
        met.sort(java.util.Comparator.comparingLong(x -> x[0]));
        for (int i = 1; i < met.size(); i++) {
          int prev = (int) met.get(i - 1)[1];
          int next = (int) met.get(i)[1];
          assertTrue(rank[prev] < rank[next], "eye " + Arrays.toString(eye) + " dims " + Arrays.toString(dims) + " brick "
              + Arrays.toString(brick) + ": ray meets brick " + prev + " (rank " + rank[prev] + ") before " + next
              + " (rank " + rank[next] + ")");
          crossings++;
        }
      }
    }
    assertTrue(crossings > 2000, "brick-to-brick crossings checked: " + crossings);
  }
}
