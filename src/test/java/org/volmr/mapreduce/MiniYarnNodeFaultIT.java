package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.File;
import java.util.Arrays;
import java.util.Locale;
import java.util.concurrent.TimeUnit;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.Counters;
import org.apache.hadoop.mapreduce.Job;
import org.apache.hadoop.mapreduce.JobCounter;
import org.apache.hadoop.mapreduce.TaskAttemptID;
import org.apache.hadoop.mapreduce.TaskID;
import org.apache.hadoop.mapreduce.TaskReport;
import org.apache.hadoop.mapreduce.TaskType;
import org.apache.hadoop.mapreduce.v2.MiniMRYarnCluster;
import org.apache.hadoop.yarn.api.records.ContainerId;
import org.apache.hadoop.yarn.conf.YarnConfiguration;
import org.apache.hadoop.yarn.server.nodemanager.NodeManager;
import org.apache.hadoop.yarn.server.nodemanager.containermanager.container.Container;
import org.junit.jupiter.api.AfterAll;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.MethodOrderer;
import org.junit.jupiter.api.Order;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.TestMethodOrder;
import org.junit.jupiter.api.Timeout;
import org.volmr.render.RenderKeys;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.store.BrickImporter;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.MiniYarnConf;
import org.volmr.testutil.SameFiles;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;

/**
 * Faults a cluster has, on one MiniMRYarnCluster of three node managers for the class: a map
 * attempt that hangs (no progress) past {@code mapreduce.task.timeout} and is killed and retried,
 * and a node manager stopped while one of its containers runs a map attempt, so that the node and
 * every container and map output on it are lost. Each job completes and writes the same bytes as a
 * clean run of the same DVR scene (ordered fragments, no combiner: a map output lost, doubled or
 * halved would change the composite). The application master asks for a whole node manager's
 * memory, so it never shares a node with a task and the node stopped is never its own. Each job's
 * wall time, and a second clean run's as the baseline, is printed ({@code MiniYarnNodeFaultIT: ...}
 * on the test's output) for docs/yarn.md.
 */
@Timeout(value = 300, unit = TimeUnit.SECONDS)
@TestMethodOrder(MethodOrderer.OrderAnnotation.class)
class MiniYarnNodeFaultIT {
  static final String NAME = "MiniYarnNodeFaultIT";
  static final int NODE_MANAGERS = 3;
  /** Each node manager's memory, and the application master's: tasks (512 MB) run on the other two, three at a time each. */
  static final int NODE_MB = 1536;
  static final int[] DIMS = {36, 32, 40};
  static final int[] BRICK = {12, 16, 16};
  /** Bricks per split: 18 bricks, three map tasks. */
  static final int BRICKS_PER_SPLIT = 6;
  static final int REDUCERS = 2;
  /** The map task whose first attempt the faults act on. */
  static final int FAULTY_MAP = 1;
  /**
   * The hung job's mapreduce.task.timeout: longer than a healthy attempt is silent (from its
   * container's launch, its JVM's start and its OpenCL set-up, to its first record) with six
   * JVMs starting on two cores; 10 s was not.
   */
  static final int TASK_TIMEOUT_MS = 30_000;
  /** How long the hung attempt would hang (it is killed long before). */
  static final int HANG_MS = 120_000;
  /** How long the attempt on the stopped node would stall, reporting progress (it is lost long before). */
  static final int STALL_MS = 120_000;
  /** How long the resource manager waits for a silent node manager's heartbeat before it declares the node lost. */
  static final int NODE_EXPIRY_MS = 10_000;

  static File baseDir;
  static org.volmr.testutil.MiniClusterDirs dirs;
  static MiniMRYarnCluster cluster;
  static Configuration yarnConf;
  static Path volumeDir;
  static Path clean;
  static double cleanSeconds;

