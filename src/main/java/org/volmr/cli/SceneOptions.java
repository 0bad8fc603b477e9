package org.volmr.cli;

import org.volmr.config.Echo;
import java.io.IOException;
import java.io.InputStream;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.volmr.scene.LabelTable;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
import org.volmr.scene.TransferPresets;
import picocli.CommandLine.Option;

/**
 * The scene flags shared by {@code render} and {@code reference}. Each flag is a shorthand for a
 * field of the scene file: {@code --scene FILE.json} gives the base, flags given on the command
 * line override its fields, and fields neither sets keep the defaults of {@link Scene}. A flag that
 * does not apply to the projection is ignored with a warning.
 */
final class SceneOptions {
  @Option(names = "--scene", paramLabel = "FILE.json", description = "scene file (JSON); flags override its fields")
  String sceneFile;

  @Option(names = "--projection", description = "mip, minip, average, sum, slice, iso or dvr (default: mip)")
  String projection;

  @Option(names = "--view",
      description = "+x, -x, +y, -y, +z, -z (look along that axis) or AZ,EL in degrees, in the volume's grid; or a view "
          + "of the patient through the volume's orientation: anterior, posterior, left, right, superior, inferior or "
          + "anterior:AZ,EL (default: +z)")
  String view;

  @Option(names = "--size", description = "WxH pixels (default: the volume's two other dims for axis views)")
  String size;

  @Option(names = "--step", description = "sample spacing in voxels (default: 0.5)")
  Double step;

  @Option(names = "--interpolation", description = "nearest, trilinear or cubic (Catmull-Rom; needs 2 ghost voxels, the import default, 3 for isosurfaces) (default: trilinear)")
  String interpolation;

  @Option(names = "--tf", paramLabel = "FILE|PRESET",
      description = "DVR transfer function: a JSON file, or a preset named by 'volmr presets' (an existing file wins); "
          + "default: a ramp over the value range")
  String tf;

  @Option(names = "--labels", paramLabel = "TABLE",
      description = "DVR of a volume imported with --labels: colour, opacity and visibility per label from a JSON table "
          + "({\"labels\": [{\"label\": 3, \"color\": [r, g, b], \"opacity\": 1, \"visible\": true}]}) or mricron's "
          + "NAME.lut (with NAME.txt beside it, when there, naming the labels shown); a visible label's colour replaces the "
          + "transfer function's and its opacity multiplies it, a hidden label is transparent, labels not in the table "
          + "keep the transfer function's")
  String labels;

  @Option(names = "--mask-labels", paramLabel = "L1,L2,...",
      description = "MIP, MinIP, average, sum and slices of a volume imported with --labels: only samples whose nearest "
          + "voxel's label is one of these count")
  String maskLabels;

  @Option(names = "--iso-labels", paramLabel = "L1,L2,...",
      description = "an isosurface of these labels (of a volume imported with --labels): where their indicator (1 inside, "
          + "0 outside, interpolated) crosses 0.5; implies --projection iso")
  String isoLabels;

  @Option(names = "--preintegrate", description = "DVR: pre-integrated classification (Engel et al. 2001): the transfer "
      + "function integrated along each segment between samples instead of evaluated at the samples; catches features "
      + "narrower than a step in value; needs 2 ghost voxels (the import default) and --step <= 1 (default: off, or the "
      + "transfer function file's \"integration\")")
  Boolean preintegrate;

  @Option(names = "--shade", negatable = true, description = "DVR: light every sample (Blinn-Phong on the gradient of "
      + "the interpolated field, two-sided, headlight); --no-shade turns off a transfer function's or scene's shade; needs "
      + "one more ghost voxel (2 trilinear, the import default; 3 cubic) (default: the scene's, else the transfer "
      + "function's \"shade\", else off)")
  Boolean shade;

  @Option(names = "--ambient", paramLabel = "A", description = "DVR shading: ambient coefficient in [0, 1] (default: the "
      + "scene's, else the transfer function's, else 0.1)")
  Double ambient;

  @Option(names = "--diffuse", paramLabel = "D", description = "DVR shading: diffuse coefficient in [0, 1] (default: the "
      + "scene's, else the transfer function's, else 0.7)")
  Double diffuse;

