package org.volmr.volume;

/**
 * A rising, swelling, swirling plume at time {@code t} in [0, 1]: the bench's moving, deforming
 * field for time series (VolumeGenerator's {@code plume} shape). In the normalised coordinates
 * [-1, 1]^3 of {@link VolumeGenerator#coordinate}, a head (an anisotropic Gaussian) rises from
 * {@code z = -0.6} to {@code z = 0.6} while circling the axis once, its radius growing from 0.15 to
 * 0.4 and its height from 0.1 to 0.25; a stem (a Gaussian tube of radius 0.06 to 0.09) joins the
 * source at {@code z = -1} to the head; a travelling ripple {@code 0.8 + 0.2 sin(8 pi z - 6 pi t)}
 * modulates both. Values lie in [0, 1] and are smooth in space and time, so every timestep differs
 * from the one before in shape as well as in place.
 */
public final class PlumeField {
  private final double cx;
  private final double cy;
  private final double cz;
  private final double radius;
  private final double height;
  private final double stem;
  private final double t;

  /** The field at time {@code t}, clamped to [0, 1]. */
  public PlumeField(double t) {
    this.t = Math.max(0, Math.min(1, t));
    double a = 2 * Math.PI * this.t;
    this.cx = 0.3 * Math.sin(a);
    this.cy = 0.15 * (1 - Math.cos(a));
    this.cz = -0.6 + 1.2 * this.t;
    this.radius = 0.15 + 0.25 * this.t;
    this.height = 0.1 + 0.15 * this.t;
    this.stem = 0.06 + 0.03 * this.t;
  }

  /** The value at normalised coordinates (x, y, z), in [0, 1]. */
  public double value(double x, double y, double z) {
    double dx = x - cx;
    double dy = y - cy;
    double dz = z - cz;
    double head = Math.exp(-(dx * dx + dy * dy) / (radius * radius) - dz * dz / (height * height));
    double body = 0;
    if (z >= -1 && z <= cz) {
      // the stem's axis runs straight from (0, 0, -1) to the head's centre
      double s = (z + 1) / (cz + 1);
      double ax = x - s * cx;
      double ay = y - s * cy;
      body = 0.6 * Math.exp(-(ax * ax + ay * ay) / (stem * stem));
    }
    double ripple = 0.8 + 0.2 * Math.sin(8 * Math.PI * z - 6 * Math.PI * t);
    return Math.max(0, Math.min(1, Math.max(head, body) * ripple));
  }
}
