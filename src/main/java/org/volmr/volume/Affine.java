package org.volmr.volume;

import com.fasterxml.jackson.annotation.JsonIgnore;
import com.fasterxml.jackson.annotation.JsonIgnoreProperties;
import java.util.Locale;

/**
 * The patient's orientation: where a volume's voxels lie in RAS millimetres (+x towards the
 * patient's right, +y anterior, +z superior, as NIfTI and Slicer's RAS). {@code directions[a]} is
 * the unit direction of increasing index a (x, y, z) and {@code origin} the centre of voxel
 * (0, 0, 0); with the volume's spacing s, voxel (i, j, k) lies at
 * {@code origin + i*s[0]*directions[0] + j*s[1]*directions[1] + k*s[2]*directions[2]}. LPS
 * (DICOM, MetaImage, ITK) becomes RAS by negating x and y of every direction and of the origin.
 * Stored in volume.json as {@code "affine"}; a volume without one has an unknown orientation.
 */
@JsonIgnoreProperties(ignoreUnknown = true)
public final class Affine {
  /** What the warning of a reader whose file turns or flips the axes says about the views. */
  public static final String STORED_ORDER = "the world views (--view +x ... AZ,EL) render the voxels in stored order, the "
      + "patient views (--view anterior ...) in the patient's orientation";

  public double[][] directions;
  public double[] origin;

  /** For JSON reading. */
  public Affine() {
  }

  private Affine(double[][] d, double[] o) {
    directions = new double[][] {d[0].clone(), d[1].clone(), d[2].clone()};
    origin = o.clone();
  }

  /**
   * An affine from the world directions of the index axes (any length: they are normalised) and
   * the first voxel's centre, in RAS; {@code lps} negates x and y first.
   *
   * @throws BadContentException naming {@code file} and {@code what} where a number is not finite
   *     or the directions are singular
   */
  public static Affine of(String file, String what, double[][] axes, double[] origin, boolean lps) throws BadContentException {
    double[][] d = new double[3][3];
    double[] o = new double[3];
    for (int a = 0; a < 3; a++) {
      double n = 0;
      for (int c = 0; c < 3; c++) {
        d[a][c] = lps && c < 2 ? -axes[a][c] : axes[a][c];
        n += d[a][c] * d[a][c];
        if (!Double.isFinite(axes[a][c])) {
          throw new BadContentException(file, what + ": the " + "xyz".charAt(a) + " axis direction holds " + axes[a][c]
              + ", expected finite numbers");
        }
      }
      n = Math.sqrt(n);
      if (!(n > 0) || !Double.isFinite(n)) {
        throw new BadContentException(file, what + ": the " + "xyz".charAt(a) + " axis direction is zero or overflows;"
            + " expected a non-zero direction for each axis");
      }
      for (int c = 0; c < 3; c++) {
        d[a][c] = d[a][c] / n + 0.0; // + 0.0: no negative zeros
      }
      o[a] = (lps && a < 2 ? -origin[a] : origin[a]) + 0.0;
      if (!Double.isFinite(o[a])) {
        throw new BadContentException(file, what + ": the origin holds " + origin[a] + ", expected finite numbers");
      }
    }
    Affine f = new Affine(d, o);
    if (!(Math.abs(f.determinant()) > 1e-6)) {
      throw new BadContentException(file, what + ": the axis directions are (nearly) parallel, so they place no volume;"
          + " expected three independent directions");
    }
    return f;
  }