  @Option(names = "--specular", paramLabel = "S", description = "DVR shading: specular coefficient in [0, 1] (default: "
      + "the scene's, else the transfer function's, else 0.2)")
  Double specular;

  @Option(names = "--specular-power", paramLabel = "P", description = "DVR shading: specular power in [0, 128] (default: "
      + "the scene's, else the transfer function's, else 10)")
  Double specularPower;

  @Option(names = "--light", paramLabel = "AZ,EL", description = "DVR shading: the light's azimuth (towards the view's "
      + "right) and elevation (towards its up), degrees relative to the view (default: 0,0, the headlight)")
  String light;

  @Option(names = "--frames", description = "frames to render (default: 1)")
  Integer frames;

  @Option(names = "--orbit", description = "azimuth degrees turned over all frames (default: 0)")
  Double orbit;

  @Option(names = "--zoom", description = "3D zoom, > 1 magnifies (default: 1)")
  Double zoom;

  @Option(names = "--iso", paramLabel = "VALUE", description = "iso: isosurface value (default: middle of the value range)")
  Double iso;

  @Option(names = "--slice", description = "slice: plane offset from the centre along the view, world units (default: 0)")
  Double slice;

  @Option(names = "--sampler", description = "buffer (filtering in the kernel, exact) or image (OpenCL 3D image and the device's "
      + "sampler: hardware filtering on GPUs) (default: buffer)")
  String sampler;

  @Option(names = "--algorithm", description = "raycast (samples on each ray) or planecut (samples on view-aligned planes) (default: raycast)")
  String algorithm;

  @Option(names = "--camera", description = "orthographic or perspective (default: orthographic)")
  String camera;

  @Option(names = "--fov", description = "perspective: vertical field of view in degrees (default: 30)")
  Double fov;

  @Option(names = "--eye", paramLabel = "X,Y,Z", description = "look-at camera: eye position (world coordinates)")
  String eye;

  @Option(names = "--center", paramLabel = "X,Y,Z", description = "look-at camera: point looked at (default: the volume's centre)")
  String center;

  @Option(names = "--up", paramLabel = "X,Y,Z", description = "look-at camera: up vector (default: +z)")
  String up;

  @Option(names = "--near", description = "near clipping depth from the eye (default: 0)")
  Double near;

  @Option(names = "--far", description = "far clipping depth from the eye (default: none)")
  Double far;

  @Option(names = "--crop", paramLabel = "X0:X1,Y0:Y1,Z0:Z1",
      description = "keep only the voxels whose centres lie in this box of voxel indices (fractions allowed; 0:63 keeps all "
          + "64 along that axis): the box from X0 - 0.5 to X1 + 0.5 voxels (default: the whole volume)")
  String crop;

  @Option(names = "--clip", paramLabel = "NX,NY,NZ,D",
      description = "keep the half-space NX*x + NY*y + NZ*z <= D of world coordinates (voxel (i,j,k) at (i*sx, j*sy, k*sz)); "
          + "repeatable, at most 6 (default: none)")
  java.util.List<String> clip;

  @Option(names = "--clip-space", paramLabel = "world|patient",
      description = "coordinates of --clip: world (the renderer's, as --eye) or patient (RAS millimetres through the volume's "
          + "orientation, as --view anterior) (default: world)")
  String clipSpace;

  @Option(names = "--keyframes", paramLabel = "FILE.json",
      description = "flythrough: JSON array of {frame, eye, center, up}; cameras in between are interpolated")
  String keyframes;

  @Option(names = "--sweep", paramLabel = "PARAM:FROM:TO",
      description = "sweep iso, slice or window over the frames, e.g. iso:0.2:0.8 or window:0,100:50,150")
  String sweep;

  @Option(names = "--window", paramLabel = "LO,HI",
      description = "value range: DVR the range a normalized transfer function spans; mip, minip, average, sum, slice the "
          + "range the PNG maps from black to white (default: the volume's value range; sum: the frame's own range)")
  String window;

  @Option(names = "--level", paramLabel = "L", description = "window centre, with --width: the same as --window L-W/2,L+W/2")
  Double level;

  @Option(names = "--width", paramLabel = "W", description = "window width, with --level")
  Double width;

  @Option(names = "--colormap", description = "PNG colours of every projection but dvr: grey or viridis (default: grey)")
  String colormap;

