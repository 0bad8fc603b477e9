package org.volmr.scene;

/**
 * An orthographic camera resolved for one frame, in world coordinates (double precision).
 * The image plane has basis {@code right} (columns grow along it) and {@code up} (rows grow
 * against it; row 0 is the top); rays travel along {@code dir}, a right-handed frame with
 * {@code right = dir x up}. Pixel (col, row) is centred at
 * {@code centre + right * ((col + 0.5) * width / W - width / 2) + up * (height / 2 - (row + 0.5) * height / H)};
 * its ray starts on the plane {@code distance} behind the centre.
 */
public final class Camera {
  private final double[] dir;
  private final double[] right;
  private final double[] up;
  private final double[] centre;
  private final double width;
  private final double height;
  private final int pixelsX;
  private final int pixelsY;
  private final double distance;

  public Camera(double[] dir, double[] right, double[] up, double[] centre, double width, double height, int pixelsX,
      int pixelsY, double distance) {
    if (pixelsX < 1 || pixelsY < 1) {
      throw new IllegalArgumentException("image size must be at least 1x1, got " + pixelsX + "x" + pixelsY);
    }
    if (!(width > 0) || !(height > 0) || !Double.isFinite(width) || !Double.isFinite(height)) {
      throw new IllegalArgumentException("image extent must be positive and finite, got " + width + " x " + height);
    }
    this.dir = dir.clone();
    this.right = right.clone();
    this.up = up.clone();
    this.centre = centre.clone();
    this.width = width;
    this.height = height;
    this.pixelsX = pixelsX;
    this.pixelsY = pixelsY;
    this.distance = distance;
  }

  /**
   * The default camera for a view of a volume box: looking at the box centre; the up vector is
   * +z projected onto the image plane, or {@code (sin az, -cos az, 0)} when looking along z
   * (so {@code +z} has right = +x, up = -y). Axis-aligned views frame the box exactly; other views
   * frame its bounding sphere with square pixels. {@code zoom} > 1 magnifies.
   *
   * @param boxLo world coordinates of the volume's low corner
   * @param boxHi world coordinates of the volume's high corner
   */
  public static Camera frame(ViewSpec view, double[] boxLo, double[] boxHi, int pixelsX, int pixelsY, double zoom) {
    if (!(zoom > 0) || !Double.isFinite(zoom)) {
      throw new IllegalArgumentException("zoom must be positive, got " + zoom);
    }
    double[] f = view.direction();
    double[] u;
    if (Math.abs(f[2]) > 1 - 1e-12) {
      u = new double[] {ViewSpec.sinDeg(view.azimuth()), -ViewSpec.cosDeg(view.azimuth()), 0};
    } else {
      u = new double[] {-f[2] * f[0], -f[2] * f[1], 1 - f[2] * f[2]};
      normalize(u);
    }
    double[] r = cross(f, u);
    normalize(r);
    u = cross(r, f);
    double[] c = new double[3];
    double diag2 = 0;
    for (int a = 0; a < 3; a++) {
      c[a] = 0.5 * (boxLo[a] + boxHi[a]);
      diag2 += (boxHi[a] - boxLo[a]) * (boxHi[a] - boxLo[a]);
    }
    double radius = 0.5 * Math.sqrt(diag2);
    int ra = axisOf(r);
    int ua = axisOf(u);
    double w;
    double h;
    if (ra >= 0 && ua >= 0 && axisOf(f) >= 0) {
      w = boxHi[ra] - boxLo[ra];
      h = boxHi[ua] - boxLo[ua];
    } else {
      double pixel = 2 * radius / Math.min(pixelsX, pixelsY);
      w = pixel * pixelsX;
      h = pixel * pixelsY;
    }
    return new Camera(f, r, u, c, w / zoom, h / zoom, pixelsX, pixelsY, Math.ceil(radius) + 1);
  }

  /** Default image size: the box's voxel counts along right and up for axis views, else the largest dim squared. */
  public static int[] defaultSize(ViewSpec view, int[] dims) {
    double[] f = view.direction();
    int fa = axisOf(f);
    if (fa >= 0) {
      Camera c = frame(view, new double[] {0, 0, 0}, new double[] {1, 1, 1}, 1, 1, 1);
      return new int[] {dims[axisOf(c.right)], dims[axisOf(c.up)]};
    }
    int m = Math.max(dims[0], Math.max(dims[1], dims[2]));
    return new int[] {m, m};
  }

  /** Index of the axis a unit vector lies on exactly, or -1. */
  static int axisOf(double[] v) {
    int axis = -1;
    for (int a = 0; a < 3; a++) {
      if (v[a] != 0) {
        if (axis >= 0 || Math.abs(v[a]) != 1) {
          return -1;
        }
        axis = a;
      }
    }
    return axis;
  }

  public double[] dir() {
    return dir.clone();
  }

  /** The direction array itself, for hot loops that must not copy; do not modify. */
  public double[] dirRef() {
    return dir;
  }

  public double[] right() {
    return right.clone();
  }

  public double[] up() {
    return up.clone();
  }

  public double[] centre() {
    return centre.clone();
  }

  public double width() {
    return width;
  }

  public double height() {
    return height;
  }

  public int pixelsX() {
    return pixelsX;
  }

  public int pixelsY() {
    return pixelsY;
  }

  public double distance() {
    return distance;
  }

  /** The ray origin of pixel (col, row) into {@code out}; the direction is {@link #dir()}. */
  public void rayOrigin(int col, int row, double[] out) {
    double x = (col + 0.5) * (width / pixelsX) - width / 2;
    double y = height / 2 - (row + 0.5) * (height / pixelsY);
    for (int a = 0; a < 3; a++) {
      out[a] = centre[a] + right[a] * x + up[a] * y - dir[a] * distance;
    }
  }

  /** Fractional (col, row) of a world point's projection (pixel centres at integers). */
  public void project(double[] p, double[] out) {
    double x = 0;
    double y = 0;
    for (int a = 0; a < 3; a++) {
      x += right[a] * (p[a] - centre[a]);
      y += up[a] * (p[a] - centre[a]);
    }
    out[0] = (x + width / 2) / (width / pixelsX) - 0.5;
    out[1] = (height / 2 - y) / (height / pixelsY) - 0.5;
  }

  /** Distance of a world point along the ray direction from the rays' origin plane. */
  public double depth(double[] p) {
    double d = distance;
    for (int a = 0; a < 3; a++) {
      d += dir[a] * (p[a] - centre[a]);
    }
    return d;
  }

  static double[] cross(double[] a, double[] b) {
    return new double[] {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  }

  static void normalize(double[] v) {
    double n = Math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int a = 0; a < 3; a++) {
      v[a] /= n;
    }
  }
}
