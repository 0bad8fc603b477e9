package org.volmr.store;

import org.volmr.volume.CellRanges;
import org.volmr.volume.DType;

/**
 * A brick's smallest and largest stored value (volume.json's {@code min} and {@code max}) taken from its cell ranges,
 * which cover every stored voxel, where the voxel type's values are all float32 values (so the cells' float32 ranges
 * hold them exactly): bit for bit what a scan of the voxels in order, keeping the first of equal values, finds,
 * without scanning them again.
 */
final class BrickRange {
  private BrickRange() {}

  private static final java.lang.invoke.VarHandle LITTLE_INT =
      java.lang.invoke.MethodHandles.byteArrayViewVarHandle(int[].class, java.nio.ByteOrder.LITTLE_ENDIAN);

  /** Whether a brick of {@code t} takes its range from its cell ranges: every value of {@code t} is a float32 value. */
  static boolean fromCells(DType t) {
    return t == DType.UINT8 || t == DType.INT8 || t == DType.UINT16 || t == DType.INT16 || t == DType.FLOAT32;
  }

  /**
   * The smallest and largest of a brick's {@code n} stored voxels {@code data} of type {@code dtype} ({@link #fromCells})
   * from {@code cells}, their ranges: a float32 minimum or maximum of 0 takes the sign of the brick's first zero, as the
   * scan in order finds it (the cells' {@code Math.min} and {@code Math.max} order -0 below 0).
   */
  static double[] of(CellRanges cells, byte[] data, DType dtype, int n) {
    float lo = Float.POSITIVE_INFINITY;
    float hi = Float.NEGATIVE_INFINITY;
    float[] mins = cells.min();
    float[] maxs = cells.max();
    for (int c = 0, m = cells.cells(); c < m; c++) {
      lo = Math.min(lo, mins[c]);
      hi = Math.max(hi, maxs[c]);
    }
    if (dtype == DType.FLOAT32 && (lo == 0 || hi == 0)) {
      float zero = firstZero(data, n);
      lo = lo == 0 ? zero : lo;
      hi = hi == 0 ? zero : hi;
    }
    return new double[] {lo, hi};
  }

  /** The first zero (0 or -0) of {@code n} little-endian float32 voxels, which hold one. */
  private static float firstZero(byte[] data, int n) {
    for (int v = 0; v < n; v++) {
      int bits = (int) LITTLE_INT.get(data, 4 * v);
      if ((bits & 0x7fffffff) == 0) {
        return Float.intBitsToFloat(bits);
      }
    }
    throw new IllegalStateException("the cell ranges hold a 0 that no voxel holds");
  }
}
