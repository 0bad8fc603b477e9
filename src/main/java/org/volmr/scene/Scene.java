package org.volmr.scene;

import com.fasterxml.jackson.annotation.JsonIgnore;
import com.fasterxml.jackson.annotation.JsonIgnoreProperties;
import com.fasterxml.jackson.annotation.JsonInclude;
import com.fasterxml.jackson.databind.ObjectMapper;
import java.io.IOException;
import org.volmr.volume.VolumeMeta;

/**
 * What one render needs, and nothing more: projection, sampling, cameras per frame and (for DVR
 * only) the transfer function. Serialised as JSON into the job configuration; the CLI flags fill
 * it. Step sizes are in voxels of the smallest spacing.
 */
@JsonInclude(JsonInclude.Include.NON_NULL)
public final class Scene {
  private static final ObjectMapper JSON = new ObjectMapper();

  /** Optional: the bricked volume directory this scene renders (used by {@code tradeoff SCENE.json}). */
  public String volume;
  public String projection = "mip";
  public String interpolation = "trilinear";
  /** Sample spacing along each ray in voxels (of the smallest spacing). */
  public double step = 0.5;
  /** Image size; 0 means the default for the view (see {@link Camera#defaultSize}). */
  public int width;
  public int height;
  public String view = "+z";
  public int frames = 1;
  /** Total azimuth turned over all frames, degrees: frame i looks from view turned by i * orbit / frames. */
  public double orbit;
  public double zoom = 1.0;
  /** 2D scale S >= 1: the job renders at 1/S of the output size and the images are scaled up bilinearly. */
  public double scale = 1.0;
  /** {@code orthographic} or {@code perspective}. */
  public String camera = "orthographic";
  /** Perspective: vertical field of view, degrees. */
  public double fov = 30;
  /** Look-at camera: the eye (world coordinates); null uses {@link #view}. */
  public double[] eye;
  /** Look-at camera: the point looked at; null is the volume's centre. */
  public double[] center;
  /** Look-at camera: the up vector; null is +z (or -y when looking along z). */
  public double[] up;
  /** Clipping: depths along the view direction from the eye; samples outside [near, far) are skipped. */
  public double near;
  /** Far clipping depth; null means none. */
  public Double far;
  /** Isosurface value (value units); null is the middle of the volume's value range. */
  public Double iso;
  /** Slice projection: offset of the slice plane from the centre along the view direction, world units. */
  public double slice;
  /** {@code buffer} (filtering in the kernel, exact) or {@code image} (3D image and the device's sampler). */
  public String sampler = "buffer";
  /** {@code raycast} (samples on each ray's lattice) or {@code planecut} (samples on view-aligned planes). */
  public String algorithm = "raycast";
  /** DVR: a ray segment stops once its accumulated opacity reaches this (1 disables early termination). */
  public double ertThreshold = 0.999;
  /** DVR: null means {@link TransferFunction#defaultRamp()}. */
  public TransferFunction transferFunction;
  /** DVR: background colour the image is composited over. */
  public double[] background = {0, 0, 0};
  /** DVR: value range [lo, hi] a normalized transfer function spans; null is the volume's value range. */
  public double[] window;
  /** Flythrough: cameras at key frames, interpolated linearly in between (eye, center, up). */
  public java.util.List<Keyframe> keyframes;
  /** A sweep of one parameter over the frames, from {@code from} at frame 0 to {@code to} at the last. */
  public Sweep sweep;

  /** One key camera of a flythrough. */
  @JsonInclude(JsonInclude.Include.NON_NULL)
  public static final class Keyframe {
    public int frame;
    public double[] eye;
    public double[] center;
    public double[] up;
  }

  /** A parameter swept linearly over the frames: {@code iso}, {@code slice} or {@code window} ([lo, hi]). */
  @JsonInclude(JsonInclude.Include.NON_NULL)
  public static final class Sweep {
    public String parameter;
    public double[] from;
    public double[] to;
  }

