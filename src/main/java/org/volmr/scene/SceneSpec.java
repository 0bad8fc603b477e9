package org.volmr.scene;

import com.fasterxml.jackson.annotation.JsonInclude;
import com.fasterxml.jackson.databind.ObjectMapper;
import java.io.IOException;

/**
 * The description of a scene as scene files and flags give it: plain, mutable fields with their
 * defaults, read and written as JSON. {@link #build} checks it and makes the immutable
 * {@link Scene} every renderer takes; a scene file is read strictly (an unknown field or a bad
 * value fails naming the file and the field).
 */
@JsonInclude(JsonInclude.Include.NON_NULL)
public final class SceneSpec {
  private static final ObjectMapper JSON = SceneJson.JSON;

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
  /**
   * Crop box: {@code [[X0, X1], [Y0, Y1], [Z0, Z1]]} in voxel index coordinates (fractions allowed),
   * the voxel centres kept: the box {@code [X0 - 0.5, X1 + 0.5]} of voxel units per axis, in world
   * units {@code [(X0 - 0.5) sx, (X1 + 0.5) sx]}; null keeps the whole volume ({@link Scene#crop}).
   */
  public double[][] crop;
  /**
   * DVR of a volume with a label map ({@code import --labels}): each label's colour, opacity and
   * visibility ({@link LabelTable}); null renders the intensities alone.
   */
  public LabelTable labels;
  /**
   * MIP, MinIP, average, sum and slices of a volume with a label map: only samples whose nearest
   * voxel's label is one of these count (the others are skipped, as samples outside the volume
   * are); null counts every sample.
   */
  public int[] maskLabels;
  /**
   * An isosurface of these labels ({@code iso} projection): the surface where their indicator (1
   * at voxels whose label is one of them, 0 elsewhere, interpolated as the scene says) crosses
   * 0.5, shaded as every isosurface is; null draws the intensity's isosurface ({@link #iso}).
   */
  public int[] isoLabels;
  /**
   * Clip planes: up to {@link Scene#MAX_CLIP_PLANES} of {@code [nx, ny, nz, d]}, each keeping the
   * half-space {@code n . p <= d} of world coordinates; null or empty keeps all ({@link Scene#clipPlanes}).
   */
  public double[][] clipPlanes;
  /**
   * Where the clip planes' coordinates live: {@code world} (null: the renderer's world, voxel
   * (i, j, k) at (i*sx, j*sy, k*sz)) or {@code patient} (RAS millimetres, through the volume's
   * affine, as the patient views; {@link Scene#clipPlanesInWorld}).
   */
  public String clipSpace;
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
  /** DVR: whether samples are lit (see {@link Shading}); null takes the transfer function's {@code shade}, else off. */
  public Boolean shade;
  /** DVR: light coefficients; a field left null takes the transfer function's, else vtkVolumeProperty's default. */
  public ShadingParams shading;
  /** DVR: the light's [azimuth, elevation], degrees relative to the view; null is the headlight [0, 0]. */
  public double[] light;
  /** DVR: background colour the image is composited over. */
  public double[] background = {0, 0, 0};
  /**
   * Value range [lo, hi]: for DVR the range a normalized transfer function spans, for the grey
   * projections (mip, minip, average, sum, slice) the range the PNG maps from black to white; null
   * is the volume's value range (a ray sum's own range for sum).
   */
  public double[] window;
  /** PNG colour map of the one-channel projections (all but DVR): {@code grey} (null) or {@code viridis}. */
  public String colormap;
  /** Frames per second of {@code movie.gif} and {@code movie.mp4} (outputs {@code gif}, {@code mp4}); null is 10. */
  public Integer fps;
  /** Flythrough: cameras at key frames, interpolated linearly in between (eye, center, up). */
  public java.util.List<Keyframe> keyframes;
  /** A sweep of one parameter over the frames, from {@code from} at frame 0 to {@code to} at the last. */
  public Sweep sweep;

  /** One key camera of a flythrough. */
  @JsonInclude(JsonInclude.Include.NON_NULL)
  public static final class Keyframe {
    /** {@link #frame} of a key that gave none: refused by the scene's check, never frame 0 by default. */
    public static final int UNSET = Integer.MIN_VALUE;
    public int frame = UNSET;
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

  /**
   * Files written: per frame any of {@code png}, {@code pfm}, {@code depth} (isosurfaces only), and
   * from the frame PNGs {@code gif} (movie.gif), {@code sheet} (sheet.png) and {@code mp4} (movie.mp4); nothing else
   * is computed.
   */
  public java.util.List<String> outputs = new java.util.ArrayList<>(java.util.List.of("png", "pfm", "depth"));

