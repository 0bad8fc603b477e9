package org.volmr.cli;

import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.Counters;
import org.apache.hadoop.mapreduce.Job;
import org.volmr.mapreduce.RenderCounters;
import org.volmr.mapreduce.RenderJob;
import org.volmr.render.RenderKeys;
import org.volmr.local.LocalRenderer;
import org.volmr.store.OutputDirs;
import org.volmr.store.VolumeStore;
import org.volmr.tradeoff.ErrorBudget;
import org.volmr.volume.Volume;
import org.volmr.scene.Scene;
import picocli.CommandLine.Command;
import picocli.CommandLine.Mixin;
import picocli.CommandLine.Option;
import picocli.CommandLine.Parameters;

/** {@code volmr render}: the MapReduce render job. */
@Command(name = "render", mixinStandardHelpOptions = true,
    description = "Render a bricked volume with the MapReduce job (OpenCL kernels in the mappers): writes "
        + "OUTDIR/frame-NNNNN.png and .pfm per frame, and _SUCCESS when all are complete.")
final class RenderCommand extends HadoopCommand {
  @Parameters(index = "0", paramLabel = "DIR", description = "bricked volume directory (from 'volmr import')")
  String dir;

  @Mixin
  SceneOptions sceneOptions;

  @Option(names = "--reducers", defaultValue = "1", description = "reduce tasks (default: ${DEFAULT-VALUE})")
  int reducers;

  @Option(names = "--out", required = true, description = "output directory (must not exist)")
  String out;

  @Option(names = "--error-budget", paramLabel = "E",
      description = "choose the cheapest step, interpolation, 2D scale (and DVR early termination) whose RMSE against a "
          + "fine reference, divided by the image's peak (value range; 1 for DVR colour), is at most E on a calibration "
          + "render of frame 0 at 1/4 of the output size (at least 32x32); exit 2 when none is")
  Double errorBudget;



  @Override
  public Integer call() throws Exception {
    Scene scene = sceneOptions.scene(conf);
    if (errorBudget != null) {
      scene = chooseForBudget(scene);
    }
    long t = System.nanoTime();
    Job job = RenderJob.run(conf, new Path(dir), scene, new Path(out), reducers);
    double s = (System.nanoTime() - t) / 1e9;
    Counters c = job.getCounters();
    System.out.printf(java.util.Locale.ROOT, "rendered %d frame(s) of %s to %s in %.2f s: %d bricks read, %d fragments, %d samples%n",
        scene.frames, scene.projection, out, s, c.findCounter(RenderCounters.BRICKS_READ).getValue(),
        c.findCounter(RenderCounters.FRAGMENTS).getValue(), c.findCounter(RenderCounters.SAMPLES_TAKEN).getValue());
    return 0;
  }

  /** The scene with the settings {@code --error-budget} picks (see {@link ErrorBudget}); prints the choice. */
  private Scene chooseForBudget(Scene scene) throws java.io.IOException {
    if (!(errorBudget > 0) || !Double.isFinite(errorBudget)) {
      throw new IllegalArgumentException("--error-budget must be a positive number, got " + errorBudget);
    }
    for (String[] f : new String[][] {{"--step", String.valueOf(sceneOptions.step)},
        {"--interpolation", sceneOptions.interpolation}, {"--scale", String.valueOf(sceneOptions.scale)},
        {"--ert", String.valueOf(sceneOptions.ert)}}) {
      if (f[1] != null && !"null".equals(f[1])) {
        System.err.println("volmr: warning: " + f[0] + " is chosen by --error-budget; the value given is ignored");
      }
    }
    Path outDir = new Path(out);
    OutputDirs.requireAbsent(outDir.getFileSystem(conf), outDir);
    Path volumeDir = new Path(dir);
    LocalRenderer r = new LocalRenderer(conf, volumeDir);
    ErrorBudget.Choice c = ErrorBudget.choose(r, VolumeStore.readVolume(conf, volumeDir, r.meta()), scene, errorBudget,
        RenderKeys.tileSize(conf::get));
    System.out.println(c.describe(errorBudget));
    return c.scene;
  }
}
