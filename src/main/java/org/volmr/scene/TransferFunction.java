package org.volmr.scene;

import org.volmr.config.Echo;
import com.fasterxml.jackson.annotation.JsonIgnore;
import com.fasterxml.jackson.annotation.JsonProperty;
import java.io.IOException;
import java.io.InputStream;
import java.util.ArrayList;
import java.util.List;

/**
 * A 1D transfer function: control points (value, r, g, b, opacity), piecewise linear between
 * them, constant beyond the first and last. Colours and opacities lie in [0, 1]. The opacity of a
 * point is the opacity of a slab {@code unitDistance} voxels thick (of the smallest spacing), or,
 * where {@code scalarOpacityUnitDistance} is given instead, of a slab that many world units thick
 * (VTK's and 3D Slicer's scalar opacity unit distance, mm for a CT); samples {@code r} unit
 * distances apart ({@link #opacityRatio}) get {@code 1 - (1 - a)^r}, computed as
 * {@code -expm1(r * log1p(-a))}. With {@code space = "normalized"} values are fractions of the
 * volume's value range.
 *
 * <p>File format (JSON): {@code {"space": "value"|"normalized", "unitDistance": 1.0,
 * "points": [{"value": v, "color": [r, g, b], "opacity": a}, ...]}}, or
 * {@code "scalarOpacityUnitDistance": D} in place of {@code unitDistance}, and optionally
 * {@code "shade": true|false}, {@code "shading": {"ambient": A, "diffuse": D, "specular": S,
 * "specularPower": P}} ({@link ShadingParams}) and {@code "gradientOpacity": [{"magnitude": g,
 * "opacity": o}, ...]} (see {@link Shading}: the scene's fields and flags override these).
 */
public final class TransferFunction {
  /** Control points a transfer function may hold (presets hold a few dozen). */
  public static final int MAX_POINTS = 4096;

  /** One control point. */
  public static final class Point {
    public double value;
    public double[] color;
    public double opacity;

    public Point() {}

    public Point(double value, double r, double g, double b, double opacity) {
      this.value = value;
      this.color = new double[] {r, g, b};
      this.opacity = opacity;
    }
  }

  @JsonProperty
  public String space = "value";
  @JsonProperty
  public double unitDistance = 1.0;
  /**
   * The unit distance in world units (VTK's and 3D Slicer's scalar opacity unit distance: mm for a
   * CT), so that the opacity per world unit is the same whatever the volume's spacing; null (the
   * default, kept out of the JSON written) leaves it to {@link #unitDistance}, in voxels. A file
   * gives one of the two; with this one given, {@link #unitDistance} keeps its default 1.
   */
  @JsonProperty
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public Double scalarOpacityUnitDistance;

  /** The file fields that give the unit distance, of which a file gives at most one. */
  private static final String UNIT_FIELDS = "unitDistance (voxels) or scalarOpacityUnitDistance (world units)";

  /**
   * The exponent of the opacity correction for samples {@code step} voxels of the smallest spacing
   * apart, {@code minSpacing} world units each: the step in unit distances. The one place the two
   * ways of giving the unit distance are resolved, for every renderer.
   */
  public double opacityRatio(double step, double minSpacing) {
    if (scalarOpacityUnitDistance == null) {
      return step / unitDistance;
    }
    return step * minSpacing / scalarOpacityUnitDistance;
  }
  /**
   * How samples are classified: {@code post} (the default: the function evaluated at each sample,
   * its opacity corrected for the step) or {@code preintegrated} (the function integrated along the
   * segment between consecutive samples, Engel et al. 2001: {@code org.volmr.render.PreIntegration});
   * null is {@code post} (and keeps the field out of the JSON written, as files before it had none).
   */
  @JsonProperty
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public String integration;

  /** {@link #integration}, null read as {@link #POST}. */
  public String integrationMode() {
    return integration == null ? POST : integration;
  }

