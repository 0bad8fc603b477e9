package org.volmr.render;

/**
 * Image resampling for the 2D scale S: the job renders at 1/S resolution, the writer scales up.
 * The whole-image form and the row form ({@link #sourceRows}, {@link #bilinearRow}) do the same
 * arithmetic, so an image scaled up row by row has the same bits as one scaled up whole.
 */
public final class Resample {
  private Resample() {}

  /**
   * Bilinear resampling of a row-major image with {@code ch} interleaved channels from
   * {@code sw x sh} to {@code dw x dh}; pixel centres map onto each other
   * ({@code src = (dst + 0.5) * sw / dw - 0.5}), clamped at the edges.
   */
  public static float[] bilinear(float[] src, int sw, int sh, int ch, int dw, int dh) {
    if (sw == dw && sh == dh) {
      return src;
    }
    float[] out = new float[dw * dh * ch];
    float[] rowA = new float[sw * ch];
    float[] rowB = new float[sw * ch];
    float[] row = new float[dw * ch];
    RowWeights wts = new RowWeights();
    for (int y = 0; y < dh; y++) {
      sourceRows(y, sh, dh, wts);
      System.arraycopy(src, wts.y0 * sw * ch, rowA, 0, sw * ch);
      System.arraycopy(src, wts.y1 * sw * ch, rowB, 0, sw * ch);
      bilinearRow(rowA, rowB, wts.fy, sw, ch, dw, row);
      System.arraycopy(row, 0, out, y * dw * ch, dw * ch);
    }
    return out;
  }

  /** The two source rows an output row is interpolated between, and the weight of the second. */
  public static final class RowWeights {
    public int y0;
    public int y1;
    public double fy;
  }

  /** The source rows and weight of output row {@code y} of {@code dh} rows scaled from {@code sh}. */
  public static void sourceRows(int y, int sh, int dh, RowWeights into) {
    double sy = Math.max(0, Math.min(sh - 1, (y + 0.5) * sh / dh - 0.5));
    into.y0 = (int) Math.floor(sy);
    into.y1 = Math.min(into.y0 + 1, sh - 1);
    into.fy = sy - into.y0;
  }

  /**
   * One output row of {@code dw} pixels from source rows {@code a} (row y0) and {@code b} (row y1)
   * of {@code sw} pixels, {@code fy} the weight of {@code b} (see {@link #sourceRows}).
   */
  public static void bilinearRow(float[] a, float[] b, double fy, int sw, int ch, int dw, float[] out) {
    for (int x = 0; x < dw; x++) {
      double sx = Math.max(0, Math.min(sw - 1, (x + 0.5) * sw / dw - 0.5));
      int x0 = (int) Math.floor(sx);
      int x1 = Math.min(x0 + 1, sw - 1);
      double fx = sx - x0;
      for (int c = 0; c < ch; c++) {
        double ra = a[x0 * ch + c] + (a[x1 * ch + c] - a[x0 * ch + c]) * fx;
        double rb = b[x0 * ch + c] + (b[x1 * ch + c] - b[x0 * ch + c]) * fx;
        out[x * ch + c] = (float) (ra + (rb - ra) * fy);
      }
    }
  }
}
