package org.volmr.cli;

import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.Counters;
import org.apache.hadoop.mapreduce.Job;
import org.apache.hadoop.mapreduce.TaskCounter;
import org.volmr.mapreduce.RenderCounters;
import org.volmr.mapreduce.RenderJob;
import org.volmr.render.RenderKeys;
import org.volmr.render.RenderPlan;
import org.volmr.render.RenderWork;
import org.volmr.render.StageTimes;
import org.volmr.volume.VolumeMeta;
import org.volmr.local.LocalRenderer;
import org.volmr.store.OutputDirs;
import org.volmr.store.VolumeStore;
import org.volmr.tradeoff.ErrorBudget;
import org.volmr.tradeoff.Tradeoff;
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

  @Mixin
  ProgressOptions progressOptions;

  @Override
  public Integer call() throws Exception {
    org.volmr.config.StartupTrace.mark("render command parsed");
    Progress.intervalMillis(conf);
    Path outDir = OutputDirs.check(conf, out); // before any work: nothing is discarded for want of a place to publish
    org.volmr.config.StartupTrace.mark("output directory checked");
    Scene scene = sceneOptions.scene(conf);
    org.volmr.config.StartupTrace.mark("scene read");
    if (errorBudget != null) {
      scene = chooseForBudget(scene);
    }
    long t = System.nanoTime();
    Path volumeDir = new Path(dir);
    VolumeMeta meta = VolumeStore.readMeta(conf, volumeDir);
    org.volmr.config.StartupTrace.mark("volume description read");
    RenderWork.require(scene, meta, conf::get); // as RenderJob.run does first, before the plan below is made
    RenderPlan plan = new RenderPlan(scene, meta, RenderKeys.CULL.getBoolean(conf::get));
    int needed = plan.neededBricks().size();
    int outside = plan.bricksOutsideKeptRegion();
    StageTimes times = new StageTimes();
    if (RenderJob.isLocal(conf) && conf.get(TASK_REPORT_INTERVAL) == null) {
      // the local runner's tasks report progress and counters to this JVM every 3 s by default: fresher, at no cost here
      conf.setInt(TASK_REPORT_INTERVAL, 1000);
    }
    org.volmr.config.StartupTrace.mark("render plan made");
    if (RenderJob.isLocal(conf) && needed > 0) {
      Prewarm.openCl(conf); // while the job is submitted: its map task takes the device opened
    }
    Job job;
    try (Progress progress = Progress.start(conf, progressOptions.quiet, "render", "frame", scene.frames)) {
      int frames = scene.frames;
      long pairs = (long) needed * frames;
      job = RenderJob.run(conf, volumeDir, scene, outDir, reducers, times, new RenderJob.Watcher() {
        private String bricks = "bricks read " + needed + "/" + needed;

        @Override
        public void running(Job running) {
          if (progress.due()) {
            String shown = show(progress, running, frames, needed, pairs);
            bricks = shown != null ? shown : bricks;
          }
        }

        @Override
        public void writing(int done, int total) {
          progress.phase(2);
          if (progress.due()) {
            progress.update(frames * Math.min(MAP_SHARE + REDUCE_SHARE + WRITE_SHARE * done / (double) total, ALMOST_ALL),
                bricks + ", writing frames " + done + "/" + total);
          }
        }
      });
      double s = (System.nanoTime() - t) / 1e9;
      Counters c = job.getCounters();
      System.out.printf(java.util.Locale.ROOT, "rendered %d frame(s) of %s to %s in %.2f s: %d bricks read, %d fragments, %d samples%n",
          scene.frames, scene.projection, out, s, c.findCounter(RenderCounters.BRICKS_READ).getValue(),
          c.findCounter(RenderCounters.FRAGMENTS).getValue(), c.findCounter(RenderCounters.SAMPLES_TAKEN).getValue());
      progress.summary(summary(scene.frames, s, meta.bricks.size(), scene.cuts() ? outside : -1, c, times));
    }
    return 0;
  }

  /**
   * Shares of a render's time its phases take, for the progress bar and, until a phase begins, its ETA: ray casting
   * (the mappers) is most of a render of few frames; the reducers composite and write tiles (or frames); the client
   * then writes (or moves) the frames (measured on the demo's renders, see docs/measurements.md). Each phase is timed
   * by its own rate once it runs ({@link Progress#phase}): many small frames make the later phases the longer ones.
   */
  static final double MAP_SHARE = 0.9;
  static final double REDUCE_SHARE = 0.08;
  static final double WRITE_SHARE = 0.02;

  /** The most a running job shows as done. */
  private static final double ALMOST_ALL = 0.999;

  private static final String TASK_REPORT_INTERVAL = "mapreduce.task.progress-report.interval";

  /**
   * Shows the running job's progress; returns the detail shown (null when nothing was). The map phase's part is
   * counted in (brick, frame) pairs done (rendered or culled, from the counters; the bricks getSplits culled are not in {@code pairs}), so {@code frame k/N} says how many frames'
   * worth of bricks the mappers have ray-cast; the reducers' part is the job's reduce progress. When the status cannot be
   * fetched this time (a cluster's application master busy) nothing is shown: RenderJob judges the job's outcome, and
   * the next poll asks again.
   */
  private static String show(Progress progress, Job job, int frames, int needed, long pairs) {
    try {
      Counters c = job.getCounters();
      if (c == null) {
        return null;
      }
      long done = c.findCounter(RenderCounters.BRICK_FRAMES).getValue() + c.findCounter(RenderCounters.BRICK_FRAMES_CULLED).getValue();
      double map = pairs == 0 ? 1 : Math.min(1, done / (double) pairs);
      // phase 1 from when the mappers are done: the reducers' speed times the rest
      progress.phase(map >= 1 ? 1 : 0);
      double p = MAP_SHARE * map + REDUCE_SHARE * job.reduceProgress();
      // the job's last steps (commit) and assembling the frames follow: all frames done shows only as the summary
      String detail = "bricks read " + c.findCounter(RenderCounters.BRICKS_READ).getValue() + "/" + needed;
      progress.update(frames * Math.min(p, ALMOST_ALL), detail);
      return detail;
    } catch (java.io.IOException e) {
      return null; // see above: shown at a later poll
    }
  }

  /** The lines printed on stderr at the end: frames, bricks, samples, bytes shuffled, then time per stage. */
  static String summary(int frames, double seconds, int bricks, Counters c, StageTimes times) {
    return summary(frames, seconds, bricks, -1, c, times);
  }

  /**
   * As above; {@code outside} (where not negative) is how many of the bricks culled lie wholly
   * outside the crop box and clip planes (render.RenderPlan#bricksOutsideKeptRegion), said after the culled count.
   */
  static String summary(int frames, double seconds, int bricks, int outside, Counters c, StageTimes times) {
    long read = c.findCounter(RenderCounters.BRICKS_READ).getValue();
    long lattice = c.findCounter(RenderCounters.SAMPLES_LATTICE).getValue();
    long taken = c.findCounter(RenderCounters.SAMPLES_TAKEN).getValue();
    long shuffled = c.findCounter(TaskCounter.REDUCE_SHUFFLE_BYTES).getValue();
    StringBuilder s = new StringBuilder(String.format(java.util.Locale.ROOT,
        "render: %d frame(s) in %s; bricks: %d read, %d culled%s of %d (brick-frames: %d rendered, %d culled); "
            + "samples: %d lattice, %d evaluated (%.0f%%); shuffled %s (fragments %s before the combiner)%n",
        frames, Progress.seconds(seconds), read, bricks - read, outside < 0 ? "" : " (" + outside
            + " outside the crop box and clip planes)", bricks, c.findCounter(RenderCounters.BRICK_FRAMES).getValue(),
        c.findCounter(RenderCounters.BRICK_FRAMES_CULLED).getValue(), lattice, taken, lattice == 0 ? 0.0 : 100.0 * taken / lattice,
        Progress.bytes(shuffled), Progress.bytes(c.findCounter(RenderCounters.FRAGMENT_BYTES).getValue())));
    s.append("render: time per stage (summed over tasks): ");
    RenderCounters[] stages = {RenderCounters.MS_READ, RenderCounters.MS_CONVERT, RenderCounters.MS_UPLOAD,
        RenderCounters.MS_RAY_SETUP, RenderCounters.MS_KERNEL, RenderCounters.MS_FRAGMENT_CUT, RenderCounters.MS_COMPOSITE};
    for (RenderCounters k : stages) {
      String name = k.name().substring(3).toLowerCase(java.util.Locale.ROOT).replace('_', ' ');
      s.append(name).append(' ').append(Progress.seconds(c.findCounter(k).getValue() / 1e3)).append(", ");
    }
    s.append("write frames ").append(Progress.seconds(times.seconds(StageTimes.Stage.WRITE)));
    long unchained = c.findCounter(RenderCounters.TASKS_UNCHAINED_SIGNALS).getValue();
    if (unchained > 0) {
      s.append(String.format(java.util.Locale.ROOT, "%nrender: warning: %d map task(s) ran OpenCL without the JVM's signal"
          + " handlers chained (libjsig not preloaded), where a kernel build may fail or the task die with SIGSEGV: see"
          + " docs/usage.md, \"Signal chaining\"", unchained));
    }
    return s.toString();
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
    Path volumeDir = new Path(dir);
    VolumeMeta meta = VolumeStore.readMeta(conf, volumeDir);
    // the calibration's fine reference is the most work the choice does: bounded as a render is
    RenderWork.require(Tradeoff.referenceScene(ErrorBudget.calibrationScene(scene, meta), meta, ErrorBudget.REFERENCE_STEP),
        meta, conf::get);
    LocalRenderer r = new LocalRenderer(conf, volumeDir);
    ErrorBudget.Choice c = ErrorBudget.choose(r, VolumeStore.readVolume(conf, volumeDir, r.meta()), scene, errorBudget,
        RenderKeys.tileSize(conf::get));
    System.out.println(c.describe(errorBudget));
    return c.scene;
  }
}
