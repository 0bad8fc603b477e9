package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Counters;
import org.apache.hadoop.mapreduce.Job;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.render.RenderKeys;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.VolumeMeta;

/** The local runner's sort buffer: no larger than the largest map task can fill, never above Hadoop's, a user's own kept. */
class SortBufferTest {
  @TempDir
  Path tmp;

  @Test
  void theBufferHoldsTheBytesBelowTheSpillThresholdWithinOneAndHadoopsDefault() {
    assertEquals(1, SortBuffer.megabytes(0, 0.8f));
    // 2 MiB at 80 %: 2.5 MiB, rounded up, one more
    assertEquals(4, SortBuffer.megabytes(2L << 20, 0.8f));
    assertEquals(3, SortBuffer.megabytes(2L << 20, 1f));
    assertEquals(100, SortBuffer.megabytes(90L << 20, 0.8f), "never above Hadoop's 100 MiB");
    assertEquals(100, SortBuffer.megabytes(1L << 40, 0.8f));
  }

  /**
   * A series' task renders one frame a timestep of its split: its bound is the largest frames' (one for a split of one
   * timestep), below every frame's together.
   */
  @Test
  void aSeriesTaskIsBoundByOneFrameAndAnOrbitsByEveryFrame() {
    VolumeMeta meta = TestMetas.of(new int[] {32, 32, 32}, new int[] {16, 16, 16}, new double[] {1, 1, 1});
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.width = 64;
    s.height = 48;
    s.view = "30,25";
    s.frames = 4;
    s.orbit = 360;
    Scene scene = s.build();
    long one = SortBuffer.largestTaskBytes(scene, meta, 16, 1);
    long all = SortBuffer.largestTaskBytes(scene, meta, 16, scene.frames);
    // every brick's footprint holds its eighth of the volume's: at least the volume's, 4 channels a pixel
    assertTrue(one > 64L * 4 * 4 * 16, "one frame: " + one);
    assertTrue(all > 3 * one && all <= 4 * one, "four frames: " + all + " against " + one);
    // the same loads as the reducer plan's per-tile table, frame by frame
    org.volmr.render.RenderPlan plan = new org.volmr.render.RenderPlan(scene, meta, false);
    org.volmr.render.TileGrid grid = new org.volmr.render.TileGrid(64, 48, 16);
    long[] table = org.volmr.render.TileLoads.of(plan, meta, grid, 16, SortBuffer.RECORD_BYTES);
    long sum = 0;
    long max = 0;
    for (int f = 0; f < 4; f++) {
      long frame = 0;
      for (int t = 0; t < grid.tileCount(); t++) {
        frame += table[f * grid.tileCount() + t];
      }
      assertEquals(frame, org.volmr.render.TileLoads.frameTotal(plan, meta, grid, f, 16, SortBuffer.RECORD_BYTES), "frame " + f);
      sum += frame;
      max = Math.max(max, frame);
    }
    assertEquals(max, one);
    assertEquals(sum, all);
    assertEquals(2 * one, SortBuffer.largestTaskBytes(scene, meta, 16, 2), "two of the orbit's equal frames");
    // a task of three timesteps: the three largest frames, whichever they are
    s.orbit = 60;
    Scene turning = s.build();
    org.volmr.render.RenderPlan tp = new org.volmr.render.RenderPlan(turning, meta, false);
    long[] frames = new long[4];
    for (int f = 0; f < 4; f++) {
      frames[f] = org.volmr.render.TileLoads.frameTotal(tp, meta, grid, f, 16, SortBuffer.RECORD_BYTES);
    }
    long[] sorted = frames.clone();
    java.util.Arrays.sort(sorted);
    assertTrue(sorted[0] < sorted[3], "the frames' loads differ: " + java.util.Arrays.toString(frames));
    assertEquals(sorted[1] + sorted[2] + sorted[3], SortBuffer.largestTaskBytes(turning, meta, 16, 3),
        java.util.Arrays.toString(frames));
  }

  /**
   * A render on the local runner sets the buffer from the bound, which the job's map output does not exceed (one frame,
   * one split: the task writes every fragment); a user's own size is kept.
   */
  @Test
  void aLocalRenderSizesTheBufferAboveWhatItsTaskWrites() throws Exception {
    ClAssume.openClAvailable();
    Configuration conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("v.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "40,40,40", "--dtype", "float32", "--out",
        nrrd.toString()).ok();
    Path vol = tmp.resolve("vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "16", "--out", vol.toString()).ok();
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(vol.toUri());
    VolumeMeta meta = VolumeStore.readMeta(conf, dir);
    SceneSpec s = new SceneSpec();
    s.projection = "dvr"; // no combiner: every record the task writes is spilled
    s.width = 96;
    s.height = 96;
    s.view = "30,25";
    Scene scene = s.build();
    Job job = RenderJob.run(new Configuration(conf), dir, scene, new org.apache.hadoop.fs.Path(tmp.resolve("o").toUri()), 1);
    Counters k = job.getCounters();
    long written = k.findCounter(RenderCounters.FRAGMENT_BYTES).getValue();
    long records = k.findCounter(RenderCounters.FRAGMENTS_WRITTEN).getValue();
    assertTrue(records > 0, "fragments written");
    long bound = SortBuffer.largestTaskBytes(scene, meta, RenderKeys.tileSize(conf::get), scene.frames);
    assertTrue(written + records * (SortBuffer.RECORD_BYTES - FragmentWritable.HEADER_BYTES) <= bound,
        "the task's " + written + " bytes in " + records + " records within the bound " + bound);
    int mb = job.getConfiguration().getInt(SortBuffer.SORT_MB, -1);
    assertEquals(SortBuffer.megabytes(bound, 0.8f), mb);
    assertTrue(mb < SortBuffer.HADOOP_MB, "below Hadoop's 100 MiB: " + mb);
    assertEquals(k.findCounter(org.apache.hadoop.mapreduce.TaskCounter.MAP_OUTPUT_RECORDS).getValue(),
        k.findCounter(org.apache.hadoop.mapreduce.TaskCounter.SPILLED_RECORDS).getValue(), "one spill: every record once");

    Configuration own = new Configuration(conf);
    own.setInt(SortBuffer.SORT_MB, 50);
    Job mine = RenderJob.run(own, dir, scene, new org.apache.hadoop.fs.Path(tmp.resolve("o2").toUri()), 1);
    assertEquals(50, mine.getConfiguration().getInt(SortBuffer.SORT_MB, -1), "the user's own size");
  }
}
