package org.volmr.render;

/** Image resampling for the 2D scale S: the job renders at 1/S resolution, the writer scales up. */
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
    for (int y = 0; y < dh; y++) {
      double sy = Math.max(0, Math.min(sh - 1, (y + 0.5) * sh / dh - 0.5));
      int y0 = (int) Math.floor(sy);
      int y1 = Math.min(y0 + 1, sh - 1);
      double fy = sy - y0;
      for (int x = 0; x < dw; x++) {
        double sx = Math.max(0, Math.min(sw - 1, (x + 0.5) * sw / dw - 0.5));
        int x0 = (int) Math.floor(sx);
        int x1 = Math.min(x0 + 1, sw - 1);
        double fx = sx - x0;
        for (int c = 0; c < ch; c++) {
          double a = src[(y0 * sw + x0) * ch + c] + (src[(y0 * sw + x1) * ch + c] - src[(y0 * sw + x0) * ch + c]) * fx;
          double b = src[(y1 * sw + x0) * ch + c] + (src[(y1 * sw + x1) * ch + c] - src[(y1 * sw + x0) * ch + c]) * fx;
          out[(y * dw + x) * ch + c] = (float) (a + (b - a) * fy);
        }
      }
    }
    return out;
  }
}
