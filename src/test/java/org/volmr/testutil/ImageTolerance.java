package org.volmr.testutil;

import java.awt.image.BufferedImage;
import java.awt.image.Raster;
import java.io.BufferedInputStream;
import java.io.ByteArrayInputStream;
import java.io.IOException;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import javax.imageio.ImageIO;
import org.volmr.image.PfmReader;

/**
 * How far an image (PFM, PFM depth image or PNG) or a trade-off row rendered on another OpenCL
 * build may lie from the reference, per projection; the bounds are those docs/accuracy.md states
 * for kernels against the double-precision reference (the accuracy table), since a build that
 * meets them meets them against each other too:
 *
 * <ul>
 *   <li>MIP, MinIP, slice and average: every value within 1e-5 of the reference image's value range;
 *   <li>ray sum: within 1e-5 of the image's largest |value|;
 *   <li>DVR: within 1e-5 per channel (opacity and premultiplied colour lie in [0, 1]); with early
 *       termination at T within 1 - T + 1e-5;
 *   <li>isosurface: shade within 1e-4 of its range and depth ({@code -depth.pfm}) within 1e-4 of a
 *       step, but for float ties (a ray that hits on one build and misses on the other): at most
 *       0.2 % of the pixels;
 *   <li>{@code --sampler image} (hardware-style 8-bit filter weights): within 4e-3 of the range;
 *   <li>PNG: each sample within 1 code plus the bound above scaled to the file's codes;
 *   <li>non-finite values (a depth image's misses) equal.
 * </ul>
 *
 * <p>Width, height and channel count must be equal. {@link #compare} returns {@code null} when the
 * file is within its bound, else one line naming the worst sample.
 */
public final class ImageTolerance {
  private final String kind;
  private final double fraction;
  private final double tiesFraction;
  private final double step;

  private ImageTolerance(String kind, double fraction, double tiesFraction, double step) {
    this.kind = kind;
    this.fraction = fraction;
    this.tiesFraction = tiesFraction;
    this.step = step;
  }

  /** The bound for a render made with {@code flags} (the render command's options). */
  public static ImageTolerance forRender(List<String> flags) {
    String projection = option(flags, "--projection", "dvr");
    double step = Double.parseDouble(option(flags, "--step", "0.5"));
    if ("image".equals(option(flags, "--sampler", "buffer"))) {
      return new ImageTolerance("range", 4e-3, 0, step);
    }
    switch (projection) {
      case "sum":
        return new ImageTolerance("peak", 1e-5, 0, step);
      case "dvr":
        String ert = option(flags, "--ert", null);
        return new ImageTolerance("absolute", ert == null ? 1e-5 : 1 - Double.parseDouble(ert) + 1e-5, 0, step);
      case "iso":
        return new ImageTolerance("range", 1e-4, 0.002, step);
      default:
        return new ImageTolerance("range", 1e-5, 0, step);
    }
  }

  private static String option(List<String> flags, String name, String dflt) {
    int i = flags.indexOf(name);
    return i < 0 ? dflt : flags.get(i + 1);
  }

  /** Null when {@code got} lies within this bound of {@code want}, else why not ({@code name} is the file's). */
  public String compare(String name, byte[] want, byte[] got) throws IOException {
    if (name.endsWith(".png")) {
      return comparePng(want, got);
    }
    PfmReader w = PfmReader.read(new BufferedInputStream(new ByteArrayInputStream(want)), name);
    PfmReader g = PfmReader.read(new BufferedInputStream(new ByteArrayInputStream(got)), name);
    if (w.width != g.width || w.height != g.height || w.channels != g.channels) {
      return "size " + g.width + "x" + g.height + "x" + g.channels + ", the reference's " + w.width + "x" + w.height + "x"
          + w.channels;
    }
    double lo = Double.POSITIVE_INFINITY;
    double hi = Double.NEGATIVE_INFINITY;
    double peak = 0;
    for (float v : w.data) {
      if (Float.isFinite(v)) {
        lo = Math.min(lo, v);
        hi = Math.max(hi, v);
        peak = Math.max(peak, Math.abs(v));
      }
    }
    boolean depth = name.endsWith("-depth.pfm");
    double bound = depth ? 1e-4 * step
        : fraction * ("absolute".equals(kind) ? 1 : "peak".equals(kind) || !(hi > lo) ? peak : hi - lo);
    double[] d = new double[w.data.length];
    for (int i = 0; i < d.length; i++) {
      float a = w.data[i];
      float b = g.data[i];
      boolean finite = Float.isFinite(a) && Float.isFinite(b);
      d[i] = finite ? Math.abs((double) a - b) : Float.compare(a, b) == 0 ? 0 : Double.POSITIVE_INFINITY;
    }
    return verdict(d, w.width, w.channels, bound, depth ? "1e-4 of a step" : describe(), i -> w.data[i], i -> g.data[i]);
  }

