package org.volmr.scene;

import org.volmr.config.Echo;
import org.volmr.volume.Affine;
/**
 * A camera resolved for one frame, in world coordinates (double precision). The image plane has
 * basis {@code right} (columns grow along it) and {@code up} (rows grow against it; row 0 is the
 * top); the camera looks along {@code dir}, a right-handed frame with {@code right = dir x up}.
 *
 * <p>Orthographic: pixel (col, row) is centred at
 * {@code centre + right * ((col + 0.5) * width / W - width / 2) + up * (height / 2 - (row + 0.5) * height / H)};
 * its ray starts on the plane {@code distance} behind the centre and travels along {@code dir}.
 *
 * <p>Perspective: every ray starts at the eye, {@code distance} behind the centre, and travels
 * along {@code normalize(dir + right * x + up * y)} with
 * {@code x = ((col + 0.5) * 2 / W - 1) * width}, {@code y = (1 - (row + 0.5) * 2 / H) * height};
 * here {@code width} and {@code height} are the tangents of the half field of view.
 */
public final class Camera {
  /** Orthographic (parallel rays) or perspective (rays from the eye). */
  public enum Kind {
    ORTHOGRAPHIC, PERSPECTIVE;

    public static Kind parse(String s) {
      String n = s == null ? "" : s.trim().toLowerCase(java.util.Locale.ROOT);
      if (n.equals("orthographic") || n.equals("ortho")) {
        return ORTHOGRAPHIC;
      }
      if (n.equals("perspective")) {
        return PERSPECTIVE;
      }
      throw new IllegalArgumentException("unknown camera " + Echo.quote(s) + ": expected orthographic or perspective");
    }
  }

  private final Kind kind;
  private final double[] dir;
  private final double[] right;
  private final double[] up;
  private final double[] centre;
  private final double width;
  private final double height;
  private final int pixelsX;
  private final int pixelsY;
  private final double distance;
  /** A pixel's width and height in world units ({@code width / pixelsX}, {@code height / pixelsY}), computed once. */
  private final double pixelWidth;
  private final double pixelHeight;

  /** An orthographic camera. */
  public Camera(double[] dir, double[] right, double[] up, double[] centre, double width, double height, int pixelsX,
      int pixelsY, double distance) {
    this(Kind.ORTHOGRAPHIC, dir, right, up, centre, width, height, pixelsX, pixelsY, distance);
  }

