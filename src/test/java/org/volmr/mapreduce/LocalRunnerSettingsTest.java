package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.attribute.PosixFilePermissions;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;

/** What a render sets for Hadoop's local runner, and that a user's own settings win. */
class LocalRunnerSettingsTest {
  @TempDir
  Path tmp;

  /** The local runner keeps shuffled fragments in memory for the reduce, unless the user says otherwise. */
  @Test
  void localReducersKeepTheirInputInMemoryUnlessTheUserSetsIt() {
    Configuration c = new Configuration(false);
    c.addResource("mapred-default.xml");
    assertEquals(0f, c.getFloat(RenderJob.REDUCE_INPUT_BUFFER, -1), "Hadoop's default");
    RenderJob.localRunnerSettings(c, 1);
    assertEquals(0.7f, c.getFloat(RenderJob.REDUCE_INPUT_BUFFER, -1));
    Configuration own = new Configuration(false);
    own.addResource("mapred-default.xml");
    own.set(RenderJob.REDUCE_INPUT_BUFFER, "0.0");
    RenderJob.localRunnerSettings(own, 1);
    assertEquals(0f, own.getFloat(RenderJob.REDUCE_INPUT_BUFFER, -1), "the user's own setting");
  }

  /**
   * The local runner's client polls every 10 ms (Hadoop's default 5 s, 50 ms for a render on a cluster) and its tasks
   * take the process tree that starts no child process, unless the user sets either; a render on the local runner is
   * configured so.
   */
  @Test
  void theLocalClientPollsOftenAndItsTasksMeasureNoProcessTree() throws Exception {
    Configuration c = new Configuration(false);
    c.addResource("mapred-default.xml");
    assertEquals(5000, c.getInt(RenderJob.POLL_INTERVAL, -1), "Hadoop's default");
    RenderJob.localRunnerSettings(c, 1);
    assertEquals(10, c.getInt(RenderJob.POLL_INTERVAL, -1));
    assertEquals(NoProcessTree.class, c.getClass(RenderJob.PROCESS_TREE, null));
    Configuration own = new Configuration(false);
    own.setInt(RenderJob.POLL_INTERVAL, 200);
    own.set(RenderJob.PROCESS_TREE, "org.apache.hadoop.yarn.util.ProcfsBasedProcessTree");
    RenderJob.localRunnerSettings(own, 36);
    assertEquals(200, own.getInt(RenderJob.POLL_INTERVAL, -1), "the user's own setting");
    assertEquals("org.apache.hadoop.yarn.util.ProcfsBasedProcessTree", own.get(RenderJob.PROCESS_TREE));
    NoProcessTree t = new NoProcessTree(null);
    t.updateProcessTree();
    assertEquals(-1L, t.getCumulativeCpuTime(), "unavailable, as Hadoop's tree reports it for a task without a process");
    assertEquals(-1L, t.getRssMemorySize());
    assertEquals(-1L, t.getVirtualMemorySize());
    org.apache.hadoop.mapreduce.Job job = org.apache.hadoop.mapreduce.Job.getInstance(new Configuration());
    job.getConfiguration().set("mapreduce.framework.name", "local");
    org.volmr.scene.SceneSpec spec = new org.volmr.scene.SceneSpec();
    spec.projection = "mip";
    spec.width = 8;
    spec.height = 8;
    RenderJob.configure(job, new org.apache.hadoop.fs.Path(tmp.toUri()), org.volmr.testutil.TestMetas.of(
        new int[] {8, 8, 8}, new int[] {8, 8, 8}, new double[] {1, 1, 1}), spec.build(), new org.apache.hadoop.fs.Path(tmp.resolve("o").toUri()), 1);
    assertEquals(10, job.getConfiguration().getInt(RenderJob.POLL_INTERVAL, -1), "a local render");
  }