  @Option(names = "--fps", description = "frames per second of movie.gif and movie.mp4 (--outputs gif, mp4), 1..100 (default: 10)")
  Integer fps;

  @Option(names = "--scale", paramLabel = "S", description = "2D scale: render at 1/S resolution and scale up (default: 1)")
  Double scale;

  @Option(names = "--outputs", paramLabel = "LIST",
      description = "files to write: any of png,pfm,depth per frame, gif (movie.gif), sheet (sheet.png, a contact "
          + "sheet) and mp4 (movie.mp4, H.264 through ffmpeg), the last three made from the PNGs (default: png,pfm,depth, "
          + "those that apply)")
  String outputs;

  @Option(names = "--png16", description = "write 16-bit PNGs (default: 8-bit)")
  Boolean png16;

  @Option(names = "--transparent", description = "PNG with an alpha channel (DVR opacity, or coverage); DVR not over the background")
  Boolean transparent;

  @Option(names = "--background", paramLabel = "R,G,B", description = "DVR background colour in [0, 1] (default: 0,0,0)")
  String background;

  @Option(names = "--jitter", description = "offset each ray's samples by a fraction of a step, hashed from its pixel, "
      + "the frame and --jitter-seed: hides the wood-grain rings of coarse steps as fine noise, the same bytes whatever "
      + "the bricking; every projection but slice (default: off)")
  Boolean jitter;

  @Option(names = "--jitter-seed", paramLabel = "N", description = "seed of --jitter's hash, an integer in 0..2147483647 "
      + "(default: 0)")
  Integer jitterSeed;

  @Option(names = "--ert", description = "DVR early ray termination threshold on opacity; 1 disables it (default: 0.999)")
  Double ert;

  /** The scene the file and flags describe, checked. */
  Scene scene(Configuration conf) throws IOException {
    return scene(conf, null);
  }