  /** {@link #integration}: the function evaluated at each sample. */
  public static final String POST = "post";
  /** {@link #integration}: the function integrated along each segment between samples. */
  public static final String PREINTEGRATED = "preintegrated";
  @JsonProperty
  @com.fasterxml.jackson.databind.annotation.JsonDeserialize(using = PointsReader.class)
  public List<Point> points = new ArrayList<>();

  /** DVR: whether samples are lit ({@link Shading}); null is not given (off unless the scene turns it on). */
  @JsonProperty
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public Boolean shade;

  /** DVR: the light coefficients; null (or a null field) is not given. */
  @JsonProperty
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public ShadingParams shading;

  /**
   * DVR: opacity as a function of the gradient magnitude (value units per world unit; fractions of
   * the window per world unit with {@code space = "normalized"}), piecewise linear between the points,
   * constant beyond the first and last, multiplied into the scalar opacity; null is none (1 everywhere).
   */
  @JsonProperty
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public List<GradientPoint> gradientOpacity;

  /** One point of {@link #gradientOpacity}. */
  public static final class GradientPoint {
    public Double magnitude;
    public Double opacity;

    public GradientPoint() {}

    public GradientPoint(double magnitude, double opacity) {
      this.magnitude = magnitude;
      this.opacity = opacity;
    }
  }

  /** Points as read from a file: at most {@code MAX_POINTS + 1} kept, all counted. */
  static final class ReadPoints extends ArrayList<Point> {
    private static final long serialVersionUID = 1L;
    long inFile;
  }

  /**
   * Reads a points array making at most {@code MAX_POINTS + 1} Point objects: the rest are only
   * counted (skipped token by token), so a file of a million points costs no million objects and
   * {@link #validate} still names how many it held.
   */
  static final class PointsReader extends com.fasterxml.jackson.databind.JsonDeserializer<List<Point>> {
    @Override
    public List<Point> deserialize(com.fasterxml.jackson.core.JsonParser p,
        com.fasterxml.jackson.databind.DeserializationContext ctxt) throws IOException {
      if (!p.isExpectedStartArrayToken()) {
        return ctxt.reportInputMismatch(List.class, "points must be an array of {value, color, opacity}");
      }
      ReadPoints out = new ReadPoints();
      com.fasterxml.jackson.core.JsonToken t;
      while ((t = p.nextToken()) != com.fasterxml.jackson.core.JsonToken.END_ARRAY) {
        out.inFile++;
        if (out.size() > MAX_POINTS) {
          p.skipChildren();
        } else if (t == com.fasterxml.jackson.core.JsonToken.VALUE_NULL) {
          out.add(null);
        } else {
          try {
            out.add(ctxt.readValue(p, Point.class));
          } catch (com.fasterxml.jackson.databind.JsonMappingException e) {
            throw com.fasterxml.jackson.databind.JsonMappingException.wrapWithPath(e, out, out.size());
          }
        }
      }
      return out;
    }
  }

  /**
   * The default used without {@code --tf}: over the value range [lo, hi], transparent below 20%,
   * blue at 20%, orange with opacity 0.05 at 60%, white with opacity 0.3 at the maximum.
   */
  /** A deep copy. */
  public TransferFunction copy() {
    TransferFunction t = new TransferFunction();
    t.space = space;
    t.unitDistance = unitDistance;
    t.scalarOpacityUnitDistance = scalarOpacityUnitDistance;
    t.integration = integration;
    t.shade = shade;
    t.shading = shading == null ? null : shading.copy();
    if (gradientOpacity != null) {
      t.gradientOpacity = new ArrayList<>();
      for (GradientPoint g : gradientOpacity) {
        GradientPoint c = null;
        if (g != null) {
          c = new GradientPoint();
          c.magnitude = g.magnitude;
          c.opacity = g.opacity;
        }
        t.gradientOpacity.add(c);
      }
    }
    if (points == null) {
      t.points = null;
      return t;
    }
    for (Point p : points) {
      if (p == null) {
        t.points.add(null);
        continue;
      }
      Point q = new Point();
      q.value = p.value;
      q.color = p.color == null ? null : p.color.clone();
      q.opacity = p.opacity;
      t.points.add(q);
    }
    return t;
  }

