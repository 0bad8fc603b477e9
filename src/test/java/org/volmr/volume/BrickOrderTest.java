package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.Arrays;
import java.util.SplittableRandom;
import org.junit.jupiter.api.Test;

/** The bricks file's orders: Morton codes, the sequence of brick indices, and compact runs. */
class BrickOrderTest {
  /** Bit b of i, j, k at 3b, 3b + 1, 3b + 2, the slow way. */
  private static long naive(int i, int j, int k) {
    long c = 0;
    for (int b = 0; b < 21; b++) {
      c |= (long) ((i >> b) & 1) << (3 * b) | (long) ((j >> b) & 1) << (3 * b + 1) | (long) ((k >> b) & 1) << (3 * b + 2);
    }
    return c;
  }

  @Test
  void mortonCodesInterleaveTheBits() {
    SplittableRandom r = new SplittableRandom(1);
    for (int t = 0; t < 10_000; t++) {
      int i = r.nextInt(1 << 21);
      int j = r.nextInt(1 << 21);
      int k = r.nextInt(1 << 21);
      assertEquals(naive(i, j, k), BrickOrder.morton(i, j, k), "(" + i + ", " + j + ", " + k + ")");
    }
    assertEquals(0b111, BrickOrder.morton(1, 1, 1));
    assertEquals(0b001_100, BrickOrder.morton(2, 0, 1));
  }

  @Test
  void bitsCoverTheLargestCount() {
    assertEquals(0, BrickOrder.bits(new int[] {1, 1, 1}));
    assertEquals(1, BrickOrder.bits(new int[] {2, 1, 1}));
    assertEquals(2, BrickOrder.bits(new int[] {3, 4, 2}));
    assertEquals(3, BrickOrder.bits(new int[] {5, 1, 1}));
    assertEquals(19, BrickOrder.bits(new int[] {400_000, 1, 1}));
  }

  @Test
  void rasterIsIndexOrderAndNamesAreChecked() {
    assertArrayEquals(new int[] {0, 1, 2, 3, 4, 5}, BrickOrder.sequence(null, new int[] {3, 2, 1}));
    assertArrayEquals(new int[] {0, 1, 2, 3, 4, 5}, BrickOrder.sequence("raster", new int[] {3, 2, 1}));
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> BrickOrder.sequence("hilbert", new int[] {2, 2, 2}));
    assertEquals("brick order 'hilbert': expected raster or morton", e.getMessage());
  }

  /** The bounding box of a run of the sequence, in bricks: its three edges. */
  private static int[] boxOf(int[] seq, int from, int to, int[] counts) {
    int[] lo = {Integer.MAX_VALUE, Integer.MAX_VALUE, Integer.MAX_VALUE};
    int[] hi = {-1, -1, -1};
    for (int p = from; p < to; p++) {
      int b = seq[p];
      int[] g = {b % counts[0], (b / counts[0]) % counts[1], b / (counts[0] * counts[1])};
      for (int a = 0; a < 3; a++) {
        lo[a] = Math.min(lo[a], g[a]);
        hi[a] = Math.max(hi[a], g[a]);
      }
    }
    return new int[] {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  }

  /** On a power-of-two cube every aligned run of 8^l records is a box of 2^l bricks a side; raster runs are rows. */
  @Test
  void mortonRunsArePowerOfTwoBoxes() {
    int[] counts = {16, 16, 16};
    int[] seq = BrickOrder.sequence(BrickOrder.MORTON, counts);
    int[] sorted = seq.clone();
    Arrays.sort(sorted);
    for (int b = 0; b < sorted.length; b++) {
      assertEquals(b, sorted[b], "every brick once");
    }
    for (int l = 1; l <= 4; l++) {
      int run = 1 << (3 * l);
      int side = 1 << l;
      for (int s = 0; s < seq.length; s += run) {
        assertArrayEquals(new int[] {side, side, side}, boxOf(seq, s, s + run, counts), "run of " + run + " at " + s);
      }
    }
    int[] raster = BrickOrder.sequence(null, counts);
    assertArrayEquals(new int[] {8, 1, 1}, boxOf(raster, 8, 16, counts), "a raster run of 8: half a row");
  }

  /**
   * Grids that are no power-of-two cube leave codes out; runs of 8 records stay close to boxes: on
   * average their bounding boxes hold about as many bricks as they do (a run that gathers the
   * partial boxes at a face spans more), and their longest edge is near 2, where a raster run of 8
   * is 8 bricks long whenever the rows are.
   */
  @Test
  void mortonRunsOnUnevenGridsStayCompact() {
    SplittableRandom r = new SplittableRandom(7);
    double ratioSum = 0;
    double edgeSum = 0;
    int runs = 0;
    for (int t = 0; t < 40; t++) {
      int[] counts = {2 + r.nextInt(30), 2 + r.nextInt(30), 2 + r.nextInt(30)};
      int[] seq = BrickOrder.sequence(BrickOrder.MORTON, counts);
      assertEquals(counts[0] * counts[1] * counts[2], seq.length);
      int[] sorted = seq.clone();
      Arrays.sort(sorted);
      for (int b = 0; b < sorted.length; b++) {
        assertEquals(b, sorted[b], Arrays.toString(counts) + ": every brick once");
      }
      double gridSum = 0;
      int gridRuns = 0;
      for (int s = 0; s + 8 <= seq.length; s += 8) {
        int[] e = boxOf(seq, s, s + 8, counts);
        gridSum += e[0] * e[1] * e[2] / 8.0;
        edgeSum += Math.max(e[0], Math.max(e[1], e[2]));
        gridRuns++;
      }
      assertTrue(gridSum / gridRuns < 2, Arrays.toString(counts) + ": runs of 8 span " + gridSum / gridRuns
          + " times their bricks on average");
      ratioSum += gridSum;
      runs += gridRuns;
    }
    assertTrue(ratioSum / runs < 1.1, "runs of 8 span " + ratioSum / runs + " times their bricks on average");
    assertTrue(edgeSum / runs < 2.5, "the longest edge of a run of 8 is " + edgeSum / runs + " bricks on average");
  }
}
