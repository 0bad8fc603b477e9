package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.File;
import java.io.IOException;
import java.io.InputStream;
import java.util.concurrent.TimeUnit;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.Counters;
import org.apache.hadoop.mapreduce.Job;
import org.apache.hadoop.mapreduce.JobCounter;
import org.apache.hadoop.mapreduce.v2.MiniMRYarnCluster;
import org.junit.jupiter.api.AfterAll;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.Timeout;
import org.volmr.image.FrameWriter;
import org.volmr.image.PfmReader;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Scene;
import org.volmr.testutil.MiniYarnConf;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Images;
import org.volmr.testutil.SameFiles;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;
import org.volmr.render.RenderKeys;
import org.volmr.store.VolumeStore;
import org.volmr.scene.SceneSpec;

/**
 * The render job as a real YARN application: one MiniMRYarnCluster (one node manager) for the
 * class, each projection rendered once in YARN containers (application master, several map tasks,
 * two reducers) and once on the local job runner, over the same volume on the local file system.
 * The two images must agree exactly (MIP) or within 1e-6 (DVR), both must agree with the
 * reference, and the job's counters, summed over the containers, must match the volume. Faults
 * survived: a DVR job whose first attempts of one map and one reduce task fail part-way
 * ({@link InjectedFaults}) and are retried, and one with speculation on whose stalled map attempt
 * is overtaken by a speculative one, write the same bytes as a clean run of the same job.
 */
@Timeout(value = 240, unit = TimeUnit.SECONDS)
class MiniYarnRenderIT {
  static final String NAME = "MiniYarnRenderIT";
  static final double MIP_BOUND = 1e-5;
  static final double DVR_BOUND = 1e-5;
  static final double YARN_VS_LOCAL_DVR = 1e-6;
  static final int[] DIMS = {36, 32, 40};
  static final int[] BRICK = {12, 16, 16};
  /** Bricks per split: several map containers. */
  static final int BRICKS_PER_SPLIT = 6;
  /** How long the speculation test's stalled map attempt waits before going on (if no speculative attempt overtook it). */
  static final int SPECULATION_STALL_MS = 60_000;


  static File baseDir;
  static org.volmr.testutil.MiniClusterDirs dirs;
  static MiniMRYarnCluster cluster;
  /** The cluster's client configuration (mapreduce.framework.name=yarn). */
  static Configuration yarnConf;
  /** Local job runner, local file system. */
  static Configuration localConf;
  static Path volumeDir;
  static VolumeMeta meta;
  static Volume volume;

  @BeforeAll
  static void startClusterAndImport() throws Exception {
    ClAssume.openClAvailable();
    // MiniYARNCluster puts its work dir under GenericTestUtils.getTestDir(), i.e. test.build.data
    dirs = org.volmr.testutil.MiniClusterDirs.open(NAME);
    baseDir = dirs.base;

    // NOTES-hadoop pitfalls, small containers, one attempt and no speculation (the test counts one
    // map container per split)
    Configuration c = MiniYarnConf.small(new File(baseDir, "tmp"), 4096, 8);
    c.setInt(RenderKeys.TILE_SIZE.key(), 16);
    c.setInt(JobKeys.BRICKS_PER_SPLIT.key(), BRICKS_PER_SPLIT);
    cluster = new MiniMRYarnCluster(NAME, 1);
    cluster.init(c);
    cluster.start();
    yarnConf = new Configuration(cluster.getConfig());

    localConf = new Configuration();
    localConf.set("mapreduce.framework.name", "local");
    localConf.set("fs.defaultFS", "file:///");
    localConf.set("hadoop.tmp.dir", new File(baseDir, "local-tmp").getPath());
    localConf.set("mapreduce.jobtracker.staging.root.dir", new File(baseDir, "local-staging").toURI().toString());
    localConf.setInt("mapreduce.client.completion.pollinterval", 50);
    localConf.setInt(RenderKeys.TILE_SIZE.key(), 16);
    localConf.setInt(JobKeys.BRICKS_PER_SPLIT.key(), BRICKS_PER_SPLIT);

    volumeDir = new Path(new File(baseDir, "volume").toURI());
    new BrickImporter(localConf).importVolume(
        VolumeGenerator.source(VolumeGenerator.Shape.MARSCHNER_LOBB, DIMS, DType.UINT16, 1), BRICK, 1, volumeDir);
    meta = VolumeStore.readMeta(localConf, volumeDir);
    volume = VolumeStore.readVolume(localConf, volumeDir);
  }