  /** PNG bits per channel: 8 or 16. */
  public int pngBits = 8;
  /** PNG with an alpha channel (DVR opacity, or coverage), DVR colour not composited over the background. */
  public boolean transparent;
  /**
   * Jitter: each ray's samples move on by a fraction of a step in [0, 1), a hash of its pixel, the
   * frame and {@link #jitterSeed} (the same whatever the bricking), which turns the wood-grain rings
   * of coarse steps into fine noise. Every projection with a lattice; not slices (one plane).
   */
  @JsonInclude(JsonInclude.Include.NON_DEFAULT) // out of the JSON unless set: existing scenes' PNG metadata unchanged
  public boolean jitter;
  /** The seed of the jitter's hash: an integer in 0..2147483647 (default 0). */
  @JsonInclude(JsonInclude.Include.NON_DEFAULT)
  public int jitterSeed;

  /** Checks every field (messages name the field) and makes the immutable scene. */
  public Scene build() {
    return new Scene(this);
  }

  /** A deep copy, field by field (nulls included). */
  public SceneSpec copy() {
    SceneSpec c = new SceneSpec();
    c.volume = volume;
    c.projection = projection;
    c.interpolation = interpolation;
    c.step = step;
    c.width = width;
    c.height = height;
    c.view = view;
    c.frames = frames;
    c.orbit = orbit;
    c.zoom = zoom;
    c.scale = scale;
    c.camera = camera;
    c.fov = fov;
    c.eye = clone(eye);
    c.center = clone(center);
    c.up = clone(up);
    c.near = near;
    c.far = far;
    c.crop = clone(crop);
    c.labels = labels == null ? null : labels.copy();
    c.maskLabels = maskLabels == null ? null : maskLabels.clone();
    c.isoLabels = isoLabels == null ? null : isoLabels.clone();
    c.clipPlanes = clone(clipPlanes);
    c.clipSpace = clipSpace;
    c.iso = iso;
    c.slice = slice;
    c.sampler = sampler;
    c.algorithm = algorithm;
    c.ertThreshold = ertThreshold;
    c.transferFunction = transferFunction == null ? null : transferFunction.copy();
    c.shade = shade;
    c.shading = shading == null ? null : shading.copy();
    c.light = clone(light);
    c.background = clone(background);
    c.window = clone(window);
    c.colormap = colormap;
    c.fps = fps;
    if (keyframes != null) {
      c.keyframes = new java.util.ArrayList<>();
      for (Keyframe k : keyframes) {
        if (k == null) {
          c.keyframes.add(null);
          continue;
        }
        Keyframe d = new Keyframe();
        d.frame = k.frame;
        d.eye = clone(k.eye);
        d.center = clone(k.center);
        d.up = clone(k.up);
        c.keyframes.add(d);
      }
    }
    if (sweep != null) {
      c.sweep = new Sweep();
      c.sweep.parameter = sweep.parameter;
      c.sweep.from = clone(sweep.from);
      c.sweep.to = clone(sweep.to);
    }
    c.outputs = outputs == null ? null : new java.util.ArrayList<>(outputs);
    c.pngBits = pngBits;
    c.transparent = transparent;
    c.jitter = jitter;
    c.jitterSeed = jitterSeed;
    return c;
  }

  private static double[] clone(double[] a) {
    return a == null ? null : a.clone();
  }

  private static double[][] clone(double[][] a) {
    if (a == null) {
      return null;
    }
    double[][] c = new double[a.length][];
    for (int i = 0; i < a.length; i++) {
      c[i] = clone(a[i]);
    }
    return c;
  }

  public String toJson() {
    try {
      return JSON.writeValueAsString(this);
    } catch (IOException e) {
      throw new IllegalStateException("scene cannot be serialised", e);
    }
  }

  /** A scene description from JSON (a job's configuration), read as a scene file is. */
  public static SceneSpec fromJson(String json) {
    return SceneJson.parse(json.getBytes(java.nio.charset.StandardCharsets.UTF_8), "scene", SceneSpec.class);
  }

  /**
   * Reads a scene file: the fields of this class as JSON (unknown fields rejected, so a typo is
   * reported rather than ignored), each value of its field's type ({@link SceneJson}); every fault
   * of the file's content is an {@link IllegalArgumentException} naming the file, the line and
   * column and the field. The values themselves are checked by {@link #build} (see {@link Scene#read}).
   */
  public static SceneSpec read(java.io.InputStream in, String name) throws IOException {
    return SceneJson.read(in, name, SceneSpec.class);
  }

  /**
   * Reads a keyframe file: a JSON array of {@code {frame, eye, center, up}} as {@link #keyframes}
   * holds, read as a scene file is, and checked as {@link Scene} checks a scene's keyframes (at
   * least one key, each with an eye, frames increasing); faults name the file.
   */
  public static java.util.List<Keyframe> readKeyframes(java.io.InputStream in, String name) throws IOException {
    java.util.List<Keyframe> keys = java.util.Arrays.asList(SceneJson.read(in, name, Keyframe[].class));
    try {
      Scene.checkKeyframes(keys, "");
    } catch (IllegalArgumentException e) {
      throw new IllegalArgumentException(name + ": " + e.getMessage(), e);
    }
    return keys;
  }
}
