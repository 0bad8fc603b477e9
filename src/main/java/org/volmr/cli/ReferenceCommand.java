package org.volmr.cli;

import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.volmr.image.FrameWriter;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Scene;
import org.volmr.store.OutputDirs;
import org.volmr.store.VolumeStore;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;
import picocli.CommandLine.Command;
import picocli.CommandLine.Mixin;
import picocli.CommandLine.Option;
import picocli.CommandLine.Parameters;

/** {@code volmr reference}: the double-precision Java renderer, no Hadoop job, same outputs. */
@Command(name = "reference", mixinStandardHelpOptions = true,
    description = "Render with the plain-Java double-precision reference renderer (whole volume in memory, no "
        + "MapReduce, no OpenCL) to the same outputs as 'render'.")
final class ReferenceCommand extends HadoopCommand {
  @Parameters(index = "0", paramLabel = "DIR", description = "bricked volume directory (from 'volmr import')")
  String dir;

  @Mixin
  SceneOptions sceneOptions;

  @Option(names = "--out", required = true, description = "output directory (must not exist)")
  String out;



  @Override
  public Integer call() throws Exception {
    Path outDir = OutputDirs.check(conf, out);
    Scene scene = sceneOptions.scene(conf);
    org.volmr.image.Mp4Encoder.require(scene, conf::get);
    Path volumeDir = new Path(dir);
    VolumeMeta meta = VolumeStore.readMeta(conf, volumeDir);
    org.volmr.render.RenderWork.require(scene, meta, conf::get);
    Volume volume = VolumeStore.readVolume(conf, volumeDir, meta);
    long t = System.nanoTime();
    try (OutputDirs.Claim claim = OutputDirs.claim(conf, outDir)) {
      ReferenceRenderer r = new ReferenceRenderer(volume, meta, scene).withLabels(VolumeStore.readLabels(conf, volumeDir, meta));
      FrameWriter w = new FrameWriter(conf, claim.dir(), scene, meta);
      int[] size = scene.imageSize(meta);
      for (int f = 0; f < scene.frames; f++) {
        w.write(f, r.renderRaw(f), size[0], size[1]);
      }
      org.volmr.image.FrameSequenceWriter.write(conf, claim.dir(), scene);
      w.markSuccess();
      claim.publish();
    }
    System.out.printf(java.util.Locale.ROOT, "reference-rendered %d frame(s) of %s to %s in %.2f s%n", scene.frames,
        scene.projection, out, (System.nanoTime() - t) / 1e9);
    return 0;
  }
}
