package org.volmr.render;

import java.util.Locale;
import org.volmr.scene.Scene;
import org.volmr.volume.VolumeMeta;

/**
 * The part of a volume a scene keeps: the volume's box intersected with the crop box
 * ({@link Scene#crop}) and the half-spaces of the clip planes ({@link Scene#clipPlanes}), in world
 * coordinates. A convex region, the same for every frame. Rays take samples only inside it, and
 * enter and leave it exactly ({@link FrameGeometry#keptCut}); bricks that cannot meet it are culled
 * ({@link #mayMeet}).
 *
 * <p>The crop box {@code X0:X1} keeps the voxel centres {@code X0..X1}: it is the box
 * {@code [(X0 - 0.5) sx, (X1 + 0.5) sx]}, as a brick owns the box {@code [(origin - 0.5) s,
 * (origin + size - 0.5) s)}; it is intersected with the volume's box axis by axis and then cuts rays
 * as the volume's box does (half-open, face planes alone). A plane {@code [nx, ny, nz, d]} keeps
 * {@code n . p <= d}; the normal is scaled to unit length with {@code d} (the same half-space), so
 * {@code d} of a unit normal is the plane's signed distance from the world origin.
 */
public final class KeptRegion {
  private final double[] lo;
  private final double[] hi;
  /** Unit normal and offset per plane: nx, ny, nz, d. */
  private final double[][] planes;
  /** A length far below the volume's rounding and far above double's at its size: the tolerance of {@link #mayMeet}. */
  private final double tolerance;

  private KeptRegion(double[] lo, double[] hi, double[][] planes, double tolerance) {
    this.lo = lo;
    this.hi = hi;
    this.planes = planes;
    this.tolerance = tolerance;
  }

  /** The region {@code scene} keeps of a volume, or null where it keeps the whole volume (no crop, no plane). */
  public static KeptRegion of(Scene scene, VolumeMeta meta) {
    if (!scene.cuts()) {
      return null;
    }
    double[] sp = meta.spacing;
    double[] lo = Scene.boxLo(meta);
    double[] hi = Scene.boxHi(meta);
    double[][] crop = scene.crop();
    if (crop != null) {
      for (int a = 0; a < 3; a++) {
        lo[a] = Math.max(lo[a], (crop[a][0] - 0.5) * sp[a]);
        hi[a] = Math.min(hi[a], (crop[a][1] + 0.5) * sp[a]);
      }
    }
    double[][] given = scene.clipPlanesInWorld(meta);
    double[][] planes = new double[given.length][];
    for (int i = 0; i < given.length; i++) {
      planes[i] = unit(given[i]);
    }
    double[] vlo = Scene.boxLo(meta);
    double[] vhi = Scene.boxHi(meta);
    double size = 0;
    for (int a = 0; a < 3; a++) {
      size = Math.max(size, Math.max(Math.abs(vlo[a]), Math.abs(vhi[a])));
    }
    return new KeptRegion(lo, hi, planes, 1e-9 * size);
  }

  /** {@code [n, d] / |n|}, scaled first by the largest component so that |n| neither overflows nor vanishes. */
  static double[] unit(double[] p) {
    double m = Math.max(Math.abs(p[0]), Math.max(Math.abs(p[1]), Math.abs(p[2])));
    double x = p[0] / m;
    double y = p[1] / m;
    double z = p[2] / m;
    double n = Math.sqrt(x * x + y * y + z * z);
    return new double[] {x / n, y / n, z / n, p[3] / m / n};
  }

  /**
   * Checks that the region keeps something of the volume: the crop box meets the volume's box, and
   * the planes leave a part of some thickness; faults name the crop or the planes as {@code scene}
   * says where they came from.
   *
   * @throws IllegalArgumentException one line naming --crop or --clip (or the scene file's field)
   */
  public static void require(Scene scene, VolumeMeta meta) {
    KeptRegion r = of(scene, meta);
    if (r == null) {
      return;
    }
    double[][] crop = scene.crop();
    if (crop != null) {
      for (int a = 0; a < 3; a++) {
        if (!(r.hi[a] > r.lo[a])) {
          throw new IllegalArgumentException(String.format(Locale.ROOT, "%s keeps nothing of the volume: along %s its voxel "
              + "indices run from 0 to %d, the crop keeps %s to %s: give a box that meets the volume", scene.origin("crop"),
              "xyz".substring(a, a + 1), meta.dims[a] - 1, RenderWork.num(crop[a][0]), RenderWork.num(crop[a][1])));
        }
      }
    }
    if (!r.meets(r.lo, r.hi, -r.tolerance)) {
      String planes = scene.origins().containsKey("clipPlanes") ? scene.origin("clipPlanes") : "--clip";
      throw new IllegalArgumentException(planes + " keeps nothing of the " + (crop != null ? "cropped " : "") + "volume: give planes whose kept half-spaces meet it"
          + " (each keeps nx*x + ny*y + nz*z <= d, world coordinates)");
    }
  }

