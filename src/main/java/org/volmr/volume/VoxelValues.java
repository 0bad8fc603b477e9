package org.volmr.volume;

/**
 * The one rule for the values a volume may hold: finite, and representable in float32, the type
 * every renderer samples, composites and writes images in. A float64 source value beyond float32's
 * range (magnitude above {@link Float#MAX_VALUE}) would become infinite, and a non-zero one too small
 * for it (below half of {@link Float#MIN_VALUE}) would become 0, so such sources are refused at import,
 * naming the voxel, rather than rendered wrong. Values float32 holds (subnormal ones included, with
 * its precision) import as before. The readers VolMR's formats come from (teem's {@code nrrdConvert},
 * nibabel's float-to-float casts) convert without a check and let such values overflow; the refusal
 * follows nibabel's array writer, which refuses a conversion the target type cannot hold.
 */
public final class VoxelValues {
  private VoxelValues() {}

  private static final java.lang.invoke.VarHandle LITTLE_INT =
      java.lang.invoke.MethodHandles.byteArrayViewVarHandle(int[].class, java.nio.ByteOrder.LITTLE_ENDIAN);

  /**
   * Checks one voxel value of {@code file} at (x, y, z).
   *
   * @throws VolumeFormatException naming the file, the voxel and what float32 holds
   */
  public static void check(String file, double v, int x, int y, int z) throws VolumeFormatException {
    if (!Double.isFinite(v)) {
      throw new VolumeFormatException(file, "voxel (" + x + "," + y + "," + z + ") is " + v
          + ": VolMR rejects NaN and Inf at import (replace them, e.g. with the volume's minimum)");
    }
    float f = (float) v;
    if (Float.isInfinite(f) || (f == 0 && v != 0)) {
      throw new VolumeFormatException(file, "voxel (" + x + "," + y + "," + z + ") is " + v
          + ": beyond what float32, the type VolMR renders in, holds (0 and magnitudes from " + Float.MIN_VALUE
          + " to " + Float.MAX_VALUE + "); rescale the data into that range (e.g. multiply by a power of ten) before importing");
    }
  }

  /** Checks the first {@code n} voxels of a z-slice {@code slice} of {@code dtype} values (rows {@code nx} wide) at depth z. */
  public static void checkSlice(String file, DType dtype, byte[] slice, int n, int nx, int z) throws VolumeFormatException {
    if (!dtype.isFloat()) {
      return;
    }
    if (dtype == DType.FLOAT32) {
      // every float32 value but NaN and Inf (exponent bits all set) is one float32 holds: test the bits alone
      for (int i = 0; i < n; i++) {
        int bits = (int) LITTLE_INT.get(slice, 4 * i);
        if ((bits & 0x7f800000) == 0x7f800000) {
          check(file, Float.intBitsToFloat(bits), i % nx, i / nx, z);
        }
      }
      return;
    }
    for (int i = 0; i < n; i++) {
      double v = dtype.get(slice, i);
      float f = (float) v;
      if (!Float.isFinite(f) || (f == 0 && v != 0)) {
        check(file, v, i % nx, i / nx, z);
      }
    }
  }
}
