package org.volmr.render;

import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.volume.VolumeMeta;

/**
 * How fragments of one pixel combine, and how a raw composited image becomes the final one.
 * Raw pixels: MIP holds the maximum ({@code -Infinity} where no sample was taken), MinIP the
 * minimum ({@code +Infinity} where none), AVERAGE the (sum, count) of samples, SUM the integral of
 * value along the ray (0 where none); DVR holds premultiplied RGBA, front to back.
 */
public final class Compositing {
  private Compositing() {}

  /**
   * The power of two average and sum multiply samples by before adding them, so the float sums of
   * a frame stay finite: 1 unless |value| x (samples or length along the longest ray) could come
   * within a factor 16 of FLT_MAX (volumes with values near 1e38), and above 1 for volumes whose
   * values all lie below 2^-100, which it lifts to [1, 2) (at most 2^126): a subnormal sample times a
   * short segment's weight would otherwise round to float's absolute 2^-149, which an average's
   * division by a small total weight magnifies. Exact: only the exponent changes.
   */
  public static double sumScale(Scene scene, VolumeMeta meta) {
    double maxAbs = Math.max(Math.abs(meta.valueRange[0]), Math.abs(meta.valueRange[1]));
    if (maxAbs > 0 && maxAbs < 0x1p-100) {
      return Math.scalb(1.0, Math.min(126, -Math.getExponent(maxAbs)));
    }
    double diag = 0;
    for (int a = 0; a < 3; a++) {
      diag += Math.pow(meta.dims[a] * meta.spacing[a], 2);
    }
    diag = Math.sqrt(diag);
    double dt = scene.worldStep(meta);
    // average adds up to diag / dt + 2 samples; sum adds value x length, length at most diag plus the
    // longest perspective plane-cut step (dt / cos of a 90-degree diagonal half field is below 64 dt)
    double bound = maxAbs * Math.max(diag / dt + 2, diag + 64 * dt);
    double limit = Float.MAX_VALUE / 16.0;
    if (!(bound > limit)) {
      return 1;
    }
    return Math.scalb(1.0, -Math.getExponent(bound / limit) - 1);
  }

  /** Value of a channel for a pixel no sample reached. */
  public static float empty(Projection p) {
    switch (p) {
      case MIP:
        return Float.NEGATIVE_INFINITY;
      case MINIP:
      case ISO:
        return Float.POSITIVE_INFINITY;
      default:
        return 0f;
    }
  }

  /** Fills {@code n} pixels with the empty value. */
  public static void clear(Projection p, float[] acc, int n) {
    if (p == Projection.ISO) {
      for (int i = 0; i < n; i++) {
        acc[2 * i] = Float.POSITIVE_INFINITY;
        acc[2 * i + 1] = 0f;
      }
      return;
    }
    java.util.Arrays.fill(acc, 0, n * p.channels(), empty(p));
  }

  /**
   * The finished image at the scene's output size from a raw one rendered at {@code rw x rh}: a
   * frame rendered below the output size (2D scale S) is scaled up bilinearly.
   */
  public static float[] finishAtOutputSize(Scene scene, VolumeMeta meta, float[] raw, int rw, int rh) {
    Projection p = scene.projectionMode();
    int[] out = scene.outputSize(meta);
    return Resample.bilinear(finish(p, raw, rw * rh, scene, meta), rw, rh, p.finishedChannels(), out[0], out[1]);
  }

  /** Per pixel coverage for a transparent background: DVR's opacity, else 1 where a ray hit and 0 elsewhere. */
  public static float[] alpha(Projection p, float[] raw, int pixels) {
    float[] a = new float[pixels];
    for (int i = 0; i < pixels; i++) {
      a[i] = p == Projection.DVR ? raw[4 * i + 3] : isEmpty(p, raw, i) ? 0f : 1f;
    }
    return a;
  }

  /** Isosurface depth image: depth along the view direction from the eye, 0 where no ray hit. */
  public static float[] depth(float[] raw, int pixels) {
    float[] out = new float[pixels];
    for (int i = 0; i < pixels; i++) {
      float d = raw[2 * i];
      out[i] = Float.isFinite(d) ? d : 0f;
    }
    return out;
  }