  /** Files written per frame, any of {@code png}, {@code pfm}, {@code depth} (isosurfaces only); nothing else is computed. */
  public java.util.List<String> outputs = new java.util.ArrayList<>(java.util.List.of("png", "pfm", "depth"));

  /** Whether the frame file kind ({@code png}, {@code pfm}, {@code depth}) is wanted. */
  public boolean wants(String output) {
    return outputs.contains(output);
  }

  /** PNG bits per channel: 8 or 16. */
  public int pngBits = 8;
  /** PNG with an alpha channel (DVR opacity, or coverage), DVR colour not composited over the background. */
  public boolean transparent;

  @JsonIgnore
  public Projection projectionMode() {
    return Projection.parse(projection);
  }

  @JsonIgnore
  public Interpolation interpolationMode() {
    return Interpolation.parse(interpolation);
  }

  @JsonIgnore
  public Camera.Kind cameraKind() {
    return Camera.Kind.parse(camera);
  }

  /** Whether samples lie on view-aligned planes (plane cutting) rather than on each ray's lattice. */
  @JsonIgnore
  public boolean planeCutting() {
    switch (algorithm == null ? "" : algorithm) {
      case "raycast":
        return false;
      case "planecut":
        return true;
      default:
        throw new IllegalArgumentException("unknown algorithm '" + algorithm + "': expected raycast or planecut");
    }
  }

  /** The isosurface value for a volume: {@link #iso}, or the middle of its value range. */
  public double isoValue(VolumeMeta meta) {
    return iso != null ? iso : 0.5 * (meta.valueRange[0] + meta.valueRange[1]);
  }

  /** Whether voxels are read through OpenCL images and the device's sampler. */
  @JsonIgnore
  public boolean imageSampler() {
    switch (sampler == null ? "" : sampler) {
      case "buffer":
        return false;
      case "image":
        if (interpolationMode() == Interpolation.CUBIC) {
          throw new IllegalArgumentException("sampler image filters nearest or trilinear only, not cubic");
        }
        return true;
      default:
        throw new IllegalArgumentException("unknown sampler '" + sampler + "': expected buffer or image");
    }
  }

  /** Far clipping depth (infinite when unset). */
  @JsonIgnore
  public double farDepth() {
    return far == null ? Double.POSITIVE_INFINITY : far;
  }