  @AfterAll
  static void stopCluster() {
    if (cluster != null) {
      cluster.stop();
      cluster = null;
    }
    if (dirs != null) {
      dirs.close();
      dirs = null;
    }
  }

  @Test
  void mipOnYarnEqualsLocalRunnerAndReference() throws Exception {
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.interpolation = "trilinear";
    s.view = "35,25";
    s.width = 41;
    s.height = 37;
    s.step = 0.6;
    s.frames = 2;
    s.orbit = 90;
    s.build();
    Job yarn = RenderJob.run(new Configuration(yarnConf), volumeDir, s.build(), out("mip-yarn"), 2);
    Job local = RenderJob.run(new Configuration(localConf), volumeDir, s.build(), out("mip-local"), 2);
    assertRanOnYarn(yarn);
    assertFalse(isYarnJob(local), "the comparison job ran on the local runner: " + local.getJobID());

    double range = meta.valueRange[1] - meta.valueRange[0];
    for (int f = 0; f < s.frames; f++) {
      float[] y = readFrame(out("mip-yarn"), f, s.build());
      float[] l = readFrame(out("mip-local"), f, s.build());
      float[] ref = new ReferenceRenderer(volume, meta, s.build()).render(f);
      assertTrue(Images.spread(ref) > 1000, "reference frame " + f + " has structure");
      assertEquals(0, Images.countDiff(l, y), "frame " + f + ": YARN and local runner MIP differ");
      double err = Images.maxAbsDiff(ref, y);
      assertTrue(err <= MIP_BOUND * range, "frame " + f + ": YARN MIP error " + err + " > " + MIP_BOUND * range);
    }

    Counters cy = yarn.getCounters();
    Counters cl = local.getCounters();
    assertEquals(meta.bricks.size(), count(cy, RenderCounters.BRICKS_READ), "each brick read once whatever the frame count");
    assertEquals((long) meta.bricks.size() * s.frames, count(cy, RenderCounters.BRICK_FRAMES), "(brick, frame) records");
    assertTrue(count(cy, RenderCounters.FRAGMENTS) > 0, "fragments emitted");
    assertTrue(count(cy, RenderCounters.SAMPLES_TAKEN) > 0, "samples taken");
    assertEquals(0, count(cy, RenderCounters.TASKS_UNCHAINED_SIGNALS), "map containers preload libjsig");
    assertEquals("$JAVA_HOME/lib/libjsig.so", yarn.getConfiguration().get(RenderJob.MAP_PRELOAD), "the job sets the map tasks' LD_PRELOAD");
    for (RenderCounters k : new RenderCounters[] {RenderCounters.BRICKS_READ, RenderCounters.FRAGMENTS,
        RenderCounters.SAMPLES_TAKEN, RenderCounters.SAMPLES_LATTICE, RenderCounters.TILES_COMPOSITED}) {
      assertEquals(count(cl, k), count(cy, k), k + ": YARN and local runner counted differently");
    }
    long maps = cy.findCounter(org.apache.hadoop.mapreduce.JobCounter.TOTAL_LAUNCHED_MAPS).getValue();
    assertEquals((meta.bricks.size() + BRICKS_PER_SPLIT - 1) / BRICKS_PER_SPLIT, maps, "one map container per split");
  }

