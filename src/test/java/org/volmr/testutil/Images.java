package org.volmr.testutil;

/** Image comparisons for tests. */
public final class Images {
  private Images() {}

  /** Largest absolute difference; fails loudly on a size mismatch or a non-finite pixel. */
  public static double maxAbsDiff(float[] a, float[] b) {
    if (a.length != b.length) {
      throw new AssertionError("image sizes differ: " + a.length + " vs " + b.length);
    }
    double m = 0;
    for (int i = 0; i < a.length; i++) {
      if (!Float.isFinite(a[i]) || !Float.isFinite(b[i])) {
        throw new AssertionError("non-finite pixel value at " + i + ": " + a[i] + " / " + b[i]);
      }
      m = Math.max(m, Math.abs((double) a[i] - b[i]));
    }
    return m;
  }

  /** Number of differing values. */
  public static int countDiff(float[] a, float[] b) {
    int n = 0;
    for (int i = 0; i < a.length; i++) {
      if (Float.compare(a[i], b[i]) != 0) {
        n++;
      }
    }
    return n;
  }

  /** Spread of values (max - min): guards against comparing two blank images. */
  public static double spread(float[] a) {
    double lo = Double.POSITIVE_INFINITY;
    double hi = Double.NEGATIVE_INFINITY;
    for (float v : a) {
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    }
    return hi - lo;
  }
}
