package org.volmr.cli;

import java.io.OutputStream;
import java.util.ArrayList;
import java.util.List;
import java.util.Locale;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.volmr.render.RenderKeys;
import org.volmr.local.LocalRenderer;
import org.volmr.store.OutputDirs;
import org.volmr.store.VolumeStore;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.tradeoff.Tradeoff;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;
import picocli.CommandLine.Command;
import picocli.CommandLine.Mixin;
import picocli.CommandLine.Option;
import picocli.CommandLine.Parameters;

/** {@code volmr tradeoff}: time and error of the speed/accuracy knobs around a base scene. */
@Command(name = "tradeoff", mixinStandardHelpOptions = true,
    description = "Sweep step, interpolation, early termination, 2D scale, algorithm and sampler around a base scene, "
        + "render each with the OpenCL path (no Hadoop job), time it and compare it with a fine double-precision "
        + "reference: writes OUTDIR/tradeoff.csv and OUTDIR/tradeoff.png (RMSE against time, Pareto front marked).")
final class TradeoffCommand extends HadoopCommand {
  @Parameters(index = "0", paramLabel = "SCENE.json|DIR",
      description = "a scene file naming its volume (field \"volume\"), or a bricked volume directory (from 'volmr import')")
  String dir;

  @Mixin
  SceneOptions sceneOptions;

  @Option(names = "--repeats", defaultValue = "3", description = "timed renders per setting after one warm-up; the median "
      + "is reported (default: ${DEFAULT-VALUE})")
  int repeats;

  @Option(names = "--requantize", description = "also sweep the voxel storage precision: the volume requantised to 16 "
      + "and 8 bits over its value range (allow this only where such storage is acceptable)")
  boolean requantize;

  @Option(names = "--out", required = true, description = "output directory (must not exist)")
  String out;

  @Mixin
  ProgressOptions progressOptions;



  @Override
  public Integer call() throws Exception {
    Progress.intervalMillis(conf);
    Path outDir = OutputDirs.check(conf, out);
    System.setProperty("java.awt.headless", "true");
    if (repeats < 1) {
      throw new IllegalArgumentException("--repeats must be at least 1, got " + repeats);
    }
    if (dir.endsWith(".json")) {
      if (sceneOptions.sceneFile != null) {
        throw new IllegalArgumentException("give the scene either as SCENE.json or with --scene, not both");
      }
      sceneOptions.sceneFile = dir;
    }
    Scene base = sceneOptions.scene(conf);
    if (dir.endsWith(".json")) {
      if (base.volume == null) {
        throw new IllegalArgumentException(dir + ": the scene names no volume: add \"volume\": \"DIR\" or pass DIR");
      }
      dir = base.volume;
    }
    Path volumeDir = new Path(dir);
    VolumeMeta meta = VolumeStore.readMeta(conf, volumeDir);
    org.volmr.render.RenderWork.require(base, meta, conf::get);
    FileSystem fs = outDir.getFileSystem(conf);
    if (base.frames > 1) {
      System.err.println("volmr: warning: tradeoff measures frame 0 only");
    }
    long t0 = System.nanoTime();
    try (OutputDirs.Claim claim = OutputDirs.claim(conf, outDir)) {
      Path work = claim.dir();
      LocalRenderer r = new LocalRenderer(conf, volumeDir);
      int tileSize = RenderKeys.tileSize(conf::get);
      List<Tradeoff.Setting> settings = Tradeoff.settings(base, meta, r.cl().supportsImages(), requantize);
      double finest = Double.POSITIVE_INFINITY;
      for (Tradeoff.Setting s : settings) {
        finest = Math.min(finest, s.step);
      }
      Scene refScene = Tradeoff.referenceScene(base, meta, finest / 4);
      long tr = System.nanoTime();
      float[] ref = Tradeoff.reference(VolumeStore.readVolume(conf, volumeDir, meta), meta, refScene, 0);
      double refS = (System.nanoTime() - tr) / 1e9;
      double peak = Tradeoff.peak(base, meta, ref);
      int[] size = base.outputSize(meta);
      System.out.printf(Locale.ROOT, "reference: %s, step %s, %dx%d, in %.1f s; peak %s; %d settings on %s%n",
          refScene.interpolation, refScene.step, size[0], size[1], refS, peak, settings.size(), r.cl());
      List<Tradeoff.Measurement> rows = new ArrayList<>();
      long tm = System.nanoTime();
      try (Progress progress = Progress.start(conf, progressOptions.quiet, "tradeoff", "setting", settings.size())) {
        for (Tradeoff.Setting s : settings) {
          Tradeoff.Measurement m = Tradeoff.measure(r, base, s, ref, peak, repeats, tileSize);
          rows.add(m);
          System.out.printf(Locale.ROOT, "  %-22s %8.4f s  rmse %.4g  ssim %.4f%n", s.name, m.timeS, m.metrics.rmse, m.metrics.ssim);
          progress.update(rows.size(), s.name);
        }
        progress.summary(String.format(Locale.ROOT, "tradeoff: %d settings x %d timed renders (+1 warm-up) in %s; reference %s",
            rows.size(), repeats, Progress.seconds((System.nanoTime() - tm) / 1e9), Progress.seconds(refS)));
      }
      Tradeoff.markPareto(rows);
      boolean dvr = base.projectionMode() == Projection.DVR;
      try (OutputStream os = fs.create(new Path(work, "tradeoff.csv"), false)) {
        Tradeoff.writeCsv(os, rows, dvr);
      }
      Tradeoff.writePlot(fs, new Path(work, "tradeoff.png"), rows, String.format(Locale.ROOT, "%s, %s, %dx%d",
          volumeDir.getName(), base.projection, size[0], size[1]));
      claim.publish();
      System.out.printf(Locale.ROOT, "tradeoff of %d settings written to %s in %.1f s%n", rows.size(), out,
          (System.nanoTime() - t0) / 1e9);
      return 0;
    }
  }
}