  /** World low corner of the kept box (the volume's box and the crop box). */
  public double[] lo() {
    return lo.clone();
  }

  /** World high corner of the kept box. */
  public double[] hi() {
    return hi.clone();
  }

  /** The kept box's corners, not copied (for the cuts of {@link BrickRays}). */
  double[] loRef() {
    return lo;
  }

  double[] hiRef() {
    return hi;
  }

  /** The planes, unit normal and offset each ({@code nx, ny, nz, d}), not copied. */
  double[][] planesRef() {
    return planes;
  }

  /**
   * Whether the box {@code [blo, bhi]} (a brick's owned box) may hold a point of the region:
   * false only where it lies wholly outside, by more than a rounding tolerance, so a brick that
   * might own a sample is never culled.
   */
  public boolean mayMeet(double[] blo, double[] bhi) {
    double[] l = new double[3];
    double[] h = new double[3];
    for (int a = 0; a < 3; a++) {
      l[a] = Math.max(blo[a], lo[a]);
      h[a] = Math.min(bhi[a], hi[a]);
      if (l[a] > h[a] + tolerance) {
        return false;
      }
      if (l[a] > h[a]) {
        l[a] = h[a] = 0.5 * (l[a] + h[a]);
      }
    }
    return meets(l, h, tolerance);
  }

  /**
   * Whether the box {@code [l, h]} cut by the planes moved outwards by {@code slack} (inwards where
   * negative) holds a point: a bounded polyhedron that is not empty has a vertex, so some three of
   * its twelve at most bounding planes meet at a point that every bound keeps.
   */
  private boolean meets(double[] l, double[] h, double slack) {
    int n = 6 + planes.length;
    double[][] c = new double[n][];
    for (int a = 0; a < 3; a++) {
      double[] e = new double[4];
      e[a] = -1;
      e[3] = -l[a];
      c[2 * a] = e;
      double[] f = new double[4];
      f[a] = 1;
      f[3] = h[a];
      c[2 * a + 1] = f;
    }
    for (int i = 0; i < planes.length; i++) {
      c[6 + i] = planes[i];
    }
    double[] p = new double[3];
    for (int i = 0; i < n; i++) {
      for (int j = i + 1; j < n; j++) {
        for (int k = j + 1; k < n; k++) {
          if (!solve(c[i], c[j], c[k], slack, p)) {
            continue;
          }
          boolean inside = true;
          for (int m = 0; m < n && inside; m++) {
            double[] q = c[m];
            inside = q[0] * p[0] + q[1] * p[1] + q[2] * p[2] <= q[3] + slack + 1e-12 * (Math.abs(q[3]) + 1);
          }
          if (inside) {
            return true;
          }
        }
      }
    }
    return false;
  }

  /** The point on the three planes {@code a, b, c} (each moved by {@code slack}), by Cramer's rule; false where they do not meet in one. */
  private static boolean solve(double[] a, double[] b, double[] c, double slack, double[] out) {
    double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    if (!(Math.abs(det) > 1e-12)) {
      return false;
    }
    double da = a[3] + slack;
    double db = b[3] + slack;
    double dc = c[3] + slack;
    out[0] = (da * (b[1] * c[2] - b[2] * c[1]) - a[1] * (db * c[2] - b[2] * dc) + a[2] * (db * c[1] - b[1] * dc)) / det;
    out[1] = (a[0] * (db * c[2] - b[2] * dc) - da * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * dc - db * c[0])) / det;
    out[2] = (a[0] * (b[1] * dc - db * c[1]) - a[1] * (b[0] * dc - db * c[0]) + da * (b[0] * c[1] - b[1] * c[0])) / det;
    return true;
  }
}