  /** Checks every field; messages name the field. */
  public Scene validate() {
    Projection p = projectionMode();
    interpolationMode();
    ViewSpec.parse(view);
    if (!(step > 0) || !Double.isFinite(step)) {
      throw new IllegalArgumentException("step must be a positive number of voxels, got " + step);
    }
    if (width < 0 || height < 0 || (width == 0) != (height == 0)) {
      throw new IllegalArgumentException("size must be WxH with both at least 1, got " + width + "x" + height);
    }
    if ((long) width * height > 1L << 28) {
      throw new IllegalArgumentException("size " + width + "x" + height + " is more than 2^28 pixels");
    }
    if (frames < 1) {
      throw new IllegalArgumentException("frames must be at least 1, got " + frames);
    }
    if (!Double.isFinite(orbit)) {
      throw new IllegalArgumentException("orbit must be finite, got " + orbit);
    }
    if (!(scale >= 1) || !Double.isFinite(scale)) {
      throw new IllegalArgumentException("scale must be >= 1, got " + scale);
    }
    if (!(zoom > 0) || !Double.isFinite(zoom)) {
      throw new IllegalArgumentException("zoom must be positive, got " + zoom);
    }
    if (!(ertThreshold > 0 && ertThreshold <= 1)) {
      throw new IllegalArgumentException("ertThreshold must lie in (0, 1], got " + ertThreshold);
    }
    Camera.Kind kind = cameraKind();
    planeCutting();
    imageSampler();
    if (kind == Camera.Kind.PERSPECTIVE && !(fov > 0 && fov < 180)) {
      throw new IllegalArgumentException("fov must lie in (0, 180) degrees, got " + fov);
    }
    checkPoint("eye", eye);
    checkPoint("center", center);
    checkPoint("up", up);
    if (center != null && eye == null) {
      throw new IllegalArgumentException("center needs eye: give both for a look-at camera");
    }
    if (iso != null && !Double.isFinite(iso)) {
      throw new IllegalArgumentException("iso must be finite, got " + iso);
    }
    if (!Double.isFinite(slice)) {
      throw new IllegalArgumentException("slice must be finite, got " + slice);
    }
    if (!(near >= 0) || !Double.isFinite(near)) {
      throw new IllegalArgumentException("near must be a finite depth >= 0, got " + near);
    }
    if (far != null && !(far > near)) {
      throw new IllegalArgumentException("far must exceed near (" + near + "), got " + far);
    }
    if (background == null || background.length != 3) {
      throw new IllegalArgumentException("background must be [r, g, b]");
    }
    for (double c : background) {
      if (!(c >= 0 && c <= 1)) {
        throw new IllegalArgumentException("background components must lie in [0, 1], got " + c);
      }
    }
    if (window != null && (window.length != 2 || !Double.isFinite(window[0]) || !(window[1] > window[0]))) {
      throw new IllegalArgumentException("window must be [lo, hi] with lo < hi");
    }
    if (keyframes != null) {
      if (keyframes.isEmpty()) {
        throw new IllegalArgumentException("keyframes must hold at least one key camera");
      }
      for (int i = 0; i < keyframes.size(); i++) {
        Keyframe k = keyframes.get(i);
        if (k.eye == null) {
          throw new IllegalArgumentException("keyframes[" + i + "].eye is missing");
        }
        checkPoint("keyframes[" + i + "].eye", k.eye);
        checkPoint("keyframes[" + i + "].center", k.center);
        checkPoint("keyframes[" + i + "].up", k.up);
        if (k.frame < 0 || (i > 0 && k.frame <= keyframes.get(i - 1).frame)) {
          throw new IllegalArgumentException("keyframes[" + i + "].frame must be >= 0 and above the previous key's");
        }
      }
    }
    if (sweep != null) {
      int n = "window".equals(sweep.parameter) ? 2 : 1;
      if (!"iso".equals(sweep.parameter) && !"slice".equals(sweep.parameter) && !"window".equals(sweep.parameter)) {
        throw new IllegalArgumentException("sweep.parameter is '" + sweep.parameter + "', expected iso, slice or window");
      }
      if (sweep.from == null || sweep.to == null || sweep.from.length != n || sweep.to.length != n) {
        throw new IllegalArgumentException("sweep.from and sweep.to must hold " + n + " number" + (n == 1 ? "" : "s")
            + " for " + sweep.parameter);
      }
    }
    if (outputs == null || outputs.isEmpty()) {
      throw new IllegalArgumentException("outputs must name at least one of png, pfm, depth");
    }
    for (String o : outputs) {
      if (!"png".equals(o) && !"pfm".equals(o) && !"depth".equals(o)) {
        throw new IllegalArgumentException("outputs holds '" + o + "': expected png, pfm or depth");
      }
    }
    if (outputs.size() == 1 && "depth".equals(outputs.get(0)) && p != Projection.ISO) {
      throw new IllegalArgumentException("outputs asks only for depth, which only --projection iso writes");
    }
    if (pngBits != 8 && pngBits != 16) {
      throw new IllegalArgumentException("pngBits must be 8 or 16, got " + pngBits);
    }
    if (p == Projection.DVR && transferFunction != null) {
      transferFunction.validate("transferFunction");
    }
    return this;
  }

  private static void checkPoint(String field, double[] p) {
    if (p == null) {
      return;
    }
    if (p.length != 3 || !Double.isFinite(p[0]) || !Double.isFinite(p[1]) || !Double.isFinite(p[2])) {
      throw new IllegalArgumentException(field + " must be three finite numbers X,Y,Z");
    }
  }

  /** The view of frame {@code i}. */
  public ViewSpec view(int frame) {
    ViewSpec v = ViewSpec.parse(view);
    return frames == 1 ? v : v.turned(orbit * frame / frames);
  }

