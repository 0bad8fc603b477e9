package org.volmr.volume;

import java.io.IOException;

/**
 * A source requantised to an integer dtype by {@link Requantization}, slice by slice. Source values
 * {@link VoxelValues} refuses (non-finite, or beyond float32) are rejected, naming the voxel.
 */
public final class RequantizedSource implements VolumeSource {
  private final VolumeSource src;
  private final Requantization rule;
  private byte[] slice = new byte[0];
  private int z;

  public RequantizedSource(VolumeSource src, DType target, double lo, double hi) {
    this.rule = new Requantization(target, lo, hi);
    this.src = src;
  }

  /** value = offset + scale * stored. */
  public double scale() {
    return rule.scale();
  }

  public double offset() {
    return rule.offset();
  }

  /** Smallest and largest value of a source, in one streaming pass. */
  public static double[] range(VolumeSource s) throws IOException {
    int[] d = s.dims();
    int n = d[0] * d[1];
    byte[] b = new byte[(int) s.sliceBytes()];
    double min = Double.POSITIVE_INFINITY;
    double max = Double.NEGATIVE_INFINITY;
    for (int z = 0; z < d[2]; z++) {
      s.readSlices(1, b, 0);
      for (int i = 0; i < n; i++) {
        double v = s.dtype().get(b, i);
        VoxelValues.check(s.name(), v, i % d[0], i / d[0], z);
        min = Math.min(min, v);
        max = Math.max(max, v);
      }
    }
    return new double[] {min, max};
  }

  @Override
  public int[] dims() {
    return src.dims();
  }

  @Override
  public double[] spacing() {
    return src.spacing();
  }

  @Override
  public Affine affine() {
    return src.affine();
  }

  @Override
  public DType dtype() {
    return rule.target();
  }

  @Override
  public String name() {
    return src.name();
  }

  @Override
  public void readSlices(int nz, byte[] dst, int offset) throws IOException {
    int[] d = src.dims();
    int n = d[0] * d[1];
    int sb = (int) src.sliceBytes();
    if (slice.length < sb) {
      slice = new byte[sb];
    }
    DType target = rule.target();
    for (int k = 0; k < nz; k++, z++) {
      src.readSlices(1, slice, 0);
      int base = (offset / target.bytes()) + k * n;
      for (int i = 0; i < n; i++) {
        double v = src.dtype().get(slice, i);
        VoxelValues.check(src.name(), v, i % d[0], i / d[0], z);
        target.put(dst, base + i, rule.level(v));
      }
    }
  }

  @Override
  public void close() throws IOException {
    src.close();
  }
}
