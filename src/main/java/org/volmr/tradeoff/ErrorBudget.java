package org.volmr.tradeoff;

import java.io.IOException;
import java.util.ArrayList;
import java.util.Comparator;
import java.util.List;
import java.util.Locale;
import java.util.TreeSet;
import java.util.concurrent.ExecutionException;
import java.util.concurrent.ExecutorService;
import java.util.concurrent.Executors;
import java.util.concurrent.Future;
import org.volmr.local.LocalRenderer;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;

/**
 * {@code render --error-budget E}: picks the cheapest sampling settings whose error at the output
 * size stays within E on every frame. The error is the RMSE of the finished image against the
 * reference, divided by the image's peak ({@link Tradeoff#peak}: the value range for scalar
 * projections, 1 for DVR colour and isosurface shading, for ray sums the surrogate's range, below).
 *
 * <p>How it is kept: on each calibration frame ({@link #calibrationFrames}) the kernels render the
 * reference's scene ({@link #referenceScene}) over the whole image at the output size: the
 * surrogate. The double-precision reference itself is rendered on a stratified sample of tiles
 * ({@link TileSample}, about one pixel in eight, the frame's own camera and resolution), which
 * bounds the surrogate's relative RMSE against it (an upper confidence bound, the only estimated
 * term). Each candidate renders the whole frame at the output size as the job will; by the
 * triangle inequality its relative RMSE against the reference is at most its relative RMSE against
 * the surrogate (exact: every pixel) plus the surrogate's bound. The first candidate whose bound
 * is at most E on every calibration frame wins; the bound is what {@code render} reports as the
 * predicted error.
 *
 * <p>Candidates: step {2, 1, 0.5, 0.25} x interpolation {nearest, trilinear, cubic when the
 * bricks have the ghosts} x 2D scale {2, 1} x, for DVR, early termination {0.95, 0.99, 0.999,
 * 1}; the scene's algorithm, sampler, shading, jitter and DVR classification are kept (cubic takes
 * the buffer sampler; a pre-integrated scene takes only the steps pre-integration allows). They
 * are tried from the cheapest to the dearest by their estimated cost, {@code rays x samples per
 * ray x voxels read per sample} (rays = pixels / S^2, samples per ray proportional to 1 / step,
 * voxel reads 1 nearest, 8 trilinear, 64 cubic; ties: the lower ERT threshold first). The
 * reference ({@link #referenceScene}) is the double-precision renderer at step 0.25 / 4 = 0.0625
 * voxels, cubic when the bricks have the ghosts the kernels need for it (trilinear otherwise), no
 * early termination, no 2D scale, no jitter, post-classified, with the scene's shading.
 */
public final class ErrorBudget {
  public static final double[] STEPS = {2, 1, 0.5, 0.25};
  public static final double[] SCALES = {2, 1};
  public static final double[] ERTS = {0.95, 0.99, 0.999, 1};
  public static final double REFERENCE_STEP = 0.25 / 4;
  /** Frames spread evenly over an animation's path (first and last included) that calibrate it. */
  public static final int PATH_FRAMES = 5;

  private ErrorBudget() {}

  /** The outcome: the chosen settings applied to the scene, and what the calibration predicts for them. */
  public static final class Choice {
    public final Tradeoff.Setting setting;
    public final Scene scene;
    /** The largest upper bound on the relative RMSE at the output size over the calibration frames. */
    public final double predicted;
    /** On the frame that gives {@link #predicted}: the relative RMSE against the surrogate, over the whole image. */
    public final double againstSurrogate;
    /** The largest bound on the surrogate's own relative RMSE against the reference over the frames. */
    public final double residual;
    public final int width;
    public final int height;
    public final int[] frames;
    public final int tilesDrawn;
    public final int tiles;
    public final int tried;
    /** Seconds spent on the surrogate and the reference's tiles, and on the candidates' renders. */
    public final double calibrationSeconds;
    public final double candidateSeconds;

    Choice(Tradeoff.Setting setting, Scene scene, double predicted, double againstSurrogate, double residual, int width,
        int height, int[] frames, int tilesDrawn, int tiles, int tried, double calibrationSeconds, double candidateSeconds) {
      this.setting = setting;
      this.scene = scene;
      this.predicted = predicted;
      this.againstSurrogate = againstSurrogate;
      this.residual = residual;
      this.width = width;
      this.height = height;
      this.frames = frames;
      this.tilesDrawn = tilesDrawn;
      this.tiles = tiles;
      this.tried = tried;
      this.calibrationSeconds = calibrationSeconds;
      this.candidateSeconds = candidateSeconds;
    }

    /** The line {@code render} prints. */
    public String describe(double budget) {
      return String.format(Locale.ROOT, "error budget %s: chose %s (predicted relative RMSE at the %dx%d output size at most "
          + "%.4g: %.4g against the reference's settings rendered whole, plus at most %.4g between those and the reference, "
          + "bounded from %d of %d %dx%d tiles, on %s; calibration %.1f s for the fine renders, %.1f s for %d candidates)",
          Tradeoff.num(budget), setting.describe(scene.projectionMode() == Projection.DVR), width, height, predicted,
          againstSurrogate, residual, tilesDrawn, tiles, TileSample.TILE, TileSample.TILE, framesText(frames), calibrationSeconds,
          candidateSeconds, tried);
    }
  }