  private String comparePng(byte[] want, byte[] got) throws IOException {
    BufferedImage w = ImageIO.read(new ByteArrayInputStream(want));
    BufferedImage g = ImageIO.read(new ByteArrayInputStream(got));
    Raster wr = w.getRaster();
    Raster gr = g.getRaster();
    if (w.getWidth() != g.getWidth() || w.getHeight() != g.getHeight() || wr.getNumBands() != gr.getNumBands()
        || wr.getSampleModel().getSampleSize(0) != gr.getSampleModel().getSampleSize(0)) {
      return "size or bands differ from the reference's";
    }
    int[] a = wr.getPixels(0, 0, w.getWidth(), w.getHeight(), (int[]) null);
    int[] b = gr.getPixels(0, 0, g.getWidth(), g.getHeight(), (int[]) null);
    double codes = (1 << wr.getSampleModel().getSampleSize(0)) - 1;
    double[] d = new double[a.length];
    for (int i = 0; i < d.length; i++) {
      d[i] = Math.abs(a[i] - b[i]);
    }
    return verdict(d, w.getWidth(), wr.getNumBands(), 1 + Math.floor(fraction * codes), "1 code + " + describe(), i -> a[i],
        i -> b[i]);
  }

  private String verdict(double[] d, int width, int channels, double bound, String rule, java.util.function.IntToDoubleFunction want,
      java.util.function.IntToDoubleFunction got) {
    int pixels = d.length / channels;
    int beyond = 0;
    int worst = -1;
    for (int p = 0; p < pixels; p++) {
      boolean out = false;
      for (int c = 0; c < channels; c++) {
        int i = p * channels + c;
        if (!(d[i] <= bound)) {
          out = true;
          if (worst < 0 || d[i] > d[worst]) {
            worst = i;
          }
        }
      }
      beyond += out ? 1 : 0;
    }
    if (beyond <= Math.floor(tiesFraction * pixels)) {
      return null;
    }
    int p = worst / channels;
    return String.format(Locale.ROOT, "%d of %d pixels beyond %.3g (%s); worst at x=%d y=%d channel %d: %s, the reference %s",
        beyond, pixels, bound, rule, p % width, p / width, worst % channels, got.applyAsDouble(worst),
        want.applyAsDouble(worst));
  }

  /** Null when the trade-off row {@code got} ("samples=N rmse=... psnr=... max_abs=... ssim=...") is within bound of {@code want}. */
  public static String compareTradeoff(String want, String got) {
    Map<String, Double> w = fields(want);
    Map<String, Double> g = fields(got);
    if (!w.keySet().equals(g.keySet())) {
      return "columns " + g.keySet() + ", the reference's " + w.keySet();
    }
    // the errors are of DVR images against the reference renderer: another build moves each by at
    // most its DVR bound, 1e-5; PSNR = -20 log10(rmse) by the derivative of that
    double rmse = w.get("rmse");
    Map<String, Double> bounds = Map.of("samples", 0.0, "rmse", 1e-5, "max_abs", 1e-5, "ssim", 1e-4, "psnr",
        20 / Math.log(10) * 1e-5 / Math.max(rmse - 1e-5, 1e-12));
    for (Map.Entry<String, Double> e : w.entrySet()) {
      double bound = bounds.getOrDefault(e.getKey(), 0.0);
      if (!(Math.abs(e.getValue() - g.get(e.getKey())) <= bound)) {
        return e.getKey() + " " + g.get(e.getKey()) + ", the reference " + e.getValue() + " (bound " + bound + ")";
      }
    }
    return null;
  }

  private static Map<String, Double> fields(String row) {
    Map<String, Double> m = new LinkedHashMap<>();
    for (String f : row.trim().split(" +")) {
      int eq = f.indexOf('=');
      m.put(f.substring(0, eq), Double.parseDouble(f.substring(eq + 1)));
    }
    return m;
  }

  public String describe() {
    String of = "absolute".equals(kind) ? "" : "peak".equals(kind) ? " of the largest |value|" : " of the value range";
    return String.format(Locale.ROOT, "%.3g%s%s", fraction, of,
        tiesFraction > 0 ? String.format(Locale.ROOT, ", %.2g %% of pixels may differ (float ties)", 100 * tiesFraction) : "");
  }
}