  /**
   * As above, of {@code seriesFrames} frames where not null (a series' timesteps, one frame each): an
   * orbit, keyframes or a sweep then spread over those frames; {@code --frames} may only repeat the count.
   */
  Scene scene(Configuration conf, Integer seriesFrames) throws IOException {
    if (seriesFrames != null && frames != null && !frames.equals(seriesFrames)) {
      throw new IllegalArgumentException("--frames " + frames + ": --timesteps chooses " + seriesFrames + " timesteps and "
          + "renders one frame each; leave --frames out");
    }
    Scene base = sceneFile == null ? null : readScene(conf, sceneFile);
    SceneSpec s = base == null ? new SceneSpec() : base.toSpec();
    if (projection != null) {
      s.projection = projection;
    }
    if (view != null) {
      s.view = view;
    }
    if (size != null) {
      int[] wh = Args.size(size);
      s.width = wh[0];
      s.height = wh[1];
    }
    if (step != null) {
      s.step = step;
    }
    if (interpolation != null) {
      s.interpolation = interpolation;
    }
    if (frames != null) {
      s.frames = frames;
    }
    if (orbit != null) {
      s.orbit = orbit;
    }
    if (zoom != null) {
      s.zoom = zoom;
    }
    if (sampler != null) {
      s.sampler = sampler;
    }
    if (algorithm != null) {
      s.algorithm = algorithm;
    }
    if (camera != null) {
      s.camera = camera;
    }
    if (eye != null) {
      s.eye = Args.point(eye, "--eye");
    }
    if (center != null) {
      s.center = Args.point(center, "--center");
    }
    if (up != null) {
      s.up = Args.point(up, "--up");
    }
    if (near != null) {
      s.near = near;
    }
    if (far != null) {
      s.far = far;
    }
    if (fov != null) {
      s.fov = fov;
    }
    if (clipSpace != null) {
      s.clipSpace = clipSpace;
    }
    if (crop != null) {
      s.crop = parseCrop(crop);
    }
    if (clip != null) {
      s.clipPlanes = parseClip(clip);
    }
    if (iso != null) {
      s.iso = iso;
    }
    if (slice != null) {
      s.slice = slice;
    }
    if (keyframes != null) {
      s.keyframes = readKeyframes(conf, keyframes);
      if (frames == null) {
        long n = s.keyframes.get(s.keyframes.size() - 1).frame + 1L;
        if (n > Scene.MAX_FRAMES) {
          throw new IllegalArgumentException(keyframes + ": frames must be between 1 and " + Scene.MAX_FRAMES + ", got " + n
              + " (the last key's frame + 1): give keys up to frame " + (Scene.MAX_FRAMES - 1) + ", or --frames");
        }
        s.frames = (int) n;
      }
    }
    if (seriesFrames != null) {
      s.frames = seriesFrames;
    }
    if (sweep != null) {
      s.sweep = parseSweep(sweep);
    }
    if (level != null || width != null) {
      s.window = levelWidth();
    }
    if (window != null) {
      s.window = Args.pair(window, "--window");
    }
    if (colormap != null) {
      s.colormap = colormap;
    }
    if (fps != null) {
      s.fps = fps;
    }
    if (scale != null) {
      s.scale = scale;
    }
    if (outputs != null) {
      s.outputs = new java.util.ArrayList<>();
      for (String o : outputs.split(",")) {
        s.outputs.add(o.trim());
      }
    }
    if (png16 != null && png16) {
      s.pngBits = 16;
    }
    if (transparent != null) {
      s.transparent = transparent;
    }
    if (background != null) {
      s.background = Args.point(background, "--background");
    }
    if (ert != null) {
      s.ertThreshold = ert;
    }
    if (jitter != null) {
      s.jitter = jitter;
    }
    if (jitterSeed != null) {
      if (jitterSeed < 0) {
        throw new IllegalArgumentException("--jitter-seed must be an integer in 0..2147483647, got " + jitterSeed);
      }
      s.jitterSeed = jitterSeed;
    }
    if (tf != null) {
      s.transferFunction = readTransferFunction(conf, tf);
    }
    if (labels != null) {
      s.labels = readLabelTable(conf, labels);
    }
    if (maskLabels != null) {
      s.maskLabels = labelSet(maskLabels, "--mask-labels");
    }
    if (isoLabels != null) {
      s.isoLabels = labelSet(isoLabels, "--iso-labels");
      if (projection == null) {
        s.projection = "iso";
      }
    }
    applyShading(s);
    if (preintegrate != null && preintegrate) {
      TransferFunction t = s.transferFunction != null ? s.transferFunction.copy() : TransferFunction.defaultRamp();
      t.integration = TransferFunction.PREINTEGRATED;
      s.transferFunction = t;
    }
    Scene built = s.build();
    warnUnused(built);
    return built.withoutUnused().withOrigins(origins(base == null ? java.util.Map.of() : base.origins()));
  }

  /** The shading flags into the scene's fields (over the scene file's), each value checked naming its flag. */
  private void applyShading(SceneSpec s) {
    if (shade != null) {
      s.shade = shade;
    }
    if (ambient != null || diffuse != null || specular != null || specularPower != null) {
      org.volmr.scene.ShadingParams p = s.shading == null ? new org.volmr.scene.ShadingParams() : s.shading.copy();
      org.volmr.scene.ShadingParams.checkCoefficient("--ambient", ambient);
      org.volmr.scene.ShadingParams.checkCoefficient("--diffuse", diffuse);
      org.volmr.scene.ShadingParams.checkCoefficient("--specular", specular);
      org.volmr.scene.ShadingParams.checkPower("--specular-power", specularPower);
      p.ambient = ambient != null ? ambient : p.ambient;
      p.diffuse = diffuse != null ? diffuse : p.diffuse;
      p.specular = specular != null ? specular : p.specular;
      p.specularPower = specularPower != null ? specularPower : p.specularPower;
      s.shading = p;
    }
    if (light != null) {
      double[] l = Args.finite(light, "--light", "AZ,EL", light);
      if (l.length != 2 || !(Math.abs(l[1]) <= 90)) {
        throw new IllegalArgumentException("--light must be AZ,EL in degrees, the elevation in [-90, 90], got "
            + Echo.quote(light));
      }
      s.light = l;
    }
  }

