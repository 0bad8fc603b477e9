package org.volmr.cli;

import java.util.concurrent.Callable;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.Counters;
import org.apache.hadoop.mapreduce.Job;
import org.volmr.mapreduce.RenderCounters;
import org.volmr.mapreduce.RenderJob;
import org.volmr.scene.Scene;
import picocli.CommandLine.Command;
import picocli.CommandLine.Mixin;
import picocli.CommandLine.Option;
import picocli.CommandLine.Parameters;

/** {@code volmr render}: the MapReduce render job. */
@Command(name = "render", mixinStandardHelpOptions = true,
    description = "Render a bricked volume with the MapReduce job (OpenCL kernels in the mappers): writes "
        + "OUTDIR/frame-NNNNN.png and .pfm per frame, and _SUCCESS when all are complete.")
final class RenderCommand implements Callable<Integer>, VolmrTool.NeedsConf {
  @Parameters(index = "0", paramLabel = "DIR", description = "bricked volume directory (from 'volmr import')")
  String dir;

  @Mixin
  SceneOptions sceneOptions;

  @Option(names = "--reducers", defaultValue = "1", description = "reduce tasks (default: ${DEFAULT-VALUE})")
  int reducers;

  @Option(names = "--out", required = true, description = "output directory (must not exist)")
  String out;

  private Configuration conf;

  @Override
  public void setConf(Configuration conf) {
    this.conf = conf;
  }

  @Override
  public Integer call() throws Exception {
    Scene scene = sceneOptions.scene(conf);
    long t = System.nanoTime();
    Job job = RenderJob.run(conf, new Path(dir), scene, new Path(out), reducers);
    double s = (System.nanoTime() - t) / 1e9;
    Counters c = job.getCounters();
    System.out.printf(java.util.Locale.ROOT, "rendered %d frame(s) of %s to %s in %.2f s: %d bricks read, %d fragments, %d samples%n",
        scene.frames, scene.projection, out, s, c.findCounter(RenderCounters.BRICKS_READ).getValue(),
        c.findCounter(RenderCounters.FRAGMENTS).getValue(), c.findCounter(RenderCounters.SAMPLES_TAKEN).getValue());
    return 0;
  }
}
