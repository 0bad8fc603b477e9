package org.volmr.scene;

/**
 * How one DVR frame lights and weighs its samples, resolved once ({@link Scene#shadingFor}) and read
 * alike by the reference renderer and the kernels' host side. Each value comes from the first source
 * that gives it: a flag, the scene file's field, the transfer function (or preset), then
 * vtkVolumeProperty's defaults with shading on ({@link #DEFAULT_AMBIENT} and the others).
 *
 * <p>The gradient is the central difference of the interpolated field, one voxel each way along
 * each axis, in value units per world unit: {@code g_a = (f(p + e_a) - f(p - e_a)) / (2 spacing_a)}
 * ({@link #GRADIENT_H} voxels; samples beyond the volume's faces clamped as every sample is), so it
 * reaches {@link #GHOST_REACH} voxel further than the sample itself. A lit sample of transfer-function
 * colour C gets {@code min(1, (ambient + diffuse |n.l|) C + specular |n.h|^power)} per channel (white
 * specular), with n the unit gradient, l the unit direction towards the light and h the unit halfway
 * vector of l and the direction towards the eye of the view's centre ray (the same for every ray, as
 * VTK's directional headlight): two-sided, a gradient and its opposite lit alike, as VTK's ray casters
 * light both sides of a surface. A vanishing gradient has no normal: a sample whose gradient is 0
 * gets {@code min(1, (ambient + diffuse) C)}, as if facing the light, no specular, and below
 * {@link #flatGradient} the lit terms fade linearly into those, with weight {@code w = min(1, |g| /
 * flatGradient)}: {@code min(1, (ambient + diffuse (w |n.l| + 1 - w)) C + w specular |n.h|^power)}.
 * So a gradient whose direction float32 rounding blurs (near a critical point of the field) weighs
 * little, and kernels stay near the reference there.
 * Gradient opacity multiplies the scalar opacity before the step's correction.
 */
public final class Shading {
  public static final double DEFAULT_AMBIENT = 0.1;
  public static final double DEFAULT_DIFFUSE = 0.7;
  public static final double DEFAULT_SPECULAR = 0.2;
  public static final double DEFAULT_SPECULAR_POWER = 10;
  /** The central differences' half distance, voxels along each axis. */
  public static final double GRADIENT_H = 1;
  /** Ghost voxels the gradient reaches beyond its sample's own interpolation ({@link Scene#requiredGhost}). */
  public static final int GHOST_REACH = 1;
  /**
   * The vanishing gradient ({@link #flatGradient}): this fraction of the volume's largest absolute
   * value per world unit of the smallest spacing, about 3000 times float32's rounding of a sample
   * (which blurs a float gradient's direction by about 3e-7 of that scale).
   */
  public static final double FLAT_FRACTION = 1e-3;

  /** Whether samples are lit. */
  public final boolean shade;
  public final double ambient;
  public final double diffuse;
  public final double specular;
  public final double specularPower;
  /** The light's azimuth and elevation, degrees, relative to the view (0, 0: the headlight). */
  public final double lightAzimuth;
  public final double lightElevation;
  /** The gradient magnitude below which the lit terms fade into the flat ones (value units per world unit). */
  public final double flatGradient;
  private final double[][] gradientOpacity;

  /** No shading and no gradient opacity: DVR as before. */
  public static final Shading NONE = new Shading(false, DEFAULT_AMBIENT, DEFAULT_DIFFUSE, DEFAULT_SPECULAR,
      DEFAULT_SPECULAR_POWER, 0, 0, 0, null);

  public Shading(boolean shade, double ambient, double diffuse, double specular, double specularPower, double lightAzimuth,
      double lightElevation, double flatGradient, double[][] gradientOpacity) {
    this.shade = shade;
    this.ambient = ambient;
    this.diffuse = diffuse;
    this.specular = specular;
    this.specularPower = specularPower;
    this.lightAzimuth = lightAzimuth;
    this.lightElevation = lightElevation;
    this.flatGradient = flatGradient;
    this.gradientOpacity = gradientOpacity == null ? null : deepCopy(gradientOpacity);
  }

