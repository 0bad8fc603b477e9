package org.volmr.render;

/**
 * A coarse grid over one brick's stored voxels for empty-space skipping: per cell of
 * {@link #CELL}^3 voxels, the smallest and largest value any nearest or trilinear sample whose
 * position lies in the cell can take. A sample at brick-local position p in cell c reads voxels
 * {@code floor(p)} and {@code floor(p) + 1} (trilinear) or {@code round(p)} (nearest), all within
 * {@code [c*CELL, (c+1)*CELL]}; the range is taken over one more voxel on every side,
 * {@code [c*CELL - 1, (c+1)*CELL + 1]}, so a position that float rounding puts just past the cell's
 * face (the kernel predicts where a ray leaves a cell from one position and its step) is still
 * covered. Interpolated values are convex combinations of the voxels they read, so they lie in the
 * cell's range; Catmull-Rom overshoots and is not covered (the kernels do not skip with it).
 *
 * <p>Computed with three separable passes (x, then y, then z), about 1.5 reads per voxel.
 */
public final class CellRanges {
  /** Voxels per cell edge; a power of two, so the kernel's {@code p / CELL} is exact. */
  public static final int CELL = 8;

  private final int[] grid = new int[3];
  private float[] min = new float[0];
  private float[] max = new float[0];
  private float[] rowMin = new float[0];
  private float[] rowMax = new float[0];
  private float[] planeMin = new float[0];
  private float[] planeMax = new float[0];

  /** Cells per axis for a brick of {@code dims} stored voxels. */
  public static int[] gridOf(int[] dims) {
    return new int[] {(dims[0] + CELL - 1) / CELL, (dims[1] + CELL - 1) / CELL, (dims[2] + CELL - 1) / CELL};
  }

  private float[] row = new float[0];

  /** Computes the ranges of a brick's voxels (x fastest) of {@code dims}; arrays are reused. */
  public CellRanges compute(float[] vox, int[] dims) {
    return compute(vox, null, null, dims);
  }

  /**
   * As {@link #compute(float[], int[])} for voxels in their stored type ({@code data} little-endian
   * {@code type}, read as they are, without a value mapping).
   */
  public CellRanges compute(byte[] data, org.volmr.volume.DType type, int[] dims) {
    return compute(null, data, type, dims);
  }

