package org.volmr.tradeoff;

/**
 * Error of a test image against a reference image of the same size, both row-major with
 * {@code ch} interleaved channels, in the images' own units; {@code peak} is the largest value
 * range a pixel can span (the volume's value range for scalar projections, 1 for DVR colour).
 *
 * <ul>
 *   <li>RMSE: the root mean square of the differences over all pixels and channels.
 *   <li>PSNR: {@code 20 log10(peak / RMSE)} decibels (infinite for identical images).
 *   <li>Max absolute error: the largest difference over all pixels and channels.
 *   <li>SSIM (Wang, Bovik, Sheikh and Simoncelli 2004): local means, variances and covariance under
 *       an 11x11 Gaussian window of sigma 1.5 (normalised to sum 1), {@code C1 = (0.01 L)^2},
 *       {@code C2 = (0.03 L)^2} with {@code L = peak}, evaluated wherever the window lies wholly
 *       inside the image and averaged; on values, not 8-bit quantised pixels; for several channels
 *       the mean of the per-channel SSIMs. An image smaller than 11 pixels along an axis uses
 *       the largest odd window that fits, with the same sigma.
 * </ul>
 */
public final class ImageMetrics {
  public static final int SSIM_WINDOW = 11;
  public static final double SSIM_SIGMA = 1.5;
  public static final double SSIM_K1 = 0.01;
  public static final double SSIM_K2 = 0.03;

  /** The four numbers for one image pair. */
  public static final class Result {
    public final double rmse;
    public final double psnr;
    public final double maxAbs;
    public final double ssim;

    Result(double rmse, double psnr, double maxAbs, double ssim) {
      this.rmse = rmse;
      this.psnr = psnr;
      this.maxAbs = maxAbs;
      this.ssim = ssim;
    }
  }

  private ImageMetrics() {}

  /** All four metrics. */
  public static Result compare(float[] test, float[] ref, int w, int h, int ch, double peak) {
    double rmse = rmse(test, ref, w, h, ch);
    return new Result(rmse, psnr(rmse, peak), maxAbs(test, ref, w, h, ch), ssim(test, ref, w, h, ch, peak));
  }

  public static double rmse(float[] test, float[] ref, int w, int h, int ch) {
    int n = check(test, ref, w, h, ch);
    double s = 0;
    for (int i = 0; i < n; i++) {
      double d = (double) test[i] - ref[i];
      s += d * d;
    }
    return Math.sqrt(s / n);
  }

  public static double maxAbs(float[] test, float[] ref, int w, int h, int ch) {
    int n = check(test, ref, w, h, ch);
    double m = 0;
    for (int i = 0; i < n; i++) {
      m = Math.max(m, Math.abs((double) test[i] - ref[i]));
    }
    return m;
  }

  /** {@code 20 log10(peak / rmse)}; infinite when rmse is 0. */
  public static double psnr(double rmse, double peak) {
    if (!(peak > 0)) {
      throw new IllegalArgumentException("peak must be positive, got " + peak);
    }
    return rmse == 0 ? Double.POSITIVE_INFINITY : 20 * Math.log10(peak / rmse);
  }

  /** Mean SSIM over the window positions inside the image, averaged over the channels. */
  public static double ssim(float[] test, float[] ref, int w, int h, int ch, double peak) {
    check(test, ref, w, h, ch);
    if (!(peak > 0)) {
      throw new IllegalArgumentException("peak must be positive, got " + peak);
    }
    int win = Math.min(SSIM_WINDOW, Math.min(oddAtMost(w), oddAtMost(h)));
    double[] g = gaussian(win, SSIM_SIGMA);
    double c1 = (SSIM_K1 * peak) * (SSIM_K1 * peak);
    double c2 = (SSIM_K2 * peak) * (SSIM_K2 * peak);
    int ow = w - win + 1;
    int oh = h - win + 1;
    double total = 0;
    double[] x = new double[w * h];
    double[] y = new double[w * h];
    for (int c = 0; c < ch; c++) {
      for (int i = 0; i < w * h; i++) {
        x[i] = test[i * ch + c];
        y[i] = ref[i * ch + c];
      }
      double[] mx = blur(x, w, h, g);
      double[] my = blur(y, w, h, g);
      double[] xx = new double[w * h];
      double[] yy = new double[w * h];
      double[] xy = new double[w * h];
      for (int i = 0; i < w * h; i++) {
        xx[i] = x[i] * x[i];
        yy[i] = y[i] * y[i];
        xy[i] = x[i] * y[i];
      }
      double[] sxx = blur(xx, w, h, g);
      double[] syy = blur(yy, w, h, g);
      double[] sxy = blur(xy, w, h, g);
      double sum = 0;
      for (int i = 0; i < ow * oh; i++) {
        double ux = mx[i];
        double uy = my[i];
        double vx = Math.max(0, sxx[i] - ux * ux);
        double vy = Math.max(0, syy[i] - uy * uy);
        double cxy = sxy[i] - ux * uy;
        sum += (2 * ux * uy + c1) * (2 * cxy + c2) / ((ux * ux + uy * uy + c1) * (vx + vy + c2));
      }
      total += sum / (ow * oh);
    }
    return total / ch;
  }

  private static int oddAtMost(int n) {
    return n % 2 == 1 ? n : n - 1;
  }

  private static double[] gaussian(int n, double sigma) {
    double[] g = new double[n];
    double s = 0;
    int r = n / 2;
    for (int i = 0; i < n; i++) {
      g[i] = Math.exp(-((i - r) * (i - r)) / (2 * sigma * sigma));
      s += g[i];
    }
    for (int i = 0; i < n; i++) {
      g[i] /= s;
    }
    return g;
  }

  /** Separable 'valid' filtering: an (w - n + 1) x (h - n + 1) result, row-major with row length w - n + 1. */
  private static double[] blur(double[] img, int w, int h, double[] g) {
    int n = g.length;
    int ow = w - n + 1;
    int oh = h - n + 1;
    double[] rows = new double[ow * h];
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < ow; x++) {
        double s = 0;
        for (int k = 0; k < n; k++) {
          s += g[k] * img[y * w + x + k];
        }
        rows[y * ow + x] = s;
      }
    }
    double[] out = new double[ow * oh];
    for (int y = 0; y < oh; y++) {
      for (int x = 0; x < ow; x++) {
        double s = 0;
        for (int k = 0; k < n; k++) {
          s += g[k] * rows[(y + k) * ow + x];
        }
        out[y * ow + x] = s;
      }
    }
    return out;
  }

  private static int check(float[] test, float[] ref, int w, int h, int ch) {
    if (w < 1 || h < 1 || ch < 1) {
      throw new IllegalArgumentException("image shape must be positive, got " + w + "x" + h + "x" + ch);
    }
    int n = w * h * ch;
    if (test.length != n || ref.length != n) {
      throw new IllegalArgumentException("images must hold " + w + "x" + h + "x" + ch + " = " + n + " values, got "
          + test.length + " and " + ref.length);
    }
    return n;
  }
}