  /**
   * A camera of either kind; for {@link Kind#PERSPECTIVE} {@code width} and {@code height} are the
   * tangents of the half field of view and the eye is {@code distance} behind {@code centre}.
   */
  public Camera(Kind kind, double[] dir, double[] right, double[] up, double[] centre, double width, double height,
      int pixelsX, int pixelsY, double distance) {
    if (pixelsX < 1 || pixelsY < 1) {
      throw new IllegalArgumentException("image size must be at least 1x1, got " + pixelsX + "x" + pixelsY);
    }
    if (!(width > 0) || !(height > 0) || !Double.isFinite(width) || !Double.isFinite(height)) {
      throw new IllegalArgumentException("image extent must be positive and finite, got " + width + " x " + height);
    }
    this.kind = kind;
    this.dir = dir.clone();
    this.right = right.clone();
    this.up = up.clone();
    this.centre = centre.clone();
    this.width = width;
    this.height = height;
    this.pixelsX = pixelsX;
    this.pixelsY = pixelsY;
    this.pixelWidth = width / pixelsX;
    this.pixelHeight = height / pixelsY;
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

  /**
   * A camera looking from {@code eye} at {@code target}, {@code up} projected onto the image
   * plane (it must not be parallel to the view). Orthographic views frame the volume's bounding
   * sphere around the target with square pixels; perspective views use the vertical field of
   * view {@code fovDeg}. {@code zoom} > 1 magnifies.
   */
  public static Camera lookAt(Kind kind, double[] eye, double[] target, double[] up, double fovDeg, double[] boxLo,
      double[] boxHi, int pixelsX, int pixelsY, double zoom) {
    double[] f = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
    double dist = Math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (!(dist > 0)) {
      throw new IllegalArgumentException("eye and center must be distinct finite points");
    }
    if (!Double.isFinite(dist)) {
      throw new IllegalArgumentException("eye and center lie farther apart than a distance holds (about 1e154 world units "
          + "along each axis): move the eye closer");
    }
    normalize(f);
    double[] r = cross(f, up);
    double rn = Math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    double un = Math.sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
    if (!(rn > 1e-9 * un)) {
      throw new IllegalArgumentException("up " + java.util.Arrays.toString(up) + " is parallel to the view direction");
    }
    normalize(r);
    double[] u = cross(r, f);
    if (kind == Kind.PERSPECTIVE) {
      double[] tan = perspectiveTangents(fovDeg, pixelsX, pixelsY, zoom);
      return new Camera(kind, f, r, u, target, tan[0], tan[1], pixelsX, pixelsY, dist);
    }
    double pixel = 2 * boundingRadius(boxLo, boxHi) / Math.min(pixelsX, pixelsY) / zoom;
    return new Camera(kind, f, r, u, target, pixel * pixelsX, pixel * pixelsY, pixelsX, pixelsY, dist);
  }

  /**
   * The camera of a patient view ({@link ViewSpec#patient}) of a volume placed in the patient by
   * {@code affine}: its direction, up and right, given in RAS, mapped into the renderer's world
   * through the affine's inverse ({@link Affine#toWorld}). The right vector is mapped too, not
   * recomputed as {@code dir x up}: where the affine mirrors (determinant < 0, e.g. LAS) the world
   * frame is left-handed, so the patient's left stays on the same side of the image whatever the
   * file's axis order and flips. Directions that the affine shears are made perpendicular (up
   * against the direction, right against both, keeping its side). Framed as a view that is not
   * along an axis: the volume's bounding sphere around the box centre, square pixels; perspective
   * views as {@link #perspective}.
   */
  public static Camera patient(ViewSpec view, Affine affine, Kind kind, double fovDeg, double[] boxLo, double[] boxHi,
      int pixelsX, int pixelsY, double zoom) {
    if (!(zoom > 0) || !Double.isFinite(zoom)) {
      throw new IllegalArgumentException("zoom must be positive, got " + zoom);
    }
    double[] pd = view.patientDirection();
    double[] pu = view.patientUp();
    double[] f = affine.toWorld(pd);
    double[] u = affine.toWorld(pu);
    double[] r = affine.toWorld(cross(pd, pu));
    normalize(f);
    double fu = f[0] * u[0] + f[1] * u[1] + f[2] * u[2];
    if (fu != 0) {
      for (int a = 0; a < 3; a++) {
        u[a] -= fu * f[a];
      }
    }
    normalize(u);
    double[] rr = cross(f, u);
    if (rr[0] * r[0] + rr[1] * r[1] + rr[2] * r[2] < 0) {
      for (int a = 0; a < 3; a++) {
        rr[a] = -rr[a];
      }
    }
    normalize(rr);
    double[] c = new double[3];
    for (int a = 0; a < 3; a++) {
      c[a] = 0.5 * (boxLo[a] + boxHi[a]);
    }
    double radius = boundingRadius(boxLo, boxHi);
    if (kind == Kind.PERSPECTIVE) {
      double[] tan = perspectiveTangents(fovDeg, pixelsX, pixelsY, zoom);
      double half = Math.atan(Math.min(tan[0], tan[1]) * zoom);
      return new Camera(Kind.PERSPECTIVE, f, rr, u, c, tan[0], tan[1], pixelsX, pixelsY, radius / Math.sin(half));
    }
    double pixel = 2 * radius / Math.min(pixelsX, pixelsY);
    return new Camera(f, rr, u, c, pixel * pixelsX / zoom, pixel * pixelsY / zoom, pixelsX, pixelsY, Math.ceil(radius) + 1);
  }

  /** A perspective camera for a view direction, placed so the volume's bounding sphere fills the field of view. */
  public static Camera perspective(ViewSpec view, double fovDeg, double[] boxLo, double[] boxHi, int pixelsX, int pixelsY,
      double zoom) {
    Camera o = frame(view, boxLo, boxHi, pixelsX, pixelsY, 1);
    double[] tan = perspectiveTangents(fovDeg, pixelsX, pixelsY, zoom);
    double half = Math.atan(Math.min(tan[0], tan[1]) * zoom);
    double dist = boundingRadius(boxLo, boxHi) / Math.sin(half);
    return new Camera(Kind.PERSPECTIVE, o.dir, o.right, o.up, o.centre, tan[0], tan[1], pixelsX, pixelsY, dist);
  }

  private static double[] perspectiveTangents(double fovDeg, int pixelsX, int pixelsY, double zoom) {
    if (!(fovDeg > 0 && fovDeg < 180)) {
      throw new IllegalArgumentException("fov must lie in (0, 180) degrees, got " + fovDeg);
    }
    double ty = Math.tan(Math.toRadians(fovDeg) / 2) / zoom;
    return new double[] {ty * pixelsX / pixelsY, ty};
  }

  private static double boundingRadius(double[] lo, double[] hi) {
    double d2 = 0;
    for (int a = 0; a < 3; a++) {
      d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
    }
    return 0.5 * Math.sqrt(d2);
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

  public Kind kind() {
    return kind;
  }

  public boolean isPerspective() {
    return kind == Kind.PERSPECTIVE;
  }

  /** The viewing direction (the centre ray's direction). */
  public double[] dir() {
    return dir.clone();
  }

  /** The eye (perspective) or the centre of the rays' origin plane (orthographic). */
  public double[] eye() {
    return new double[] {centre[0] - dir[0] * distance, centre[1] - dir[1] * distance, centre[2] - dir[2] * distance};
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

  /** The ray origin of pixel (col, row) into {@code out} (the eye for perspective cameras). */
  public void rayOrigin(int col, int row, double[] out) {
    if (kind == Kind.PERSPECTIVE) {
      for (int a = 0; a < 3; a++) {
        out[a] = centre[a] - dir[a] * distance;
      }
      return;
    }
    double x = (col + 0.5) * pixelWidth - width / 2;
    double y = height / 2 - (row + 0.5) * pixelHeight;
    for (int a = 0; a < 3; a++) {
      out[a] = centre[a] + right[a] * x + up[a] * y - dir[a] * distance;
    }
  }

  /**
   * The parts of {@link #rayOrigin} for orthographic cameras, for the pixels of columns
   * {@code col0 .. col0 + cols - 1} and rows {@code row0 .. row0 + rows - 1}, so that origin
   * {@code a} of pixel (col, row) is {@code (colTerms[3 * (col - col0) + a] + rowTerms[3 * (row - row0) + a]) - back[a]}:
   * the same operations in the same order, so the same bits, with the terms of a column, a row and
   * the eye's offset each computed once.
   */
  public void rayOriginTerms(int col0, int cols, int row0, int rows, double[] colTerms, double[] rowTerms, double[] back) {
    if (kind != Kind.ORTHOGRAPHIC) {
      throw new IllegalStateException("perspective rays all start at the eye");
    }
    for (int c = 0; c < cols; c++) {
      double x = (col0 + c + 0.5) * pixelWidth - width / 2;
      for (int a = 0; a < 3; a++) {
        colTerms[3 * c + a] = centre[a] + right[a] * x;
      }
    }
    for (int r = 0; r < rows; r++) {
      double y = height / 2 - (row0 + r + 0.5) * pixelHeight;
      for (int a = 0; a < 3; a++) {
        rowTerms[3 * r + a] = up[a] * y;
      }
    }
    for (int a = 0; a < 3; a++) {
      back[a] = dir[a] * distance;
    }
  }

  /** The unit ray direction of pixel (col, row) into {@code out} ({@link #dir()} for orthographic cameras). */
  public void rayDirection(int col, int row, double[] out) {
    if (kind == Kind.ORTHOGRAPHIC) {
      System.arraycopy(dir, 0, out, 0, 3);
      return;
    }
    double x = ((col + 0.5) * 2 / pixelsX - 1) * width;
    double y = (1 - (row + 0.5) * 2 / pixelsY) * height;
    double n = 0;
    for (int a = 0; a < 3; a++) {
      out[a] = dir[a] + right[a] * x + up[a] * y;
      n += out[a] * out[a];
    }
    n = Math.sqrt(n);
    for (int a = 0; a < 3; a++) {
      out[a] /= n;
    }
  }

  /**
   * Fractional (col, row) of a world point's projection (pixel centres at integers).
   *
   * @return false when the point lies on or behind the eye's plane (perspective), so it has no projection
   */
  public boolean project(double[] p, double[] out) {
    if (kind == Kind.PERSPECTIVE) {
      double x = 0;
      double y = 0;
      double z = 0;
      for (int a = 0; a < 3; a++) {
        double v = p[a] - (centre[a] - dir[a] * distance);
        x += right[a] * v;
        y += up[a] * v;
        z += dir[a] * v;
      }
      if (!(z > 0)) {
        return false;
      }
      out[0] = ((x / z) / width + 1) * pixelsX / 2 - 0.5;
      out[1] = (1 - (y / z) / height) * pixelsY / 2 - 0.5;
      return true;
    }
    double x = 0;
    double y = 0;
    for (int a = 0; a < 3; a++) {
      x += right[a] * (p[a] - centre[a]);
      y += up[a] * (p[a] - centre[a]);
    }
    out[0] = (x + width / 2) / pixelWidth - 0.5;
    out[1] = (height / 2 - y) / pixelHeight - 0.5;
    return true;
  }

  /** Distance of a world point along the view direction from the eye (or the rays' origin plane). */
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