  @Test
  void dvrOnYarnMatchesLocalRunnerAndReference() throws Exception {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = "trilinear";
    s.view = "-120,-30";
    s.width = 39;
    s.height = 43;
    s.step = 0.5;
    s.ertThreshold = 1.0;
    s.build();
    Job yarn = RenderJob.run(new Configuration(yarnConf), volumeDir, s.build(), out("dvr-yarn"), 2);
    Job local = RenderJob.run(new Configuration(localConf), volumeDir, s.build(), out("dvr-local"), 2);
    assertRanOnYarn(yarn);

    float[] y = readFrame(out("dvr-yarn"), 0, s.build());
    float[] l = readFrame(out("dvr-local"), 0, s.build());
    float[] ref = new ReferenceRenderer(volume, meta, s.build()).render(0);
    assertTrue(Images.spread(ref) > 0.05, "reference image has structure");
    double dl = Images.maxAbsDiff(l, y);
    assertTrue(dl <= YARN_VS_LOCAL_DVR, "YARN and local runner DVR differ by " + dl + " > " + YARN_VS_LOCAL_DVR);
    double err = Images.maxAbsDiff(ref, y);
    assertTrue(err <= DVR_BOUND, "YARN DVR error " + err + " > " + DVR_BOUND);

    Counters cy = yarn.getCounters();
    assertEquals(meta.bricks.size(), count(cy, RenderCounters.BRICKS_READ), "bricks read");
    assertTrue(count(cy, RenderCounters.FRAGMENTS) > 0, "fragments emitted");
    assertTrue(count(cy, RenderCounters.SAMPLES_TAKEN) > 0, "samples taken");
    assertEquals(count(cy, RenderCounters.SAMPLES_LATTICE), count(cy, RenderCounters.SAMPLES_TAKEN),
        "early ray termination is off: every lattice sample is taken");
    assertEquals(count(local.getCounters(), RenderCounters.FRAGMENTS), count(cy, RenderCounters.FRAGMENTS),
        "YARN and local runner emitted different fragment counts");
    assertPerReducerShuffleIsTheTaskReports(yarn);
  }

  /**
   * The DVR scene the retry and speculation tests render: ordered fragments (no combiner), so a
   * map attempt's output reaching the reducers twice or half would change the composite.
   */
  private static SceneSpec faultScene() {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = "trilinear";
    s.view = "30,-20";
    s.width = 37;
    s.height = 35;
    s.step = 0.5;
    return s;
  }

  /** The clean YARN run the fault tests compare against, rendered once for the class. */
  private static synchronized Path cleanFaultSceneRun() throws Exception {
    Path clean = out("faults-clean");
    if (!clean.getFileSystem(localConf).exists(clean)) {
      Job job = RenderJob.run(new Configuration(yarnConf), volumeDir, faultScene().build(), clean, 2);
      assertRanOnYarn(job);
      assertEquals(0, job.getCounters().findCounter(JobCounter.NUM_FAILED_MAPS).getValue(), "clean run: no failed map");
    }
    return clean;
  }

  @Test
  void failedMapAndReduceAttemptsAreRetriedAndGiveTheSameBytes() throws Exception {
    Path clean = cleanFaultSceneRun();
    Configuration c = new Configuration(yarnConf);
    c.setInt("mapreduce.map.maxattempts", 2);
    c.setInt("mapreduce.reduce.maxattempts", 2);
    // map task 1 fails after its first record, reduce task 0 after writing its first tile
    c.setInt(InjectedFaults.MAP_TASK.key(), 1);
    c.setInt(InjectedFaults.REDUCE_TASK.key(), 0);
    // do not let the application master wait up to 60 s for a failed attempt's container to exit on its own
    c.setInt("mapreduce.task.exit.timeout", 1000);
    c.setInt("mapreduce.task.exit.timeout.check-interval-ms", 200);
    Path faulty = out("faults-retried");
    Job job = RenderJob.run(c, volumeDir, faultScene().build(), faulty, 2);
    assertRanOnYarn(job);
    Counters k = job.getCounters();
    assertEquals(1, k.findCounter(JobCounter.NUM_FAILED_MAPS).getValue(), "one map attempt failed and was retried");
    assertEquals(1, k.findCounter(JobCounter.NUM_FAILED_REDUCES).getValue(), "one reduce attempt failed and was retried");
    assertEquals(meta.bricks.size(), count(k, RenderCounters.BRICKS_READ), "job counters add up the successful attempts only");
    assertPerReducerShuffleIsTheTaskReports(job);
    assertSameBytes(clean, faulty);
  }

