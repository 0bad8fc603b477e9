package org.volmr.tradeoff;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.Locale;
import java.util.TreeSet;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.Arguments;
import org.junit.jupiter.params.provider.MethodSource;
import org.volmr.bench.Bench;
import org.volmr.local.LocalRenderer;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;
import org.volmr.volume.VolumeSources;

/**
 * {@code render --error-budget E} on a real brain MRI (mricron-data's ch2 template, 181x217x181,
 * 1 mm). Every frame of a DVR orbit and of an isosurface sweep is within the budget (64x64); so is
 * the choice for shaded, jittered and pre-integrated DVR, MinIP, average and ray sum (64x64, E =
 * 0.01 and 0.003) and isosurfaces (E = 0.05 and 0.03, the shading's error at grazing hits). MIP
 * and DVR (the bench's transfer function), two views, at E = 0.01, 0.003 and 0.001:
 * the chosen setting's relative RMSE against the reference rendered over the whole image at the
 * output size is at most E, and the chosen setting is at most one rung of the candidate ladder
 * (candidates of one estimated cost make one rung) dearer than the cheapest candidate whose
 * full-size error is within E; the predicted error is never below the measured one. Prints each
 * case's ladder with its full-size errors and the budget's bound (the surrogate's exact error plus
 * its residual), which is never below them; with {@link #COMPARE} also what three other ways of
 * predicting them say: frame 0 at a quarter of the output size (the budget's former calibration),
 * that grown by the error's growth from a quarter to half the size, and the stratified tile
 * sample's normal bound alone ({@link TileSample}).
 */
class ErrorBudgetBrainTest {
  static final Path CH2 = Path.of("/usr/share/mricron/templates/ch2.nii.gz");
  /** The output size; {@code -Dvolmr.test.budget-size=160} measures the size (about three times the time). */
  static final int SIZE = Integer.getInteger("volmr.test.budget-size", 96);
  /**
   * {@code -Dvolmr.test.budget-compare=true} also prints what the other ways of predicting the
   * full-size error say (docs/accuracy.md's comparison; the quarter- and half-size references and
   * two more renders of each candidate, about twice the time).
   */
  static final boolean COMPARE = Boolean.getBoolean("volmr.test.budget-compare");
  static final double[] BUDGETS = {0.01, 0.003, 0.001};

  @TempDir
  static Path tmp;

  static Configuration conf;
  static VolumeMeta meta;
  static Volume volume;
  static LocalRenderer renderer;

