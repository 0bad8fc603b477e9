package org.volmr.mapreduce;

import java.io.IOException;
import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileStatus;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.Job;
import org.apache.hadoop.mapreduce.TaskCompletionEvent;
import org.apache.hadoop.mapreduce.lib.output.FileOutputFormat;
import org.apache.hadoop.mapreduce.lib.output.SequenceFileOutputFormat;
import org.volmr.cl.ClKeys;
import org.volmr.cl.DeviceTuning;
import org.volmr.image.FrameSequenceWriter;
import org.volmr.image.FrameWriter;
import org.volmr.render.RenderKeys;
import org.volmr.render.RenderWork;
import org.volmr.render.StageTimes;
import org.volmr.render.TileGrid;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.store.OutputDirs;
import org.volmr.store.VolumeStore;
import org.volmr.volume.VolumeMeta;

/**
 * The render job: configures it consistently in one call ({@link #configure}), runs it, then
 * assembles the reducers' tiles into {@code frame-NNNNN.png/.pfm} and writes {@code _SUCCESS}
 * only when every frame is complete. Everything is written under a private temporary directory
 * beside {@code OUTDIR} (reducers' tiles under its {@code _tiles}) and published with one rename
 * ({@link OutputDirs}); on any failure, or when the JVM is shut down, the temporary directory is
 * removed, so nothing half-written is left and {@code OUTDIR} is never touched.
 */
public final class RenderJob {
  /** Reduce tasks a render may ask for; each costs a task start and a tiles file, however few tiles it gets. */
  public static final int MAX_REDUCERS = 1000;

  /** Folder under the output directory where reducers write finished tiles. */
  public static final String TILES_DIR = "_tiles";
  private static final String IMAGE_WIDTH = "volmr.internal.image.width";
  private static final String IMAGE_HEIGHT = "volmr.internal.image.height";

  private RenderJob() {}

  /** Thrown when the job fails; the message is the task's own error when it can be found. */
  public static final class RenderFailedException extends IOException {
    private static final long serialVersionUID = 1L;

    public RenderFailedException(String message) {
      super(message);
    }

    /** With the task's exception, when the runner gave it (shown with VOLMR_DEBUG). */
    public RenderFailedException(String message, Throwable cause) {
      super(message, cause);
    }
  }

  public static Scene getScene(Configuration conf) {
    String json = JobKeys.SCENE.get(conf::get);
    if (json.isEmpty()) {
      throw new IllegalArgumentException(JobKeys.SCENE.key() + " is not set: no scene to render");
    }
    try {
      return Scene.fromJson(json);
    } catch (IOException e) {
      throw new IllegalArgumentException(JobKeys.SCENE.key() + " is not a valid scene: " + e.getMessage(), e);
    }
  }

  public static int[] getImageSize(Configuration conf) {
    return new int[] {conf.getInt(IMAGE_WIDTH, 0), conf.getInt(IMAGE_HEIGHT, 0)};
  }

  /** Whether {@code conf} runs its jobs in this JVM, on Hadoop's local runner (the default framework). */
  public static boolean isLocal(Configuration conf) {
    return "local".equals(conf.get("mapreduce.framework.name", "local"));
  }

  /** Share of the heap a reduce keeps shuffled map outputs in during the reduce (Hadoop's default: 0). */
  static final String REDUCE_INPUT_BUFFER = "mapreduce.reduce.input.buffer.percent";

