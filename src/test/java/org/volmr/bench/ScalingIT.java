package org.volmr.bench;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.File;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.util.ArrayList;
import java.util.List;
import java.util.Locale;
import java.util.concurrent.TimeUnit;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileUtil;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.Counters;
import org.apache.hadoop.mapreduce.Job;
import org.apache.hadoop.mapreduce.JobCounter;
import org.apache.hadoop.mapreduce.TaskCounter;
import org.apache.hadoop.mapreduce.TaskReport;
import org.apache.hadoop.mapreduce.TaskType;
import org.apache.hadoop.mapreduce.v2.MiniMRYarnCluster;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.Timeout;
import org.junit.jupiter.api.condition.EnabledIfSystemProperty;
import org.volmr.mapreduce.JobKeys;
import org.volmr.mapreduce.RenderCounters;
import org.volmr.mapreduce.RenderJob;
import org.volmr.render.RenderKeys;
import org.volmr.scene.Scene;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.MiniYarnConf;
import org.volmr.testutil.ClAssume;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;

/**
 * The scaling model's measurement driver, not a CI test: runs only with {@code -Dvolmr.scaling=true}
 * ({@code mvn -B -ntp -o verify -Dit.test=ScalingIT -Dtest=none -Dsurefire.failIfNoSpecifiedTests=false
 * -Dvolmr.scaling=true}). It starts a MiniMRYarnCluster with 1, 2 and 4 node managers in turn,
 * renders the same DVR and MIP orbit on each with as many reducers as node managers, and writes
 * the job time, Hadoop's and VolMR's counters, task counts and task times, the per-reducer shuffle
 * bytes and the model's predictions side by side to {@code bench-out/scaling/scaling.csv} and
 * {@code scaling.md} (or {@code -Dvolmr.scaling.out=DIR}). It asserts only that the model's byte
 * and count predictions equal the counters: times on one shared machine say nothing about nodes.
 */
@EnabledIfSystemProperty(named = "volmr.scaling", matches = "true")
@Timeout(value = 30, unit = TimeUnit.MINUTES)
class ScalingIT {
  static final int[] DIMS = {48, 48, 48};
  static final int BRICK = 16;
  static final int TILE = 16;
  static final int PER_SPLIT = 4;
  static final int IMAGE = 96;
  static final int FRAMES = 4;
  static final int[] NODE_MANAGERS = {1, 2, 4};