  /**
   * Where each field's value came from ({@link Scene#origin}): the scene file's fields, each one a
   * flag set replaced by that flag ({@link #flagFor}), and the keyframe file's keys.
   */
  private java.util.Map<String, String> origins(java.util.Map<String, String> fromFile) {
    java.util.Map<String, String> o = new java.util.HashMap<>(fromFile);
    for (String field : fromFile.keySet()) {
      String flag = flagFor(field);
      if (flag != null) {
        o.put(field, flag);
      }
    }
    if (keyframes != null) {
      o.put("keyframes", keyframes + ": keyframes");
    }
    if (clip != null) {
      o.put("clipPlanes", "--clip");
    }
    if (clipSpace != null) {
      o.put("clipSpace", "--clip-space");
    }
    return o;
  }

  /** The flag given that sets a scene field, or null: each field {@link Scene#unusedFields} or a render's bounds name. */
  private String flagFor(String field) {
    switch (field) {
      case "step": return step != null ? "--step" : null;
      case "near": return near != null ? "--near" : null;
      case "far": return far != null ? "--far" : null;
      case "crop": return crop != null ? "--crop" : null;
      case "clipPlanes": return clip != null ? "--clip" : null;
      case "clipSpace": return clipSpace != null ? "--clip-space" : null;
      case "eye": return eye != null ? "--eye" : null;
      case "center": return center != null ? "--center" : null;
      case "up": return up != null ? "--up" : null;
      case "keyframes": return keyframes != null ? "--keyframes" : null;
      case "sweep": return sweep != null ? "--sweep" : null;
      case "fov": return fov != null ? "--fov" : null;
      case "iso": return iso != null ? "--iso" : null;
      case "slice": return slice != null ? "--slice" : null;
      case "window": return window != null ? "--window" : level != null ? "--level/--width" : null;
      case "colormap": return colormap != null ? "--colormap" : null;
      case "fps": return fps != null ? "--fps" : null;
      case "background": return background != null ? "--background" : null;
      case "ertThreshold": return ert != null ? "--ert" : null;
      case "jitter": return jitter != null ? "--jitter" : null;
      case "jitterSeed": return jitterSeed != null ? "--jitter-seed" : null;
      case "transferFunction": return tf != null ? "--tf" : preintegrate != null && preintegrate ? "--preintegrate" : null;
      case "shade": return shade != null ? (shade ? "--shade" : "--no-shade") : null;
      case "shading": return shadingFlag();
      case "light": return light != null ? "--light" : null;
      case "labels": return labels != null ? "--labels" : null;
      case "maskLabels": return maskLabels != null ? "--mask-labels" : null;
      case "isoLabels": return isoLabels != null ? "--iso-labels" : null;
      default: return null;
    }
  }

  /** The shading coefficient flags given, as a message names them ({@code --ambient/--specular}), or null. */
  private String shadingFlag() {
    java.util.List<String> f = new java.util.ArrayList<>();
    if (ambient != null) {
      f.add("--ambient");
    }
    if (diffuse != null) {
      f.add("--diffuse");
    }
    if (specular != null) {
      f.add("--specular");
    }
    if (specularPower != null) {
      f.add("--specular-power");
    }
    return f.isEmpty() ? null : String.join("/", f);
  }

  /** One warning per field the scene does not use, naming the flag that set it, or else the scene file's field. */
  private void warnUnused(Scene s) {
    java.util.List<String> unused = s.unusedFields();
    for (String field : Scene.CONDITIONAL_FIELDS) {
      String flag = flagFor(field);
      if (s.uses(field) || (flag == null && !unused.contains(field))) {
        continue;
      }
      String what = flag != null ? flag : "scene field '" + field + "'";
      if ("fov".equals(field)) {
        System.err.println("volmr: warning: " + what + " applies to --camera perspective only and is ignored");
      } else if ("jitterSeed".equals(field) && s.uses("jitter")) {
        System.err.println("volmr: warning: " + what + " applies to --jitter only and is ignored");
      } else if ("fps".equals(field)) {
        System.err.println("volmr: warning: " + what + " applies to --outputs gif and mp4 only and is ignored");
      } else {
        System.err.println("volmr: warning: " + what + " does not apply to --projection " + s.projection + " and is ignored");
      }
    }
  }

