package org.volmr.render;

import org.volmr.scene.TransferFunction;

/**
 * Pre-integrated classification (Engel, Kraus and Ertl, 2001) of a transfer function, in double
 * precision (an instance keeps scratch arrays: one thread each): the ray segment between two samples of values {@code a} (front) and {@code b} (back)
 * is taken as a linear ramp of values from a to b, and the transfer function is integrated along
 * it instead of being evaluated at the samples alone, so that features narrower than a step in
 * value (thin shells of a sharp transfer function) are neither missed nor aliased.
 *
 * <p>The model, per unit distance of the transfer function ({@link TransferFunction#unitDistance}):
 * the extinction {@code tau(v) = -ln(1 - alpha(v))} (an opacity of 1 counts as {@link #MAX_OPACITY}),
 * and along the ramp its mean {@code tauBar(a, b) = 1/(b - a) * integral_a^b tau(v) dv} and the mean of
 * colour times extinction {@code kBar(a, b)} (the colour of each value weighted by how much light it
 * takes). A segment {@code L} unit distances long then has opacity {@code 1 - exp(-L * tauBar)} and
 * colour {@code kBar / tauBar} (Engel's integral-table form, which neglects attenuation inside one
 * segment: exact for a constant segment, where it is post-classification's opacity correction).
 * For {@code a == b} the means are the values at a.
 *
 * <p>{@link #segment} integrates each ramp exactly, in closed form over the pieces of the transfer
 * function, where opacity and colour are linear (the reference); {@link #table} gives the kernels a
 * table of both means over a grid of front and back values, from prefix integrals at the grid's
 * nodes, which they interpolate bilinearly.
 */
public final class PreIntegration {
  /** The largest opacity per unit distance the extinction takes: an opacity of 1 becomes this (tau about 13.9). */
  public static final double MAX_OPACITY = 1 - 0x1p-20;
  /** The fewest front and back values per table axis. */
  public static final int MIN_TABLE_SIZE = 256;
  /** The most front and back values per table axis (a 16 MiB table). */
  public static final int MAX_TABLE_SIZE = 1024;
  /** Table nodes the narrowest piece of the transfer function should span ({@link #tableSize}). */
  static final int NODES_PER_PIECE = 8;

  private static final double[] GL_X = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
    0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
  private static final double[] GL_W = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
    0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

  private final double[][] tf;
  private final double[] rgba = new double[4];
  // scratch for segment and linearPiece (an instance serves one thread)
  private final double[] rgb = new double[3];
  private final double[] sum = new double[4];
  private final double[] c0 = new double[4];
  private final double[] c1 = new double[4];
  private final double[] q0 = new double[3];
  private final double[] q1 = new double[3];
  /** Where set ({@link #tabled}): segments interpolate this table as the kernels do. */
  private float[] lookup;
  private int lookupSize;
  private double lookupLo;
  private double lookupScale;

  /** For resolved transfer-function points (v, r, g, b, a sorted by v; constant beyond the ends). */
  public PreIntegration(double[][] points) {
    if (points == null || points.length == 0) {
      throw new IllegalArgumentException("pre-integration needs at least one transfer-function point");
    }
    this.tf = points;
  }

  /** Extinction per unit distance at {@code v}, with the colour there into {@code rgb} (may be null). */
  public double tau(double v, double[] rgb) {
    TransferFunction.evaluate(tf, v, rgba);
    if (rgb != null) {
      rgb[0] = rgba[0];
      rgb[1] = rgba[1];
      rgb[2] = rgba[2];
    }
    double a = Math.min(Math.max(rgba[3], 0), MAX_OPACITY);
    return -Math.log1p(-a);
  }

  /**
   * Means along the ramp from {@code a} to {@code b} into {@code out}: kBar (r, g, b) and tauBar, in that
   * order; the values at {@code a} where {@code a == b}.
   */
  public void segment(double a, double b, double[] out) {
    if (lookup != null) {
      interpolate(a, b, out);
      return;
    }
    if (a == b) {
      double t = tau(a, rgb);
      out[0] = rgb[0] * t;
      out[1] = rgb[1] * t;
      out[2] = rgb[2] * t;
      out[3] = t;
      return;
    }
    double lo = Math.min(a, b);
    double hi = Math.max(a, b);
    java.util.Arrays.fill(sum, 0);
    integrate(lo, hi, sum);
    double len = hi - lo;
    for (int c = 0; c < 4; c++) {
      out[c] = sum[c] / len;
    }
  }

  /** Adds the integrals over [lo, hi] of colour times extinction (3 values) and of extinction to {@code sum}. */
  private void integrate(double lo, double hi, double[] sum) {
    double x = lo;
    int j = 0;
    // the pieces of [lo, hi] between transfer-function points, where opacity and colour are linear
    while (x < hi) {
      while (j < tf.length && tf[j][0] <= x) {
        j++;
      }
      double end = j < tf.length ? Math.min(hi, tf[j][0]) : hi;
      if (end > x) {
        linearPiece(x, end, sum);
      }
      x = end;
    }
  }