  @Test
  void oneTwoAndFourNodeManagers() throws Exception {
    ClAssume.openClAvailable();
    java.nio.file.Path outDir = java.nio.file.Path.of(System.getProperty("volmr.scaling.out", "bench-out/scaling"));
    String root = System.getProperty("volmr.test.dir", System.getProperty("java.io.tmpdir"));
    File base = new File(root, "ScalingIT").getAbsoluteFile();
    FileUtil.fullyDelete(base);
    assertTrue(base.mkdirs() || base.isDirectory(), "cannot create " + base);
    String previousTestData = System.getProperty("test.build.data");

    Configuration local = new Configuration();
    local.set("fs.defaultFS", "file:///");
    Path volumeDir = new Path(new File(base, "volume").toURI());
    new BrickImporter(local).importVolume(
        VolumeGenerator.source(VolumeGenerator.Shape.MARSCHNER_LOBB, DIMS, DType.UINT8, 1), new int[] {BRICK, BRICK, BRICK}, 1,
        volumeDir);
    VolumeMeta meta = VolumeStore.readMeta(local, volumeDir);

    List<String[]> rows = new ArrayList<>();
    String[] header = {"node_managers", "mode", "reducers", "job_s", "maps", "reduces", "map_task_s_mean", "reduce_task_s_mean",
        "bricks", "model_bricks", "samples_lattice", "model_samples", "fragments", "model_fragments", "fragment_bytes",
        "model_fragment_bytes", "map_output_bytes", "model_map_output_bytes", "shuffle_bytes", "model_shuffle_bytes",
        "max_reducer_shuffle_bytes", "model_max_reducer_bytes", "tiles", "model_tiles", "max_tile_fragments",
        "mean_tile_fragments", "ms_read", "ms_kernel", "ms_fragment_cut", "ms_composite"};
    try {
      for (int nms : NODE_MANAGERS) {
        System.setProperty("test.build.data", new File(base, "yarn-" + nms).getPath());
        MiniMRYarnCluster cluster = new MiniMRYarnCluster("ScalingIT-" + nms, nms);
        cluster.init(clusterConf(new File(base, "tmp-" + nms)));
        cluster.start();
        try {
          for (String mode : List.of("dvr", "mip")) {
            Scene s = ScalingModelTest.scene(mode, "30,20", IMAGE, FRAMES, 0.75);
            Configuration c = new Configuration(cluster.getConfig());
            c.setInt(RenderKeys.TILE_SIZE.key(), TILE);
            c.setInt(JobKeys.BRICKS_PER_SPLIT.key(), PER_SPLIT);
            // as docs/scaling.md's table was measured: without DVR's map-side compositing (the model
            // counts it too, ScalingModelTest), tiles dealt as when the client assembles the frames
            c.setInt(JobKeys.MAP_COMPOSITE_MIB.key(), 0);
            c.set(JobKeys.REDUCE_WRITE_FRAMES.key(), "false");
            Path out = new Path(new File(base, "out-" + nms + "-" + mode).toURI());
            long t0 = System.nanoTime();
            Job job = RenderJob.run(c, volumeDir, s, out, nms);
            double seconds = (System.nanoTime() - t0) * 1e-9;
            assertTrue(job.isSuccessful(), "job " + job.getJobID());
            Counters k = job.getCounters();
            ScalingModel.Workload w = ScalingModel.workload(s, meta, TILE, PER_SPLIT, nms, true);
            TaskReport[] maps = job.getTaskReports(TaskType.MAP);
            TaskReport[] reduces = job.getTaskReports(TaskType.REDUCE);
            long maxReducer = 0;
            for (TaskReport r : reduces) {
              maxReducer = Math.max(maxReducer, r.getTaskCounters().findCounter(TaskCounter.REDUCE_SHUFFLE_BYTES).getValue());
            }
            String[] row = {Integer.toString(nms), mode, Integer.toString(nms), f(seconds),
                Long.toString(k.findCounter(JobCounter.TOTAL_LAUNCHED_MAPS).getValue()),
                Long.toString(k.findCounter(JobCounter.TOTAL_LAUNCHED_REDUCES).getValue()), f(meanSeconds(maps)),
                f(meanSeconds(reduces)), c(k, RenderCounters.BRICKS_READ), Long.toString(w.bricks),
                c(k, RenderCounters.SAMPLES_LATTICE), Long.toString(Math.round(w.samples)), c(k, RenderCounters.FRAGMENTS),
                Long.toString(w.fragments), c(k, RenderCounters.FRAGMENT_BYTES), Long.toString(w.fragmentBytes),
                Long.toString(k.findCounter(TaskCounter.MAP_OUTPUT_BYTES).getValue()), Long.toString(w.mapOutputBytes),
                Long.toString(k.findCounter(TaskCounter.REDUCE_SHUFFLE_BYTES).getValue()), Long.toString(w.shuffleBytes),
                Long.toString(maxReducer), Long.toString(w.maxReducerBytes()), c(k, RenderCounters.TILES_COMPOSITED),
                Long.toString(w.tiles), Integer.toString(w.maxTileFragments), f(w.meanTileFragments), c(k, RenderCounters.MS_READ),
                c(k, RenderCounters.MS_KERNEL), c(k, RenderCounters.MS_FRAGMENT_CUT), c(k, RenderCounters.MS_COMPOSITE)};
            rows.add(row);
            System.err.println("scaling: " + String.join(",", row));
            assertEquals(w.maps, k.findCounter(JobCounter.TOTAL_LAUNCHED_MAPS).getValue(), nms + " NMs " + mode + ": maps");
            assertEquals(w.fragmentBytes, k.findCounter(RenderCounters.FRAGMENT_BYTES).getValue(), nms + " NMs " + mode);
            assertEquals(w.shuffleBytes, k.findCounter(TaskCounter.REDUCE_SHUFFLE_BYTES).getValue(), nms + " NMs " + mode);
            assertEquals(w.maxReducerBytes(), maxReducer, nms + " NMs " + mode + ": the most loaded reducer");
          }
        } finally {
          cluster.stop();
        }
      }
    } finally {
      if (previousTestData == null) {
        System.clearProperty("test.build.data");
      } else {
        System.setProperty("test.build.data", previousTestData);
      }
      write(outDir, header, rows);
    }
  }

  static Configuration clusterConf(File tmp) {
    // as MiniYarnRenderIT, smaller nodes; no speculation: speculative attempts would fetch and
    // count shuffle bytes twice
    Configuration c = MiniYarnConf.small(tmp, 2048, 4);
    return c;
  }

  private static double meanSeconds(TaskReport[] reports) {
    double s = 0;
    for (TaskReport r : reports) {
      s += (r.getFinishTime() - r.getStartTime()) / 1e3;
    }
    return reports.length == 0 ? 0 : s / reports.length;
  }

  private static String c(Counters k, RenderCounters name) {
    return Long.toString(k.findCounter(name).getValue());
  }

  private static String f(double v) {
    return String.format(Locale.ROOT, "%.3f", v);
  }

  private static void write(java.nio.file.Path dir, String[] header, List<String[]> rows) throws java.io.IOException {
    Files.createDirectories(dir);
    StringBuilder csv = new StringBuilder(String.join(",", header)).append('\n');
    StringBuilder md = new StringBuilder("| NMs | mode | reducers | job (s) | maps | reduces | map task (s) | reduce task (s) "
        + "| fragments (run / model) | fragment bytes (run / model) | map output bytes (run / model) "
        + "| shuffle bytes (run / model) | largest reducer (run / model) | tiles (run / model) | lattice samples (run / model) |\n"
        + "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (String[] r : rows) {
      csv.append(String.join(",", r)).append('\n');
      md.append(String.format(Locale.ROOT, "| %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s / %s | %s / %s | %s / %s "
          + "| %s / %s | %s / %s | %s / %s |%n", r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[12], r[13], r[14], r[15],
          r[16], r[17], r[18], r[19], r[20], r[21], r[22], r[23], r[10], r[11]));
    }
    Files.writeString(dir.resolve("scaling.csv"), csv, StandardCharsets.UTF_8);
    Files.writeString(dir.resolve("scaling.md"), md, StandardCharsets.UTF_8);
  }
}
