package org.volmr.render;

import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Which bricks a frame needs (invariant 5: bricks that cannot change the image are never read).
 * Conservative: a brick is dropped only when no sample it owns can change the frame's image —
 * off-screen; for DVR, every value it can produce maps to zero opacity; for isosurfaces, every value
 * lies below the iso value; for slices, the slice plane misses it. Sample values lie within the
 * brick's stored [min, max] for nearest and trilinear sampling; cubic sampling can overshoot, so the
 * range is widened by half its width (Catmull-Rom's weights sum to at most 1.25 in magnitude per axis).
 */
public final class BrickCulling {
  private BrickCulling() {}

  /** Whether brick {@code b} can change frame {@code frame}'s image. */
  public static boolean needed(Scene scene, VolumeMeta meta, BrickInfo b, FrameGeometry g, int frame) {
    double[] lo = FrameGeometry.ownedLo(b, meta.spacing);
    double[] hi = FrameGeometry.ownedHi(b, meta.spacing);
    int[] fp = BrickRays.footprint(g.camera(), lo, hi);
    if (fp[2] == 0 || fp[3] == 0) {
      return false;
    }
    double vmin = b.min;
    double vmax = b.max;
    int[] mask = scene.maskLabelSet();
    if (mask != null && b.labels != null && !org.volmr.scene.LabelTable.intersects(b.labels, mask)) {
      // no sample in the brick has a label of the mask: none counts
      return false;
    }
    int[] isoSet = scene.isoLabelSet();
    if (isoSet != null && b.labels != null) {
      // the brick's indicator: 1 where it holds a label of the set, 0 elsewhere
      vmax = org.volmr.scene.LabelTable.intersects(b.labels, isoSet) ? 1 : 0;
      vmin = 0;
    }
    if (scene.interpolationMode() == Interpolation.CUBIC) {
      double widen = 0.5 * (vmax - vmin);
      vmin -= widen;
      vmax += widen;
    }
    Projection p = scene.projectionMode();
    if (p == Projection.DVR) {
      float[] table = scene.packedLabels();
      if (table != null && b.labels != null && allHidden(table, b.labels)) {
        // every label the brick's samples can see is hidden: the brick is transparent
        return false;
      }
      return maxOpacity(scene.transferPoints(meta, frame), vmin, vmax) > 0;
    }
    if (p == Projection.ISO) {
      return vmax >= scene.isoValue(meta, frame);
    }
    if (p == Projection.SLICE) {
      double depth = g.t0();
      double dmin = Double.POSITIVE_INFINITY;
      double dmax = Double.NEGATIVE_INFINITY;
      double[] c = new double[3];
      for (int k = 0; k < 8; k++) {
        c[0] = (k & 1) == 0 ? lo[0] : hi[0];
        c[1] = (k & 2) == 0 ? lo[1] : hi[1];
        c[2] = (k & 4) == 0 ? lo[2] : hi[2];
        double d = g.camera().depth(c);
        dmin = Math.min(dmin, d);
        dmax = Math.max(dmax, d);
      }
      return depth >= dmin && depth <= dmax;
    }
    return true;
  }

  /** Whether label table {@code table} ({@link org.volmr.scene.LabelTable#packed}) hides each of {@code labels}. */
  static boolean allHidden(float[] table, int[] labels) {
    for (int l : labels) {
      if (4 * l >= table.length || table[4 * l + 3] != 0) {
        return false;
      }
    }
    return true;
  }

  /** Largest opacity a piecewise-linear transfer function takes on [lo, hi]. */
  static double maxOpacity(double[][] pts, double lo, double hi) {
    double[] rgba = new double[4];
    TransferFunction.evaluate(pts, lo, rgba);
    double m = rgba[3];
    TransferFunction.evaluate(pts, hi, rgba);
    m = Math.max(m, rgba[3]);
    for (double[] p : pts) {
      if (p[0] > lo && p[0] < hi) {
        m = Math.max(m, p[4]);
      }
    }
    return m;
  }
}