  static String framesText(int[] frames) {
    if (frames.length == 1) {
      return "frame " + frames[0];
    }
    StringBuilder b = new StringBuilder("frames ");
    for (int i = 0; i < frames.length; i++) {
      b.append(i == 0 ? "" : ",").append(frames[i]);
    }
    return b.toString();
  }

  /**
   * The frames the budget is calibrated on: {@link #PATH_FRAMES} spread evenly from the first to
   * the last (an orbit's angles, a sweep's ends, where its swept value is extreme), and every
   * keyframe's frame (the path's corners); each frame once, in order.
   */
  public static int[] calibrationFrames(Scene s) {
    int n = s.frames;
    TreeSet<Integer> f = new TreeSet<>();
    for (int i = 0; i < PATH_FRAMES; i++) {
      f.add((int) Math.round(i * (n - 1) / (double) (PATH_FRAMES - 1)));
    }
    List<SceneSpec.Keyframe> keys = s.toSpec().keyframes;
    if (keys != null) {
      for (SceneSpec.Keyframe k : keys) {
        f.add(Math.max(0, Math.min(n - 1, k.frame)));
      }
    }
    return f.stream().mapToInt(Integer::intValue).toArray();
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

  /**
   * The reference the calibration renders, at the output size ({@link Tradeoff#referenceScene}),
   * trilinear where the bricks lack the ghosts the kernels need for it cubic ({@link
   * Scene#requiredGhost}: 3 for shaded DVR), as the surrogate is the kernels' render of it.
   */
  public static Scene referenceScene(Scene base, VolumeMeta meta) {
    Scene r = Tradeoff.referenceScene(base, meta, REFERENCE_STEP);
    if (r.requiredGhost() <= meta.ghost) {
      return r;
    }
    SceneSpec s = r.toSpec();
    s.interpolation = "trilinear";
    return s.build();
  }

  /**
   * One calibration frame: the kernels' render of the reference scene over the whole image (the
   * surrogate), the peak, and the upper bound on the surrogate's own relative RMSE against the
   * reference that the reference on the tile sample gives.
   */
  static final class Frame {
    final int frame;
    final int width;
    final int height;
    final int channels;
    final float[] surrogate;
    final double peak;
    final TileSample sample;
    final TileSample.Estimate residual;

    Frame(int frame, int width, int height, int channels, float[] surrogate, double peak, TileSample sample,
        TileSample.Estimate residual) {
      this.frame = frame;
      this.width = width;
      this.height = height;
      this.channels = channels;
      this.surrogate = surrogate;
      this.peak = peak;
      this.sample = sample;
      this.residual = residual;
    }

    /** The candidate image's relative RMSE against the surrogate, over the whole image. */
    double againstSurrogate(float[] img) {
      return ImageMetrics.rmse(img, surrogate, width, height, channels) / peak;
    }

    /**
     * The upper bound on the candidate image's relative RMSE against the reference at the output size:
     * by the triangle inequality, its RMSE against the surrogate (exact, every pixel) plus the
     * surrogate's bound against the reference.
     */
    double bound(float[] img) {
      return againstSurrogate(img) + residual.upperBound;
    }
  }

  /** The calibration of a scene: one {@link Frame} per calibration frame, and what it took. */
  public static final class Calibration {
    final List<Frame> frames;
    final int[] frameNumbers;
    public final double seconds;

    Calibration(List<Frame> frames, int[] frameNumbers, double seconds) {
      this.frames = frames;
      this.frameNumbers = frameNumbers;
      this.seconds = seconds;
    }

    /** The largest bound on the surrogate's relative RMSE against the reference over the frames. */
    public double residualBound() {
      double m = 0;
      for (Frame f : frames) {
        m = Math.max(m, f.residual.upperBound);
      }
      return m;
    }
  }

  /** The seed of frame {@code frame}'s tile sample. */
  static long seed(int frame) {
    return 0x5eedL * 31 + frame;
  }

  /**
   * Calibrates {@code base}: on each of its {@link #calibrationFrames}, the surrogate (the kernels
   * at the reference's settings, whole image, output size) and the reference on a {@link TileSample}
   * of it, seeded by the frame.
   */
  public static Calibration calibrate(LocalRenderer r, Volume volume, Scene base, int tileSize) throws IOException {
    VolumeMeta meta = r.meta();
    Scene refScene = referenceScene(base, meta);
    int[] out = base.outputSize(meta);
    int ch = base.projectionMode().finishedChannels();
    int[] frames = calibrationFrames(base);
    int threads = Runtime.getRuntime().availableProcessors();
    long t0 = System.nanoTime();
    List<Frame> cals = new ArrayList<>();
    for (int f : frames) {
      float[] surrogate = r.finishAtOutputSize(refScene, r.renderFrame(refScene, f, tileSize));
      double peak = Tradeoff.peak(base, meta, surrogate);
      TileSample ts = new TileSample(out[0], out[1], seed(f));
      float[] ref = referenceOn(volume, meta, refScene, f, ts.mask(), threads);
      cals.add(new Frame(f, out[0], out[1], ch, surrogate, peak, ts, ts.estimate(surrogate, ref, ch, peak)));
    }
    return new Calibration(cals, frames, (System.nanoTime() - t0) / 1e9);
  }

  /**
   * The reference of frame {@code frame} on the pixels {@code mask} names (the others mean nothing),
   * rendered on up to {@code threads} threads, each a band of rows.
   */
  static float[] referenceOn(Volume volume, VolumeMeta meta, Scene refScene, int frame, boolean[] mask, int threads)
      throws IOException {
    int[] size = refScene.imageSize(meta);
    int w = size[0];
    int h = size[1];
    int ch = refScene.projectionMode().finishedChannels();
    int bands = Math.max(1, Math.min(threads, h));
    if (bands == 1) {
      return new ReferenceRenderer(volume, meta, refScene).render(frame, mask);
    }
    ExecutorService pool = Executors.newFixedThreadPool(bands);
    try {
      List<Future<float[]>> parts = new ArrayList<>();
      for (int b = 0; b < bands; b++) {
        boolean[] m = new boolean[mask.length];
        // interleaved rows: each band gets a like share of the sampled tiles
        for (int y = b; y < h; y += bands) {
          System.arraycopy(mask, y * w, m, y * w, w);
        }
        parts.add(pool.submit(() -> new ReferenceRenderer(volume, meta, refScene).render(frame, m)));
      }
      float[] out = new float[w * h * ch];
      for (int b = 0; b < bands; b++) {
        float[] p = parts.get(b).get();
        for (int y = b; y < h; y += bands) {
          System.arraycopy(p, y * w * ch, out, y * w * ch, w * ch);
        }
      }
      return out;
    } catch (InterruptedException e) {
      Thread.currentThread().interrupt();
      throw new IOException("interrupted while rendering the error budget's reference", e);
    } catch (ExecutionException e) {
      if (e.getCause() instanceof RuntimeException) {
        throw (RuntimeException) e.getCause();
      }
      throw new IOException(e.getCause());
    } finally {
      pool.shutdownNow();
    }
  }

  /**
   * Chooses the cheapest candidate within {@code budget} on every calibration frame.
   *
   * @throws IllegalArgumentException when no candidate meets the budget, giving the best error achieved
   */
  public static Choice choose(LocalRenderer r, Volume volume, Scene base, double budget, int tileSize) throws IOException {
    if (!(budget > 0) || !Double.isFinite(budget)) {
      throw new IllegalArgumentException("--error-budget must be a positive number, got " + budget);
    }
    return choose(r, base, budget, tileSize, calibrate(r, volume, base, tileSize));
  }

  /** As {@link #choose(LocalRenderer, Volume, Scene, double, int)} with the scene's calibration done. */
  static Choice choose(LocalRenderer r, Scene base, double budget, int tileSize, Calibration cal) throws IOException {
    VolumeMeta meta = r.meta();
    int[] out = base.outputSize(meta);
    List<Frame> order = new ArrayList<>(cal.frames);
    long t1 = System.nanoTime();
    double best = Double.POSITIVE_INFINITY;
    Tradeoff.Setting bestSetting = null;
    int tried = 0;
    for (Tradeoff.Setting s : candidates(base, meta)) {
      Scene sc = s.apply(base);
      tried++;
      double worst = 0;
      double worstExact = 0;
      for (int i = 0; i < order.size(); i++) {
        Frame c = order.get(i);
        float[] img = r.finishAtOutputSize(sc, r.renderFrame(sc, c.frame, tileSize));
        double exact = c.againstSurrogate(img);
        double bound = exact + c.residual.upperBound;
        if (bound > worst) {
          worst = bound;
          worstExact = exact;
        }
        if (worst > budget) {
          // the frame that failed is tried first next time: it is likely to fail again
          order.add(0, order.remove(i));
          break;
        }
      }
      if (worst <= budget) {
        return new Choice(s, sc, worst, worstExact, cal.residualBound(), out[0], out[1], cal.frameNumbers,
            cal.frames.get(0).sample.tilesDrawn(), cal.frames.get(0).sample.tiles(), tried, cal.seconds,
            (System.nanoTime() - t1) / 1e9);
      }
      if (worst < best) {
        best = worst;
        bestSetting = s;
      }
    }
    throw new IllegalArgumentException(String.format(Locale.ROOT,
        "error budget %s cannot be met: the best achievable relative RMSE is %.4g (%s; the upper bound at the %dx%d output "
            + "size): give a larger --error-budget",
        Tradeoff.num(budget), best, bestSetting == null ? "no candidate" : bestSetting.describe(base.projectionMode() == Projection.DVR),
        out[0], out[1]));
  }
}
