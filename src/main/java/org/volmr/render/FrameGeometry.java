package org.volmr.render;

import org.volmr.scene.Camera;
import org.volmr.scene.Scene;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * The sampling lattice of one frame, shared by the reference renderer and the OpenCL path.
 * Every ray samples at {@code t_k = t0 + k * dt}, with {@code t0} fixed per frame by the whole
 * volume (half a step past the depth of its nearest corner), so all rays sample the same planes
 * perpendicular to the view and every brick takes exactly the samples inside its owned box.
 *
 * <p>A box is half-open, {@code [lo, hi)} per axis. Its lattice range along a ray is the
 * intersection of per-axis ranges computed from the face planes alone, so two bricks sharing a
 * face compute the same boundary index from the same double value, and their ranges tile the
 * volume's range exactly: each sample belongs to exactly one brick.
 */
public final class FrameGeometry {
  private final Camera camera;
  private final double[] spacing;
  private final double dt;
  private final double t0;

  public FrameGeometry(Scene scene, int frame, VolumeMeta meta) {
    this(scene.camera(frame, meta), meta, scene.worldStep(meta));
  }

  /** The lattice of {@code camera} over a volume with world step {@code dt}. */
  public FrameGeometry(Camera camera, VolumeMeta meta, double dt) {
    this.camera = camera;
    this.spacing = meta.spacing.clone();
    this.dt = dt;
    double[] lo = Scene.boxLo(meta);
    double[] hi = Scene.boxHi(meta);
    double min = Double.POSITIVE_INFINITY;
    double[] p = new double[3];
    for (int c = 0; c < 8; c++) {
      p[0] = (c & 1) == 0 ? lo[0] : hi[0];
      p[1] = (c & 2) == 0 ? lo[1] : hi[1];
      p[2] = (c & 4) == 0 ? lo[2] : hi[2];
      min = Math.min(min, camera.depth(p));
    }
    this.t0 = min + 0.5 * dt;
  }

  /** A lattice given in full (as carried by a SubVolumeKey). */
  public FrameGeometry(Camera camera, double[] spacing, double dt, double t0) {
    this.camera = camera;
    this.spacing = spacing.clone();
    this.dt = dt;
    this.t0 = t0;
  }

  public Camera camera() {
    return camera;
  }

  /** Step between samples, world units. */
  public double dt() {
    return dt;
  }

  /** Parameter of lattice index 0. */
  public double t0() {
    return t0;
  }

  public double[] spacing() {
    return spacing.clone();
  }

  /**
   * Lattice indices {@code [out[0], out[1])} of the samples of ray (o, dir) inside box
   * {@code [lo, hi)}.
   *
   * @return whether the range holds at least one sample
   */
  public boolean range(double[] o, double[] lo, double[] hi, long[] out) {
    double[] d = camera.dirRef();
    long k0 = Long.MIN_VALUE;
    long k1 = Long.MAX_VALUE;
    for (int a = 0; a < 3; a++) {
      long a0;
      long a1;
      if (d[a] > 0) {
        a0 = ceilIndex((lo[a] - o[a]) / d[a]);
        a1 = ceilIndex((hi[a] - o[a]) / d[a]);
      } else if (d[a] < 0) {
        // position falls with t: x in [lo, hi) <=> t in ((hi - o) / d, (lo - o) / d]
        a0 = floorIndex((hi[a] - o[a]) / d[a]) + 1;
        a1 = floorIndex((lo[a] - o[a]) / d[a]) + 1;
      } else {
        if (o[a] >= lo[a] && o[a] < hi[a]) {
          continue;
        }
        return false;
      }
      k0 = Math.max(k0, a0);
      k1 = Math.min(k1, a1);
    }
    out[0] = k0;
    out[1] = k1;
    return k1 > k0;
  }

  private long ceilIndex(double t) {
    return (long) Math.ceil((t - t0) / dt);
  }

  private long floorIndex(double t) {
    return (long) Math.floor((t - t0) / dt);
  }

  /** Ray parameter of lattice index k. */
  public double t(long k) {
    return t0 + k * dt;
  }

  /** World low corner of a brick's owned box: {@code (origin - 0.5) * spacing}. */
  public static double[] ownedLo(BrickInfo b, double[] spacing) {
    return new double[] {
      (b.origin[0] - 0.5) * spacing[0], (b.origin[1] - 0.5) * spacing[1], (b.origin[2] - 0.5) * spacing[2]
    };
  }

  /** World high corner of a brick's owned box: {@code (origin + size - 0.5) * spacing}. */
  public static double[] ownedHi(BrickInfo b, double[] spacing) {
    return new double[] {
      (b.origin[0] + b.size[0] - 0.5) * spacing[0],
      (b.origin[1] + b.size[1] - 0.5) * spacing[1],
      (b.origin[2] + b.size[2] - 0.5) * spacing[2]
    };
  }
}
