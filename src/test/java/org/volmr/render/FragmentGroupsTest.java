package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;
import static org.junit.jupiter.api.Assertions.fail;

import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.SplittableRandom;
import org.junit.jupiter.api.Test;
import org.volmr.scene.Camera;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Map-side compositing ({@link FragmentGroups}) against the reducers' compositing of every brick's
 * fragment one by one: random volumes split into random contiguous runs of bricks (as
 * {@code VolumeInputFormat} makes splits), random views (some zoomed so that culling leaves bricks
 * out), random premultiplied fragments on random tiles, memory budgets from generous to a few
 * fragments. Every tile of every frame must come out bit for bit the same, while whole slabs and
 * rows held by one task must shrink to one piece per tile.
 */
class FragmentGroupsTest {
  private record Out(int frame, int tile, int rank, Fragment fragment) {}

  private record Case(VolumeMeta meta, Scene scene, RenderPlan plan, int tileSize) {}

  private static Case randomCase(SplittableRandom r, boolean cull) {
    return randomCase(r, cull, null);
  }

  /** A random case whose volume's bricks are stored in {@code brickOrder} (null: raster). */
  private static Case randomCase(SplittableRandom r, boolean cull, String brickOrder) {
    int[] brick = {2 + r.nextInt(5), 2 + r.nextInt(5), 2 + r.nextInt(5)};
    int[] dims = new int[3];
    for (int a = 0; a < 3; a++) {
      dims[a] = brick[a] * (1 + r.nextInt(brickOrder == null ? 4 : 6)) + r.nextInt(brick[a]);
    }
    VolumeMeta meta = TestMetas.of(dims, brick, new double[] {0.5 + r.nextDouble(), 0.5 + r.nextDouble(), 0.5 + r.nextDouble()});
    meta.brickOrder = brickOrder;
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.width = 20 + r.nextInt(40);
    s.height = 20 + r.nextInt(40);
    s.view = (r.nextDouble() * 360) + "," + (r.nextDouble() * 170 - 85);
    s.frames = 1 + r.nextInt(4);
    s.orbit = r.nextDouble() * 360;
    s.zoom = cull ? 1.5 + 2 * r.nextDouble() : 1;
    Scene scene = s.build();
    return new Case(meta, scene, new RenderPlan(scene, meta, cull), 4 + r.nextInt(12));
  }

  /** A random premultiplied DVR fragment inside tile {@code rect}. */
  private static Fragment randomFragment(SplittableRandom r, int[] rect) {
    int w = 1 + r.nextInt(rect[2]);
    int h = 1 + r.nextInt(rect[3]);
    Fragment f = new Fragment();
    f.reset(rect[0] + r.nextInt(rect[2] - w + 1), rect[1] + r.nextInt(rect[3] - h + 1), w, h, 4);
    float[] d = f.data();
    for (int i = 0; i < w * h; i++) {
      float a = r.nextInt(8) == 0 ? 0f : (float) r.nextDouble();
      d[4 * i] = (float) (a * r.nextDouble());
      d[4 * i + 1] = (float) (a * r.nextDouble());
      d[4 * i + 2] = (float) (a * r.nextDouble());
      d[4 * i + 3] = a;
    }
    return f;
  }

  /** fragments[frame][brick]: per tile, or null where the brick does not reach the tile. */
  private static Fragment[][][] fragments(SplittableRandom r, Case c) {
    int frames = c.scene.frames;
    int n = c.meta.bricks.size();
    Fragment[][][] out = new Fragment[frames][n][];
    for (int f = 0; f < frames; f++) {
      Camera cam = c.plan.geometry(f).camera();
      TileGrid grid = new TileGrid(cam.pixelsX(), cam.pixelsY(), c.tileSize);
      for (BrickInfo b : c.meta.bricks) {
        if (!c.plan.needed(b, f)) {
          continue;
        }
        out[f][b.index] = new Fragment[grid.tileCount()];
        for (int t = 0; t < grid.tileCount(); t++) {
          if (r.nextInt(3) != 0) {
            out[f][b.index][t] = randomFragment(r, grid.rect(t));
          }
        }
      }
    }
    return out;
  }