  /**
   * A one-frame job running one map task at a time takes every brick in one split; a user's own split size, several
   * map tasks at once, or several frames keep the splits by file block.
   */
  @Test
  void oneMapTaskAtATimeTakesOneSplit() throws Exception {
    Configuration c = new Configuration(false);
    RenderJob.localRunnerSettings(c, 1);
    assertEquals(Integer.MAX_VALUE, JobKeys.BRICKS_PER_SPLIT.getInt(c::get));
    Configuration own = new Configuration(false);
    own.set(JobKeys.BRICKS_PER_SPLIT.key(), "0");
    RenderJob.localRunnerSettings(own, 1);
    assertEquals(0, JobKeys.BRICKS_PER_SPLIT.getInt(own::get), "the user's own setting");
    Configuration parallel = new Configuration(false);
    parallel.setInt(RenderJob.LOCAL_MAPS, 2);
    RenderJob.localRunnerSettings(parallel, 1);
    assertEquals(0, JobKeys.BRICKS_PER_SPLIT.getInt(parallel::get), "two map tasks at once: splits by block");
    Configuration orbit = new Configuration(false);
    RenderJob.localRunnerSettings(orbit, 36);
    assertEquals(0, JobKeys.BRICKS_PER_SPLIT.getInt(orbit::get), "many frames: splits by block");

    // a volume whose bricks span several file blocks: one split of them all
    Configuration conf = new Configuration();
    conf.setLong("fs.local.block.size", 4096);
    conf.setBoolean("fs.file.impl.disable.cache", true); // a file system of its own, with these blocks
    Path nrrd = tmp.resolve("v.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "24,24,24", "--out", nrrd.toString()).ok();
    Path vol = tmp.resolve("vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", vol.toString()).ok();
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(vol.toUri());
    org.volmr.volume.VolumeMeta meta = org.volmr.store.VolumeStore.readMeta(conf, dir);
    assertTrue(VolumeInputFormat.splits(conf, dir, meta, 0).size() > 1, "by file block: several splits");
    Configuration local = new Configuration(conf);
    RenderJob.localRunnerSettings(local, 1);
    java.util.List<org.apache.hadoop.mapreduce.InputSplit> one = VolumeInputFormat.splits(local, dir, meta,
        JobKeys.BRICKS_PER_SPLIT.getInt(local::get));
    assertEquals(1, one.size());
    assertEquals(meta.bricks.size(), ((BrickSplit) one.get(0)).bricks().length, "every brick in it");
  }

  /** Runs {@code r} with the JVM's user name set to {@code user} (Hadoop's ${user.name}). */
  static <T> T as(String user, java.util.concurrent.Callable<T> r) throws Exception {
    String was = System.getProperty("user.name");
    System.setProperty("user.name", user);
    try {
      return r.call();
    } finally {
      System.setProperty("user.name", was);
    }
  }

  /** Two users' staging and temporary folders differ: Hadoop's /tmp/hadoop-${user.name}, or under $TMPDIR; never the shared one. */
  @Test
  void stagingAndTheTemporaryFolderArePrivateToTheUser() throws Exception {
    String alice = as("alice", () -> LocalDirs.stagingRoot(new Configuration()));
    String bob = as("bob", () -> LocalDirs.stagingRoot(new Configuration()));
    assertEquals("/tmp/hadoop-alice/mapred/staging", alice);
    assertEquals("/tmp/hadoop-bob/mapred/staging", bob);
    String underTmpdir = as("alice", () -> {
      Configuration c = new Configuration();
      LocalDirs.userTmp(c, "/scratch/alice-tmp");
      return c.get(LocalDirs.TMP) + " " + LocalDirs.stagingRoot(c);
    });
    assertEquals("/scratch/alice-tmp/hadoop-alice /scratch/alice-tmp/hadoop-alice/mapred/staging", underTmpdir);
    Configuration own = new Configuration();
    own.set(LocalDirs.TMP, "/data/tmp");
    LocalDirs.userTmp(own, "/scratch");
    assertEquals("/data/tmp/mapred/staging", LocalDirs.stagingRoot(own), "a user's own hadoop.tmp.dir is kept");
    own.set(LocalDirs.STAGING, "/data/staging");
    assertEquals("/data/staging", LocalDirs.stagingRoot(own), "and a user's own staging root");
  }

  /**
   * A second user renders on a machine where another has: each render stages under its own user's temporary folder
   * (Hadoop's hadoop.tmp.dir pattern, here under this test's folder), the other user's folder being closed to it (mode
   * 0700; binding when the tests do not run as root). Before, every user's local job staged in the one shared
   * /tmp/hadoop/mapred/staging, whose first owner's 0700 folders refused everyone else.
   */
  @Test
  void aSecondUserRendersWhereAnotherHas() throws Exception {
    ClAssume.openClAvailable();
    Configuration conf = new Configuration();
    conf.set("mapreduce.framework.name", "local");
    conf.set("fs.defaultFS", "file:///");
    conf.set(LocalDirs.TMP, tmp + "/hadoop-${user.name}");
    Path nrrd = tmp.resolve("v.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "16,16,16", "--out", nrrd.toString()).ok();
    Path vol = tmp.resolve("vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", vol.toString()).ok();
    for (String user : new String[] {"volmr-first-user", "volmr-second-user"}) {
      as(user, () -> CliRunner.run(conf, "render", vol.toString(), "--size", "16x16", "--out", tmp.resolve("out-" + user).toString())
          .ok());
      Path mine = tmp.resolve("hadoop-" + user);
      assertTrue(Files.isDirectory(mine.resolve("mapred/staging")), "staged under the user's own folder: " + mine);
      try (java.util.stream.Stream<Path> s = Files.list(mine.resolve("mapred/staging"))) {
        assertEquals(0, s.count(), "the job's own staging folder removed");
      }
      Files.setPosixFilePermissions(mine, PosixFilePermissions.fromString("rwx------"));
    }
    assertNotEquals(tmp.resolve("hadoop-volmr-first-user"), tmp.resolve("hadoop-volmr-second-user"));
    assertFalse(Files.exists(tmp.resolve("hadoop-" + System.getProperty("user.name"))), "nothing under the JVM's own user");
  }
}