  /**
   * The local runner's reducer keeps the fragments it has shuffled into memory there for the reduce,
   * up to 70% of the heap (Hadoop's shuffle already holds them in memory, up to its own 70%); Hadoop's
   * default, 0, first writes them all to disk and reads them back (217 MB for the brain's 36-frame
   * DVR orbit: its reduce phase took 0.69 s that way, 0.55 s kept in memory). A job of one frame, running one map
   * task at a time ({@link #LOCAL_MAPS}, Hadoop's default 1), takes all bricks in one split: more splits only add a
   * task's set-up, sort buffer, spill and shuffle each (a 512x512 frame of a 256^3 volume in 64 bricks: 3 splits by
   * file block, 0.15 s more; docs/bench/2026-12-24-7166cef-startup.md); a 36-frame DVR orbit of it was 8-10% slower in
   * one split, so more frames keep the blocks. The client polls the finished job every {@link #LOCAL_POLL_MS} ms
   * (a call into this JVM; Hadoop's cluster client polls every 5 s, a render elsewhere every 50 ms), and the tasks'
   * process tree is {@link NoProcessTree} (Hadoop's measures nothing here and starts two child processes). A user's
   * own settings are kept.
   */
  static void localRunnerSettings(Configuration conf, int frames) {
    setUnlessUsers(conf, REDUCE_INPUT_BUFFER, "0.7");
    setUnlessUsers(conf, POLL_INTERVAL, Integer.toString(LOCAL_POLL_MS));
    setUnlessUsers(conf, PROCESS_TREE, NoProcessTree.class.getName());
    if (frames == 1 && conf.getInt(LOCAL_MAPS, 1) <= 1) {
      setUnlessUsers(conf, JobKeys.BRICKS_PER_SPLIT.key(), Integer.toString(Integer.MAX_VALUE));
    }
  }

  /** Milliseconds between the client's polls of a job on the local runner: on average half of it is lost at the end. */
  static final int LOCAL_POLL_MS = 10;
  static final String POLL_INTERVAL = "mapreduce.client.completion.pollinterval";
  /** The class of the tasks' process tree (memory and CPU counters). */
  static final String PROCESS_TREE = "mapreduce.job.process-tree.class";

  /** How many map tasks the local runner runs at once. */
  static final String LOCAL_MAPS = "mapreduce.local.map.tasks.maximum";

  /** Sets {@code key} to {@code value} unless a configuration file or the user already set it. */
  private static void setUnlessUsers(Configuration conf, String key, String value) {
    String[] from = conf.getPropertySources(key);
    if (from == null || (from.length == 1 && from[0].endsWith("-default.xml"))) {
      conf.set(key, value);
    }
  }

  /**
   * Makes {@code job} a render of {@code scene} over the volume in {@code volumeDir}: input format,
   * mapper, combiner (order-free projections only), partitioner, sort and grouping comparators,
   * reducer and output, all at once.
   */
  public static void configure(Job job, Path volumeDir, VolumeMeta meta, Scene scene, Path outDir, int reducers) {
    if (reducers < 1 || reducers > MAX_REDUCERS) {
      throw new IllegalArgumentException("reducers must be between 1 and " + MAX_REDUCERS + ", got " + reducers);
    }
    Configuration conf = job.getConfiguration();
    VolumeInputFormat.setVolumeDir(conf, volumeDir);
    conf.set(JobKeys.SCENE.key(), scene.toJson());
    int[] size = scene.imageSize(meta);
    conf.setInt(IMAGE_WIDTH, size[0]);
    conf.setInt(IMAGE_HEIGHT, size[1]);
    RenderKeys.tileSize(conf::get);
    RenderKeys.maxRaysPerLaunch(conf::get);
    // the output directory gets frames and our own _SUCCESS; tiles are intermediate
    conf.setBoolean("mapreduce.fileoutputcommitter.marksuccessfuljobs", false);
    if (isLocal(conf)) {
      localRunnerSettings(conf, scene.frames);
      SeriesFrames series = SeriesFrames.of(conf);
      int framesPerTask = series.isSet() ? SeriesSplits.mostTimestepsPerTask(conf, scene.frames) : scene.frames;
      setUnlessUsers(conf, SortBuffer.SORT_MB, Integer.toString(SortBuffer.megabytes(SortBuffer.largestTaskBytes(scene, meta,
          RenderKeys.tileSize(conf::get), framesPerTask), conf.getFloat(SortBuffer.SPILL_PERCENT, 0.8f))));
    } else {
      // Hadoop polls a finished job only every 5 s by default; keep a user's own setting
      setUnlessUsers(conf, POLL_INTERVAL, "50");
      // a cluster's tasks need the job jar; the local runner's tasks run in this JVM with these
      // classes, and setting the jar would copy it (70 MB for the standalone jar) into staging per job
      job.setJarByClass(RenderJob.class);
      chainTaskSignals(conf);
    }
    job.setJobName("volmr render " + scene.projection + " " + volumeDir.getName());
    job.setInputFormatClass(VolumeInputFormat.class);
    job.setMapperClass(RenderMapper.class);
    job.setMapOutputKeyClass(SubImageKey.class);
    job.setMapOutputValueClass(FragmentWritable.class);
    boolean wholeFrames = framesInReducers(conf, scene, size, reducers);
    conf.setBoolean(JobKeys.FRAMES_IN_REDUCERS.key(), wholeFrames);
    if (!wholeFrames && bandsInReducers(conf, scene, meta, size)) {
      BandPlan.forJob(scene, meta, RenderKeys.tileSize(conf::get), reducers, RenderKeys.CULL.getBoolean(conf::get))
          .configure(conf);
    } else if (!wholeFrames) {
      conf.set(JobKeys.REDUCER_PLAN.key(), ReducerPlan.forJob(scene, meta, RenderKeys.tileSize(conf::get), reducers,
          RenderKeys.CULL.getBoolean(conf::get)).encode());
    }
    job.setPartitionerClass(TilePartitioner.class);
    job.setSortComparatorClass(SubImageKey.Comparator.class);
    job.setGroupingComparatorClass(SubImageKey.GroupComparator.class);
    Projection p = scene.projectionMode();
    if (p.exactlyOrderFree()) {
      // max, min, slice sample, nearest hit: the same bits in any order, merged map-side
      job.setCombinerClass(CompositeReducer.class);
    }
    job.setReducerClass(CompositeReducer.class);
    job.setNumReduceTasks(reducers);
    job.setOutputKeyClass(SubImageKey.class);
    job.setOutputValueClass(FragmentWritable.class);
    job.setOutputFormatClass(SequenceFileOutputFormat.class);
    // tiles are read back by seeking to tile rows (TileBands): never block-compressed
    FileOutputFormat.setCompressOutput(job, false);
    FileOutputFormat.setOutputPath(job, new Path(outDir, TILES_DIR));
  }

