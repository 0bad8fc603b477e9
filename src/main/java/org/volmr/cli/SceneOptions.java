package org.volmr.cli;

import org.volmr.config.Echo;
import java.io.IOException;
import java.io.InputStream;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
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
      description = "+x, -x, +y, -y, +z, -z (look along that axis) or AZ,EL in degrees (default: +z)")
  String view;

  @Option(names = "--size", description = "WxH pixels (default: the volume's two other dims for axis views)")
  String size;

  @Option(names = "--step", description = "sample spacing in voxels (default: 0.5)")
  Double step;

  @Option(names = "--interpolation", description = "nearest, trilinear or cubic (Catmull-Rom; needs --ghost 2 at import) (default: trilinear)")
  String interpolation;

  @Option(names = "--tf", paramLabel = "FILE", description = "DVR transfer function (JSON); default: a ramp over the value range")
  String tf;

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

  @Option(names = "--keyframes", paramLabel = "FILE.json",
      description = "flythrough: JSON array of {frame, eye, center, up}; cameras in between are interpolated")
  String keyframes;

  @Option(names = "--sweep", paramLabel = "PARAM:FROM:TO",
      description = "sweep iso, slice or window over the frames, e.g. iso:0.2:0.8 or window:0,100:50,150")
  String sweep;

  @Option(names = "--window", paramLabel = "LO,HI", description = "DVR: value range a normalized transfer function spans")
  String window;

  @Option(names = "--scale", paramLabel = "S", description = "2D scale: render at 1/S resolution and scale up (default: 1)")
  Double scale;

  @Option(names = "--outputs", paramLabel = "LIST", description = "files per frame: any of png,pfm,depth (default: all that apply)")
  String outputs;

  @Option(names = "--png16", description = "write 16-bit PNGs (default: 8-bit)")
  Boolean png16;

  @Option(names = "--transparent", description = "PNG with an alpha channel (DVR opacity, or coverage); DVR not over the background")
  Boolean transparent;

  @Option(names = "--background", paramLabel = "R,G,B", description = "DVR background colour in [0, 1] (default: 0,0,0)")
  String background;

  @Option(names = "--ert", description = "DVR early ray termination threshold on opacity; 1 disables it (default: 0.999)")
  Double ert;

  /** The scene the file and flags describe, checked. */
  Scene scene(Configuration conf) throws IOException {
    SceneSpec s = sceneFile == null ? new SceneSpec() : readScene(conf, sceneFile).toSpec();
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
    if (iso != null) {
      s.iso = iso;
    }
    if (slice != null) {
      s.slice = slice;
    }
    if (keyframes != null) {
      s.keyframes = readKeyframes(conf, keyframes);
      if (frames == null) {
        s.frames = s.keyframes.get(s.keyframes.size() - 1).frame + 1;
      }
    }
    if (sweep != null) {
      s.sweep = parseSweep(sweep);
    }
    if (window != null) {
      s.window = Args.pair(window, "--window");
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
    if (tf != null) {
      s.transferFunction = readTransferFunction(conf, tf);
    }
    Scene built = s.build();
    warnUnused(built);
    return built.withoutUnused();
  }

  /** The flag that sets each scene field {@link Scene#unusedFields} can name. */
  private String flagFor(String field) {
    switch (field) {
      case "fov": return fov != null ? "--fov" : null;
      case "iso": return iso != null ? "--iso" : null;
      case "slice": return slice != null ? "--slice" : null;
      case "window": return window != null ? "--window" : null;
      case "background": return background != null ? "--background" : null;
      case "ertThreshold": return ert != null ? "--ert" : null;
      case "transferFunction": return tf != null ? "--tf" : null;
      default: return null;
    }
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
      } else {
        System.err.println("volmr: warning: " + what + " does not apply to --projection " + s.projection + " and is ignored");
      }
    }
  }

  private static TransferFunction readTransferFunction(Configuration conf, String file) throws IOException {
    Path p = new Path(file);
    try (InputStream in = p.getFileSystem(conf).open(p)) {
      return TransferFunction.read(in, file);
    } catch (java.io.FileNotFoundException e) {
      throw new IOException(file + ": transfer function file not found", e);
    }
  }

  private static SceneSpec.Sweep parseSweep(String text) {
    String[] p = text.split(":");
    if (p.length != 3) {
      throw new IllegalArgumentException("--sweep must be PARAM:FROM:TO, got " + Echo.quote(text));
    }
    SceneSpec.Sweep sw = new SceneSpec.Sweep();
    sw.parameter = p[0].trim();
    try {
      sw.from = java.util.Arrays.stream(p[1].split(",")).mapToDouble(v -> Double.parseDouble(v.trim())).toArray();
      sw.to = java.util.Arrays.stream(p[2].split(",")).mapToDouble(v -> Double.parseDouble(v.trim())).toArray();
    } catch (NumberFormatException e) {
      throw new IllegalArgumentException("--sweep values must be numbers, got " + Echo.quote(text));
    }
    return sw;
  }

  private static java.util.List<SceneSpec.Keyframe> readKeyframes(Configuration conf, String file) throws IOException {
    Path p = new Path(file);
    try (InputStream in = p.getFileSystem(conf).open(p)) {
      return java.util.Arrays.asList(org.volmr.volume.StrictJson.mapper(true).readValue(
          org.volmr.volume.StrictJson.readFile(in, file), SceneSpec.Keyframe[].class));
    } catch (java.io.FileNotFoundException e) {
      throw new IOException(file + ": keyframe file not found", e);
    } catch (com.fasterxml.jackson.core.JacksonException e) {
      throw new IllegalArgumentException(file + ": not a keyframe list ([{\"frame\": 0, \"eye\": [x, y, z]}, ...]): "
          + e.getOriginalMessage(), e);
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