  /** The resolved camera of frame {@code i} for a volume. */
  public Camera camera(int frame, VolumeMeta meta) {
    int[] size = imageSize(meta);
    double[] lo = boxLo(meta);
    double[] hi = boxHi(meta);
    Camera.Kind kind = cameraKind();
    double[] eye = this.eye;
    double[] center = this.center;
    double[] up = this.up;
    double orbit = this.orbit;
    if (keyframes != null) {
      Keyframe[] k = keyAround(frame);
      double w = k[1].frame == k[0].frame ? 0 : (frame - k[0].frame) / (double) (k[1].frame - k[0].frame);
      eye = lerp(k[0].eye, k[1].eye, w);
      center = k[0].center == null || k[1].center == null ? null : lerp(k[0].center, k[1].center, w);
      up = k[0].up == null || k[1].up == null ? null : lerp(k[0].up, k[1].up, w);
      orbit = 0;
    }
    if (eye != null) {
      double[] c = center != null ? center.clone() : new double[] {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
      double[] e = eye.clone();
      if (frames > 1 && orbit != 0) {
        // orbit: the eye turns about the +z axis through the centre
        double ang = Math.toRadians(orbit * frame / frames);
        double dx = e[0] - c[0];
        double dy = e[1] - c[1];
        e[0] = c[0] + dx * Math.cos(ang) - dy * Math.sin(ang);
        e[1] = c[1] + dx * Math.sin(ang) + dy * Math.cos(ang);
      }
      double[] u = up;
      if (u == null) {
        double[] f = {c[0] - e[0], c[1] - e[1], c[2] - e[2]};
        double n = Math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
        u = Math.abs(f[2]) > (1 - 1e-12) * n ? new double[] {0, -1, 0} : new double[] {0, 0, 1};
      }
      return Camera.lookAt(kind, e, c, u, fov, lo, hi, size[0], size[1], zoom);
    }
    ViewSpec v = view(frame);
    if (kind == Camera.Kind.PERSPECTIVE) {
      return Camera.perspective(v, fov, lo, hi, size[0], size[1], zoom);
    }
    return Camera.frame(v, lo, hi, size[0], size[1], zoom);
  }

  /** The key cameras before and after {@code frame} (the same one twice outside the keys). */
  private Keyframe[] keyAround(int frame) {
    Keyframe prev = keyframes.get(0);
    if (frame <= prev.frame) {
      return new Keyframe[] {prev, prev};
    }
    for (Keyframe k : keyframes) {
      if (k.frame >= frame) {
        return new Keyframe[] {prev, k};
      }
      prev = k;
    }
    return new Keyframe[] {prev, prev};
  }

  private static double[] lerp(double[] a, double[] b, double w) {
    return new double[] {a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w, a[2] + (b[2] - a[2]) * w};
  }

  /** The swept value(s) at {@code frame}, or null when {@code parameter} is not swept. */
  private double[] swept(String parameter, int frame) {
    if (sweep == null || !parameter.equals(sweep.parameter)) {
      return null;
    }
    double w = frames > 1 ? frame / (double) (frames - 1) : 0;
    double[] v = new double[sweep.from.length];
    for (int i = 0; i < v.length; i++) {
      v[i] = sweep.from[i] + (sweep.to[i] - sweep.from[i]) * w;
    }
    return v;
  }

  /** Isosurface value of a frame: swept, {@link #iso}, or the middle of the volume's value range. */
  public double isoValue(VolumeMeta meta, int frame) {
    double[] s = swept("iso", frame);
    return s != null ? s[0] : isoValue(meta);
  }

  /** Slice offset of a frame (swept or {@link #slice}). */
  public double sliceOffset(int frame) {
    double[] s = swept("slice", frame);
    return s != null ? s[0] : slice;
  }

  /** Value range a normalized transfer function spans in a frame: swept, {@link #window} or the volume's range. */
  public double[] window(VolumeMeta meta, int frame) {
    double[] s = swept("window", frame);
    if (s != null) {
      return s;
    }
    return window != null ? window.clone() : meta.valueRange.clone();
  }

  /** The frame's transfer function resolved to control points in value units (DVR). */
  public double[][] transferPoints(VolumeMeta meta, int frame) {
    double[] w = window(meta, frame);
    return transferFunctionOrDefault().resolve(w[0], w[1]);
  }

  /** Rendered width and height: the output size divided by the 2D scale (rounded up). */
  public int[] imageSize(VolumeMeta meta) {
    int[] out = outputSize(meta);
    if (scale == 1) {
      return out;
    }
    return new int[] {(int) Math.ceil(out[0] / scale), (int) Math.ceil(out[1] / scale)};
  }

  /** Output image width and height for a volume (the same for all frames). */
  public int[] outputSize(VolumeMeta meta) {
    if (width > 0) {
      return new int[] {width, height};
    }
    if (eye != null || cameraKind() == Camera.Kind.PERSPECTIVE) {
      int m = Math.max(meta.dims[0], Math.max(meta.dims[1], meta.dims[2]));
      return new int[] {m, m};
    }
    return Camera.defaultSize(ViewSpec.parse(view), meta.dims);
  }

  /** DVR transfer function (the default ramp when none was given). */
  public TransferFunction transferFunctionOrDefault() {
    return transferFunction != null ? transferFunction : TransferFunction.defaultRamp();
  }

  /** Sample spacing in world units. */
  public double worldStep(VolumeMeta meta) {
    return step * meta.minSpacing();
  }

  /** World coordinates of the volume's low corner: {@code -0.5 * spacing}. */
  public static double[] boxLo(VolumeMeta meta) {
    double[] lo = new double[3];
    for (int a = 0; a < 3; a++) {
      lo[a] = -0.5 * meta.spacing[a];
    }
    return lo;
  }

  /** World coordinates of the volume's high corner: {@code (dim - 0.5) * spacing}. */
  public static double[] boxHi(VolumeMeta meta) {
    double[] hi = new double[3];
    for (int a = 0; a < 3; a++) {
      hi[a] = (meta.dims[a] - 0.5) * meta.spacing[a];
    }
    return hi;
  }

  public String toJson() {
    try {
      return JSON.writeValueAsString(this);
    } catch (IOException e) {
      throw new IllegalStateException("scene cannot be serialised", e);
    }
  }

  public static Scene fromJson(String json) throws IOException {
    return JSON.readValue(json, Scene.class).validate();
  }

  /**
   * Reads a scene file: the fields of this class as JSON (unknown fields rejected, so a typo is
   * reported rather than ignored); a bad value fails naming the file and the field.
   */
  public static Scene read(java.io.InputStream in, String name) throws IOException {
    Scene s;
    try {
      s = JSON.readerFor(Scene.class).with(com.fasterxml.jackson.databind.DeserializationFeature.FAIL_ON_UNKNOWN_PROPERTIES)
          .readValue(in);
    } catch (com.fasterxml.jackson.databind.exc.UnrecognizedPropertyException e) {
      throw new IllegalArgumentException(name + ": unknown scene field '" + e.getPropertyName() + "' (known: "
          + e.getKnownPropertyIds() + ")", e);
    } catch (com.fasterxml.jackson.databind.JsonMappingException e) {
      StringBuilder path = new StringBuilder();
      for (com.fasterxml.jackson.databind.JsonMappingException.Reference r : e.getPath()) {
        if (r.getFieldName() != null) {
          path.append(path.length() == 0 ? "" : ".").append(r.getFieldName());
        } else if (r.getIndex() >= 0) {
          path.append('[').append(r.getIndex()).append(']');
        }
      }
      String field = path.length() == 0 ? "" : " in field '" + path + "'";
      throw new IllegalArgumentException(name + ": bad value" + field + ": " + e.getOriginalMessage(), e);
    } catch (com.fasterxml.jackson.core.JacksonException e) {
      throw new IOException(name + ": not a scene file: " + e.getOriginalMessage(), e);
    }
    try {
      return s.validate();
    } catch (IllegalArgumentException e) {
      throw new IllegalArgumentException(name + ": " + e.getMessage(), e);
    }
  }
}