  /** Environment key of the map tasks' LD_PRELOAD (Hadoop's per-variable form of {@code mapreduce.map.env}). */
  static final String MAP_PRELOAD = "mapreduce.map.env.LD_PRELOAD";

  /**
   * Map tasks build OpenCL kernels, so their JVMs preload {@code libjsig} ({@link org.volmr.cl.SignalChaining}):
   * the tasks' own JVM's, {@code $JAVA_HOME/lib/libjsig.so}. A job whose map environment already sets
   * LD_PRELOAD keeps it as it is.
   */
  static void chainTaskSignals(Configuration conf) {
    String list = conf.get("mapreduce.map.env", "");
    if (conf.get(MAP_PRELOAD) != null || list.matches("(?s)(.*,)?\\s*LD_PRELOAD\\s*=.*")) {
      return;
    }
    conf.set(MAP_PRELOAD, "$JAVA_HOME/lib/libjsig.so");
  }

  /**
   * Renders and writes the frames.
   *
   * @return the finished job (for its counters)
   * @throws IllegalArgumentException for a bad scene or configuration, or an existing output directory
   *     (also one that appeared while the job ran: exactly one of two jobs given the same output publishes)
   * @throws IOException for bad data or a failed job; nothing is left at {@code outDir}
   */
  public static Job run(Configuration conf, Path volumeDir, Scene scene, Path outDir, int reducers)
      throws IOException, InterruptedException {
    return run(conf, volumeDir, scene, outDir, reducers, null);
  }

  /**
   * As {@link #run(Configuration, Path, Scene, Path, int)}, adding the time spent writing frames to
   * {@code times} (when given). The job writes under a private temporary directory beside
   * {@code outDir} ({@link OutputDirs#claim}); the steps after the job are separate: assemble the
   * frames, write whatever else belongs in the output, mark it complete with {@code _SUCCESS},
   * publish it onto {@code outDir} with one rename.
   */
  public static Job run(Configuration conf, Path volumeDir, Scene scene, Path outDir, int reducers, StageTimes times)
      throws IOException, InterruptedException {
    return run(conf, volumeDir, scene, outDir, reducers, times, null);
  }

  /**
   * Looks at the job while it runs (progress bars, progress lines): called on the thread that
   * waits for the job, once per completion poll ({@code mapreduce.client.completion.pollinterval}),
   * with the submitted, still running job. It should return quickly and throttle its own work.
   */
  @FunctionalInterface
  public interface Watcher {
    void running(Job job) throws InterruptedException;