  @Test
  void speculativeAttemptsGiveTheSameBytes() throws Exception {
    Path clean = cleanFaultSceneRun();
    Configuration c = new Configuration(yarnConf);
    c.setBoolean("mapreduce.map.speculative", true);
    c.setBoolean("mapreduce.reduce.speculative", true);
    // the speculator looks often and acts on few, short tasks
    c.setInt("mapreduce.job.speculative.retry-after-no-speculate", 200);
    c.setInt("mapreduce.job.speculative.retry-after-speculate", 1000);
    // map task 1's first attempt stalls after its first record, so a speculative attempt overtakes it
    c.setInt(InjectedFaults.MAP_TASK.key(), 1);
    c.setInt(InjectedFaults.MAP_STALL_MS.key(), SPECULATION_STALL_MS);
    Path spec = out("faults-speculative");
    Job job = RenderJob.run(c, volumeDir, faultScene().build(), spec, 2);
    assertRanOnYarn(job);
    Counters k = job.getCounters();
    long splits = (meta.bricks.size() + BRICKS_PER_SPLIT - 1) / BRICKS_PER_SPLIT;
    assertTrue(k.findCounter(JobCounter.TOTAL_LAUNCHED_MAPS).getValue() > splits,
        "a speculative map attempt was launched beside the stalled one: " + k.findCounter(JobCounter.TOTAL_LAUNCHED_MAPS).getValue()
            + " map attempts for " + splits + " splits");
    assertSameBytes(clean, spec);
  }

  /**
   * Each reducer's shuffle bytes as the job reports them ({@link ReducerShuffle}) are YARN's task reports' (the
   * successful attempt's), reducer by reducer.
   */
  private static void assertPerReducerShuffleIsTheTaskReports(Job job) throws Exception {
    long[] reports = new long[job.getNumReduceTasks()];
    for (org.apache.hadoop.mapreduce.TaskReport r : job.getTaskReports(org.apache.hadoop.mapreduce.TaskType.REDUCE)) {
      reports[r.getTaskID().getId()] = r.getTaskCounters().findCounter(org.apache.hadoop.mapreduce.TaskCounter.REDUCE_SHUFFLE_BYTES)
          .getValue();
    }
    assertTrue(java.util.Arrays.stream(reports).allMatch(b -> b > 0), "every reducer shuffled: " + java.util.Arrays.toString(reports));
    org.junit.jupiter.api.Assertions.assertArrayEquals(reports, ReducerShuffle.of(job), "per-reducer shuffle bytes");
  }

  /** Every file of the two output directories, by name and byte for byte. */
  private static void assertSameBytes(Path want, Path got) throws IOException {
    SameFiles.assertSameFiles(want.getFileSystem(localConf), want, got);
  }

  private static Path out(String name) {
    return new Path(new File(baseDir, "renders/" + name).toURI());
  }

  private static long count(Counters c, RenderCounters k) {
    return c.findCounter(k).getValue();
  }

  private static boolean isYarnJob(Job job) {
    return !job.getJobID().toString().contains("local");
  }

  private static void assertRanOnYarn(Job job) throws Exception {
    assertTrue(job.isSuccessful(), "job " + job.getJobID() + " succeeded");
    assertEquals("yarn", job.getConfiguration().get("mapreduce.framework.name"));
    assertTrue(isYarnJob(job), "job ran on YARN, not the local runner: " + job.getJobID());
  }

  /** Frame {@code f} from the PFM, after checking the output directory is complete. */
  private static float[] readFrame(Path outDir, int f, Scene s) throws IOException {
    FileSystem fs = outDir.getFileSystem(localConf);
    assertTrue(fs.exists(new Path(outDir, FrameWriter.SUCCESS)), outDir + "/_SUCCESS exists");
    assertFalse(fs.exists(new Path(outDir, RenderJob.TILES_DIR)), outDir + "/" + RenderJob.TILES_DIR + " is removed");
    assertTrue(fs.exists(new Path(outDir, FrameWriter.stem(f) + ".png")), "PNG of frame " + f + " written");
    Path p = new Path(outDir, FrameWriter.stem(f) + ".pfm");
    PfmReader pfm;
    try (InputStream in = fs.open(p)) {
      pfm = PfmReader.read(in, p.toString());
    }
    int[] size = s.imageSize(meta);
    assertEquals(size[0], pfm.width, p + " width");
    assertEquals(size[1], pfm.height, p + " height");
    assertEquals("mip".equals(s.projection) ? 1 : 3, pfm.channels, p + " channels");
    return pfm.data;
  }
}
