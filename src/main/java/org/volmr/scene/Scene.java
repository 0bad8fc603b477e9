package org.volmr.scene;

import org.volmr.config.Echo;
import java.io.IOException;
import org.volmr.volume.VolumeMeta;

/**
 * What one render needs, and nothing more: projection, sampling, cameras per frame and (for DVR
 * only) the transfer function, as an immutable value made from a checked {@link SceneSpec}
 * ({@link SceneSpec#build}); {@link #toSpec} gives a copy to derive variants from. Its
 * requirements ({@link #requiredGhost}, {@link #requireServable}) and the rule for which fields
 * apply ({@link #uses}, {@link #unusedFields}) are methods of the scene, used alike by flags and
 * scene files. Serialised as JSON into the job configuration. Step sizes are in voxels of the
 * smallest spacing. The fields' meanings are documented on {@link SceneSpec}.
 */
public final class Scene {
  public final String volume;
  public final String projection;
  public final String interpolation;
  public final double step;
  public final int width;
  public final int height;
  public final String view;
  /**
   * The smallest sample step, voxels: 10,000 samples a voxel. A step of 1e-320 (which once hung a
   * render, found by the fuzzer) or 1e-9 would take more samples per ray than any image needs.
   */
  public static final double MIN_STEP = 1e-4;
  /**
   * The largest zoom, and 1 over it the smallest: beyond, a volume is far below a pixel or a pixel
   * far below a voxel's rounding, and a zoom of 1e-320 made the image's extent infinite.
   */
  public static final double MAX_ZOOM = 1e6;
  /** Frames one render may have: frame files are numbered with five digits (frame-00000 to frame-99999). */
  public static final int MAX_FRAMES = 100_000;

  public final int frames;
  public final double orbit;
  public final double zoom;
  public final double scale;
  public final String camera;
  public final double fov;
  private final double[] eye;
  private final double[] center;
  private final double[] up;
  public final double near;
  public final Double far;
  private final double[][] crop;
  private final LabelTable labels;
  private final int[] maskLabels;
  private final int[] isoLabels;
  private final double[][] clipPlanes;
  private final String clipSpace;
  public final Double iso;
  public final double slice;
  public final String sampler;
  public final String algorithm;
  public final double ertThreshold;
  private final TransferFunction transferFunction;
  private final Boolean shade;
  private final ShadingParams shading;
  private final double[] light;
  private final double[] background;
  private final double[] window;
  /** PNG colour map: {@code grey} or {@code viridis}. */
  public final String colormap;
  /** Frames per second of movie.gif and movie.mp4. */
  public final int fps;
  private final java.util.List<SceneSpec.Keyframe> keyframes;
  private final SceneSpec.Sweep sweep;
  private final java.util.List<String> outputs;
  public final int pngBits;
  public final boolean transparent;
  /** Whether each ray's lattice is jittered (see {@link SceneSpec#jitter}; {@link #jitters}). */
  public final boolean jitter;
  /** The jitter's seed, 0..2147483647. */
  public final int jitterSeed;
  /** This scene's own deep copy of its description; the arrays and lists above are its, never handed out. */
  private final SceneSpec spec;
  /** Where each field's value came from, as messages name it ({@link #origin}); not part of the scene's JSON. */
  private java.util.Map<String, String> origins = java.util.Map.of();

  /** Checks every field of {@code s} (messages name the field) and copies it. */
  Scene(SceneSpec s) {
    spec = s.copy();
    SceneSpec c = spec;
    volume = c.volume;
    projection = c.projection;
    interpolation = c.interpolation;
    step = c.step;
    width = c.width;
    height = c.height;
    view = c.view;
    frames = c.frames;
    orbit = c.orbit;
    zoom = c.zoom;
    scale = c.scale;
    camera = c.camera;
    fov = c.fov;
    eye = c.eye;
    center = c.center;
    up = c.up;
    near = c.near;
    far = c.far;
    crop = c.crop;
    labels = c.labels;
    maskLabels = c.maskLabels;
    isoLabels = c.isoLabels;
    clipPlanes = c.clipPlanes;
    clipSpace = c.clipSpace;
    iso = c.iso;
    slice = c.slice;
    sampler = c.sampler;
    algorithm = c.algorithm;
    ertThreshold = c.ertThreshold;
    transferFunction = c.transferFunction;
    shade = c.shade;
    shading = c.shading;
    light = c.light;
    background = c.background;
    window = c.window;
    colormap = c.colormap == null ? "grey" : c.colormap;
    fps = c.fps == null ? DEFAULT_FPS : c.fps;
    keyframes = c.keyframes == null ? null : java.util.Collections.unmodifiableList(c.keyframes);
    sweep = c.sweep;
    outputs = c.outputs == null ? null : java.util.Collections.unmodifiableList(c.outputs);
    pngBits = c.pngBits;
    transparent = c.transparent;
    jitter = c.jitter;
    jitterSeed = c.jitterSeed;
    validate();
  }

  /** A mutable copy of this scene's description. */
  public SceneSpec toSpec() {
    return spec.copy();
  }