    /**
     * After the job, while its frames are written (assembled from the reducers' tiles, or the reducers' files moved
     * into place): {@code done} of {@code total} are, called on the same thread after each frame.
     */
    default void writing(int done, int total) {
    }
  }

  /** As {@link #run(Configuration, Path, Scene, Path, int, StageTimes)}, with {@code watcher} (when given) called while the job runs. */
  public static Job run(Configuration conf, Path volumeDir, Scene scene, Path outDir, int reducers, StageTimes times,
      Watcher watcher) throws IOException, InterruptedException {
    VolumeMeta top = VolumeStore.readMeta(conf, volumeDir);
    SeriesFrames series = SeriesFrames.of(conf);
    series.check(volumeDir, top, scene.frames);
    // the geometry is every timestep's; the value range the frames' (a series' global one unless per timestep)
    VolumeMeta meta = series.frameMeta(top, 0);
    RenderWork.require(scene, meta, conf::get); // the scene servable, its work bounded
    org.volmr.image.Mp4Encoder.require(scene, conf::get); // an MP4 asked for: its encoder installed
    ClKeys.deviceType(conf::get); // a bad device type is a bad parameter, not a failed task
    ClKeys.maxDeviceMemory(conf::get); // so is a bad device memory cap
    ClKeys.packet(conf::get); // and a bad packet width
    ClKeys.workGroupTile(conf::get); // or work-group tile, or skip block, or prefetch
    ClKeys.packetSkipBlock(conf::get);
    ClKeys.packetPrefetch(conf::get);
    ClKeys.packetSkipBoundPass(conf::get);
    JobKeys.TIMESTEPS_PER_SPLIT.getInt(conf::get, 0, Integer.MAX_VALUE); // and a bad count of timesteps a split
    try (OutputDirs.Claim claim = OutputDirs.claim(conf, outDir)) {
      Path work = claim.dir();
      org.volmr.config.StartupTrace.mark("output claimed");
      Job job = Job.getInstance(new Configuration(conf));
      configure(job, volumeDir, meta, scene, work, reducers);
      // whether and where to tune, when given to this JVM as system properties (a test run, a bench), holds for
      // the tasks too, which on a cluster run in JVMs of their own
      for (org.volmr.config.ConfigKey k : List.of(ClKeys.TUNING, ClKeys.TUNING_DIR)) {
        String v = System.getProperty(k.key());
        if (v != null && job.getConfiguration().get(k.key()) == null) {
          job.getConfiguration().set(k.key(), v);
        }
      }
      if (isLocal(job.getConfiguration())) {
        LocalDirs.forJob(job, claim); // staging and job cache private to the user and the job
        // the tasks share this process's device: its tuning is chosen once, here, and handed to them
        String tuning = DeviceTuning.chooseForJob(job.getConfiguration()::get);
        if (tuning != null) {
          job.getConfiguration().set(ClKeys.TUNING_CHOSEN.key(), tuning);
        }
        org.volmr.config.StartupTrace.mark("device tuning chosen");
      }
      claim.onInterrupt(() -> stop(job));
      org.volmr.config.StartupTrace.mark("job configured");
      boolean ok;
      try (LocalRunnerErrors seen = LocalRunnerErrors.watch(job.getConfiguration())) {
        try {
          ok = waitFor(job, watcher);
        } catch (ClassNotFoundException e) {
          throw new IOException("job classes missing: " + e.getMessage(), e);
        }
        if (!ok) {
          seen.awaitFirst(job.getJobID(), 2000); // the local runner logs why just after it marks the job failed
          throw new RenderFailedException(failureMessage(job, seen), seen.first(job.getJobID()));
        }
      }
      org.volmr.config.StartupTrace.mark("job complete");
      // 1. the frames: written by the reducers, or assembled here from their tiles
      long w0 = System.nanoTime();
      Watcher w = watcher != null ? watcher : new Watcher() {
        @Override
        public void running(Job j) {
        }
      };
      ReducerShuffle.collect(job, new Path(work, TILES_DIR));
      FrameWriter frames = framesInReducers(job.getConfiguration()) ? collectFrames(job.getConfiguration(), top, scene, work, w)
          : job.getConfiguration().getInt(JobKeys.BAND_ROWS.key(), 0) > 0 ? collectBands(job.getConfiguration(), top, scene, work, w)
          : assemble(job.getConfiguration(), top, scene, work, w);
      if (times != null) {
        times.add(StageTimes.Stage.WRITE, System.nanoTime() - w0);
      }
      // 2. outputs made from the finished frames (movie.gif, sheet.png), into work, before the directory is marked complete
      FrameSequenceWriter.write(job.getConfiguration(), work, scene);
      // 3. complete: _SUCCESS, then 4. published onto outDir with one rename
      frames.markSuccess();
      claim.publish();
      org.volmr.config.StartupTrace.mark("published");
      return job;
    }
  }

