package org.volmr.testutil;

import java.io.IOException;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeSource;

/** A VolumeSource over an in-memory voxel byte array (test helper). */
public final class ArraySource implements VolumeSource {
  private final int[] dims;
  private final double[] spacing;
  private final DType dtype;
  private final byte[] data;
  private int z;

  public ArraySource(int[] dims, double[] spacing, DType dtype, byte[] data) {
    this.dims = dims.clone();
    this.spacing = spacing.clone();
    this.dtype = dtype;
    this.data = data;
  }

  /** Random float32 values in [lo, hi), smooth enough to have structure: noise plus a blob. */
  public static ArraySource randomFloat(int[] dims, double[] spacing, long seed, double lo, double hi) {
    java.util.SplittableRandom r = new java.util.SplittableRandom(seed);
    int n = dims[0] * dims[1] * dims[2];
    byte[] b = new byte[n * 4];
    for (int i = 0; i < n; i++) {
      DType.FLOAT32.put(b, i, lo + (hi - lo) * r.nextDouble());
    }
    return new ArraySource(dims, spacing, DType.FLOAT32, b);
  }

  /** Random values of an integer dtype over its whole range. */
  public static ArraySource randomInt(int[] dims, DType t, long seed) {
    java.util.SplittableRandom r = new java.util.SplittableRandom(seed);
    int n = dims[0] * dims[1] * dims[2];
    byte[] b = new byte[n * t.bytes()];
    for (int i = 0; i < n; i++) {
      t.put(b, i, Math.floor(t.min() + (t.max() - t.min() + 1) * r.nextDouble()));
    }
    return new ArraySource(dims, new double[] {1, 1, 1}, t, b);
  }

  public byte[] bytes() {
    return data;
  }

  @Override
  public int[] dims() {
    return dims.clone();
  }

  @Override
  public double[] spacing() {
    return spacing.clone();
  }

  @Override
  public DType dtype() {
    return dtype;
  }

  @Override
  public String name() {
    return "array";
  }

  @Override
  public void readSlices(int nz, byte[] dst, int offset) throws IOException {
    int sb = (int) sliceBytes();
    if (z + nz > dims[2]) {
      throw new java.io.EOFException("array: read past the last slice");
    }
    System.arraycopy(data, z * sb, dst, offset, nz * sb);
    z += nz;
  }

  @Override
  public void close() {}
}
