package org.volmr.cli;

import java.io.IOException;
import java.io.InputStream;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import picocli.CommandLine.Option;

/** The scene flags shared by {@code render} and {@code reference}. */
final class SceneOptions {
  @Option(names = "--projection", defaultValue = "mip", description = "mip, minip, average, sum or dvr (default: ${DEFAULT-VALUE})")
  String projection;

  @Option(names = "--view", defaultValue = "+z",
      description = "+x, -x, +y, -y, +z, -z (look along that axis) or AZ,EL in degrees (default: ${DEFAULT-VALUE})")
  String view;

  @Option(names = "--size", description = "WxH pixels (default: the volume's two other dims for axis views)")
  String size;

  @Option(names = "--step", defaultValue = "0.5", description = "sample spacing in voxels (default: ${DEFAULT-VALUE})")
  double step;

  @Option(names = "--interpolation", defaultValue = "trilinear", description = "nearest or trilinear (default: ${DEFAULT-VALUE})")
  String interpolation;

  @Option(names = "--tf", paramLabel = "FILE", description = "DVR transfer function (JSON); default: a ramp over the value range")
  String tf;

  @Option(names = "--frames", defaultValue = "1", description = "frames to render (default: ${DEFAULT-VALUE})")
  int frames;

  @Option(names = "--orbit", defaultValue = "0", description = "azimuth degrees turned over all frames (default: ${DEFAULT-VALUE})")
  double orbit;

  @Option(names = "--zoom", defaultValue = "1", description = "3D zoom, > 1 magnifies (default: ${DEFAULT-VALUE})")
  double zoom;

  @Option(names = "--ert", defaultValue = "0.999",
      description = "DVR early ray termination threshold on opacity; 1 disables it (default: ${DEFAULT-VALUE})")
  double ert;

  /** The scene these flags describe, checked. */
  Scene scene(Configuration conf) throws IOException {
    Scene s = new Scene();
    s.projection = projection;
    s.view = view;
    if (size != null) {
      int[] wh = Args.size(size);
      s.width = wh[0];
      s.height = wh[1];
    }
    s.step = step;
    s.interpolation = interpolation;
    s.frames = frames;
    s.orbit = orbit;
    s.zoom = zoom;
    s.ertThreshold = ert;
    if (tf != null) {
      if (!"dvr".equalsIgnoreCase(projection)) {
        System.err.println("volmr: warning: --tf is ignored for --projection " + projection);
      } else {
        Path p = new Path(tf);
        try (InputStream in = p.getFileSystem(conf).open(p)) {
          s.transferFunction = TransferFunction.read(in, tf);
        } catch (java.io.FileNotFoundException e) {
          throw new IOException(tf + ": transfer function file not found", e);
        }
      }
    }
    return s.validate();
  }
}