  /**
   * Submits the job and waits for it as {@code job.waitForCompletion(false)} does (no log lines),
   * calling {@code watcher} at each poll; true when it succeeded.
   */
  private static boolean waitFor(Job job, Watcher watcher) throws IOException, InterruptedException, ClassNotFoundException {
    if (watcher == null) {
      return job.waitForCompletion(false);
    }
    job.submit();
    org.volmr.config.StartupTrace.mark("job submitted");
    int poll = Job.getCompletionPollInterval(job.getConfiguration());
    while (!job.isComplete()) {
      watcher.running(job);
      Thread.sleep(poll);
    }
    return job.isSuccessful();
  }

  /** Kills a running job and waits (a few seconds at most) for its tasks to stop writing. */
  private static void stop(Job job) {
    try {
      if (job.getJobState() == null || job.isComplete()) {
        return;
      }
      job.killJob();
      long end = System.nanoTime() + 10_000_000_000L;
      while (!job.isComplete() && System.nanoTime() < end) {
        Thread.sleep(50);
      }
    } catch (IOException | IllegalStateException e) {
      // not submitted yet, or gone: nothing runs
    } catch (InterruptedException e) {
      Thread.currentThread().interrupt();
    }
  }

  /** The task error that failed the job, first line of each distinct one; the job's own info otherwise. */
  static String failureMessage(Job job, LocalRunnerErrors seen) throws IOException, InterruptedException {
    List<String> found = new ArrayList<>(TaskErrors.read(job.getConfiguration(), FileOutputFormat.getOutputPath(job)));
    if (found.isEmpty()) {
      found.addAll(seen.lines(job.getJobID()));
    }
    if (!found.isEmpty()) {
      return String.join("; ", found);
    }
    TaskCompletionEvent[] events = job.getTaskCompletionEvents(0, 1000);
    for (TaskCompletionEvent e : events) {
      if (e.getStatus() == TaskCompletionEvent.Status.FAILED || e.getStatus() == TaskCompletionEvent.Status.TIPFAILED) {
        for (String d : job.getTaskDiagnostics(e.getTaskAttemptId())) {
          String line = rootLine(d);
          if (!line.isEmpty() && !found.contains(line)) {
            found.add(line);
          }
        }
      }
    }
    if (found.isEmpty()) {
      String info = job.getStatus().getFailureInfo();
      boolean none = info == null || info.isBlank() || "NA".equals(info.strip());
      found.add("render job " + job.getJobID() + " failed" + (none ? " and no task reported why (see the job's task logs)"
          : ": " + rootLine(info)));
    }
    return String.join("; ", found);
  }

  /** First line of a stack trace, without the exception class name prefix. */
  static String rootLine(String trace) {
    String line = trace.strip().lines().findFirst().orElse("");
    line = line.replaceFirst("^Error: ", "");
    int colon = line.indexOf(": ");
    if (colon > 0 && line.substring(0, colon).matches("[\\w.$]+(Exception|Error)")) {
      line = line.substring(colon + 2);
    }
    return line;
  }

