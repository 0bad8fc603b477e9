package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.SplittableRandom;
import org.junit.jupiter.api.Test;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;

/**
 * The pre-integration model ({@link PreIntegration}) and what it is for: its segment means match a
 * closed form and the post-classification opacity correction of a constant segment, the kernels'
 * table matches the quadrature, and, for a transfer function with a shell thinner than a step in
 * value, a pre-integrated render at a coarse step lies much closer to the converged image than a
 * post-classified one at the same step (the double-precision reference, no OpenCL).
 */
class PreIntegrationTest {
  @Test
  void aLinearRampOfOpacityIntegratesToItsClosedForm() {
    for (double a1 : new double[] {1e-6, 0.01, 0.3, 0.9, 0.999}) {
      // opacity a1 * v on [0, 1], constant colour: tau(v) = -ln(1 - a1 v), mean 1 + (1 - a1) ln(1 - a1) / a1
      PreIntegration p = new PreIntegration(new double[][] {{0, 0.2, 0.4, 0.6, 0}, {1, 0.2, 0.4, 0.6, a1}});
      double[] out = new double[4];
      p.segment(0, 1, out);
      double exact = 1 + (1 - a1) * Math.log1p(-a1) / a1;
      assertEquals(exact, out[3], 1e-12 * Math.max(1, exact) + 1e-15, "mean extinction, opacity up to " + a1);
      assertEquals(0.4 * exact, out[1], 1e-12 * Math.max(1, exact) + 1e-15, "colour times extinction");
      double[] back = new double[4];
      p.segment(1, 0, back);
      for (int c = 0; c < 4; c++) {
        assertEquals(out[c], back[c], 1e-15, "a ramp down means what the ramp up does");
      }
    }
  }

  @Test
  void aConstantSegmentIsPostClassificationsOpacityCorrection() {
    double[][] tf = {{0, 0, 0, 0, 0}, {0.5, 1, 0.5, 0.25, 0.4}, {1, 1, 1, 1, 1}};
    PreIntegration p = new PreIntegration(tf);
    double[] out = new double[4];
    double[] rgba = new double[4];
    for (double v : new double[] {0.1, 0.37, 0.5, 0.8}) {
      p.segment(v, v, out);
      TransferFunction.evaluate(tf, v, rgba);
      for (double len : new double[] {0.25, 1, 3}) {
        double alpha = -Math.expm1(-len * out[3]);
        assertEquals(1 - Math.pow(1 - rgba[3], len), alpha, 1e-12, "v " + v + " length " + len);
      }
      assertEquals(rgba[0], out[0] / out[3], 1e-12, "colour at v " + v);
      // a segment narrowing onto v tends to the point value
      double[] near = new double[4];
      p.segment(v, v + 1e-7, near);
      assertEquals(out[3], near[3], 1e-6, "continuity at v " + v);
    }
    // opacity 1 counts as MAX_OPACITY: a unit segment lets 2^-20 of the light through
    p.segment(1, 1, out);
    assertEquals(0x1p-20, Math.exp(-out[3]), 1e-12);
  }

  @Test
  void theKernelsTableHoldsTheQuadraturesMeans() {
    SplittableRandom r = new SplittableRandom(5);
    for (int trial = 0; trial < 6; trial++) {
      int n = 2 + r.nextInt(6);
      double[][] tf = new double[n][];
      double v = -3 + r.nextDouble();
      for (int i = 0; i < n; i++) {
        v += r.nextDouble() * 2;
        tf[i] = new double[] {v, r.nextDouble(), r.nextDouble(), r.nextDouble(), r.nextInt(4) == 0 ? 1 : r.nextDouble()};
      }
      PreIntegration p = new PreIntegration(tf);
      double lo = tf[0][0] - 1;
      double hi = tf[n - 1][0] + 1;
      int size = 33;
      float[] t = p.table(lo, hi, size);
      assertEquals(4 * size * size, t.length);
      double[] out = new double[4];
      for (int k = 0; k < 200; k++) {
        int i = r.nextInt(size);
        int j = r.nextInt(size);
        double a = i == size - 1 ? hi : lo + (hi - lo) * i / (size - 1);
        double b = j == size - 1 ? hi : lo + (hi - lo) * j / (size - 1);
        p.segment(a, b, out);
        for (int c = 0; c < 4; c++) {
          assertEquals(out[c], t[4 * (i + size * j) + c], 1e-6 * Math.max(1, Math.abs(out[c])),
              "trial " + trial + " entry (" + i + ", " + j + ") channel " + c);
        }
      }
    }
    assertThrows(IllegalArgumentException.class, () -> new PreIntegration(new double[][] {{0, 0, 0, 0, 1}}).table(0, 1, 1));
  }

