package org.volmr.volume;

/**
 * Per cell of a brick's skipping grid ({@link CellRanges}), the distance in cells to the nearest
 * cell a ray may not leap, along the largest axis (Chebyshev): a cell at distance {@code d >= 1}
 * is the centre of a cube of {@code 2d - 1} cells on each axis that a ray may leap whole, so a
 * packet of rays crosses it in one leap instead of one test per few samples. Cells beyond the grid
 * count as leapable (a sample there reads the grid's edge cells, clamped).
 */
public final class CellDistances {
  /** Largest distance stored: a cube of {@code 2 * MAX - 1} cells is wider than any brick's grid. */
  public static final int MAX = 4096;

  private CellDistances() {}

  /**
   * Writes into {@code out[offset ..]} (x fastest, {@code grid} cells per axis) each cell's
   * distance to the nearest cell that {@code leapable} marks false, 0 for such a cell, at most
   * {@link #MAX}.
   */
  public static void chebyshev(boolean[] leapable, int[] grid, float[] out, int offset) {
    int gx = grid[0];
    int gy = grid[1];
    int gz = grid[2];
    int n = gx * gy * gz;
    int[] a = new int[n];
    int[] b = new int[n];
    // along x: the distance to the nearest blocked cell of the row; then along y and z, the
    // largest-axis distance is the least over the line of max(offset, the previous pass's distance)
    for (int i = 0; i < n; i++) {
      a[i] = leapable[i] ? MAX : 0;
    }
    pass(a, b, gx, 1, n);
    pass(b, a, gy, gx, n);
    pass(a, b, gz, gx * gy, n);
    for (int i = 0; i < n; i++) {
      out[offset + i] = b[i];
    }
  }

  /** One axis of {@code len} cells, {@code stride} apart: {@code to[i]} the least over the line of max(|offset|, from). */
  private static void pass(int[] from, int[] to, int len, int stride, int n) {
    for (int i = 0; i < n; i++) {
      int at = (i / stride) % len;
      int base = i - at * stride;
      int best = MAX;
      for (int j = 0; j < len && best > 0; j++) {
        best = Math.min(best, Math.max(Math.abs(j - at), from[base + j * stride]));
      }
      to[i] = best;
    }
  }
}