  /**
   * This scene, its messages naming where each field's value came from: {@code origins} maps a
   * field to the flag that gave it ({@code --step}) or to its file and field ({@code scene.json:
   * field step}, {@code keys.json: keyframes}); see {@link #origin}.
   */
  public Scene withOrigins(java.util.Map<String, String> origins) {
    Scene s = new Scene(spec);
    s.origins = java.util.Map.copyOf(origins);
    return s;
  }

  /** Where each field's value came from, as {@link #withOrigins} was given it (empty when unknown). */
  public java.util.Map<String, String> origins() {
    return origins;
  }

  /**
   * How a message names the value of {@code field}, which may carry an index ({@code keyframes[1]}):
   * its origin with the index appended ({@code keys.json: keyframes[1]}, {@code scene.json: field
   * step}, {@code --step}); a field of no known origin is named as its flag ({@code --step}), or as
   * itself when indexed. The one rule every message about a scene's values follows.
   */
  public String origin(String field) {
    int bracket = field.indexOf('[');
    String base = bracket < 0 ? field : field.substring(0, bracket);
    String o = origins.get(base);
    if (o == null) {
      return bracket < 0 ? "--" + field : field;
    }
    return bracket < 0 ? o : o + field.substring(bracket);
  }

  /** Whether {@link #origin} names {@code field} as a flag (given as one, or of no known origin). */
  public boolean fromFlag(String field) {
    return origin(field).startsWith("--");
  }

  /**
   * How a message names what places frame {@code frame}'s eye: the key cameras around the frame
   * ({@code keys.json: keyframes[0] to [1]}), or the eye (and the centre, when given); null when the
   * view places it.
   */
  public String eyeOrigin(int frame) {
    if (keyframes != null) {
      int[] k = keyIndexAround(frame);
      if (keyframes.get(k[1]).frame == frame) {
        return origin("keyframes[" + k[1] + "]");
      }
      String first = origin("keyframes[" + k[0] + "]");
      return k[0] == k[1] ? first : first + " to [" + k[1] + "]";
    }
    if (eye == null) {
      return null;
    }
    return center == null ? origin("eye") : origin("eye") + " and " + origin("center");
  }

  /** Look-at camera: the eye, or null. */
  public double[] eye() {
    return eye == null ? null : eye.clone();
  }

  /** Look-at camera: the point looked at, or null. */
  public double[] center() {
    return center == null ? null : center.clone();
  }

  /** Look-at camera: the up vector, or null. */
  public double[] up() {
    return up == null ? null : up.clone();
  }

  /** The most clip planes a scene may have (VTK's mappers take six). */
  public static final int MAX_CLIP_PLANES = 6;

  /**
   * The crop box as given: {@code [[X0, X1], [Y0, Y1], [Z0, Z1]]}, the voxel centres kept per axis
   * (voxel index coordinates), or null for none. The box kept is {@code [X0 - 0.5, X1 + 0.5]} voxel
   * units per axis, the volume's own box being {@code [-0.5, dim - 0.5]}: {@code 0:dim-1} keeps
   * every voxel, {@code 5:5} one slab of voxels one voxel thick.
   */
  public double[][] crop() {
    return crop == null ? null : new double[][] {crop[0].clone(), crop[1].clone(), crop[2].clone()};
  }

  /** The clip planes as given, {@code [nx, ny, nz, d]} each (keeping {@code n . p <= d}); empty for none. */
  public double[][] clipPlanes() {
    if (clipPlanes == null) {
      return new double[0][];
    }
    double[][] c = new double[clipPlanes.length][];
    for (int i = 0; i < c.length; i++) {
      c[i] = clipPlanes[i].clone();
    }
    return c;
  }

  /** DVR's label table ({@link LabelTable}), or null where the scene renders intensities alone. */
  public LabelTable labelTable() {
    return labels == null ? null : labels.copy();
  }

  /**
   * What the kernels take of the labels, per label 0..largest named as 4 floats: DVR's label table
   * ({@link LabelTable#packed}); for MIP, MinIP, average, sum and slices restricted to
   * {@link #maskLabels} a mask whose 4th float is 1 for a label in the set, 0 for one outside; null
   * where samples ignore the labels.
   */
  public float[] packedLabels() {
    Projection p = projectionMode();
    if (p == Projection.DVR) {
      return labels == null ? null : labels.packed();
    }
    return masks() ? LabelTable.packedSet(maskLabels) : null;
  }

  /** Whether the projection counts only samples whose label is in {@link #maskLabelSet}. */
  private boolean masks() {
    Projection p = projectionMode();
    return maskLabels != null && p != Projection.DVR && p != Projection.ISO;
  }

  /** The labels MIP, MinIP, average, sum and slices are restricted to, ascending, or null. */
  public int[] maskLabelSet() {
    return masks() ? LabelTable.sortedSet(maskLabels) : null;
  }

  /** The labels whose indicator the isosurface is drawn of (at 0.5), ascending, or null for the intensity's. */
  public int[] isoLabelSet() {
    return isoLabels != null && projectionMode() == Projection.ISO ? LabelTable.sortedSet(isoLabels) : null;
  }

  /** Whether the scene reads the bricks' labels (a label table, a mask or labels' isosurface). */
  public boolean readsLabels() {
    return packedLabels() != null || isoLabelSet() != null;
  }

