package org.volmr.scene;

import org.volmr.config.Echo;
import java.util.Locale;

/**
 * A view direction: an axis shorthand ({@code +x -x +y -y +z -z}: the camera looks along that
 * axis) or {@code AZ,EL} in degrees, the camera looking along
 * {@code (cos EL cos AZ, cos EL sin AZ, sin EL)}; so {@code 0,0} is {@code +x}, {@code 90,0} is
 * {@code +y} and {@code 0,90} is {@code +z}. Multiples of 90 degrees give exact axis vectors.
 */
public final class ViewSpec {
  private final double azimuth;
  private final double elevation;
  private final String text;
  /** For patient views: the view direction and up in the patient's RAS, else null. */
  private final double[] patientDir;
  private final double[] patientUp;

  private ViewSpec(double azimuth, double elevation, String text) {
    this(azimuth, elevation, text, null, null);
  }

  private ViewSpec(double azimuth, double elevation, String text, double[] patientDir, double[] patientUp) {
    this.azimuth = azimuth;
    this.elevation = elevation;
    this.text = text;
    this.patientDir = patientDir;
    this.patientUp = patientUp;
  }

  /**
   * The anatomical views (as Slicer's 3D view presets): the side the camera looks from, its view
   * direction and up in RAS. anterior: from the front, superior up (the patient's left on the
   * image's right); posterior: from behind, superior up; left: from the patient's left, superior
   * up, anterior on the image's left; right: from the right, anterior on the image's right;
   * superior: from above, anterior up; inferior: from below, anterior up.
   */
  private static final java.util.Map<String, double[][]> PATIENT = java.util.Map.of(
      "anterior", new double[][] {{0, -1, 0}, {0, 0, 1}},
      "posterior", new double[][] {{0, 1, 0}, {0, 0, 1}},
      "left", new double[][] {{1, 0, 0}, {0, 0, 1}},
      "right", new double[][] {{-1, 0, 0}, {0, 0, 1}},
      "superior", new double[][] {{0, 0, -1}, {0, 1, 0}},
      "inferior", new double[][] {{0, 0, 1}, {0, 1, 0}});

  /**
   * {@code anterior:AZ,EL}: the camera's eye at {@code (-sin AZ cos EL, cos AZ cos EL, sin EL)} in
   * RAS from the centre (0,0 the anterior view, 90,0 the left, 180,0 the posterior, 270,0 the
   * right; EL > 0 from above), looking at the centre, up the superior axis projected onto the
   * image (at EL = 90 and -90 its limit: at 0,90 posterior is up, at 0,-90 anterior).
   */
  private static ViewSpec anterior(double az, double el, String text) {
    double ce = cosDeg(el);
    double se = sinDeg(el);
    double[] d = {sinDeg(az) * ce, -cosDeg(az) * ce, -se};
    double[] u;
    if (Math.abs(d[2]) > 1 - 1e-12) {
      double sign = d[2] < 0 ? 1 : -1;
      u = new double[] {sign * sinDeg(az), -sign * cosDeg(az), 0};
    } else {
      u = new double[] {-d[2] * d[0], -d[2] * d[1], 1 - d[2] * d[2]};
      Camera.normalize(u);
    }
    return new ViewSpec(az, el, text, d, u);
  }

  public static ViewSpec of(double azimuthDeg, double elevationDeg) {
    return new ViewSpec(azimuthDeg, elevationDeg, fmt(azimuthDeg) + "," + fmt(elevationDeg));
  }

