package org.volmr.volume;


/**
 * A whole volume in memory as floats (exact for every dtype up to 24-bit integers and float32),
 * x fastest. Used by the reference renderer and tests; the job itself never holds a whole volume.
 */
public final class Volume {
  private final int[] dims;
  private final double[] spacing;
  private final float[] data;

  public Volume(int[] dims, double[] spacing, float[] data) {
    long n = (long) dims[0] * dims[1] * dims[2];
    if (data.length != n) {
      throw new IllegalArgumentException("volume data has " + data.length + " values, dims need " + n);
    }
    this.dims = dims.clone();
    this.spacing = spacing.clone();
    this.data = data;
  }

  public int[] dims() {
    return dims.clone();
  }

  public int dim(int axis) {
    return dims[axis];
  }

  public double[] spacing() {
    return spacing.clone();
  }

  public float[] data() {
    return data;
  }

  public float get(int x, int y, int z) {
    return data[x + dims[0] * (y + dims[1] * z)];
  }
}