  /** What the reducers make of the records: each (frame, tile) folded in rank order. */
  private static float[][][] reduce(Case c, List<Out> records) {
    return reduce(c, records, true);
  }

  /** As above, nested by each frame's order, or folded flat front to back. */
  private static float[][][] reduce(Case c, List<Out> records, boolean nested) {
    records.sort((a, b) -> a.frame != b.frame ? Integer.compare(a.frame, b.frame)
        : a.tile != b.tile ? Integer.compare(a.tile, b.tile) : Integer.compare(a.rank, b.rank));
    int frames = c.scene.frames;
    float[][][] tiles = new float[frames][][];
    TileCompositor comp = new TileCompositor(Projection.DVR);
    Fragment done = new Fragment();
    int i = 0;
    while (i < records.size()) {
      Out first = records.get(i);
      Camera cam = c.plan.geometry(first.frame).camera();
      TileGrid grid = new TileGrid(cam.pixelsX(), cam.pixelsY(), c.tileSize);
      if (tiles[first.frame] == null) {
        tiles[first.frame] = new float[grid.tileCount()][];
      }
      int[] rect = grid.rect(first.tile);
      comp.begin(rect[0], rect[1], rect[2], rect[3], nested ? DepthOrder.order(c.meta, cam) : null);
      int last = -1;
      while (i < records.size() && records.get(i).frame == first.frame && records.get(i).tile == first.tile) {
        Out o = records.get(i);
        assertTrue(o.rank > last, "one record per rank of a tile: rank " + o.rank + " after " + last);
        last = o.rank;
        comp.add(o.fragment, o.rank);
        i++;
      }
      comp.finish(done);
      tiles[first.frame][first.tile] = Arrays.copyOf(done.data(), done.floatCount());
    }
    return tiles;
  }

  /** Every brick's fragments, unmerged, as one list of records. */
  private static List<Out> singles(Case c, Fragment[][][] frags) {
    List<Out> out = new ArrayList<>();
    for (int f = 0; f < frags.length; f++) {
      CompositeOrder order = DepthOrder.order(c.meta, c.plan.geometry(f).camera());
      for (int b = 0; b < frags[f].length; b++) {
        if (frags[f][b] == null) {
          continue;
        }
        for (int t = 0; t < frags[f][b].length; t++) {
          if (frags[f][b][t] != null) {
            out.add(new Out(f, t, order.rank(b), frags[f][b][t]));
          }
        }
      }
    }
    return out;
  }

  /** Counts of one task's run. */
  private record Run(long pieces, long passed, long shed, long peak, long largestFragment) {}

  /**
   * One map task over {@code owned} bricks, in the record reader's order (brick by brick, every
   * frame of a brick), each fragment handed over as the renderer does and then its brick done.
   */
  private static Run mapTask(Case c, Fragment[][][] frags, int[] owned, long budget, List<Out> sink) throws Exception {
    FragmentGroups groups = new FragmentGroups(c.plan, c.meta, c.tileSize, owned, budget,
        (frame, tile, rank, f) -> sink.add(new Out(frame, tile, rank, f.copy())));
    long largest = 0;
    Fragment reused = new Fragment();
    for (int b : owned) {
      for (int f = 0; f < c.scene.frames; f++) {
        if (frags[f][b] == null) {
          continue; // culled: the record reader hands no record
        }
        int rank = DepthOrder.order(c.meta, c.plan.geometry(f).camera()).rank(b);
        for (int t = 0; t < frags[f][b].length; t++) {
          Fragment src = frags[f][b][t];
          if (src != null) {
            // the renderer reuses its fragment object: the sink must copy what it keeps
            reused.reset(src.x0(), src.y0(), src.width(), src.height(), 4);
            System.arraycopy(src.data(), 0, reused.data(), 0, src.floatCount());
            largest = Math.max(largest, 4L * src.floatCount() + 64);
            groups.fragment(f, t, rank, reused);
            Arrays.fill(reused.data(), 0, src.floatCount(), Float.NaN);
          }
        }
        groups.brickDone(f, c.meta.bricks.get(b));
      }
    }
    groups.finish();
    return new Run(groups.piecesWritten(), groups.fragmentsPassed(), groups.groupsShed(), groups.peakHeldBytes(), largest);
  }