  /** The window --level L --width W spell: [L - W/2, L + W/2]; both or neither, and not with --window. */
  private double[] levelWidth() {
    if (window != null) {
      throw new IllegalArgumentException("--window and --level/--width both set the window: give one of them");
    }
    if (level == null || width == null) {
      throw new IllegalArgumentException((level == null ? "--width needs --level" : "--level needs --width")
          + ": the window is --level L --width W");
    }
    if (!Double.isFinite(level) || !(width > 0) || !Double.isFinite(width)) {
      throw new IllegalArgumentException("--level must be finite and --width positive, got --level " + level + " --width "
          + width);
    }
    return new double[] {level - width / 2, level + width / 2};
  }

  /** A transfer-function file when one exists at {@code arg}, else the preset of that name (see {@link TransferPresets}). */
  static TransferFunction readTransferFunction(Configuration conf, String arg) throws IOException {
    Path p = new Path(arg);
    org.apache.hadoop.fs.FileSystem fs = p.getFileSystem(conf);
    if (!fs.exists(p) && TransferPresets.exists(arg)) {
      return TransferPresets.get(arg);
    }
    try (InputStream in = fs.open(p)) {
      return TransferFunction.read(in, arg);
    } catch (java.io.FileNotFoundException e) {
      throw new IllegalArgumentException("--tf " + arg + ": no such file and no such preset (presets: "
          + TransferPresets.names() + ")", e);
    }
  }

  /**
   * A label table: {@code .lut} (mricron's colours, with the {@code .txt} of the same stem beside it
   * when there), {@code .txt} (names; colours from the {@code .lut} beside it, which must exist), or
   * else a JSON table ({@link LabelTable}).
   */
  static LabelTable readLabelTable(Configuration conf, String arg) throws IOException {
    String lower = arg.toLowerCase(java.util.Locale.ROOT);
    boolean lut = lower.endsWith(".lut");
    boolean txt = lower.endsWith(".txt");
    Path p = new Path(arg);
    org.apache.hadoop.fs.FileSystem fs = p.getFileSystem(conf);
    if (!fs.exists(p)) {
      throw new IllegalArgumentException("--labels " + arg + ": no such file (give a JSON label table, or mricron's "
          + "NAME.lut or NAME.txt)");
    }
    if (!lut && !txt) {
      try (InputStream in = fs.open(p)) {
        return LabelTable.readJson(in, arg);
      }
    }
    String stem = arg.substring(0, arg.length() - 4);
    Path lutPath = lut ? p : new Path(stem + ".lut");
    Path txtPath = txt ? p : new Path(stem + ".txt");
    if (!fs.exists(lutPath)) {
      throw new IllegalArgumentException("--labels " + arg + ": names labels but " + lutPath + " (their colours) does not "
          + "exist; put mricron's .lut beside it");
    }
    byte[] lutBytes = readSmall(fs, lutPath, LabelTable.LUT_BYTES + 1);
    byte[] txtBytes = fs.exists(txtPath) ? readSmall(fs, txtPath, 16 << 20) : null;
    return LabelTable.mricron(lutBytes, lutPath.toString(), txtBytes, txtPath.toString());
  }

  /** {@code 3,4,17}: labels 0..65535, faults naming {@code flag}. */
  static int[] labelSet(String text, String flag) {
    String[] parts = text.split(",", -1);
    int[] set = new int[parts.length];
    for (int i = 0; i < parts.length; i++) {
      String p = parts[i].strip();
      try {
        set[i] = Integer.parseInt(p);
      } catch (NumberFormatException e) {
        throw new IllegalArgumentException(flag + " " + Echo.quote(text) + ": " + Echo.quote(p) + " is not a label; give "
            + "labels 0.." + LabelTable.MAX_LABEL + " separated by commas, e.g. 3,4", e);
      }
      if (set[i] < 0 || set[i] > LabelTable.MAX_LABEL) {
        throw new IllegalArgumentException(flag + " " + Echo.quote(text) + ": label " + set[i] + " lies outside 0.."
            + LabelTable.MAX_LABEL);
      }
    }
    return set;
  }

  private static byte[] readSmall(org.apache.hadoop.fs.FileSystem fs, Path p, int max) throws IOException {
    try (InputStream in = fs.open(p)) {
      byte[] b = in.readNBytes(max + 1);
      if (b.length > max) {
        throw new IllegalArgumentException("--labels " + p + ": larger than " + max + " bytes, not a label table");
      }
      return b;
    }
  }

