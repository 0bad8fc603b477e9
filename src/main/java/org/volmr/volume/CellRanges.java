package org.volmr.volume;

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
 * <p>Computed with three separable passes (x, then y, then z), about 1.5 reads per voxel. The
 * importer computes each brick's ranges over its stored numbers and stores them beside the bricks
 * ({@link #toBytes}, {@link #fromBytes}; {@link VolumeMeta#cellsFile}), so a renderer reads them
 * with the brick instead of computing them at each upload.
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
  /** One row of float32 voxels' bits as ordered integers ({@link #computeFinite}). */
  private int[] keys = new int[0];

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

  /**
   * As {@link #compute(byte[], DType, int[])} for voxels known to be finite (the importer's, checked as they are
   * read), the same ranges bit for bit: float32 voxels' pass along x compares their bits as ordered integers (-0
   * below 0, as {@link Math#min} orders them), without converting them to floats first.
   */
  public CellRanges computeFinite(byte[] data, org.volmr.volume.DType type, int[] dims) {
    if (type != org.volmr.volume.DType.FLOAT32) {
      return compute(null, data, type, dims);
    }
    int nx = dims[0];
    int ny = dims[1];
    int nz = dims[2];
    int gx = rowsFor(dims);
    if (keys.length < nx) {
      keys = new int[nx];
    }
    for (int z = 0; z < nz; z++) {
      for (int y = 0; y < ny; y++) {
        int base = 4 * nx * (y + ny * z);
        for (int x = 0; x < nx; x++) {
          int k = (int) LITTLE_INT.get(data, base + 4 * x);
          keys[x] = k ^ ((k >> 31) & 0x7fffffff); // ordered as the floats: negatives' magnitude bits flipped
        }
        for (int c = 0; c < gx; c++) {
          int a = Math.max(0, c * CELL - 1);
          int b = Math.min(nx - 1, (c + 1) * CELL + 1);
          int lo = Integer.MAX_VALUE;
          int hi = Integer.MIN_VALUE;
          for (int x = a; x <= b; x++) {
            lo = Math.min(lo, keys[x]);
            hi = Math.max(hi, keys[x]);
          }
          int i = c + gx * (y + ny * z);
          rowMin[i] = Float.intBitsToFloat(lo ^ ((lo >> 31) & 0x7fffffff));
          rowMax[i] = Float.intBitsToFloat(hi ^ ((hi >> 31) & 0x7fffffff));
        }
      }
    }
    return acrossRows(dims);
  }

  /** The cells along x of a brick of {@code dims}, with the first pass's per-row ranges sized for it ([gx][ny][nz]). */
  private int rowsFor(int[] dims) {
    int gx = gridOf(dims)[0];
    int n1 = gx * dims[1] * dims[2];
    if (rowMin.length < n1) {
      rowMin = new float[n1];
      rowMax = new float[n1];
    }
    return gx;
  }

  private static final java.lang.invoke.VarHandle LITTLE_INT =
      java.lang.invoke.MethodHandles.byteArrayViewVarHandle(int[].class, java.nio.ByteOrder.LITTLE_ENDIAN);

  private CellRanges compute(float[] vox, byte[] data, org.volmr.volume.DType type, int[] dims) {
    int nx = dims[0];
    int ny = dims[1];
    int nz = dims[2];
    // pass 1: along x, per (y, z) row -> [gx][ny][nz] (acrossRows sets the grid)
    int gx = rowsFor(dims);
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
    return acrossRows(dims);
  }

  /** Passes 2 and 3 over pass 1's ranges of the rows along x (rowMin, rowMax): the cells' ranges. */
  private CellRanges acrossRows(int[] dims) {
    int ny = dims[1];
    int nz = dims[2];
    int[] g = gridOf(dims);
    System.arraycopy(g, 0, grid, 0, 3);
    int gx = g[0];
    int gy = g[1];
    int gz = g[2];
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

  /** Bytes of one brick's stored ranges ({@link #toBytes}) for a brick of {@code dims} stored voxels. */
  public static int recordBytes(int[] dims) {
    int[] g = gridOf(dims);
    long n = (long) g[0] * g[1] * g[2];
    return (int) Math.min(Integer.MAX_VALUE, 4L * Integer.BYTES + 2L * Float.BYTES * n);
  }

  /**
   * The ranges as stored beside the bricks, little-endian: the brick's index, the cells per axis,
   * then every cell's minimum and every cell's maximum (x fastest).
   */
  public byte[] toBytes(int brick) {
    int n = cells();
    java.nio.ByteBuffer b = java.nio.ByteBuffer.allocate(4 * Integer.BYTES + 2 * Float.BYTES * n)
        .order(java.nio.ByteOrder.LITTLE_ENDIAN);
    b.putInt(brick).putInt(grid[0]).putInt(grid[1]).putInt(grid[2]);
    for (int i = 0; i < n; i++) {
      b.putFloat(min[i]);
    }
    for (int i = 0; i < n; i++) {
      b.putFloat(max[i]);
    }
    return b.array();
  }

  /**
   * Reads ranges {@link #toBytes} wrote for brick {@code brick} of {@code dims} stored voxels from
   * {@code len} bytes at {@code off}; arrays are reused.
   *
   * @throws IllegalArgumentException naming what disagrees (length, brick index, grid) or a
   *     minimum above its maximum
   */
  public CellRanges fromBytes(byte[] bytes, int off, int len, int brick, int[] dims) {
    int[] g = gridOf(dims);
    int n = g[0] * g[1] * g[2];
    if (len != recordBytes(dims)) {
      throw new IllegalArgumentException(len + " bytes of cell ranges, expected " + recordBytes(dims) + " for "
          + g[0] + "x" + g[1] + "x" + g[2] + " cells");
    }
    java.nio.ByteBuffer b = java.nio.ByteBuffer.wrap(bytes, off, len).order(java.nio.ByteOrder.LITTLE_ENDIAN);
    int index = b.getInt();
    int gx = b.getInt();
    int gy = b.getInt();
    int gz = b.getInt();
    if (index != brick || gx != g[0] || gy != g[1] || gz != g[2]) {
      throw new IllegalArgumentException("cell ranges of brick " + index + " with " + gx + "x" + gy + "x" + gz
          + " cells, expected brick " + brick + " with " + g[0] + "x" + g[1] + "x" + g[2]);
    }
    if (min.length < n) {
      min = new float[n];
      max = new float[n];
    }
    for (int i = 0; i < n; i++) {
      min[i] = b.getFloat();
    }
    for (int i = 0; i < n; i++) {
      max[i] = b.getFloat();
      if (!(min[i] <= max[i])) {
        throw new IllegalArgumentException("cell " + i + " has minimum " + min[i] + " and maximum " + max[i]);
      }
    }
    System.arraycopy(g, 0, grid, 0, 3);
    return this;
  }

  /** Sets these ranges to a copy of {@code from}'s; returns this. */
  public CellRanges set(CellRanges from) {
    int n = from.cells();
    if (min.length < n) {
      min = new float[n];
      max = new float[n];
    }
    System.arraycopy(from.min, 0, min, 0, n);
    System.arraycopy(from.max, 0, max, 0, n);
    System.arraycopy(from.grid, 0, grid, 0, 3);
    return this;
  }

  /**
   * Sets these ranges to {@code from}'s mapped to value units as {@link VolumeMeta#toValues} maps
   * voxels, {@code (float) (offset + scale * v)}: for a positive scale the mapping keeps order, so
   * a cell's mapped minimum and maximum are those of its mapped voxels, bit for bit. Returns this.
   */
  public CellRanges setMapped(CellRanges from, double scale, double offset) {
    if (!(scale > 0)) {
      throw new IllegalArgumentException("value mapping needs a positive scale, got " + scale);
    }
    int n = from.cells();
    if (min.length < n) {
      min = new float[n];
      max = new float[n];
    }
    for (int i = 0; i < n; i++) {
      min[i] = (float) (offset + scale * from.min[i]);
      max[i] = (float) (offset + scale * from.max[i]);
    }
    System.arraycopy(from.grid, 0, grid, 0, 3);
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