  /** Contiguous runs of the volume's records (its brick order), of random lengths: the splits. */
  private static List<int[]> randomSplits(SplittableRandom r, VolumeMeta meta, int maxLen) {
    int[] seq = meta.storageSequence();
    int n = seq.length;
    List<int[]> out = new ArrayList<>();
    for (int s = 0; s < n; ) {
      int len = Math.min(n - s, 1 + r.nextInt(maxLen));
      int[] split = new int[len];
      for (int i = 0; i < len; i++) {
        split[i] = seq[s + i];
      }
      out.add(split);
      s += len;
    }
    return out;
  }

  /** Every brick dealt to one of {@code tasks} at random (most to the first): owned sets with holes. */
  private static List<int[]> scattered(SplittableRandom r, int n, int tasks) {
    List<List<Integer>> owned = new ArrayList<>();
    for (int t = 0; t < tasks; t++) {
      owned.add(new ArrayList<>());
    }
    for (int b = 0; b < n; b++) {
      owned.get(r.nextInt(4) == 0 ? 1 + r.nextInt(tasks - 1) : 0).add(b);
    }
    List<int[]> out = new ArrayList<>();
    for (List<Integer> o : owned) {
      if (!o.isEmpty()) {
        out.add(o.stream().mapToInt(Integer::intValue).toArray());
      }
    }
    return out;
  }

  private static void assertSameTiles(float[][][] want, float[][][] got, String what) {
    for (int f = 0; f < want.length; f++) {
      if (want[f] == null) {
        assertTrue(got[f] == null, what + ": frame " + f + " has tiles where it should have none");
        continue;
      }
      for (int t = 0; t < want[f].length; t++) {
        float[] a = want[f][t];
        float[] b = got[f] == null ? null : got[f][t];
        if (a == null || b == null) {
          assertTrue(a == b, what + ": frame " + f + " tile " + t + " present on one side only");
          continue;
        }
        for (int i = 0; i < a.length; i++) {
          if (Float.floatToRawIntBits(a[i]) != Float.floatToRawIntBits(b[i])) {
            fail(what + ": frame " + f + " tile " + t + " float " + i + ": " + a[i] + " one by one, " + b[i] + " through map-side groups");
          }
        }
      }
    }
  }

  @Test
  void mapSideGroupsGiveTheReducersBitsOnRandomSplitsAndBudgets() throws Exception {
    randomSplitsAndBudgets(new SplittableRandom(20261217), null, 0.8);
  }

  /**
   * A volume stored in Morton order is nested by boxes, and its splits (runs of its records) are
   * boxes: the groups give the reducers' bits bit for bit, and shrink what the tasks write.
   */
  @Test
  void boxOrderGroupsGiveTheReducersBitsOnRandomSplitsAndBudgets() throws Exception {
    randomSplitsAndBudgets(new SplittableRandom(29), org.volmr.volume.BrickOrder.MORTON, 0.8);
  }

  private static void randomSplitsAndBudgets(SplittableRandom r, String brickOrder, double shrink) throws Exception {
    long pieces = 0;
    long shed = 0;
    long singlesCount = 0;
    long written = 0;
    for (int k = 0; k < 120; k++) {
      Case c = randomCase(r, k % 3 == 0, brickOrder);
      Fragment[][][] frags = fragments(r, c);
      List<Out> one = singles(c, frags);
      float[][][] want = reduce(c, new ArrayList<>(one));
      int n = c.meta.bricks.size();
      // one split, contiguous runs of bricks (VolumeInputFormat's splits), or bricks dealt to tasks at random
      List<int[]> splits = k % 4 == 0 ? List.of(java.util.stream.IntStream.range(0, n).toArray())
          : k % 4 == 1 ? scattered(r, n, 2 + r.nextInt(3)) : randomSplits(r, c.meta, 1 + r.nextInt(n));
      long budget = k % 5 == 4 ? 200 + r.nextInt(4000) : 1L << 30;
      List<Out> records = new ArrayList<>();
      for (int[] split : splits) {
        Run run = mapTask(c, frags, split, budget, records);
        pieces += run.pieces;
        shed += run.shed;
        assertTrue(run.peak <= budget + run.largestFragment, "held " + run.peak + " bytes at most, budget " + budget);
      }
      singlesCount += one.size();
      written += records.size();
      assertSameTiles(want, reduce(c, records), "case " + k + " (" + n + " bricks, " + splits.size() + " splits, budget " + budget + ")");
    }
    assertTrue(pieces > 500, "pieces written: " + pieces);
    assertTrue(shed > 20, "groups given up to the budget: " + shed);
    assertTrue(written < shrink * singlesCount, "records written " + written + " against " + singlesCount + " fragments");
  }