  public static TransferFunction defaultRamp() {
    TransferFunction tf = new TransferFunction();
    tf.space = "normalized";
    tf.points.add(new Point(0.0, 0, 0, 0, 0));
    tf.points.add(new Point(0.2, 0.23, 0.30, 0.75, 0));
    tf.points.add(new Point(0.6, 0.90, 0.55, 0.25, 0.05));
    tf.points.add(new Point(1.0, 1, 1, 1, 0.3));
    return tf;
  }

  /**
   * Reads and validates a transfer-function file, as a scene file is read ({@link SceneJson}): every
   * fault of its content is an {@link IllegalArgumentException} naming the file.
   */
  public static TransferFunction read(InputStream in, String name) throws IOException {
    byte[] bytes = SceneJson.readBytes(in, name);
    TransferFunction tf = SceneJson.parse(bytes, name, TransferFunction.class);
    java.util.List<String> fields = SceneJson.fieldNames(bytes);
    if (fields.contains("unitDistance") && fields.contains("scalarOpacityUnitDistance")) {
      throw new IllegalArgumentException(name + ": gives both unitDistance and scalarOpacityUnitDistance, give one: "
          + UNIT_FIELDS);
    }
    tf.validate(name);
    return tf;
  }

  /** Checks every field; the message names {@code source} and the bad field. */
  public void validate(String source) {
    if (!"value".equals(space) && !"normalized".equals(space)) {
      throw new IllegalArgumentException(source + ": space is " + Echo.quote(space) + ", expected value or normalized");
    }
    if (!(unitDistance > 0) || !Double.isFinite(unitDistance)) {
      throw new IllegalArgumentException(source + ": unitDistance must be positive, got " + unitDistance);
    }
    if (scalarOpacityUnitDistance != null) {
      if (!(scalarOpacityUnitDistance > 0) || !Double.isFinite(scalarOpacityUnitDistance)) {
        throw new IllegalArgumentException(source + ": scalarOpacityUnitDistance must be positive, got "
            + scalarOpacityUnitDistance);
      }
      if (unitDistance != 1.0) {
        throw new IllegalArgumentException(source + ": unitDistance " + unitDistance + " and scalarOpacityUnitDistance "
            + scalarOpacityUnitDistance + " both given, give one: " + UNIT_FIELDS);
      }
    }
    if (integration != null && !POST.equals(integration) && !PREINTEGRATED.equals(integration)) {
      throw new IllegalArgumentException(source + ": integration is " + Echo.quote(integration) + ", expected " + POST
          + " or " + PREINTEGRATED);
    }
    if (points == null || points.isEmpty()) {
      throw new IllegalArgumentException(source + ": points must hold at least one control point");
    }
    long count = points instanceof ReadPoints ? ((ReadPoints) points).inFile : points.size();
    if (count > MAX_POINTS) {
      throw new IllegalArgumentException(source + ": points holds " + count + " control points, at most "
          + MAX_POINTS + " are allowed");
    }
    for (int i = 0; i < points.size(); i++) {
      Point p = points.get(i);
      String at = source + ": points[" + i + "]";
      if (p == null) {
        throw new IllegalArgumentException(at + " is null, expected {value, color, opacity}");
      }
      if (!Double.isFinite(p.value)) {
        throw new IllegalArgumentException(at + ".value must be finite");
      }
      if (i > 0 && p.value < points.get(i - 1).value) {
        throw new IllegalArgumentException(at + ".value " + p.value + " is below the previous point's " + points.get(i - 1).value);
      }
      if (p.color == null || p.color.length != 3) {
        throw new IllegalArgumentException(at + ".color must be [r, g, b]");
      }
      for (double c : p.color) {
        if (!(c >= 0 && c <= 1)) {
          throw new IllegalArgumentException(at + ".color components must lie in [0, 1], got " + c);
        }
      }
      if (!(p.opacity >= 0 && p.opacity <= 1)) {
        throw new IllegalArgumentException(at + ".opacity must lie in [0, 1], got " + p.opacity);
      }
    }
    if (shading != null) {
      shading.validate(source + ": shading");
    }
    if (gradientOpacity != null) {
      validateGradientOpacity(source);
    }
  }