  /**
   * Reads every reducer's tiles, frame by frame, writes the finished frames and removes the tiles;
   * returns the writer. Frames are assembled one row of screen tiles at a time ({@link TileBands}):
   * what is held is a couple of tile rows and a few image rows, never a frame.
   */
  static FrameWriter assemble(Configuration conf, VolumeMeta meta, Scene scene, Path outDir, Watcher watcher)
      throws IOException {
    Path tilesDir = new Path(outDir, TILES_DIR);
    FileSystem fs = tilesDir.getFileSystem(conf);
    FileStatus[] parts = fs.listStatus(tilesDir, p -> p.getName().startsWith("part-"));
    int[] size = scene.imageSize(meta);
    TileGrid grid = new TileGrid(size[0], size[1], RenderKeys.tileSize(conf::get));
    SeriesFrames series = SeriesFrames.of(conf);
    FrameWriter writer = new FrameWriter(conf, outDir, scene, frame -> series.frameMeta(meta, frame));
    int threads = writeThreads(conf, scene, size);
    try (TileBands bands = new TileBands(conf, parts, grid, scene.projectionMode())) {
      if (threads <= 1) {
        for (int frame = 0; frame < scene.frames; frame++) {
          bands.startFrame(frame);
          writer.write(frame, bands);
          watcher.writing(frame + 1, scene.frames);
        }
      } else {
        writeInParallel(writer, bands, scene.frames, threads, watcher);
      }
      bands.finish(scene.frames);
    }
    fs.delete(tilesDir, true);
    return writer;
  }

  /**
   * Whether a job's reducers write its frames ({@link JobKeys#REDUCE_WRITE_FRAMES}): asked, or
   * (auto) when every reducer gets a frame and a frame's raw pixels fit {@link #PARALLEL_FRAME_BYTES}.
   */
  static boolean framesInReducers(Configuration conf, Scene scene, int[] size, int reducers) {
    Boolean asked = JobKeys.REDUCE_WRITE_FRAMES.getAutoBoolean(conf::get);
    return asked != null ? asked
        : scene.frames >= reducers && 4L * size[0] * size[1] * scene.projectionMode().channels() <= PARALLEL_FRAME_BYTES;
  }

  /**
   * Whether a job's reducers that do not write whole frames write them in bands ({@link JobKeys#REDUCE_WRITE_BANDS}):
   * only for frames that can be ({@link FrameWriter#bandable}); auto when a frame's raw pixels exceed
   * {@link #PARALLEL_FRAME_BYTES}.
   */
  static boolean bandsInReducers(Configuration conf, Scene scene, VolumeMeta meta, int[] size) {
    Boolean given = JobKeys.REDUCE_WRITE_BANDS.getAutoBoolean(conf::get);
    boolean asked = given != null ? given : 4L * size[0] * size[1] * scene.projectionMode().channels() > PARALLEL_FRAME_BYTES;
    return asked && FrameWriter.bandable(scene, meta);
  }

  /** Set on a finished job's configuration by the client: how its frames were written ({@link #framesWritten}). */
  static final String FRAMES_WRITTEN = "volmr.job.frames-written";

  /**
   * How a job {@link #run} finished wrote its frames, for its summary: "by the client", "by the reducers", "by the
   * reducers in bands, joined by the file system" or "by the reducers in bands, joined by the client".
   */
  public static String framesWritten(Job job) {
    return job.getConfiguration().get(FRAMES_WRITTEN, "by the client");
  }

  /**
   * Joins the bands the reducers wrote (committed under {@code outDir/_tiles}) into each frame's files and removes the
   * tiles folder; notes on {@code conf} how they were joined ({@link #FRAMES_WRITTEN}). Returns the writer that marks
   * the directory complete.
   */
  static FrameWriter collectBands(Configuration conf, VolumeMeta meta, Scene scene, Path outDir, Watcher watcher)
      throws IOException {
    Path tilesDir = new Path(outDir, TILES_DIR);
    int[] size = scene.imageSize(meta);
    TileGrid grid = new TileGrid(size[0], size[1], RenderKeys.tileSize(conf::get));
    SeriesFrames series = SeriesFrames.of(conf);
    FrameWriter writer = new FrameWriter(conf, outDir, scene, frame -> series.frameMeta(meta, frame));
    FileSystem fs = FrameWriter.imageFs(conf, tilesDir);
    boolean joined = BandFlow.collect(fs, tilesDir, writer, grid, BandPlan.of(conf, grid), scene.frames, watcher);
    conf.set(FRAMES_WRITTEN, "by the reducers in bands, joined by " + (joined ? "the file system" : "the client"));
    tilesDir.getFileSystem(conf).delete(tilesDir, true);
    return writer;
  }