  /**
   * A piece [lo, hi] over which opacity and colour are linear (within one segment of the transfer
   * function, or beyond its ends): split where the opacity's clamp to [0, MAX_OPACITY] bends it,
   * then integrated in closed form.
   */
  private void linearPiece(double lo, double hi, double[] sum) {
    TransferFunction.evaluate(tf, lo, c0);
    TransferFunction.evaluate(tf, hi, c1);
    double a0 = c0[3];
    double a1 = c1[3];
    double[] cuts = new double[4];
    int n = 0;
    cuts[n++] = lo;
    for (double level : new double[] {0, MAX_OPACITY}) {
      if ((a0 - level) * (a1 - level) < 0) {
        cuts[n++] = lo + (hi - lo) * (level - a0) / (a1 - a0);
      }
    }
    if (n == 3 && cuts[2] < cuts[1]) {
      double t = cuts[1];
      cuts[1] = cuts[2];
      cuts[2] = t;
    }
    cuts[n++] = hi;
    for (int k = 0; k + 1 < n; k++) {
      double x0 = cuts[k];
      double x1 = cuts[k + 1];
      if (!(x1 > x0)) {
        continue;
      }
      // opacity and colour at the sub-piece's ends by the piece's own lines (clamped opacity)
      double f0 = (x0 - lo) / (hi - lo);
      double f1 = (x1 - lo) / (hi - lo);
      for (int c = 0; c < 3; c++) {
        q0[c] = c0[c] + (c1[c] - c0[c]) * f0;
        q1[c] = c0[c] + (c1[c] - c0[c]) * f1;
      }
      double u0 = 1 - clampOpacity(a0 + (a1 - a0) * f0);
      double u1 = 1 - clampOpacity(a0 + (a1 - a0) * f1);
      double mid = clampOpacity(a0 + (a1 - a0) * 0.5 * (f0 + f1));
      if (mid <= 0 && u0 >= 1 && u1 >= 1) {
        continue; // transparent
      }
      subPiece(x1 - x0, u0, u1, q0, q1, sum);
    }
  }

  private static double clampOpacity(double a) {
    return Math.min(Math.max(a, 0), MAX_OPACITY);
  }

  /**
   * Integrals over a sub-piece of length {@code len} along which the transmittance per unit distance
   * u = 1 - alpha runs linearly from u0 to u1 and the colour from q0 to q1: tau = -ln u, so with
   * H(u) = u ln u - u and J(u) = u^2 ln u / 2 - u^2 / 4, the integral of tau is
   * len (H(u1) - H(u0)) / (u0 - u1) and that of colour times tau follows by parts. Where u barely
   * changes (cancellation) an 8-point Gauss-Legendre rule on the smooth integrand instead.
   */
  private static void subPiece(double len, double u0, double u1, double[] q0, double[] q1, double[] sum) {
    double du = u0 - u1;
    if (Math.abs(du) < 0.05 * Math.min(u0, u1)) {
      for (int g = 0; g < GL_X.length; g++) {
        double f = 0.5 + 0.5 * GL_X[g];
        double w = 0.5 * len * GL_W[g];
        double t = -Math.log(u0 + (u1 - u0) * f);
        for (int c = 0; c < 3; c++) {
          sum[c] += w * (q0[c] + (q1[c] - q0[c]) * f) * t;
        }
        sum[3] += w * t;
      }
      return;
    }
    // v from 0 to len; u = u0 - s v with s = du / len; integral of tau dv = (H(u1) - H(u0)) / s
    double s = du / len;
    double iTau = (h(u1) - h(u0)) / s;
    // integral of v tau dv = (1 / s^2) [u0 H(u) - J(u)] from u0 to u1
    double iVTau = ((u0 * h(u1) - j(u1)) - (u0 * h(u0) - j(u0))) / (s * s);
    for (int c = 0; c < 3; c++) {
      double slope = (q1[c] - q0[c]) / len;
      sum[c] += q0[c] * iTau + slope * iVTau;
    }
    sum[3] += iTau;
  }

  private static double h(double u) {
    return u * Math.log(u) - u;
  }

  private static double j(double u) {
    return u * u * Math.log(u) / 2 - u * u / 4;
  }

  /**
   * The high end of the table over a volume's values [lo, hi]: hi, or lo + 1 for a constant volume
   * (whose segments are all constant, so any span serves).
   */
  public static double tableHigh(double lo, double hi) {
    return hi > lo ? hi : lo + 1;
  }