  /** A task holding the whole volume writes one record per (frame, tile): the tile itself. */
  @Test
  void aTaskHoldingEveryBrickWritesOneRecordPerTile() throws Exception {
    SplittableRandom r = new SplittableRandom(5);
    for (int k = 0; k < 40; k++) {
      Case c = randomCase(r, false, k % 2 == 0 ? null : org.volmr.volume.BrickOrder.MORTON);
      Fragment[][][] frags = fragments(r, c);
      List<Out> one = singles(c, frags);
      long tiles = one.stream().map(o -> o.frame * 100_000L + o.tile).distinct().count();
      List<Out> records = new ArrayList<>();
      Run run = mapTask(c, frags, java.util.stream.IntStream.range(0, c.meta.bricks.size()).toArray(), 1L << 30, records);
      assertEquals(tiles, records.size(), "records: one per (frame, tile) reached");
      assertEquals(0, run.passed, "fragments passed through");
      for (Out o : records) {
        int levels = DepthOrder.order(c.meta, c.plan.geometry(o.frame).camera()).levels();
        assertEquals(c.meta.bricks.size() > 1 ? levels : 0, o.fragment.level(), "a whole volume's piece is at the tile's level");
      }
      assertSameTiles(reduce(c, new ArrayList<>(one)), reduce(c, records), "case " + k);
    }
  }

  /**
   * The nesting matters: folding every fragment flat, front to back, gives other last bits on some
   * pixels (so the comparison above can see a group composited in another association), though
   * within float rounding of the nested image.
   */
  @Test
  void nestedAndFlatFoldsDifferOnlyByRounding() throws Exception {
    SplittableRandom r = new SplittableRandom(11);
    long differing = 0;
    double worst = 0;
    for (int k = 0; k < 20; k++) {
      Case c = randomCase(r, false);
      Fragment[][][] frags = fragments(r, c);
      List<Out> one = singles(c, frags);
      float[][][] nested = reduce(c, new ArrayList<>(one), true);
      float[][][] flat = reduce(c, new ArrayList<>(one), false);
      for (int f = 0; f < nested.length; f++) {
        for (int t = 0; nested[f] != null && t < nested[f].length; t++) {
          for (int i = 0; nested[f][t] != null && i < nested[f][t].length; i++) {
            float a = nested[f][t][i];
            float b = flat[f][t][i];
            differing += a != b ? 1 : 0;
            worst = Math.max(worst, Math.abs(a - b));
          }
        }
      }
    }
    assertTrue(differing > 100, "floats that differ between nested and flat folds: " + differing);
    assertTrue(worst < 1e-5, "largest difference " + worst);
  }

  @Test
  void aBrickThatNeverRendersIsAnError() throws Exception {
    Case c = randomCase(new SplittableRandom(3), false);
    int n = c.meta.bricks.size();
    FragmentGroups groups = new FragmentGroups(c.plan, c.meta, c.tileSize, java.util.stream.IntStream.range(0, n).toArray(), 1 << 20,
        (frame, tile, rank, f) -> {});
    groups.brickDone(0, c.meta.bricks.get(0));
    if (n > 1) {
      IllegalStateException e = assertThrows(IllegalStateException.class, groups::finish);
      assertTrue(e.getMessage().contains("never rendered"), e.getMessage());
    }
    assertThrows(IllegalArgumentException.class, () -> new FragmentGroups(c.plan, c.meta, c.tileSize, new int[] {0}, 0,
        (frame, tile, rank, f) -> {}));
  }
}