  @BeforeAll
  static void importTemplate() throws Exception {
    Assumptions.assumeTrue(Files.isReadable(CH2), CH2 + " not installed (Debian package mricron-data)");
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("ch2").toUri());
    try (VolumeSource src = VolumeSources.open(CH2, null, null, null)) {
      meta = new BrickImporter(conf).importVolume(src, new int[] {64, 64, 64}, BrickImporter.DEFAULT_GHOST, dir);
    }
    volume = VolumeStore.readVolume(conf, dir);
    renderer = new LocalRenderer(conf, dir);
  }

  static Stream<Arguments> cases() {
    return Stream.of(Arguments.of("mip", "30,20"), Arguments.of("mip", "120,-35"), Arguments.of("dvr", "30,20"),
        Arguments.of("dvr", "120,-35"));
  }

  static Scene scene(String projection, String view) {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.view = view;
    s.width = SIZE;
    s.height = SIZE;
    if ("dvr".equals(projection)) {
      s.transferFunction = Bench.benchTransferFunction(meta);
    }
    return s.build();
  }

  /** The reference's finished image of {@code base} at {@code w} x {@code h}. */
  static float[] reference(Scene base, int w, int h) {
    return Tradeoff.reference(volume, meta, ErrorBudget.referenceScene(resized(base, w, h), meta), 0);
  }

  static Scene resized(Scene base, int w, int h) {
    SceneSpec s = base.toSpec();
    s.width = w;
    s.height = h;
    return s.build();
  }

  static double error(Tradeoff.Setting s, Scene base, float[] ref, double peak) throws Exception {
    Scene sc = s.apply(base);
    int[] size = sc.outputSize(meta);
    float[] img = renderer.finishAtOutputSize(sc, renderer.renderFrame(sc, 0, 64));
    return ImageMetrics.rmse(img, ref, size[0], size[1], sc.projectionMode().finishedChannels()) / peak;
  }

  /** The first candidate whose predicted error is at most e, or -1. */
  static int pick(double[] predicted, double e) {
    for (int i = 0; i < predicted.length; i++) {
      if (predicted[i] <= e) {
        return i;
      }
    }
    return -1;
  }

  @ParameterizedTest(name = "{0} view {1}")
  @MethodSource("cases")
  void theBudgetHoldsAtTheOutputSizeAndCostsAtMostOneRungMore(String projection, String view) throws Exception {
    Scene base = scene(projection, view);
    int ch = base.projectionMode().finishedChannels();
    long t0 = System.nanoTime();
    float[] ref = reference(base, SIZE, SIZE);
    double refSeconds = (System.nanoTime() - t0) / 1e9;
    double peak = Tradeoff.peak(base, meta, ref);
    // the alternatives measured against each other: frame 0 at a quarter of the output size (as
    // before), and that corrected by the growth from a quarter to half of it, e(1/2)^2 / e(1/4)
    int q = Math.max(32, (SIZE + 3) / 4);
    int hf = SIZE / 2;
    Scene quarter = resized(base, q, q);
    Scene half = resized(base, hf, hf);
    float[] refQ = COMPARE ? reference(base, q, q) : null;
    float[] refH = COMPARE ? reference(base, hf, hf) : null;
    double peakQ = COMPARE ? Tradeoff.peak(quarter, meta, refQ) : 1;
    double peakH = COMPARE ? Tradeoff.peak(half, meta, refH) : 1;
    long t1 = System.nanoTime();
    ErrorBudget.Calibration cal = ErrorBudget.calibrate(renderer, volume, base, 64);
    double calSeconds = (System.nanoTime() - t1) / 1e9;
    ErrorBudget.Frame f0 = cal.frames.get(0);
    TileSample plain = new TileSample(SIZE, SIZE, ErrorBudget.seed(0));
    List<Tradeoff.Setting> ladder = ErrorBudget.candidates(base, meta);
    TreeSet<Double> costs = new TreeSet<>();
    int n = ladder.size();
    double[] full = new double[n];
    double[] atQuarter = new double[n];
    double[] grown = new double[n];
    double[] tiles = new double[n];
    double[] bound = new double[n];
    double[] seconds = new double[n];
    long renderNanos = 0;
    StringBuilder out = new StringBuilder(String.format(Locale.ROOT, "%s view %s %dx%d: reference %.1f s, calibration %.1f s "
        + "(surrogate's bound %.2g); ladder: cost, setting, relative RMSE at full size, at 1/4, grown from 1/4 and 1/2, "
        + "tile-sample bound (those three NaN unless compared), surrogate bound:%n", projection, view, SIZE, SIZE, refSeconds,
        calSeconds, f0.residual.upperBound));
    for (int i = 0; i < n; i++) {
      Tradeoff.Setting s = ladder.get(i);
      costs.add(ErrorBudget.cost(s));
      Scene sc = s.apply(base);
      long t = System.nanoTime();
      float[] img = renderer.finishAtOutputSize(sc, renderer.renderFrame(sc, 0, 64));
      seconds[i] = (System.nanoTime() - t) / 1e9;
      renderNanos += System.nanoTime() - t;
      full[i] = ImageMetrics.rmse(img, ref, SIZE, SIZE, ch) / peak;
      bound[i] = f0.bound(img);
      if (COMPARE) {
        tiles[i] = plain.estimate(img, ref, ch, peak).normalBound;
        atQuarter[i] = error(s, quarter, refQ, peakQ);
        double eh = error(s, half, refH, peakH);
        grown[i] = atQuarter[i] > 0 ? eh * eh / atQuarter[i] : eh;
      } else {
        tiles[i] = atQuarter[i] = grown[i] = Double.NaN;
      }
      out.append(String.format(Locale.ROOT, "  %2d %7.3f  %-66s %.5f %.5f %.5f %.5f %.5f%n", i, ErrorBudget.cost(s), // NaN: not compared
          s.describe("dvr".equals(projection)).replace(", algorithm=raycast, sampler=buffer", ""), full[i], atQuarter[i],
          grown[i], tiles[i], bound[i]));
    }
    out.append(String.format(Locale.ROOT, "  bound below the truth: %ssurrogate %d of %d; the ladder's renders %.1f s%n",
        COMPARE ? "1/4 " + below(atQuarter, full) + ", grown " + below(grown, full) + ", tile sample " + below(tiles, full) + ", " : "",
        below(bound, full), n, renderNanos / 1e9));
    assertEquals(0, below(bound, full), "the budget's bound is never below the full-size error\n" + out);
    List<Double> rungs = new ArrayList<>(costs);
    List<String> failures = new ArrayList<>();
    for (double e : BUDGETS) {
      int needed = pick(full, e);
      int neededRung = needed < 0 ? rungs.size() : rungs.indexOf(ErrorBudget.cost(ladder.get(needed)));
      out.append(String.format(Locale.ROOT, "  E=%s: cheapest within E at full size %s; picks (measured at full size): %s"
          + "surrogate %s%n", e, needed, COMPARE ? "1/4 " + shown(pick(atQuarter, e), full) + ", grown " + shown(pick(grown, e), full)
          + ", tile sample " + shown(pick(tiles, e), full) + ", " : "", shown(pick(bound, e), full)));
      ErrorBudget.Choice c;
      try {
        c = ErrorBudget.choose(renderer, base, e, 64, cal);
      } catch (IllegalArgumentException refused) {
        out.append("    refused: " + refused.getMessage() + "\n");
        if (neededRung < rungs.size() - 1) {
          failures.add("E=" + e + " refused, but candidate " + needed + " is within it at full size, rung " + neededRung
              + " of " + rungs.size());
        }
        continue;
      }
      int chosen = -1;
      for (int i = 0; i < n; i++) {
        if (ladder.get(i).key().equals(c.setting.key())) {
          chosen = i;
        }
      }
      assertTrue(chosen >= 0, "the choice is on the ladder: " + c.setting.describe(true));
      int rung = rungs.indexOf(ErrorBudget.cost(c.setting));
      out.append(String.format(Locale.ROOT, "    chose %d (rung %d; the cheapest within E rung %d): predicted %.5f, measured %.5f; "
          + "%d candidates rendered in %.1f s, the choice's own render %.2f s%n", chosen, rung, neededRung, c.predicted,
          full[chosen], c.tried, c.candidateSeconds, seconds[chosen]));
      if (!(full[chosen] <= e)) {
        failures.add("E=" + e + ": candidate " + chosen + " measured " + full[chosen] + " at full size");
      }
      if (!(c.predicted >= full[chosen])) {
        failures.add("E=" + e + ": candidate " + chosen + " predicted " + c.predicted + " below its measured " + full[chosen]);
      }
      if (rung > neededRung + 1) {
        failures.add("E=" + e + ": candidate " + chosen + " is rung " + rung + ", the cheapest within E rung " + neededRung);
      }
    }
    System.out.print(out);
    assertTrue(failures.isEmpty(), failures + "\n" + out);
  }

  /** The worst relative RMSE of the choice over every frame of {@code base}, against the reference of each frame, with its frame. */
  static double[] worstFrame(Scene base, ErrorBudget.Choice c, StringBuilder out) throws Exception {
    Scene refScene = ErrorBudget.referenceScene(base, meta);
    int[] size = base.outputSize(meta);
    int ch = base.projectionMode().finishedChannels();
    double worst = 0;
    int at = -1;
    for (int f = 0; f < base.frames; f++) {
      float[] ref = Tradeoff.reference(volume, meta, refScene, f);
      float[] img = renderer.finishAtOutputSize(c.scene, renderer.renderFrame(c.scene, f, 64));
      double e = ImageMetrics.rmse(img, ref, size[0], size[1], ch) / Tradeoff.peak(base, meta, ref);
      out.append(String.format(Locale.ROOT, " %d:%.5f", f, e));
      if (e > worst) {
        worst = e;
        at = f;
      }
    }
    return new double[] {worst, at};
  }

  static Stream<Arguments> paths() {
    SceneSpec orbit = scene("dvr", "30,20").toSpec();
    orbit.frames = 8;
    orbit.orbit = 360;
    SceneSpec sweep = scene("iso", "120,-35").toSpec();
    sweep.frames = 5;
    sweep.sweep = new SceneSpec.Sweep();
    sweep.sweep.parameter = "iso";
    double lo = meta.valueRange[0];
    double hi = meta.valueRange[1];
    sweep.sweep.from = new double[] {lo + 0.15 * (hi - lo)};
    sweep.sweep.to = new double[] {lo + 0.6 * (hi - lo)};
    // isosurface shading differs where a ray grazes the surface: below 0.03 is out of reach at ghost 2 (no cubic)
    return Stream.of(Arguments.of("DVR orbit of 8 frames", small(orbit), 0.003), Arguments.of("isosurface sweep of 5 frames",
        small(sweep), 0.05));
  }

  static Scene small(SceneSpec s) {
    s.width = 64;
    s.height = 64;
    return s.build();
  }

  /** Every frame of an orbit and of a sweep is within the budget, measured over the whole image of each. */
  @ParameterizedTest(name = "{0}")
  @MethodSource("paths")
  void everyFrameOfAPathIsWithinTheBudget(String name, Scene base, double e) throws Exception {
    ErrorBudget.Choice c = ErrorBudget.choose(renderer, volume, base, e, 64);
    StringBuilder out = new StringBuilder(name + ", E=" + e + ": " + c.describe(e) + "\n  full-size error per frame:");
    double[] w = worstFrame(base, c, out);
    System.out.println(out);
    assertTrue(w[0] <= e, "frame " + (int) w[1] + " measured " + w[0] + " over budget " + e + "\n" + out);
    assertTrue(c.predicted >= w[0], "the prediction " + c.predicted + " is below frame " + (int) w[1] + "'s " + w[0] + "\n" + out);
  }

  static Stream<Arguments> knobs() {
    List<Arguments> a = new ArrayList<>();
    double[] fine = {0.01, 0.003};
    SceneSpec shaded = scene("dvr", "30,20").toSpec();
    shaded.shade = true;
    a.add(Arguments.of("shaded DVR", small(shaded), fine));
    SceneSpec jittered = scene("dvr", "120,-35").toSpec();
    jittered.jitter = true;
    a.add(Arguments.of("jittered DVR", small(jittered), fine));
    SceneSpec pre = scene("dvr", "30,20").toSpec();
    pre.transferFunction.integration = org.volmr.scene.TransferFunction.PREINTEGRATED;
    a.add(Arguments.of("pre-integrated DVR", small(pre), fine));
    for (String p : List.of("minip", "average", "sum")) {
      a.add(Arguments.of(p, small(scene(p, "120,-35").toSpec()), fine));
    }
    a.add(Arguments.of("iso", small(scene("iso", "30,20").toSpec()), new double[] {0.05, 0.03}));
    return a.stream();
  }

  /** Shading, jitter, pre-integration and the other projections: the choice is within the budget at full size. */
  @ParameterizedTest(name = "{0}")
  @MethodSource("knobs")
  void theBudgetHoldsWithEachKnobAndProjection(String name, Scene base, double[] budgets) throws Exception {
    ErrorBudget.Calibration cal = ErrorBudget.calibrate(renderer, volume, base, 64);
    for (double e : budgets) {
      ErrorBudget.Choice c = ErrorBudget.choose(renderer, base, e, 64, cal);
      StringBuilder out = new StringBuilder(name + ", E=" + e + ": " + c.describe(e) + "\n  full-size error:");
      double[] w = worstFrame(base, c, out);
      System.out.println(out);
      assertTrue(w[0] <= e, name + " measured " + w[0] + " over budget " + e + "\n" + out);
      assertTrue(c.predicted >= w[0], "the prediction " + c.predicted + " is below the measured " + w[0] + "\n" + out);
    }
  }

  /** How many predictions are below the truth. */
  static int below(double[] predicted, double[] truth) {
    int k = 0;
    for (int i = 0; i < truth.length; i++) {
      k += predicted[i] < truth[i] ? 1 : 0;
    }
    return k;
  }

  static String shown(int i, double[] full) {
    return i < 0 ? "none" : String.format(Locale.ROOT, "%d (%.5f)", i, full[i]);
  }
}