  public static ViewSpec parse(String s) {
    String t = s == null ? "" : s.trim().toLowerCase(Locale.ROOT);
    switch (t) {
      case "+x":
      case "x":
        return new ViewSpec(0, 0, "+x");
      case "-x":
        return new ViewSpec(180, 0, "-x");
      case "+y":
      case "y":
        return new ViewSpec(90, 0, "+y");
      case "-y":
        return new ViewSpec(270, 0, "-y");
      case "+z":
      case "z":
        return new ViewSpec(0, 90, "+z");
      case "-z":
        return new ViewSpec(0, -90, "-z");
      default:
        break;
    }
    double[][] named = PATIENT.get(t);
    if (named != null) {
      return new ViewSpec(0, 0, t, named[0], named[1]);
    }
    if (t.startsWith("anterior:")) {
      String[] q = t.substring("anterior:".length()).split(",");
      if (q.length == 2) {
        try {
          double az = Double.parseDouble(q[0].trim());
          double el = Double.parseDouble(q[1].trim());
          if (Double.isFinite(az) && Double.isFinite(el) && el >= -90 && el <= 90) {
            return anterior(az, el, s.trim());
          }
        } catch (NumberFormatException e) {
          // fall through to the error below
        }
      }
      throw new IllegalArgumentException("bad view " + Echo.quote(s)
          + ": expected anterior:AZ,EL in degrees with -90 <= EL <= 90 (the patient's frame, 0,0 the anterior view)");
    }
    String[] p = t.split(",");
    if (p.length == 2) {
      try {
        double az = Double.parseDouble(p[0].trim());
        double el = Double.parseDouble(p[1].trim());
        if (Double.isFinite(az) && Double.isFinite(el) && el >= -90 && el <= 90) {
          return new ViewSpec(az, el, s.trim());
        }
      } catch (NumberFormatException e) {
        // fall through to the error below
      }
    }
    throw new IllegalArgumentException("bad view " + Echo.quote(s)
        + ": expected +x, -x, +y, -y, +z, -z or AZ,EL in degrees with -90 <= EL <= 90, or a patient view: anterior, "
        + "posterior, left, right, superior, inferior or anterior:AZ,EL");
  }

  public double azimuth() {
    return azimuth;
  }

  public double elevation() {
    return elevation;
  }

  /**
   * The same elevation, azimuth turned by {@code deg} (an orbit about +z); a patient view turns
   * about the patient's superior axis (anterior towards left).
   */
  public ViewSpec turned(double deg) {
    if (deg == 0) {
      return this;
    }
    if (patientDir != null) {
      double c = cosDeg(deg);
      double sn = sinDeg(deg);
      return new ViewSpec(azimuth + deg, elevation, text + " turned " + fmt(deg),
          new double[] {patientDir[0] * c - patientDir[1] * sn, patientDir[0] * sn + patientDir[1] * c, patientDir[2]},
          new double[] {patientUp[0] * c - patientUp[1] * sn, patientUp[0] * sn + patientUp[1] * c, patientUp[2]});
    }
    return of(azimuth + deg, elevation);
  }

  /** Whether this is a view of the patient (anterior, ..., anterior:AZ,EL), placed through the volume's affine. */
  public boolean patient() {
    return patientDir != null;
  }

  /** A patient view's direction in RAS (a copy). */
  public double[] patientDirection() {
    return patientDir.clone();
  }

  /** A patient view's up in RAS (a copy), perpendicular to its direction. */
  public double[] patientUp() {
    return patientUp.clone();
  }

  /** Unit view direction, exact for multiples of 90 degrees. */
  public double[] direction() {
    double ce = cosDeg(elevation);
    return new double[] {ce * cosDeg(azimuth), ce * sinDeg(azimuth), sinDeg(elevation)};
  }

  @Override
  public String toString() {
    return text;
  }

  static double cosDeg(double deg) {
    return sinDeg(deg + 90);
  }

  static double sinDeg(double deg) {
    double r = deg % 360;
    if (r < 0) {
      r += 360;
    }
    if (r == 0 || r == 180) {
      return 0;
    }
    if (r == 90) {
      return 1;
    }
    if (r == 270) {
      return -1;
    }
    return Math.sin(Math.toRadians(r));
  }

  private static String fmt(double d) {
    return d == Math.rint(d) ? Long.toString((long) d) : Double.toString(d);
  }
}