  private void validateGradientOpacity(String source) {
    if (gradientOpacity.isEmpty()) {
      throw new IllegalArgumentException(source + ": gradientOpacity must hold at least one point "
          + "{\"magnitude\": g, \"opacity\": o}, or be left out");
    }
    if (gradientOpacity.size() > MAX_POINTS) {
      throw new IllegalArgumentException(source + ": gradientOpacity holds " + gradientOpacity.size() + " points, at most "
          + MAX_POINTS + " are allowed");
    }
    for (int i = 0; i < gradientOpacity.size(); i++) {
      GradientPoint g = gradientOpacity.get(i);
      String at = source + ": gradientOpacity[" + i + "]";
      if (g == null) {
        throw new IllegalArgumentException(at + " is null, expected {magnitude, opacity}");
      }
      if (g.magnitude == null || g.opacity == null) {
        throw new IllegalArgumentException(at + " needs both magnitude and opacity");
      }
      if (!(g.magnitude >= 0)) {
        throw new IllegalArgumentException(at + ".magnitude must be >= 0, got " + g.magnitude);
      }
      if (i > 0 && !(g.magnitude > gradientOpacity.get(i - 1).magnitude)) {
        throw new IllegalArgumentException(at + ".magnitude " + g.magnitude + " must exceed the previous point's "
            + gradientOpacity.get(i - 1).magnitude);
      }
      if (!(g.opacity >= 0 && g.opacity <= 1)) {
        throw new IllegalArgumentException(at + ".opacity must lie in [0, 1], got " + g.opacity);
      }
    }
  }

  /**
   * {@link #gradientOpacity} as rows (magnitude in value units per world unit, opacity) for a window
   * [lo, hi]: a normalized function's magnitudes are fractions of hi - lo; null when there is none.
   */
  @JsonIgnore
  public double[][] resolveGradientOpacity(double lo, double hi) {
    if (!weighsGradient()) {
      return null;
    }
    boolean norm = "normalized".equals(space);
    double[][] out = new double[gradientOpacity.size()][];
    for (int i = 0; i < out.length; i++) {
      GradientPoint g = gradientOpacity.get(i);
      double m = norm ? g.magnitude * (hi - lo) : g.magnitude;
      out[i] = new double[] {Math.min(Double.MAX_VALUE, m), g.opacity};
    }
    return out;
  }

  /**
   * Whether the gradient opacity changes any sample's opacity: given, with some point below 1. A
   * gradient opacity of 1 at every magnitude (every one of Slicer's presets has one) multiplies by 1,
   * so it needs no gradient, no extra ghost voxel, and composes with pre-integration.
   */
  @JsonIgnore
  public boolean weighsGradient() {
    if (gradientOpacity == null) {
      return false;
    }
    for (GradientPoint g : gradientOpacity) {
      if (g.opacity != 1) {
        return true;
      }
    }
    return false;
  }

  /** Control points in value units for a volume whose values span [lo, hi]: rows of (v, r, g, b, a). */
  @JsonIgnore
  public double[][] resolve(double lo, double hi) {
    double[][] out = new double[points.size()][];
    boolean norm = "normalized".equals(space);
    for (int i = 0; i < out.length; i++) {
      Point p = points.get(i);
      double v = norm ? lo + p.value * (hi - lo) : p.value;
      if (norm && !Double.isFinite(v)) {
        // a window wider than double's range (e.g. +-1e308): the same point without forming hi - lo
        v = lo * (1 - p.value) + hi * p.value;
      }
      v = Math.max(-Double.MAX_VALUE, Math.min(Double.MAX_VALUE, v));
      out[i] = new double[] {v, p.color[0], p.color[1], p.color[2], p.opacity};
    }
    return out;
  }