  /**
   * Cubic samples overshoot the volume's range, where the table ends: a ramp from inside to beyond
   * either end (or wholly beyond) meets the transfer function's end values there, as the exact
   * integral does; clamping both ends to the table (the lookup before 2026-12-24) is 0.021 off.
   */
  @Test
  void rampsBeyondTheTablesEndsMeetTheEndValues() {
    double lo = -1;
    double hi = 1;
    double[][] tf = {{lo, 0, 0.2, 1, 0}, {hi, 1, 0.8, 0, 0.4}};
    PreIntegration exact = new PreIntegration(tf);
    PreIntegration tabled = exact.tabled(lo, hi);
    SplittableRandom r = new SplittableRandom(1);
    double[] e = new double[4];
    double[] t = new double[4];
    double worst = 0;
    int beyond = 0;
    for (int k = 0; k < 20000; k++) {
      double a = -1.5 + 3 * r.nextDouble();
      double b = a + (r.nextDouble() - 0.5) * (k % 2 == 0 ? 0.6 : 1e-4);
      beyond += Math.max(a, b) > hi || Math.min(a, b) < lo ? 1 : 0;
      exact.segment(a, b, e);
      tabled.segment(a, b, t);
      for (int c = 0; c < 4; c++) {
        worst = Math.max(worst, Math.abs(e[c] - t[c]));
      }
    }
    assertTrue(beyond > 5000, "ramps beyond the ends: " + beyond);
    // measured 2026-12-24: 2.3e-6 (the table's interpolation inside the range)
    assertTrue(worst <= 1e-5, "tabled segments differ from the exact integrals by " + worst);
  }

  /**
   * A radial field through a transfer function whose opacity is a spike 2% of the value range wide:
   * at a step of one voxel the values jump by more than the spike between samples, so post
   * classification misses it on some rays and hits it on others (rings); pre-integration integrates
   * across it. Errors against the converged image (post-classification at 1/32 voxel).
   */
  @Test
  void preIntegrationCatchesAShellThinnerThanAStep() {
    int e = 40;
    int[] dims = {e, e, e};
    float[] f = new float[e * e * e];
    for (int z = 0; z < e; z++) {
      for (int y = 0; y < e; y++) {
        for (int x = 0; x < e; x++) {
          double rad = Math.sqrt(Math.pow(x - 19.5, 2) + Math.pow(y - 19.5, 2) + Math.pow(z - 19.5, 2));
          f[x + e * (y + e * z)] = (float) (rad / 20.0 * 100);
        }
      }
    }
    VolumeMeta meta = new VolumeMeta();
    meta.dims = dims;
    meta.spacing = new double[] {1, 1, 1};
    meta.dtype = DType.FLOAT32.id();
    meta.valueRange = new double[] {0, 100 * Math.sqrt(3) * 19.5 / 20};
    Volume vol = new Volume(dims, meta.spacing, f);
    TransferFunction tf = new TransferFunction();
    tf.space = "value";
    tf.points.add(new TransferFunction.Point(0, 0, 0, 0, 0));
    tf.points.add(new TransferFunction.Point(49, 0, 0, 0, 0));
    tf.points.add(new TransferFunction.Point(50, 1, 0.5, 0.2, 0.6));
    tf.points.add(new TransferFunction.Point(51, 0, 0, 0, 0));
    float[] truth = render(vol, meta, tf, 1.0 / 32);
    double post = meanError(render(vol, meta, tf, 1), truth);
    TransferFunction pre = tf.copy();
    pre.integration = TransferFunction.PREINTEGRATED;
    double preErr = meanError(render(vol, meta, pre, 1), truth);
    double preHalf = meanError(render(vol, meta, pre, 0.5), truth);
    double postHalf = meanError(render(vol, meta, tf, 0.5), truth);
    assertTrue(post > 0.003, "post-classification at a step of 1 misses the shell: mean error " + post);
    // measured 2026-12-16: post 0.0094 and pre-integrated 0.00028 at a step of 1, 0.0021 and 0.00012 at 0.5
    assertTrue(preErr < post / 10, "pre-integrated " + preErr + " against post-classified " + post + " at a step of 1");
    assertTrue(preHalf < postHalf / 5, "pre-integrated " + preHalf + " against post-classified " + postHalf + " at 0.5");
    assertTrue(preErr < postHalf, "pre-integrated at a step of 1 (" + preErr + ") beats post-classified at 0.5 (" + postHalf + ")");
  }

  private static float[] render(Volume vol, VolumeMeta meta, TransferFunction tf, double step) {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.view = "31,17";
    s.width = 40;
    s.height = 40;
    s.step = step;
    s.ertThreshold = 1;
    s.transferFunction = tf;
    return new ReferenceRenderer(vol, meta, s.build()).renderRaw(0);
  }

  /** Mean absolute difference over the RGBA channels. */
  private static double meanError(float[] got, float[] truth) {
    double sum = 0;
    for (int i = 0; i < got.length; i++) {
      sum += Math.abs(got[i] - truth[i]);
    }
    return sum / got.length;
  }
}
