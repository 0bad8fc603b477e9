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

  private ViewSpec(double azimuth, double elevation, String text) {
    this.azimuth = azimuth;
    this.elevation = elevation;
    this.text = text;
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
        + ": expected +x, -x, +y, -y, +z, -z or AZ,EL in degrees with -90 <= EL <= 90");
  }

  public double azimuth() {
    return azimuth;
  }

  public double elevation() {
    return elevation;
  }

  /** The same elevation, azimuth turned by {@code deg} (an orbit about +z). */
  public ViewSpec turned(double deg) {
    if (deg == 0) {
      return this;
    }
    return of(azimuth + deg, elevation);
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