  /**
   * Evaluates resolved control points at {@code v} into {@code rgba}, exactly as the kernel does:
   * below the first and above the last point constant, linear in between.
   */
  public static void evaluate(double[][] pts, double v, double[] rgba) {
    int n = pts.length;
    if (v <= pts[0][0]) {
      copy(pts[0], rgba);
      return;
    }
    if (v >= pts[n - 1][0]) {
      copy(pts[n - 1], rgba);
      return;
    }
    int j = 0;
    while (j + 1 < n && pts[j + 1][0] <= v) {
      j++;
    }
    double[] a = pts[j];
    double[] b = pts[j + 1];
    double span = b[0] - a[0];
    double t = span > 0 ? (v - a[0]) / span : 1;
    if (Double.isInfinite(span)) {
      // points at both ends of double's range
      t = (0.5 * v - 0.5 * a[0]) / (0.5 * b[0] - 0.5 * a[0]);
    }
    for (int c = 0; c < 4; c++) {
      rgba[c] = a[c + 1] + (b[c + 1] - a[c + 1]) * t;
    }
  }

  /**
   * Resolved control points as float32 arithmetic can use them, giving the function of {@code pts}
   * (as {@link #evaluate}) at every float value: the points themselves when each is a float within
   * float's range (or a normal number, which rounds by less than 2^-24 of its magnitude), no two
   * distinct points round to the same float and no span between neighbours passes
   * {@link Float#MAX_VALUE}. Otherwise (transfer functions or windows beyond float's range, spans
   * wider than it, points closer than float's spacing near 0) the function is sampled at the floats
   * just below and above each point, at +-{@link Float#MAX_VALUE} for points beyond them, and at 0
   * inside a span wider than {@link Float#MAX_VALUE}: between such nodes the function is linear or
   * no float lies, and where it jumps (two points at one value) a node of each side is kept.
   */
  public static double[][] forFloats(double[][] pts) {
    boolean plain = true;
    for (int i = 0; i < pts.length && plain; i++) {
      double v = pts[i][0];
      double f = (float) v;
      plain = Math.abs(v) <= Float.MAX_VALUE && (f == v || Math.abs(v) >= Float.MIN_NORMAL)
          && (i == 0 || (double) (float) pts[i - 1][0] != f || pts[i - 1][0] == v)
          && (i == 0 || f - (float) pts[i - 1][0] <= Float.MAX_VALUE);
    }
    if (plain) {
      return pts;
    }
    java.util.TreeSet<Double> nodes = new java.util.TreeSet<>();
    for (double[] p : pts) {
      double v = Math.max(-Float.MAX_VALUE, Math.min(Float.MAX_VALUE, p[0]));
      float f = (float) v;
      nodes.add((double) f);
      nodes.add((double) (f < v ? Math.nextUp(f) : f > v ? Math.nextDown(f) : f));
    }
    if (nodes.first() < 0 && nodes.last() > 0 && nodes.last() - nodes.first() > Float.MAX_VALUE) {
      nodes.add(0.0);
    }
    java.util.List<double[]> out = new java.util.ArrayList<>();
    double[] rgba = new double[4];
    for (double v : nodes) {
      double[] left = leftLimit(pts, v);
      evaluate(pts, v, rgba);
      if (left != null && !java.util.Arrays.equals(left, rgba)) {
        out.add(new double[] {v, left[0], left[1], left[2], left[3]});
      }
      out.add(new double[] {v, rgba[0], rgba[1], rgba[2], rgba[3]});
    }
    return out.toArray(new double[0][]);
  }

  /** The function's limit from below at {@code v} where points jump there (two points at v), else null. */
  private static double[] leftLimit(double[][] pts, double v) {
    for (int i = 0; i + 1 < pts.length; i++) {
      if (pts[i][0] == v && pts[i + 1][0] == v) {
        if (i == 0) {
          return new double[] {pts[0][1], pts[0][2], pts[0][3], pts[0][4]};
        }
        double[] rgba = new double[4];
        evaluate(java.util.Arrays.copyOf(pts, i + 1), v, rgba);
        return rgba;
      }
    }
    return null;
  }

  private static void copy(double[] p, double[] rgba) {
    for (int c = 0; c < 4; c++) {
      rgba[c] = p[c + 1];
    }
  }
}
