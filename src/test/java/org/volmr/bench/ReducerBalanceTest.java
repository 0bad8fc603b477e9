package org.volmr.bench;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import java.util.Arrays;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Job;
import org.apache.hadoop.mapreduce.TaskCounter;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.mapreduce.JobKeys;
import org.volmr.mapreduce.ReducerPlan;
import org.volmr.mapreduce.ReducerShuffle;
import org.volmr.mapreduce.RenderJob;
import org.volmr.render.RenderKeys;
import org.volmr.scene.Scene;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;

/**
 * The reducers' balance in a real job on the local runner with eight reducers: a 64^3 volume in
 * 64 bricks seen at an angle onto 128x128 pixels in 8x8 tiles of 16, one DVR frame. Dealt
 * {@code tile mod 8}, each reducer's tiles are one column of the image, and the columns through the
 * centre carry the most (the model of that rule, which counts the job's shuffle exactly with a
 * transfer function nowhere transparent, says so);
 * the job's plan ({@link ReducerPlan}) keeps the largest reducer within {@link #BOUND} of the mean,
 * read from the job's own per-reducer shuffle bytes ({@link ReducerShuffle}).
 */
class ReducerBalanceTest {
  /** The largest reducer's shuffle bytes over the mean, at most. */
  static final double BOUND = 1.15;
  static final int REDUCERS = 8;
  static final int TILE = 16;

  @TempDir
  Path tmp;

  @Test
  void theLargestReducerCarriesAtMostBoundTimesTheMean() throws Exception {
    ClAssume.openClAvailable();
    Configuration conf = CliRunner.localConf(tmp);
    conf.setInt(RenderKeys.TILE_SIZE.key(), TILE);
    conf.setInt(JobKeys.MAP_COMPOSITE_MIB.key(), 0);
    conf.setInt(JobKeys.BRICKS_PER_SPLIT.key(), 8);
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("vol").toUri());
    new BrickImporter(conf).importVolume(
        VolumeGenerator.source(VolumeGenerator.Shape.MARSCHNER_LOBB, new int[] {64, 64, 64}, DType.UINT8, 1),
        new int[] {16, 16, 16}, 1, dir);
    VolumeMeta meta = VolumeStore.readMeta(conf, dir);
    Scene s = ScalingModelTest.scene("dvr", "30,20", 128, 1, 1.0);
    // the model of the same job: under tile mod R the balance this test must not see
    ScalingModel.Workload roundRobin = ScalingModel.workload(s, meta, TILE, 8, REDUCERS, true, false,
        (f, t) -> (int) Math.floorMod(f * 1_000_003L + t, (long) REDUCERS));
    assertTrue(roundRobin.reducerSkew() > BOUND, "tile mod " + REDUCERS + " gives the largest reducer "
        + roundRobin.reducerSkew() + "x the mean here");

    Job job = RenderJob.run(conf, dir, s, new org.apache.hadoop.fs.Path(tmp.resolve("out").toUri()), REDUCERS);
    long[] perReducer = ReducerShuffle.of(job);
    assertEquals(REDUCERS, perReducer.length, "one count per reducer: " + Arrays.toString(perReducer));
    assertEquals(job.getCounters().findCounter(TaskCounter.REDUCE_SHUFFLE_BYTES).getValue(), Arrays.stream(perReducer).sum(),
        "the reducers' counts add up to the job's shuffle bytes");
    double skew = ReducerShuffle.largestOverMean(perReducer);
    assertTrue(skew <= BOUND, "largest reducer " + skew + "x the mean: " + Arrays.toString(perReducer));
    ScalingModel.Workload planned = ScalingModel.workload(s, meta, TILE, 8, REDUCERS, true, false);
    assertArrayEquals(planned.reducerBytes, perReducer, "the model of the job's plan, reducer by reducer");
  }
}