  /** Whether samples need the gradient: shading or gradient opacity. */
  public boolean needsGradient() {
    return shade || gradientOpacity != null;
  }

  /** Whether a gradient opacity is given. */
  public boolean hasGradientOpacity() {
    return gradientOpacity != null;
  }

  /** Gradient opacity's points as rows (magnitude in value units per world unit, opacity), or null. */
  public double[][] gradientOpacityPoints() {
    return gradientOpacity == null ? null : deepCopy(gradientOpacity);
  }

  /** The gradient opacity at magnitude {@code g}: linear between the points, constant beyond the ends; 1 without one. */
  public double gradientOpacity(double g) {
    double[][] pts = gradientOpacity;
    if (pts == null) {
      return 1;
    }
    int n = pts.length;
    if (g <= pts[0][0]) {
      return pts[0][1];
    }
    if (g >= pts[n - 1][0]) {
      return pts[n - 1][1];
    }
    int j = 0;
    while (pts[j + 1][0] <= g) {
      j++;
    }
    double t = (g - pts[j][0]) / (pts[j + 1][0] - pts[j][0]);
    return pts[j][1] + (pts[j + 1][1] - pts[j][1]) * t;
  }

  /**
   * The unit direction towards the light for a camera: towards the eye turned by the azimuth about
   * the camera's up (positive towards its right) and raised by the elevation towards its up.
   */
  public double[] lightDirection(Camera cam) {
    double[] d = cam.dir();
    double[] r = cam.right();
    double[] u = cam.up();
    double az = Math.toRadians(lightAzimuth);
    double el = Math.toRadians(lightElevation);
    double[] l = new double[3];
    for (int a = 0; a < 3; a++) {
      l[a] = Math.cos(el) * (-Math.cos(az) * d[a] + Math.sin(az) * r[a]) + Math.sin(el) * u[a];
    }
    return unit(l);
  }

  /** The unit halfway vector between {@link #lightDirection} and the direction towards the eye. */
  public double[] halfway(Camera cam) {
    double[] l = lightDirection(cam);
    double[] d = cam.dir();
    double[] h = {l[0] - d[0], l[1] - d[1], l[2] - d[2]};
    double n = Math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    // light straight behind the volume: no halfway vector, taken as 0 (n.h = 0)
    return n == 0 ? new double[3] : new double[] {h[0] / n, h[1] / n, h[2] / n};
  }

  /**
   * Lights {@code rgb} (the transfer function's colour, in place) for gradient {@code g} (value units
   * per world unit), {@code l} and {@code h} from {@link #lightDirection} and {@link #halfway}: the
   * rule of the class comment, in double.
   */
  public void light(double[] rgb, double[] g, double[] l, double[] h) {
    double m = Math.sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    double diff = diffuse;
    double spec = 0;
    if (m > 0) {
      double w = m >= flatGradient ? 1 : m / flatGradient;
      double nl = Math.abs(g[0] * l[0] + g[1] * l[1] + g[2] * l[2]) / m;
      double nh = Math.abs(g[0] * h[0] + g[1] * h[1] + g[2] * h[2]) / m;
      diff = diffuse * (w * Math.min(1, nl) + (1 - w));
      spec = w * specular * Math.pow(Math.min(1, nh), specularPower);
    }
    for (int c = 0; c < 3; c++) {
      rgb[c] = Math.min(1, (ambient + diff) * rgb[c] + spec);
    }
  }

  private static double[] unit(double[] v) {
    double n = Math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return new double[] {v[0] / n, v[1] / n, v[2] / n};
  }

  private static double[][] deepCopy(double[][] a) {
    double[][] c = new double[a.length][];
    for (int i = 0; i < a.length; i++) {
      c[i] = a[i].clone();
    }
    return c;
  }
}