  /**
   * Checks a read {@code affine} (volume.json): three unit, finite, independent directions and a
   * finite origin.
   */
  void validate(String file) throws VolumeFormatException {
    if (directions == null || directions.length != 3 || origin == null || origin.length != 3) {
      throw new VolumeFormatException(file, "affine needs 3 directions of 3 numbers and an origin of 3 numbers");
    }
    for (int a = 0; a < 3; a++) {
      if (directions[a] == null || directions[a].length != 3) {
        throw new VolumeFormatException(file, "affine.directions[" + a + "] must be 3 numbers");
      }
      double n = 0;
      for (int c = 0; c < 3; c++) {
        if (!Double.isFinite(directions[a][c])) {
          throw new VolumeFormatException(file, "affine.directions[" + a + "] holds " + directions[a][c]
              + ", expected finite numbers");
        }
        n += directions[a][c] * directions[a][c];
      }
      if (Math.abs(Math.sqrt(n) - 1) > 1e-6) {
        throw new VolumeFormatException(file, "affine.directions[" + a + "] has length " + Math.sqrt(n)
            + ", expected a unit direction (import the source again)");
      }
      if (!Double.isFinite(origin[a])) {
        throw new VolumeFormatException(file, "affine.origin holds " + origin[a] + ", expected finite numbers");
      }
    }
    if (!(Math.abs(determinant()) > 1e-6)) {
      throw new VolumeFormatException(file, "affine.directions are (nearly) parallel (a singular affine), so they place "
          + "no volume: import the source again");
    }
  }

  /** The determinant of the directions: 1 for a rotation, -1 where they also mirror (e.g. LAS). */
  public double determinant() {
    double[][] d = directions;
    return d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) - d[1][0] * (d[0][1] * d[2][2] - d[0][2] * d[2][1])
        + d[2][0] * (d[0][1] * d[1][2] - d[0][2] * d[1][1]);
  }

  /**
   * A patient (RAS) direction in the renderer's world, where voxel (i, j, k) lies at
   * {@code (i*sx, j*sy, k*sz)}: the inverse of the directions applied to {@code v} (their
   * transpose when they are orthonormal), not normalised. Entries that are 0 and 1 give exact
   * results, so axis permutations and flips map exactly.
   */
  public double[] toWorld(double[] v) {
    double[][] d = directions;
    // world w with sum_a w[a] * d[a] = v: w = M^-1 v, M's columns the directions
    double det = determinant();
    double[] w = new double[3];
    if (orthonormal()) {
      for (int a = 0; a < 3; a++) {
        w[a] = d[a][0] * v[0] + d[a][1] * v[1] + d[a][2] * v[2];
      }
      return w;
    }
    for (int a = 0; a < 3; a++) {
      // Cramer's rule: replace column a by v
      double[][] m = {d[0].clone(), d[1].clone(), d[2].clone()};
      m[a] = v.clone();
      w[a] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[1][0] * (m[0][1] * m[2][2] - m[0][2] * m[2][1])
          + m[2][0] * (m[0][1] * m[1][2] - m[0][2] * m[1][1])) / det;
    }
    return w;
  }

  /** Whether the directions are perpendicular (within 1e-6). */
  @JsonIgnore
  public boolean orthonormal() {
    for (int a = 0; a < 3; a++) {
      for (int b = a + 1; b < 3; b++) {
        if (Math.abs(directions[a][0] * directions[b][0] + directions[a][1] * directions[b][1]
            + directions[a][2] * directions[b][2]) > 1e-6) {
          return false;
        }
      }
    }
    return true;
  }

  /**
   * The orientation in words: the three letters the index axes point towards (x, y, z; {@code RAS},
   * {@code LPS}, {@code LAS}, as nibabel's aff2axcodes: each axis named by its largest component),
   * and {@code oblique N degrees} where some axis lies N degrees off the anatomical axis it is named
   * by (the largest such angle, rounded).
   */
  public String describe() {
    StringBuilder b = new StringBuilder();
    double worst = 0;
    for (int a = 0; a < 3; a++) {
      int big = 0;
      for (int c = 1; c < 3; c++) {
        if (Math.abs(directions[a][c]) > Math.abs(directions[a][big])) {
          big = c;
        }
      }
      double v = directions[a][big];
      b.append(v > 0 ? "RAS".charAt(big) : "LPI".charAt(big));
      worst = Math.max(worst, Math.toDegrees(Math.acos(Math.min(1, Math.abs(v)))));
    }
    long deg = Math.round(worst);
    return b + (deg > 0 ? String.format(Locale.ROOT, ", oblique %d degrees", deg) : worst > 1e-6 ? ", oblique under 1 degree" : "");
  }

  @Override
  public String toString() {
    return describe() + " " + java.util.Arrays.deepToString(directions) + " origin " + java.util.Arrays.toString(origin);
  }
}
