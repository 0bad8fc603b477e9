package org.volmr.tradeoff;

import java.io.IOException;
import java.util.ArrayList;
import java.util.Comparator;
import java.util.List;
import java.util.Locale;
import org.volmr.local.LocalRenderer;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;

/**
 * {@code render --error-budget E}: picks the cheapest sampling settings whose error stays within
 * E. The error is the RMSE of the finished image against the reference, divided by the image's
 * peak ({@link Tradeoff#peak}: the value range for scalar projections, 1 for DVR colour and
 * isosurface shading, the reference's range for ray sums), measured on frame 0 rendered at a
 * calibration size: the output size / 4 per axis, at least 32 (never above the output size).
 *
 * <p>Candidates: step {2, 1, 0.5, 0.25} x interpolation {nearest, trilinear, cubic when the
 * bricks have the ghosts} x 2D scale {2, 1} x, for DVR, early termination {0.95, 0.99, 0.999,
 * 1}; the scene's algorithm and sampler are kept (cubic takes the buffer sampler). They are tried
 * from the cheapest to the dearest by their estimated cost, {@code rays x samples per ray x
 * voxels read per sample} (rays = pixels / S^2, samples per ray proportional to 1 / step, voxel
 * reads 1 nearest, 8 trilinear, 64 cubic; ties: the lower ERT threshold first), and the first
 * whose measured error is at most E wins. The reference is the double-precision renderer at step
 * 0.25 / 4 = 0.0625 voxels, cubic when the bricks allow it (trilinear otherwise), no early
 * termination, no 2D scale.
 */
public final class ErrorBudget {
  public static final double[] STEPS = {2, 1, 0.5, 0.25};
  public static final double[] SCALES = {2, 1};
  public static final double[] ERTS = {0.95, 0.99, 0.999, 1};
  public static final double REFERENCE_STEP = 0.25 / 4;

  private ErrorBudget() {}

  /** The outcome: the chosen settings applied to the scene at full size, and their calibration error. */
  public static final class Choice {
    public final Tradeoff.Setting setting;
    public final Scene scene;
    public final double relativeRmse;
    public final int width;
    public final int height;
    public final int tried;

    Choice(Tradeoff.Setting setting, Scene scene, double relativeRmse, int width, int height, int tried) {
      this.setting = setting;
      this.scene = scene;
      this.relativeRmse = relativeRmse;
      this.width = width;
      this.height = height;
      this.tried = tried;
    }

    /** The line {@code render} prints. */
    public String describe(double budget) {
      return String.format(Locale.ROOT, "error budget %s: chose %s (measured relative RMSE %.4g on a %dx%d calibration render)",
          Tradeoff.num(budget), setting.describe(scene.projectionMode() == Projection.DVR), relativeRmse, width, height);
    }
  }

  /** Calibration image size for an output size: a quarter per axis, at least 32, at most the output size. */
  public static int[] calibrationSize(int w, int h) {
    return new int[] {Math.min(w, Math.max(32, (w + 3) / 4)), Math.min(h, Math.max(32, (h + 3) / 4))};
  }

  /** Estimated cost of a setting: rays x samples per ray x voxel reads per sample (up to a common factor). */
  public static double cost(Tradeoff.Setting s) {
    double reads = "nearest".equals(s.interpolation) ? 1 : "trilinear".equals(s.interpolation) ? 8 : 64;
    return reads / (s.scale * s.scale * s.step);
  }

  /** The candidates, cheapest first; those the scene cannot take (an isosurface above step 1) are left out. */
  public static List<Tradeoff.Setting> candidates(Scene base, VolumeMeta meta) {
    boolean dvr = base.projectionMode() == Projection.DVR;
    List<String> interps = new ArrayList<>(List.of("nearest", "trilinear"));
    if (Tradeoff.cubicAllowed(base, meta)) {
      interps.add("cubic");
    }
    double[] erts = dvr ? ERTS : new double[] {base.ertThreshold};
    List<Tradeoff.Setting> out = new ArrayList<>();
    for (double st : STEPS) {
      for (String in : interps) {
        for (double sc : SCALES) {
          for (double e : erts) {
            Tradeoff.Setting s = new Tradeoff.Setting("candidate", st, in, e, sc, base.algorithm,
                "cubic".equals(in) ? "buffer" : base.sampler);
            try {
              s.apply(base).requireServable(meta);
            } catch (IllegalArgumentException ex) {
              continue;
            }
            out.add(s);
          }
        }
      }
    }
    out.sort(Comparator.comparingDouble(ErrorBudget::cost).thenComparingDouble(s -> s.ert));
    return out;
  }

  /** The scene at the calibration size. */
  public static Scene calibrationScene(Scene base, VolumeMeta meta) {
    SceneSpec c = base.toSpec();
    int[] out = base.outputSize(meta);
    int[] cs = calibrationSize(out[0], out[1]);
    c.width = cs[0];
    c.height = cs[1];
    return c.build();
  }

  /**
   * Chooses the cheapest candidate within {@code budget}.
   *
   * @throws IllegalArgumentException when no candidate meets the budget, giving the best error achieved
   */
  public static Choice choose(LocalRenderer r, Volume volume, Scene base, double budget, int tileSize) throws IOException {
    if (!(budget > 0) || !Double.isFinite(budget)) {
      throw new IllegalArgumentException("--error-budget must be a positive number, got " + budget);
    }
    VolumeMeta meta = r.meta();
    Scene cal = calibrationScene(base, meta);
    Scene refScene = Tradeoff.referenceScene(cal, meta, REFERENCE_STEP);
    float[] ref = Tradeoff.reference(volume, meta, refScene, 0);
    double peak = Tradeoff.peak(cal, meta, ref);
    int ch = cal.projectionMode().finishedChannels();
    double best = Double.POSITIVE_INFINITY;
    Tradeoff.Setting bestSetting = null;
    int tried = 0;
    for (Tradeoff.Setting s : candidates(base, meta)) {
      Scene sc = s.apply(cal);
      float[] img = r.finishAtOutputSize(sc, r.renderFrame(sc, 0, tileSize));
      double rel = ImageMetrics.rmse(img, ref, cal.width, cal.height, ch) / peak;
      tried++;
      if (rel <= budget) {
        return new Choice(s, s.apply(base), rel, cal.width, cal.height, tried);
      }
      if (rel < best) {
        best = rel;
        bestSetting = s;
      }
    }
    throw new IllegalArgumentException(String.format(Locale.ROOT,
        "error budget %s cannot be met: the best achievable relative RMSE is %.4g (%s, on a %dx%d calibration render)",
        Tradeoff.num(budget), best, bestSetting == null ? "no candidate" : bestSetting.describe(cal.projectionMode() == Projection.DVR),
        cal.width, cal.height));
  }
}