  /** Whether the clip planes are given in patient coordinates (RAS mm, {@code clipSpace: patient}). */
  public boolean patientClip() {
    return "patient".equals(clipSpace);
  }

  /**
   * The clip planes in the renderer's world: as given ({@link #clipPlanes}), or, for patient planes,
   * each {@code n . p_RAS <= d} rewritten through the volume's affine ({@code p_RAS = origin +
   * sum_a w_a dir_a}, {@code w} the world position): normal {@code (n . dir_a)_a}, offset
   * {@code d - n . origin}. Exact where the directions are axis permutations and flips.
   *
   * @throws IllegalArgumentException naming the clip space where the volume's orientation is unknown
   */
  public double[][] clipPlanesInWorld(VolumeMeta meta) {
    double[][] given = clipPlanes();
    if (!patientClip() || given.length == 0) {
      return given;
    }
    org.volmr.volume.Affine af = meta.affine;
    if (af == null) {
      throw new IllegalArgumentException(origin("clipSpace") + " patient needs the patient's orientation, which this volume "
          + "does not record (its file gives none, or it was imported before 2026-12-24: import it again), or give the planes "
          + "in world coordinates");
    }
    double[][] w = new double[given.length][];
    for (int i = 0; i < given.length; i++) {
      double[] n = given[i];
      double[] o = af.origin;
      w[i] = new double[4];
      for (int a = 0; a < 3; a++) {
        double[] dir = af.directions[a];
        w[i][a] = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2];
      }
      w[i][3] = n[3] - (n[0] * o[0] + n[1] * o[1] + n[2] * o[2]);
    }
    return w;
  }

  /** Whether the scene keeps less than the whole volume: a crop box or a clip plane. */
  public boolean cuts() {
    return crop != null || (clipPlanes != null && clipPlanes.length > 0);
  }

  /** DVR background colour. */
  public double[] background() {
    return background.clone();
  }

  /** Frames per second of movie.gif and movie.mp4 when the scene gives none. */
  public static final int DEFAULT_FPS = 10;
  /** The PNG colour maps. */
  public static final java.util.List<String> COLORMAPS = java.util.List.of("grey", "viridis");
  /** What {@code outputs} may name. */
  public static final java.util.List<String> OUTPUTS = java.util.List.of("png", "pfm", "depth", "gif", "sheet", "mp4");

  /** Window [lo, hi] as given, or null. */
  public double[] window() {
    return window == null ? null : window.clone();
  }

  /** The transfer function as given, or null (see {@link #transferFunctionOrDefault}). */
  public TransferFunction transferFunction() {
    return transferFunction == null ? null : transferFunction.copy();
  }

  /** The swept parameter, or null. */
  public String sweepParameter() {
    return sweep == null ? null : sweep.parameter;
  }

  /** Files written per frame. */
  public java.util.List<String> outputs() {
    return outputs;
  }

  /** Whether the frame file kind ({@code png}, {@code pfm}, {@code depth}) is wanted. */
  public boolean wants(String output) {
    return outputs.contains(output);
  }

  public Projection projectionMode() {
    return Projection.parse(projection);
  }

  public Interpolation interpolationMode() {
    return Interpolation.parse(interpolation);
  }

  public Camera.Kind cameraKind() {
    return Camera.Kind.parse(camera);
  }

  /** Whether rays take jittered lattices: {@link #jitter} set and a projection with a lattice (not a slice's one plane). */
  public boolean jitters() {
    return jitter && projectionMode() != Projection.SLICE;
  }

  /** Whether samples lie on view-aligned planes (plane cutting) rather than on each ray's lattice. */
  public boolean planeCutting() {
    switch (algorithm == null ? "" : algorithm) {
      case "raycast":
        return false;
      case "planecut":
        return true;
      default:
        throw new IllegalArgumentException("unknown algorithm " + Echo.quote(algorithm) + ": expected raycast or planecut");
    }
  }

  /** The isosurface value for a volume: {@link #iso}, or the middle of its value range. */
  public double isoValue(VolumeMeta meta) {
    if (isoLabelSet() != null) {
      return 0.5;
    }
    return iso != null ? iso : 0.5 * (meta.valueRange[0] + meta.valueRange[1]);
  }

  /** Whether voxels are read through OpenCL images and the device's sampler. */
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
        throw new IllegalArgumentException("unknown sampler " + Echo.quote(sampler) + ": expected buffer or image");
    }
  }

  /** Far clipping depth (infinite when unset). */
  public double farDepth() {
    return far == null ? Double.POSITIVE_INFINITY : far;
  }

  /**
   * Ghost voxels this scene needs around each brick: 1 for nearest and trilinear, 2 for cubic;
   * isosurfaces read one sample before each brick and central differences one voxel around each
   * hit, so one more; DVR with shading or gradient opacity one more ({@link Shading#GHOST_REACH}:
   * the gradient's central differences).
   */
  public int requiredGhost() {
    boolean cubic = interpolationMode() == Interpolation.CUBIC;
    return (cubic ? 2 : 1) + (projectionMode() == Projection.ISO || preIntegrated() ? 1 : 0)
        + (needsGradient() ? Shading.GHOST_REACH : 0);
  }

  /** Whether DVR samples are lit: the scene's {@code shade}, else the transfer function's, else off. */
  public boolean shaded() {
    if (projectionMode() != Projection.DVR) {
      return false;
    }
    if (shade != null) {
      return shade;
    }
    TransferFunction tf = transferFunctionOrDefault();
    return tf.shade != null && tf.shade;
  }

  /** Whether DVR samples need the field's gradient: lit, or the transfer function has a gradient opacity. */
  public boolean needsGradient() {
    return shaded() || (projectionMode() == Projection.DVR && transferFunctionOrDefault().weighsGradient());
  }

  /**
   * How DVR frame {@code frame} of a volume lights and weighs its samples ({@link Shading}): each
   * coefficient from the scene's {@code shading} (flags write there), else the transfer function's,
   * else vtkVolumeProperty's default; the gradient opacity's magnitudes resolved for the frame's
   * window; {@link Shading#NONE} for the other projections.
   */
  public Shading shadingFor(VolumeMeta meta, int frame) {
    if (projectionMode() != Projection.DVR) {
      return Shading.NONE;
    }
    TransferFunction tf = transferFunctionOrDefault();
    ShadingParams own = shading == null ? new ShadingParams() : shading;
    ShadingParams tfs = tf.shading == null ? new ShadingParams() : tf.shading;
    double[] w = window(meta, frame);
    double[] range = meta.valueRange;
    double top = Math.max(Math.abs(range[0]), Math.abs(range[1]));
    return new Shading(shaded(), pick(own.ambient, tfs.ambient, Shading.DEFAULT_AMBIENT),
        pick(own.diffuse, tfs.diffuse, Shading.DEFAULT_DIFFUSE), pick(own.specular, tfs.specular, Shading.DEFAULT_SPECULAR),
        pick(own.specularPower, tfs.specularPower, Shading.DEFAULT_SPECULAR_POWER), light == null ? 0 : light[0],
        light == null ? 0 : light[1], Shading.FLAT_FRACTION * top / meta.minSpacing(), tf.resolveGradientOpacity(w[0], w[1]));
  }

  private static double pick(Double first, Double second, double otherwise) {
    return first != null ? first : second != null ? second : otherwise;
  }

  /** The light's [azimuth, elevation] as given, or null (the headlight). */
  public double[] light() {
    return light == null ? null : light.clone();
  }

  /**
   * Whether DVR classifies segments by pre-integration ({@link TransferFunction#integration}); its
   * segments reach from the sample before each brick, so, as isosurfaces, it needs one more ghost
   * voxel and steps of at most one voxel.
   */
  public boolean preIntegrated() {
    return projectionMode() == Projection.DVR && TransferFunction.PREINTEGRATED.equals(transferFunctionOrDefault().integration);
  }

  /**
   * Checks that a volume can serve this scene: enough ghost voxels ({@link #requiredGhost}), and
   * for isosurfaces and pre-integrated DVR steps of at most one voxel (the ghosts cover one step).
   *
   * @throws IllegalArgumentException naming the option to change
   */
  public void requireServable(VolumeMeta meta) {
    boolean cubic = interpolationMode() == Interpolation.CUBIC;
    boolean isoSurface = projectionMode() == Projection.ISO;
    boolean pre = preIntegrated();
    String reads = isoSurface ? "--projection iso" : pre ? "a pre-integrated transfer function"
        : needsGradient() ? (shaded() ? "shading (--shade)" : "gradient opacity") : "";
    if (readsLabels() && !meta.hasLabels()) {
      throw new IllegalArgumentException((packedLabels() == null ? "--iso-labels" : maskLabelSet() != null ? "--mask-labels"
          : "--labels") + ": this volume has no label map; import it with --labels LABELS to store "
          + "its segmentation beside the voxels");
    }
    int need = requiredGhost();
    if (meta.ghost < need) {
      throw new IllegalArgumentException(reads + (!reads.isEmpty() && cubic ? " with " : "")
          + (cubic ? "--interpolation cubic" : "") + " needs bricks with " + need + " ghost voxels, this volume has "
          + meta.ghost + ": import it again with --ghost " + need);
    }
    if ((isoSurface || pre) && step > 1) {
      throw new IllegalArgumentException(reads + " needs --step <= 1 voxel (ghost voxels cover one step), got " + step);
    }
    double span = meta.valueRange[1] - meta.valueRange[0];
    if (pre && span > 0 && !(span >= PRE_SPAN_MIN && span <= PRE_SPAN_MAX)) {
      throw new IllegalArgumentException(reads + " needs a volume whose values span " + PRE_SPAN_MIN + " to " + PRE_SPAN_MAX
          + " (its table's coordinates are float32), this one's span " + span
          + ": classify after sampling instead (leave out --preintegrate and \"integration\": \"preintegrated\")");
    }
  }

  /**
   * The value spans pre-integrated DVR takes (2^-110 and 2^126): the kernels find a sample's table
   * node as {@code (v - lo) * (nodes - 1) / span} in float, which overflows beyond them.
   */
  public static final double PRE_SPAN_MIN = 0x1p-110;
  public static final double PRE_SPAN_MAX = 0x1p126;

  /** The fields only some projections or cameras use (see {@link #uses}), in the order warnings name them. */
  public static final java.util.List<String> CONDITIONAL_FIELDS = java.util.List.of("fov", "iso", "slice", "window",
      "background", "ertThreshold", "transferFunction", "shade", "shading", "light", "colormap", "fps", "jitter",
      "jitterSeed", "labels", "maskLabels", "isoLabels");

  /**
   * Whether this scene's projection and camera use a field: {@code fov} perspective cameras only;
   * {@code iso} isosurfaces; {@code slice} slices; {@code window} DVR and the grey projections
   * (all but iso); {@code background}, {@code ertThreshold}, {@code transferFunction}, {@code shade},
   * {@code shading} and {@code light} DVR; {@code colormap} all but DVR; {@code fps} scenes whose
   * outputs hold {@code gif} or {@code mp4}; {@code jitter} all but slices, {@code jitterSeed} jittered scenes
   * ({@link #jitters}). Every other
   * field is always used. The one rule for flags and scene files alike.
   */
  public boolean uses(String field) {
    Projection p = projectionMode();
    switch (field) {
      case "fov":
        return cameraKind() == Camera.Kind.PERSPECTIVE;
      case "iso":
        return p == Projection.ISO;
      case "slice":
        return p == Projection.SLICE;
      case "window":
        return p != Projection.ISO;
      case "colormap":
        return p != Projection.DVR;
      case "fps":
        return outputs != null && (outputs.contains("gif") || outputs.contains("mp4"));
      case "jitter":
        return p != Projection.SLICE;
      case "jitterSeed":
        return jitters();
      case "maskLabels":
        return p != Projection.DVR && p != Projection.ISO;
      case "isoLabels":
        return p == Projection.ISO;
      case "labels":
      case "background":
      case "ertThreshold":
      case "transferFunction":
      case "shade":
      case "shading":
      case "light":
        return p == Projection.DVR;
      default:
        return true;
    }
  }

  /** The {@link #CONDITIONAL_FIELDS} set to something other than their default that this scene does not {@link #uses use}. */
  public java.util.List<String> unusedFields() {
    SceneSpec d = new SceneSpec();
    java.util.List<String> out = new java.util.ArrayList<>();
    for (String f : CONDITIONAL_FIELDS) {
      boolean set;
      switch (f) {
        case "fov": set = fov != d.fov; break;
        case "iso": set = iso != null; break;
        case "slice": set = slice != d.slice; break;
        case "window": set = window != null; break;
        case "background": set = !java.util.Arrays.equals(background, d.background); break;
        case "ertThreshold": set = ertThreshold != d.ertThreshold; break;
        case "colormap": set = !"grey".equals(colormap); break;
        case "fps": set = fps != DEFAULT_FPS; break;
        case "jitter": set = jitter; break;
        case "jitterSeed": set = jitterSeed != 0; break;
        case "shade": set = shade != null; break;
        case "shading": set = shading != null; break;
        case "light": set = light != null; break;
        case "labels": set = labels != null; break;
        case "maskLabels": set = maskLabels != null; break;
        case "isoLabels": set = isoLabels != null; break;
        default: set = transferFunction != null; break;
      }
      if (set && !uses(f)) {
        out.add(f);
      }
    }
    return out;
  }

  /** This scene with its {@link #unusedFields} at their defaults, so what is ignored is not carried along. */
  public Scene withoutUnused() {
    java.util.List<String> unused = unusedFields();
    if (unused.isEmpty()) {
      return this;
    }
    SceneSpec s = toSpec();
    SceneSpec d = new SceneSpec();
    for (String f : unused) {
      switch (f) {
        case "fov": s.fov = d.fov; break;
        case "iso": s.iso = null; break;
        case "slice": s.slice = d.slice; break;
        case "window": s.window = null; break;
        case "background": s.background = d.background; break;
        case "ertThreshold": s.ertThreshold = d.ertThreshold; break;
        case "transferFunction": s.transferFunction = null; break;
        case "colormap": s.colormap = null; break;
        case "fps": s.fps = null; break;
        case "jitter": s.jitter = false; break;
        case "jitterSeed": s.jitterSeed = 0; break;
        case "shade": s.shade = null; break;
        case "shading": s.shading = null; break;
        case "light": s.light = null; break;
        case "labels": s.labels = null; break;
        case "maskLabels": s.maskLabels = null; break;
        case "isoLabels": s.isoLabels = null; break;
        default: throw new IllegalStateException(f);
      }
    }
    return s.build();
  }

  private void validate() {
    Projection p = projectionMode();
    interpolationMode();
    ViewSpec.parse(view);
    if (!(step >= MIN_STEP) || !Double.isFinite(step)) {
      throw new IllegalArgumentException("step must be a number of voxels, at least " + MIN_STEP + ", got " + step);
    }
    if (width < 0 || height < 0 || (width == 0) != (height == 0)) {
      throw new IllegalArgumentException("size must be WxH with both at least 1, got " + width + "x" + height);
    }
    if ((long) width * height > 1L << 28) {
      throw new IllegalArgumentException("size " + width + "x" + height + " is more than 2^28 pixels");
    }
    if (frames < 1 || frames > MAX_FRAMES) {
      throw new IllegalArgumentException("frames must be between 1 and " + MAX_FRAMES + ", got " + frames);
    }
    if (!Double.isFinite(orbit)) {
      throw new IllegalArgumentException("orbit must be finite, got " + orbit);
    }
    if (!(scale >= 1) || !Double.isFinite(scale)) {
      throw new IllegalArgumentException("scale must be >= 1, got " + scale);
    }
    if (!(zoom >= 1 / MAX_ZOOM && zoom <= MAX_ZOOM)) {
      throw new IllegalArgumentException("zoom must lie in [" + 1 / MAX_ZOOM + ", " + MAX_ZOOM + "], got " + zoom);
    }
    if (!(ertThreshold > 0 && ertThreshold <= 1)) {
      throw new IllegalArgumentException("ertThreshold must lie in (0, 1], got " + ertThreshold);
    }
    Camera.Kind kind = cameraKind();
    planeCutting();
    imageSampler();
    if (!Double.isFinite(fov) || (kind == Camera.Kind.PERSPECTIVE && !(fov > 0 && fov < 180))) {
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
    checkCrop(crop, "crop");
    LabelTable.checkSet(maskLabels, "maskLabels");
    LabelTable.checkSet(isoLabels, "isoLabels");
    if (isoLabels != null && iso != null && p == Projection.ISO) {
      throw new IllegalArgumentException("iso and isoLabels both given: iso draws the intensity's isosurface, isoLabels the "
          + "labels' (at 0.5); give one");
    }
    if (labels != null) {
      labels.validate("labels");
      if (p == Projection.DVR && preIntegrated()) {
        throw new IllegalArgumentException("labels colour each sample by its nearest voxel's label, which pre-integrated "
            + "segments between two samples have no one of: leave out --preintegrate (and \"integration\": "
            + "\"preintegrated\") with --labels");
      }
    }
    checkClipPlanes(clipPlanes, "clipPlanes");
    if (clipSpace != null && !clipSpace.equals("world") && !clipSpace.equals("patient")) {
      throw new IllegalArgumentException("unknown clipSpace " + Echo.quote(clipSpace) + ": expected world or patient");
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
      checkKeyframes(keyframes, "keyframes");
    }
    if (sweep != null) {
      int n = "window".equals(sweep.parameter) ? 2 : 1;
      if (!"iso".equals(sweep.parameter) && !"slice".equals(sweep.parameter) && !"window".equals(sweep.parameter)) {
        throw new IllegalArgumentException("sweep.parameter is " + Echo.quote(sweep.parameter) + ", expected iso, slice or window");
      }
      if (sweep.from == null || sweep.to == null || sweep.from.length != n || sweep.to.length != n) {
        throw new IllegalArgumentException("sweep.from and sweep.to must hold " + n + " number" + (n == 1 ? "" : "s")
            + " for " + sweep.parameter);
      }
      for (int i = 0; i < n; i++) {
        if (!Double.isFinite(sweep.from[i]) || !Double.isFinite(sweep.to[i])) {
          throw new IllegalArgumentException("sweep.from and sweep.to must be finite, got "
              + java.util.Arrays.toString(sweep.from) + " and " + java.util.Arrays.toString(sweep.to));
        }
      }
      if (n == 2 && !(sweep.from[1] > sweep.from[0] && sweep.to[1] > sweep.to[0])) {
        throw new IllegalArgumentException("sweep of window: from and to must each be [lo, hi] with lo < hi, got "
            + java.util.Arrays.toString(sweep.from) + " and " + java.util.Arrays.toString(sweep.to));
      }
    }
    if (outputs == null || outputs.isEmpty()) {
      throw new IllegalArgumentException("outputs must name at least one of png, pfm, depth, gif, sheet, mp4");
    }
    for (String o : outputs) {
      if (!OUTPUTS.contains(o)) {
        throw new IllegalArgumentException("outputs holds " + Echo.quote(o) + ": expected png, pfm, depth, gif, sheet or mp4");
      }
    }
    if ((outputs.contains("gif") || outputs.contains("sheet") || outputs.contains("mp4")) && !outputs.contains("png")) {
      throw new IllegalArgumentException("outputs gif, sheet and mp4 are made from the frame PNGs: add png to outputs");
    }
    if (!COLORMAPS.contains(colormap)) {
      throw new IllegalArgumentException("colormap is " + Echo.quote(colormap) + ", expected grey or viridis");
    }
    if (fps < 1 || fps > 100) {
      throw new IllegalArgumentException("fps must lie in 1..100 (GIF delays are hundredths of a second), got " + fps);
    }
    if (outputs.size() == 1 && "depth".equals(outputs.get(0)) && p != Projection.ISO) {
      throw new IllegalArgumentException("outputs asks only for depth, which only --projection iso writes");
    }
    if (jitterSeed < 0) {
      throw new IllegalArgumentException("jitterSeed must be an integer in 0..2147483647, got " + jitterSeed);
    }
    if (pngBits != 8 && pngBits != 16) {
      throw new IllegalArgumentException("pngBits must be 8 or 16, got " + pngBits);
    }
    if (p == Projection.DVR && transferFunction != null) {
      transferFunction.validate("transferFunction");
    }
    if (shading != null) {
      shading.validate("shading");
    }
    if (light != null && (light.length != 2 || !(Math.abs(light[1]) <= 90) || !Double.isFinite(light[0]))) {
      throw new IllegalArgumentException("light must be [azimuth, elevation] in degrees, the elevation in [-90, 90], got "
          + java.util.Arrays.toString(light));
    }
    if (needsGradient()) {
      checkGradientCombinations();
    }
  }

  /** Shading and gradient opacity: the combinations they refuse (one line each, naming what to leave out). */
  private void checkGradientCombinations() {
    String what = shaded() ? "shading (--shade, or the transfer function's shade)"
        : "gradient opacity (the transfer function's gradientOpacity)";
    String off = shaded() ? "give --no-shade" : "leave out the gradientOpacity";
    if (preIntegrated()) {
      throw new IllegalArgumentException(what + " does not combine with pre-integrated classification: leave out "
          + "--preintegrate (or \"integration\": \"preintegrated\"), or " + off);
    }
    if (imageSampler()) {
      throw new IllegalArgumentException(what + " needs --sampler buffer: the image sampler does not compute gradients; "
          + "leave out --sampler image, or " + off);
    }
    if (planeCutting()) {
      throw new IllegalArgumentException(what + " needs --algorithm raycast: plane cutting does not compute gradients; "
          + "leave out --algorithm planecut, or " + off);
    }
  }

  /**
   * Checks a list of key cameras: at least one, each with an eye, frames from 0 up, each above the
   * previous key's; messages name each key as {@code field[i]} (or {@code key i} when {@code field}
   * is empty: a keyframe file's own list).
   */
  static void checkKeyframes(java.util.List<SceneSpec.Keyframe> keyframes, String field) {
    if (keyframes.isEmpty()) {
      throw new IllegalArgumentException((field.isEmpty() ? "the keyframe list" : field) + " is empty: give at least one "
          + "key camera, as [{\"frame\": 0, \"eye\": [x, y, z]}, ...]");
    }
    for (int i = 0; i < keyframes.size(); i++) {
      SceneSpec.Keyframe k = keyframes.get(i);
      String at = field.isEmpty() ? "key " + i : field + "[" + i + "]";
      if (k == null) {
        throw new IllegalArgumentException(at + " is null, expected {frame, eye, center, up}");
      }
      if (k.eye == null) {
        throw new IllegalArgumentException(at + ".eye is missing");
      }
      if (k.frame == SceneSpec.Keyframe.UNSET) {
        throw new IllegalArgumentException(at + ".frame is missing: give each key its frame number");
      }
      checkPoint(at + ".eye", k.eye);
      checkPoint(at + ".center", k.center);
      checkPoint(at + ".up", k.up);
      if (k.frame < 0 || (i > 0 && k.frame <= keyframes.get(i - 1).frame)) {
        throw new IllegalArgumentException(at + ".frame must be >= 0 and above the previous key's, got " + k.frame);
      }
    }
  }

  /**
   * Checks a crop box {@code [[X0, X1], [Y0, Y1], [Z0, Z1]]}: three pairs of finite numbers, each
   * with {@code X0 <= X1}; messages name {@code field} (whether it meets the volume is judged
   * against the volume, {@code render.KeptRegion}).
   */
  public static void checkCrop(double[][] crop, String field) {
    if (crop == null) {
      return;
    }
    if (crop.length != 3) {
      throw new IllegalArgumentException(field + " must be [[X0, X1], [Y0, Y1], [Z0, Z1]] (voxel indices), got " + crop.length
          + " pair" + (crop.length == 1 ? "" : "s"));
    }
    for (int a = 0; a < 3; a++) {
      double[] r = crop[a];
      String axis = "xyz".substring(a, a + 1);
      if (r == null || r.length != 2) {
        throw new IllegalArgumentException(field + "[" + a + "] must be the pair [" + axis.toUpperCase(java.util.Locale.ROOT)
            + "0, " + axis.toUpperCase(java.util.Locale.ROOT) + "1] of first and last voxel indices kept along " + axis);
      }
      if (!Double.isFinite(r[0]) || !Double.isFinite(r[1])) {
        throw new IllegalArgumentException(field + "[" + a + "] must be finite, got " + r[0] + ":" + r[1]);
      }
      if (!(r[0] <= r[1])) {
        throw new IllegalArgumentException(field + "[" + a + "] keeps nothing along " + axis + ": " + r[0] + ":" + r[1]
            + " must have its first index at most its last");
      }
    }
  }

  /**
   * Checks clip planes: at most {@link #MAX_CLIP_PLANES} of {@code [nx, ny, nz, d]}, finite, with a
   * normal that is not zero; messages name {@code field[i]}.
   */
  public static void checkClipPlanes(double[][] planes, String field) {
    if (planes == null) {
      return;
    }
    if (planes.length > MAX_CLIP_PLANES) {
      throw new IllegalArgumentException(field + " holds " + planes.length + " planes, at most " + MAX_CLIP_PLANES + " are taken");
    }
    for (int i = 0; i < planes.length; i++) {
      double[] p = planes[i];
      String at = field + "[" + i + "]";
      if (p == null || p.length != 4) {
        throw new IllegalArgumentException(at + " must be [nx, ny, nz, d], the half-space nx*x + ny*y + nz*z <= d kept");
      }
      for (double v : p) {
        if (!Double.isFinite(v)) {
          throw new IllegalArgumentException(at + " must be four finite numbers, got " + java.util.Arrays.toString(p));
        }
      }
      if (p[0] == 0 && p[1] == 0 && p[2] == 0) {
        throw new IllegalArgumentException(at + " has a zero normal: give nx, ny, nz not all 0");
      }
    }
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
      SceneSpec.Keyframe[] k = keyAround(frame);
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
      try {
        return Camera.lookAt(kind, e, c, u, fov, lo, hi, size[0], size[1], zoom);
      } catch (IllegalArgumentException bad) {
        throw new IllegalArgumentException(eyeOrigin(frame) + ": " + bad.getMessage(), bad);
      }
    }
    ViewSpec v = view(frame);
    if (v.patient()) {
      return Camera.patient(v, patientAffine(meta), kind, fov, lo, hi, size[0], size[1], zoom);
    }
    if (kind == Camera.Kind.PERSPECTIVE) {
      return Camera.perspective(v, fov, lo, hi, size[0], size[1], zoom);
    }
    return Camera.frame(v, lo, hi, size[0], size[1], zoom);
  }

  /** The volume's affine, which a patient view needs; refused in one line where the volume has none. */
  private org.volmr.volume.Affine patientAffine(VolumeMeta meta) {
    if (meta.affine == null) {
      throw new IllegalArgumentException("view " + Echo.quote(view) + " looks at the patient, but the volume's orientation "
          + "is unknown (its file gives none, or it was imported before VolMR recorded it: import it again); use +x, -x, +y, "
          + "-y, +z, -z or AZ,EL");
    }
    return meta.affine;
  }

  /** The key cameras before and after {@code frame} (the same one twice outside the keys). */
  private SceneSpec.Keyframe[] keyAround(int frame) {
    int[] k = keyIndexAround(frame);
    return new SceneSpec.Keyframe[] {keyframes.get(k[0]), keyframes.get(k[1])};
  }

  /** The indices of {@link #keyAround}'s keys. */
  private int[] keyIndexAround(int frame) {
    if (frame <= keyframes.get(0).frame) {
      return new int[] {0, 0};
    }
    for (int i = 1; i < keyframes.size(); i++) {
      if (keyframes.get(i).frame >= frame) {
        return new int[] {i - 1, i};
      }
    }
    return new int[] {keyframes.size() - 1, keyframes.size() - 1};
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
      double span = sweep.to[i] - sweep.from[i];
      // from and to finite: a span that overflows (from -1e308 to 1e308) is weighed term by term instead
      v[i] = Double.isFinite(span) ? sweep.from[i] + span * w : sweep.from[i] * (1 - w) + sweep.to[i] * w;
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

  /** The window of a frame as given (swept or {@link #window}), or null when the scene gives none. */
  public double[] windowOrNull(int frame) {
    double[] s = swept("window", frame);
    if (s != null) {
      return s;
    }
    return window == null ? null : window.clone();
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
    if (eye != null || cameraKind() == Camera.Kind.PERSPECTIVE || ViewSpec.parse(view).patient()) {
      int m = Math.max(meta.dims[0], Math.max(meta.dims[1], meta.dims[2]));
      return new int[] {m, m};
    }
    return Camera.defaultSize(ViewSpec.parse(view), meta.dims);
  }

  /** DVR transfer function (the default ramp when none was given). */
  public TransferFunction transferFunctionOrDefault() {
    return transferFunction != null ? transferFunction : TransferFunction.defaultRamp();
  }

  /** DVR's opacity-correction exponent: the step in the transfer function's unit distances ({@link TransferFunction#opacityRatio}). */
  public double opacityRatio(VolumeMeta meta) {
    return transferFunctionOrDefault().opacityRatio(step, meta.minSpacing());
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

  /** The scene as JSON (its {@link SceneSpec}). */
  public String toJson() {
    return toSpec().toJson();
  }

  /** A scene from JSON, checked. */
  public static Scene fromJson(String json) throws IOException {
    return SceneSpec.fromJson(json).build();
  }

  /**
   * Reads and checks a scene file ({@link SceneSpec#read}); a bad value fails naming the file and
   * the field. The scene's {@link #origins} name each field the file gives as {@code name: field F}.
   */
  public static Scene read(java.io.InputStream in, String name) throws IOException {
    byte[] bytes = SceneJson.readBytes(in, name);
    SceneSpec s = SceneJson.parse(bytes, name, SceneSpec.class);
    Scene scene;
    try {
      scene = s.build();
    } catch (IllegalArgumentException e) {
      throw new IllegalArgumentException(name + ": " + e.getMessage(), e);
    }
    java.util.Map<String, String> o = new java.util.HashMap<>();
    for (String f : SceneJson.fieldNames(bytes)) {
      o.put(f, name + ": field " + f);
    }
    return scene.withOrigins(o);
  }
}