  private CellRanges compute(float[] vox, byte[] data, org.volmr.volume.DType type, int[] dims) {
    int nx = dims[0];
    int ny = dims[1];
    int nz = dims[2];
    int[] g = gridOf(dims);
    System.arraycopy(g, 0, grid, 0, 3);
    int gx = g[0];
    int gy = g[1];
    int gz = g[2];
    // pass 1: along x, per (y, z) row -> [gx][ny][nz]
    int n1 = gx * ny * nz;
    if (rowMin.length < n1) {
      rowMin = new float[n1];
      rowMax = new float[n1];
    }
    float[] src = vox;
    if (vox == null && row.length < nx) {
      row = new float[nx];
    }
    for (int z = 0; z < nz; z++) {
      for (int y = 0; y < ny; y++) {
        int base = nx * (y + ny * z);
        if (vox == null) {
          type.toFloats(data, base, nx, row, 0);
          src = row;
          base = 0;
        }
        for (int c = 0; c < gx; c++) {
          int a = Math.max(0, c * CELL - 1);
          int b = Math.min(nx - 1, (c + 1) * CELL + 1);
          float lo = Float.POSITIVE_INFINITY;
          float hi = Float.NEGATIVE_INFINITY;
          for (int x = a; x <= b; x++) {
            float v = src[base + x];
            lo = Math.min(lo, v);
            hi = Math.max(hi, v);
          }
          int i = c + gx * (y + ny * z);
          rowMin[i] = lo;
          rowMax[i] = hi;
        }
      }
    }
    // pass 2: along y -> [gx][gy][nz]
    int n2 = gx * gy * nz;
    if (planeMin.length < n2) {
      planeMin = new float[n2];
      planeMax = new float[n2];
    }
    for (int z = 0; z < nz; z++) {
      for (int cy = 0; cy < gy; cy++) {
        int a = Math.max(0, cy * CELL - 1);
        int b = Math.min(ny - 1, (cy + 1) * CELL + 1);
        for (int cx = 0; cx < gx; cx++) {
          float lo = Float.POSITIVE_INFINITY;
          float hi = Float.NEGATIVE_INFINITY;
          for (int y = a; y <= b; y++) {
            int i = cx + gx * (y + ny * z);
            lo = Math.min(lo, rowMin[i]);
            hi = Math.max(hi, rowMax[i]);
          }
          int j = cx + gx * (cy + gy * z);
          planeMin[j] = lo;
          planeMax[j] = hi;
        }
      }
    }
    // pass 3: along z -> [gx][gy][gz]
    int n3 = gx * gy * gz;
    if (min.length < n3) {
      min = new float[n3];
      max = new float[n3];
    }
    for (int cz = 0; cz < gz; cz++) {
      int a = Math.max(0, cz * CELL - 1);
      int b = Math.min(nz - 1, (cz + 1) * CELL + 1);
      for (int cy = 0; cy < gy; cy++) {
        for (int cx = 0; cx < gx; cx++) {
          float lo = Float.POSITIVE_INFINITY;
          float hi = Float.NEGATIVE_INFINITY;
          for (int z = a; z <= b; z++) {
            int j = cx + gx * (cy + gy * z);
            lo = Math.min(lo, planeMin[j]);
            hi = Math.max(hi, planeMax[j]);
          }
          int k = cx + gx * (cy + gy * cz);
          min[k] = lo;
          max[k] = hi;
        }
      }
    }
    return this;
  }

  /** Cells per axis of the last {@link #compute}. */
  public int[] grid() {
    return grid.clone();
  }

  /** Number of cells of the last {@link #compute}. */
  public int cells() {
    return grid[0] * grid[1] * grid[2];
  }

  /** Smallest voxel value a sample in each cell reads (x fastest); valid for {@link #cells()} entries. */
  public float[] min() {
    return min;
  }

  /** Largest voxel value a sample in each cell reads. */
  public float[] max() {
    return max;
  }

  /**
   * {@code v} widened by a margin for the float rounding of interpolation (far more than the few
   * ulps of the largest magnitude involved that 7 lerps can add), upwards ({@code up}) or
   * downwards: a bound the kernel's float trilinear value cannot cross. A cell of zeros keeps the
   * bound 0, which interpolation reproduces exactly.
   */
  public static float widen(float v, float magnitude, boolean up) {
    if (magnitude == 0) {
      return v;
    }
    float m = Math.max(1e-5f * magnitude, 16 * Float.MIN_VALUE);
    return up ? v + m : v - m;
  }

  /**
   * Whether every value in {@code [lo, hi]} maps to zero opacity under transfer function
   * {@code tf} (points v, r, g, b, a sorted by v; constant beyond its ends) as the kernel evaluates
   * it, with the points' values and opacities in float as the kernel holds them: every control
   * point from the last at or below {@code lo} to the first at or above {@code hi} has opacity 0
   * (at most 0: the kernel clamps), so any value in between interpolates two such points. A value
   * exactly on a point may make the kernel take the segment on either side, with a weight of
   * exactly 0 or 1 for the other point, which still gives exactly 0.
   */
  public static boolean transparent(double[][] tf, double lo, double hi) {
    int n = tf.length;
    int first = 0;
    while (first + 1 < n && (float) tf[first + 1][0] <= lo) {
      first++;
    }
    int last = n - 1;
    while (last - 1 >= 0 && (float) tf[last - 1][0] >= hi) {
      last--;
    }
    for (int i = Math.min(first, last); i <= Math.max(first, last); i++) {
      if ((float) tf[i][4] > 0) {
        return false;
      }
    }
    return true;
  }
}