  /**
   * Table nodes per axis for values [lo, hi]: enough that the narrowest piece of the transfer
   * function between points inside the range spans {@link #NODES_PER_PIECE} of them, as a power of
   * two from {@link #MIN_TABLE_SIZE} to {@link #MAX_TABLE_SIZE}; the kernels interpolate the table
   * bilinearly, and its error grows where opacity changes within a few nodes.
   */
  public static int tableSize(double[][] points, double lo, double hi) {
    hi = tableHigh(lo, hi);
    double range = hi - lo;
    double narrowest = range;
    for (int i = 0; i + 1 < points.length; i++) {
      double w = points[i + 1][0] - points[i][0];
      boolean inside = points[i + 1][0] > lo && points[i][0] < hi;
      boolean opaque = points[i][4] > 0 || points[i + 1][4] > 0;
      if (w > 0 && inside && opaque) {
        narrowest = Math.min(narrowest, w);
      }
    }
    int n = MIN_TABLE_SIZE;
    while (n < MAX_TABLE_SIZE && (n - 1) * narrowest / range < NODES_PER_PIECE) {
      n *= 2;
    }
    return n;
  }

  /**
   * A view of this transfer function whose {@link #segment} interpolates its table over values
   * [lo, hi] ({@link #tableSize} nodes) bilinearly, in double, exactly as the kernels address and
   * weight it (value to node in float, as they compute it): the reference for their arithmetic.
   * A ramp's parts beyond [lo, hi] (cubic samples overshoot the volume's range) take the transfer
   * function's values at the ends, the table's corners.
   */
  public PreIntegration tabled(double lo, double hi) {
    PreIntegration p = new PreIntegration(tf);
    double h = tableHigh(lo, hi);
    p.lookupSize = tableSize(tf, lo, hi);
    p.lookup = table(lo, h, p.lookupSize);
    p.lookupLo = lo;
    p.lookupScale = (p.lookupSize - 1) / (h - lo);
    return p;
  }

  private void interpolate(double a, double b, double[] out) {
    int n = lookupSize;
    float lo = (float) lookupLo;
    float scale = (float) lookupScale;
    float va = ((float) a - lo) * scale;
    float vb = ((float) b - lo) * scale;
    float ua = Math.min(Math.max(va, 0f), n - 1);
    float ub = Math.min(Math.max(vb, 0f), n - 1);
    int ia = Math.min((int) ua, n - 2);
    int ib = Math.min((int) ub, n - 2);
    double fa = ua - ia;
    double fb = ub - ib;
    for (int c = 0; c < 4; c++) {
      double t00 = lookup[4 * (ia + n * ib) + c];
      double t10 = lookup[4 * (ia + 1 + n * ib) + c];
      double t01 = lookup[4 * (ia + n * (ib + 1)) + c];
      double t11 = lookup[4 * (ia + 1 + n * (ib + 1)) + c];
      out[c] = (t00 + (t10 - t00) * fa) * (1 - fb) + (t01 + (t11 - t01) * fa) * fb;
    }
    // a ramp beyond the table's ends (cubic samples overshoot the volume's range) meets the transfer
    // function's values at the ends there: the means over those parts are the table's corners
    float u0 = Math.min(va, vb);
    float u1 = Math.max(va, vb);
    float below = Math.min(u1, 0f) - Math.min(u0, 0f);
    float above = Math.max(u1, n - 1) - Math.max(u0, n - 1);
    if (below + above > 0) {
      double d = (double) u1 - u0;
      for (int c = 0; c < 4; c++) {
        double first = lookup[c];
        double last = lookup[4 * (n - 1 + n * (n - 1)) + c];
        out[c] = (out[c] * (d - below - above) + below * first + above * last) / d;
      }
    }
  }

  /**
   * The kernels' table over values [lo, hi] (the volume's range; the parts of a ramp beyond it, where
   * cubic samples overshoot, take the end values: {@link #tabled}),
   * {@code n} nodes per axis: float4 entries (kBar r, g, b, tauBar) for front node i and back node j
   * at {@code 4 * (i + n * j)}. Entries come from prefix integrals at the nodes (their differences
   * over neighbouring nodes keep double accuracy), the diagonal from the values at the node.
   */
  public float[] table(double lo, double hi, int n) {
    if (n < 2) {
      throw new IllegalArgumentException("a pre-integration table needs at least 2 nodes per axis, got " + n);
    }
    hi = tableHigh(lo, hi);
    double[] node = new double[n];
    double[][] prefix = new double[n][4];
    double[] acc = new double[4];
    for (int i = 0; i < n; i++) {
      node[i] = i == n - 1 ? hi : lo + (hi - lo) * i / (n - 1);
      if (i > 0) {
        integrate(node[i - 1], node[i], acc);
      }
      prefix[i] = acc.clone();
    }
    float[] t = new float[4 * n * n];
    double[] point = new double[4];
    for (int j = 0; j < n; j++) {
      for (int i = 0; i < n; i++) {
        int k = 4 * (i + n * j);
        if (i == j) {
          segment(node[i], node[i], point);
          for (int c = 0; c < 4; c++) {
            t[k + c] = (float) point[c];
          }
          continue;
        }
        double len = node[j] - node[i];
        for (int c = 0; c < 4; c++) {
          t[k + c] = (float) ((prefix[j][c] - prefix[i][c]) / len);
        }
      }
    }
    return t;
  }
}