  /** What the job decided ({@link JobKeys#FRAMES_IN_REDUCERS}). */
  static boolean framesInReducers(Configuration conf) {
    return Boolean.parseBoolean(conf.get(JobKeys.FRAMES_IN_REDUCERS.key(), "false"));
  }

  /**
   * Moves the frames the reducers wrote (committed under {@code outDir/_tiles}) into {@code outDir}
   * and removes the tiles folder; fails, naming it, when a frame is missing. Returns the writer
   * that marks the directory complete.
   */
  static FrameWriter collectFrames(Configuration conf, VolumeMeta meta, Scene scene, Path outDir, Watcher watcher)
      throws IOException {
    Path tilesDir = new Path(outDir, TILES_DIR);
    FileSystem fs = tilesDir.getFileSystem(conf);
    java.util.Set<String> names = new java.util.HashSet<>();
    FileStatus[] files = fs.listStatus(tilesDir, p -> p.getName().startsWith("frame-"));
    int perFrame = Math.max(1, files.length / Math.max(1, scene.frames));
    for (int i = 0; i < files.length; i++) {
      FileStatus st = files[i];
      Path dst = new Path(outDir, st.getPath().getName());
      if (!fs.rename(st.getPath(), dst)) {
        throw new IOException("could not move " + st.getPath() + " to " + dst);
      }
      names.add(st.getPath().getName());
      watcher.writing(Math.min(scene.frames, (i + 1) / perFrame), scene.frames);
    }
    String ext = scene.wants("png") ? ".png" : scene.wants("pfm") ? ".pfm" : null;
    for (int f = 0; ext != null && f < scene.frames; f++) {
      if (!names.contains(FrameWriter.stem(f) + ext)) {
        throw new IOException("reducer " + Math.floorMod(f, Math.max(1, conf.getInt("mapreduce.job.reduces", 1))) + " wrote no "
            + FrameWriter.stem(f) + ext + " (" + names.size() + " frame files in " + tilesDir + ")");
      }
    }
    fs.delete(tilesDir, true);
    conf.set(FRAMES_WRITTEN, "by the reducers");
    return new FrameWriter(conf, outDir, scene, meta);
  }

  /** Raw frames larger than this are always streamed in bands ({@link JobKeys#WRITE_THREADS}). */
  static final long PARALLEL_FRAME_BYTES = 64L << 20;

  /** Encoder threads for {@code scene}'s frames of {@code size} ({@link JobKeys#WRITE_THREADS}): 1 for one frame or large frames. */
  static int writeThreads(Configuration conf, Scene scene, int[] size) {
    int asked = JobKeys.WRITE_THREADS.getInt(conf::get, 0, 64);
    int threads = asked == 0 ? Math.min(4, Runtime.getRuntime().availableProcessors()) : asked;
    long bytes = 4L * size[0] * size[1] * scene.projectionMode().channels();
    return scene.frames > 1 && bytes <= PARALLEL_FRAME_BYTES ? Math.min(threads, scene.frames) : 1;
  }

  /**
   * Reads each frame's tiles on this thread into a raw frame and hands it to one of {@code threads}
   * encoders, at most {@code threads} frames waiting or being written at once (so memory holds
   * about {@code 2 x threads} raw frames); each frame is written by the same code as when streamed,
   * so its files are the same bytes. The first failure stops the rest and is thrown.
   */
  private static void writeInParallel(FrameWriter writer, TileBands bands, int frames, int threads, Watcher watcher)
      throws IOException {
    try (FrameEncoders encoders = new FrameEncoders(writer, threads)) {
      int w = bands.width();
      int h = bands.height();
      int ch = bands.channels();
      int bh = bands.bandHeight();
      float[] band = new float[bh * w * ch];
      for (int frame = 0; frame < frames; frame++) {
        bands.startFrame(frame);
        float[] raw = new float[w * h * ch];
        for (int b = 0, y0 = 0; y0 < h; b++, y0 += bh) {
          bands.readBand(b, band);
          System.arraycopy(band, 0, raw, y0 * w * ch, Math.min(bh, h - y0) * w * ch);
        }
        encoders.write(frame, raw, w, h);
        watcher.writing(frame + 1, frames); // handed to an encoder: at most a few frames ahead of the files
      }
      encoders.finish();
    }
  }
}