  @BeforeAll
  static void startClusterImportAndRenderClean() throws Exception {
    ClAssume.openClAvailable();
    // MiniYARNCluster puts its work dir under GenericTestUtils.getTestDir(), i.e. test.build.data
    dirs = org.volmr.testutil.MiniClusterDirs.open(NAME);
    baseDir = dirs.base;

    Configuration c = MiniYarnConf.small(new File(baseDir, "tmp"), NODE_MB, 8);
    // MiniYARNCluster sizes its node managers by this key of its own (4096 MB by default), not the node manager's
    c.setInt(YarnConfiguration.YARN_MINICLUSTER_NM_PMEM_MB, NODE_MB);
    c.setInt("yarn.scheduler.maximum-allocation-mb", NODE_MB);
    c.setInt("yarn.app.mapreduce.am.resource.mb", NODE_MB);
    c.setInt(RenderKeys.TILE_SIZE.key(), 16);
    c.setInt(JobKeys.BRICKS_PER_SPLIT.key(), BRICKS_PER_SPLIT);
    // retries: a lost or timed-out attempt runs again (attempt 1, which the faults leave alone)
    c.setInt("mapreduce.map.maxattempts", 2);
    c.setInt("mapreduce.reduce.maxattempts", 2);
    // do not let the application master wait up to 60 s for a failed attempt's container to exit on its own
    c.setInt("mapreduce.task.exit.timeout", 1000);
    c.setInt("mapreduce.task.exit.timeout.check-interval-ms", 200);
    // a node manager that stops heartbeating is lost after this (Hadoop's default is 10 minutes)
    c.setLong(YarnConfiguration.RM_NM_EXPIRY_INTERVAL_MS, NODE_EXPIRY_MS);
    // the application master stops a lost attempt's container on its node before it runs the attempt again: give up on
    // a node that does not answer after a few seconds, not Hadoop's 3 minutes
    c.setLong(YarnConfiguration.CLIENT_NM_CONNECT_MAX_WAIT_MS, 3000);
    c.setLong(YarnConfiguration.CLIENT_NM_CONNECT_RETRY_INTERVAL_MS, 1000);
    cluster = new MiniMRYarnCluster(NAME, NODE_MANAGERS);
    cluster.init(c);
    cluster.start();
    yarnConf = new Configuration(cluster.getConfig());

    Configuration local = new Configuration();
    local.set("fs.defaultFS", "file:///");
    volumeDir = new Path(new File(baseDir, "volume").toURI());
    new BrickImporter(local).importVolume(
        VolumeGenerator.source(VolumeGenerator.Shape.MARSCHNER_LOBB, DIMS, DType.UINT16, 1), BRICK, 1, volumeDir);

    // the first job pays for the cluster's first localisation and kernel builds; the second, timed, is the baseline
    clean = out("clean");
    Job job = RenderJob.run(new Configuration(yarnConf), volumeDir, scene(), clean, REDUCERS);
    assertTrue(job.isSuccessful() && !job.getJobID().toString().contains("local"), "the clean run ran on YARN");
    assertEquals(0, job.getCounters().findCounter(JobCounter.NUM_FAILED_MAPS).getValue(), "clean run: no failed map");
    Path again = out("clean-again");
    long t = System.nanoTime();
    RenderJob.run(new Configuration(yarnConf), volumeDir, scene(), again, REDUCERS);
    cleanSeconds = (System.nanoTime() - t) / 1e9;
    SameFiles.assertSameFiles(clean.getFileSystem(yarnConf), clean, again);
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

  static Scene scene() {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = "trilinear";
    s.view = "30,-20";
    s.width = 37;
    s.height = 35;
    s.step = 0.5;
    return s.build();
  }

  @Test
  @Order(1)
  void aMapAttemptHungPastTheTaskTimeoutIsKilledAndRetriedWithTheSameBytes() throws Exception {
    Configuration c = new Configuration(yarnConf);
    c.setInt(InjectedFaults.MAP_TASK.key(), FAULTY_MAP);
    c.setInt(InjectedFaults.MAP_HANG_MS.key(), HANG_MS);
    c.setInt("mapreduce.task.timeout", TASK_TIMEOUT_MS);
    c.setInt("mapreduce.task.timeout.check-interval-ms", 500);
    Path hung = out("hung-map");
    long t = System.nanoTime();
    Job job = RenderJob.run(c, volumeDir, scene(), hung, REDUCERS);
    double seconds = (System.nanoTime() - t) / 1e9;
    assertTrue(job.isSuccessful(), "the job completed");
    Counters k = job.getCounters();
    assertEquals(1, k.findCounter(JobCounter.NUM_FAILED_MAPS).getValue(), "the hung attempt failed (timed out), once");
    assertEquals(splits() + 1, k.findCounter(JobCounter.TOTAL_LAUNCHED_MAPS).getValue(), "one map attempt more than splits");
    String[] why = job.getTaskDiagnostics(new TaskAttemptID(new TaskID(job.getJobID(), TaskType.MAP, FAULTY_MAP), 0));
    // Hadoop's words: "task timeout set: 30s, taskTimedOut: true"
    assertTrue(Arrays.stream(why).anyMatch(d -> d.contains("taskTimedOut: true")),
        "attempt 0 of map " + FAULTY_MAP + " was killed for its timeout: " + Arrays.toString(why));
    SameFiles.assertSameFiles(clean.getFileSystem(yarnConf), clean, hung);
    report("hung map attempt (mapreduce.task.timeout " + TASK_TIMEOUT_MS / 1000 + " s)", seconds);
  }

  @Test
  @Order(2)
  void aNodeManagerStoppedMidJobLosesItsContainersAndTheJobCompletesWithTheSameBytes() throws Exception {
    Configuration c = new Configuration(yarnConf);
    c.setInt(InjectedFaults.MAP_TASK.key(), FAULTY_MAP);
    c.setInt(InjectedFaults.MAP_STALL_MS.key(), STALL_MS);
    Path lost = out("lost-node");
    String attempt = "_m_" + String.format(Locale.ROOT, "%06d", FAULTY_MAP) + "_0";
    int[] stopped = {-1};
    long[] stoppedAt = {0};
    long[] looked = {0};
    long t = System.nanoTime();
    Job job = RenderJob.run(c, volumeDir, scene(), lost, REDUCERS, null, running -> {
      if (System.nanoTime() - looked[0] < 1_000_000_000L) {
        return;
      }
      looked[0] = System.nanoTime();
      if (stopped[0] >= 0) {
        return;
      }
      if (!stalling(running)) {
        return;
      }
      // the node manager whose container runs the stalling attempt, mid-work: stop it, and all it holds is lost
      for (int i = 0; i < NODE_MANAGERS; i++) {
        NodeManager nm = cluster.getNodeManager(i);
        for (Container ct : nm.getNMContext().getContainers().values()) {
          if (String.join(" ", ct.getLaunchContext().getCommands()).contains(attempt)) {
            // (the node manager also lists earlier jobs' finished containers for a while)
            java.util.List<ContainerId> ours = nm.getNMContext().getContainers().keySet().stream()
                .filter(id -> id.getApplicationAttemptId().equals(ct.getContainerId().getApplicationAttemptId())).toList();
            assertTrue(ours.stream().noneMatch(id -> id.getContainerId() == 1),
                "the stopped node manager does not run the application master: " + ours);
            stopped[0] = i;
            stoppedAt[0] = System.nanoTime();
            System.err.println(NAME + ": stopping node manager " + i + ", which runs " + ct.getContainerId() + " (attempt 0 of map "
                + FAULTY_MAP + ") and " + (ours.size() - 1) + " other container(s) of the job");
            nm.stop();
            System.err.println(NAME + ": node manager " + i + " stopped after "
                + String.format(Locale.ROOT, "%.1f s", (System.nanoTime() - stoppedAt[0]) / 1e9));
            return;
          }
        }
      }
    });
    double seconds = (System.nanoTime() - t) / 1e9;
    assertTrue(stopped[0] >= 0, "a node manager was stopped while the job ran");
    assertTrue(job.isSuccessful(), "the job completed on the two node managers left");
    Counters k = job.getCounters();
    assertTrue(k.findCounter(JobCounter.NUM_KILLED_MAPS).getValue() >= 1,
        "the attempt on the lost node was killed: " + k.findCounter(JobCounter.NUM_KILLED_MAPS).getValue());
    assertTrue(k.findCounter(JobCounter.TOTAL_LAUNCHED_MAPS).getValue() > splits(),
        "map work of the lost node ran again: " + k.findCounter(JobCounter.TOTAL_LAUNCHED_MAPS).getValue() + " attempts for "
            + splits() + " splits");
    SameFiles.assertSameFiles(clean.getFileSystem(yarnConf), clean, lost);
    report("node manager stopped mid-job (" + String.format(Locale.ROOT, "%.1f", (System.nanoTime() - stoppedAt[0]) / 1e9)
        + " s from the stop to the output)", seconds);
  }

  /**
   * Whether the faulty map task's first attempt is running and has read a record (so it stalls after
   * rendering it, mid-work).
   */
  private static boolean stalling(Job job) throws InterruptedException {
    try {
      for (TaskReport r : job.getTaskReports(TaskType.MAP)) {
        if (r.getTaskID().getId() == FAULTY_MAP && r.getProgress() > 0
            && r.getRunningTaskAttemptIds().stream().anyMatch(a -> a.getId() == 0)) {
          return true;
        }
      }
    } catch (java.io.IOException e) {
      // the application master is busy: look again at the next poll
    }
    return false;
  }

  private static long splits() {
    int bricks = 1;
    for (int a = 0; a < 3; a++) {
      bricks *= (DIMS[a] + BRICK[a] - 1) / BRICK[a];
    }
    return (bricks + BRICKS_PER_SPLIT - 1) / BRICKS_PER_SPLIT;
  }

  private static void report(String fault, double seconds) {
    System.out.printf(Locale.ROOT, "%s: clean run (warm) %.1f s; %s %.1f s (%+.1f s)%n", NAME, cleanSeconds, fault, seconds,
        seconds - cleanSeconds);
  }

  private static Path out(String name) {
    return new Path(new File(baseDir, "renders/" + name).toURI());
  }
}