  /** Whether pixel {@code i} of a raw buffer carries anything. */
  public static boolean isEmpty(Projection p, float[] raw, int i) {
    switch (p) {
      case MIP:
      case MINIP:
      case SUM:
        return raw[i] == empty(p);
      case AVERAGE:
      case SLICE:
        return raw[2 * i + 1] == 0;
      case ISO:
        return raw[2 * i] == Float.POSITIVE_INFINITY;
      default: {
        int o = 4 * i;
        return raw[o] == 0 && raw[o + 1] == 0 && raw[o + 2] == 0 && raw[o + 3] == 0;
      }
    }
  }

  /**
   * Composites pixel {@code fi} of {@code frag} behind pixel {@code ai} of {@code acc}
   * (the fragment lies further from the eye than everything already in acc for DVR).
   */
  public static void under(Projection p, float[] acc, int ai, float[] frag, int fi) {
    switch (p) {
      case MIP:
        if (frag[fi] > acc[ai]) {
          acc[ai] = frag[fi];
        }
        return;
      case MINIP:
        if (frag[fi] < acc[ai]) {
          acc[ai] = frag[fi];
        }
        return;
      case SUM:
        acc[ai] += frag[fi];
        return;
      case ISO:
        if (frag[2 * fi] < acc[2 * ai]) {
          acc[2 * ai] = frag[2 * fi];
          acc[2 * ai + 1] = frag[2 * fi + 1];
        }
        return;
      case AVERAGE:
      case SLICE:
        acc[2 * ai] += frag[2 * fi];
        acc[2 * ai + 1] += frag[2 * fi + 1];
        return;
      default:
        break;
    }
    int a = 4 * ai;
    int f = 4 * fi;
    float t = 1f - acc[a + 3];
    acc[a] += t * frag[f];
    acc[a + 1] += t * frag[f + 1];
    acc[a + 2] += t * frag[f + 2];
    acc[a + 3] += t * frag[f + 3];
  }

  /**
   * Final image from a raw one: MIP, MinIP and AVERAGE give one channel in value units (the
   * volume's minimum where no ray hit), SUM one channel in value x world length (0 where no ray
   * hit); DVR gives RGB composited over the scene background. Never NaN or Inf.
   */
  public static float[] finish(Projection p, float[] raw, int pixels, Scene scene, VolumeMeta meta) {
    if (p == Projection.ISO) {
      float[] out = new float[pixels];
      for (int i = 0; i < pixels; i++) {
        out[i] = Float.isFinite(raw[2 * i]) ? raw[2 * i + 1] : 0f;
      }
      return out;
    }
    if (p != Projection.DVR) {
      float bg = p == Projection.SUM ? 0f : (float) meta.valueRange[0];
      double unscale = (p == Projection.SUM || p.channels() == 2) ? 1 / sumScale(scene, meta) : 1;
      float[] out = new float[pixels];
      for (int i = 0; i < pixels; i++) {
        double v = p.channels() == 2 ? (raw[2 * i + 1] > 0 ? (raw[2 * i] / (double) raw[2 * i + 1]) * unscale : bg)
            : p == Projection.SUM ? raw[i] * unscale : raw[i];
        if (Double.isFinite(v)) {
          // a ray sum beyond float's range saturates rather than leave the image, and so does an
          // average of values near FLT_MAX that the rounding of its sum and weight pushes past it
          v = Math.max(-Float.MAX_VALUE, Math.min(Float.MAX_VALUE, v));
        }
        out[i] = Double.isFinite(v) ? (float) v : bg;
      }
      return out;
    }
    float[] out = new float[pixels * 3];
    double[] bg = scene.background();
    for (int i = 0; i < pixels; i++) {
      float t = 1f - raw[4 * i + 3];
      for (int c = 0; c < 3; c++) {
        float v = raw[4 * i + c] + t * (float) bg[c];
        out[3 * i + c] = Float.isFinite(v) ? v : 0f;
      }
    }
    return out;
  }

}