  /** {@code X0:X1,Y0:Y1,Z0:Z1}, checked as the scene's crop is ({@link Scene#checkCrop}), faults naming --crop. */
  static double[][] parseCrop(String text) {
    String[] axes = text.split(",", -1);
    if (axes.length != 3) {
      throw new IllegalArgumentException("--crop must be X0:X1,Y0:Y1,Z0:Z1 (first and last voxel indices kept per axis), got "
          + Echo.quote(text));
    }
    double[][] box = new double[3][];
    for (int a = 0; a < 3; a++) {
      String[] ends = axes[a].split(":", -1);
      if (ends.length != 2) {
        throw new IllegalArgumentException("--crop must be X0:X1,Y0:Y1,Z0:Z1 (first and last voxel indices kept per axis), got "
            + Echo.quote(text));
      }
      box[a] = new double[2];
      for (int e = 0; e < 2; e++) {
        try {
          box[a][e] = Double.parseDouble(ends[e].trim());
        } catch (NumberFormatException bad) {
          throw new IllegalArgumentException("--crop must be X0:X1,Y0:Y1,Z0:Z1 numbers, got " + Echo.quote(text));
        }
      }
    }
    try {
      Scene.checkCrop(box, "crop");
    } catch (IllegalArgumentException e) {
      throw new IllegalArgumentException("--crop " + Echo.quote(text) + ": " + e.getMessage(), e);
    }
    return box;
  }

  /** Each {@code NX,NY,NZ,D}, at most {@link Scene#MAX_CLIP_PLANES}, checked as the scene's planes are, faults naming --clip. */
  static double[][] parseClip(java.util.List<String> texts) {
    if (texts.size() > Scene.MAX_CLIP_PLANES) {
      throw new IllegalArgumentException("--clip is given " + texts.size() + " times, at most " + Scene.MAX_CLIP_PLANES
          + " planes are taken");
    }
    double[][] planes = new double[texts.size()][];
    for (int i = 0; i < planes.length; i++) {
      String t = texts.get(i);
      if (t.split(",", -1).length != 4) {
        throw new IllegalArgumentException("--clip must be NX,NY,NZ,D (keeping NX*x + NY*y + NZ*z <= D), got " + Echo.quote(t));
      }
      planes[i] = Args.finite(t, "--clip", "NX,NY,NZ,D", t);
      if (planes[i][0] == 0 && planes[i][1] == 0 && planes[i][2] == 0) {
        throw new IllegalArgumentException("--clip " + Echo.quote(t) + " has a zero normal: give NX, NY, NZ not all 0");
      }
    }
    return planes;
  }

  private static SceneSpec.Sweep parseSweep(String text) {
    String[] p = text.split(":");
    if (p.length != 3) {
      throw new IllegalArgumentException("--sweep must be PARAM:FROM:TO, got " + Echo.quote(text));
    }
    SceneSpec.Sweep sw = new SceneSpec.Sweep();
    sw.parameter = p[0].trim();
    sw.from = Args.finite(p[1], "--sweep", "PARAM:FROM:TO", text);
    sw.to = Args.finite(p[2], "--sweep", "PARAM:FROM:TO", text);
    if ("window".equals(sw.parameter) && sw.from.length == 2 && sw.to.length == 2
        && !(sw.from[0] < sw.from[1] && sw.to[0] < sw.to[1])) {
      throw new IllegalArgumentException("--sweep " + Echo.quote(text) + ": each window must be LO,HI with LO below HI");
    }
    return sw;
  }

  private static java.util.List<SceneSpec.Keyframe> readKeyframes(Configuration conf, String file) throws IOException {
    Path p = new Path(file);
    try (InputStream in = p.getFileSystem(conf).open(p)) {
      return SceneSpec.readKeyframes(in, file);
    } catch (java.io.FileNotFoundException e) {
      throw new IOException(file + ": keyframe file not found", e);
    }
  }

  private static Scene readScene(Configuration conf, String file) throws IOException {
    Path p = new Path(file);
    try (InputStream in = p.getFileSystem(conf).open(p)) {
      return Scene.read(in, file);
    } catch (java.io.FileNotFoundException e) {
      throw new IOException(file + ": scene file not found", e);
    }
  }
}
