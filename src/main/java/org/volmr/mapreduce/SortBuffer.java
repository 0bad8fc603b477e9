package org.volmr.mapreduce;

import org.volmr.render.RenderPlan;
import org.volmr.render.TileGrid;
import org.volmr.render.TileLoads;
import org.volmr.scene.Scene;
import org.volmr.volume.VolumeMeta;

/**
 * The local runner's map-side sort buffer ({@code mapreduce.task.io.sort.mb}) no larger than the
 * largest map task can fill: every map task allocates it (and the JVM clears it) afresh, so Hadoop's
 * 100 MiB made each of a 100-timestep series' 100 tasks start 25-45 ms before its mapper (about
 * 10 ms with 9 MiB, load 8-10) and took 0.5 s of garbage collection in all, while each wrote 2 MiB. The bound is geometry's alone ({@link TileLoads}: each brick's
 * screen footprint over the tiles it meets, whole, every brick in every frame, none culled), so it
 * is never below what a task writes; a series' task renders one frame for each of its timesteps
 * ({@link SeriesSplits}), and any other job's task at most every frame. It only lowers the buffer (never above Hadoop's 100 MiB), and where
 * a task writes more than it holds the task spills more often: the same image bits either way.
 */
final class SortBuffer {
  private SortBuffer() {}

  static final String SORT_MB = "mapreduce.task.io.sort.mb";
  static final String SPILL_PERCENT = "mapreduce.map.sort.spill.percent";
  /** Hadoop's default sort buffer, MiB: the most this sets. */
  static final int HADOOP_MB = 100;
  /** Bytes past which every frame's sum need not be known: Hadoop's buffer is then what it gets ({@link #megabytes}). */
  private static final long FULL = (long) HADOOP_MB << 20;
  /**
   * Bytes a map output record costs in the buffer besides its fragment's pixels: the key (3 ints), the
   * fragment's header, Hadoop's metadata (4 ints) and the two lengths it writes before them (at most 5 bytes each).
   */
  static final int RECORD_BYTES = 3 * 4 + FragmentWritable.HEADER_BYTES + 4 * 4 + 2 * 5;

  /**
   * The bytes the largest map task of a render of {@code scene} over {@code meta} may write when a task renders at most
   * {@code framesPerTask} of its frames (a series: one a timestep of its split; any other job: every frame): the sum of
   * the largest frames'.
   */
  static long largestTaskBytes(Scene scene, VolumeMeta meta, int tileSize, int framesPerTask) {
    if (framesPerTask < 1) {
      throw new IllegalArgumentException("frames a task must be >= 1, got " + framesPerTask);
    }
    int[] size = scene.imageSize(meta);
    TileGrid grid = new TileGrid(size[0], size[1], tileSize);
    RenderPlan plan = new RenderPlan(scene, meta, false);
    int pixelBytes = scene.projectionMode().channels() * 4;
    // the largest framesPerTask frames so far, smallest first; their sum only grows
    java.util.PriorityQueue<Long> largest = new java.util.PriorityQueue<>();
    long sum = 0;
    for (int f = 0; f < scene.frames && sum <= FULL; f++) {
      long frame = TileLoads.frameTotal(plan, meta, grid, f, pixelBytes, RECORD_BYTES);
      largest.add(frame);
      sum += frame;
      if (largest.size() > framesPerTask) {
        sum -= largest.poll();
      }
    }
    return sum;
  }

  /** The buffer, MiB, in which {@code bytes} stay below the spill threshold ({@code spillPercent}): 1 to {@link #HADOOP_MB}. */
  static int megabytes(long bytes, float spillPercent) {
    double need = Math.ceil(bytes / (double) spillPercent / (1 << 20)) + 1;
    return (int) Math.max(1, Math.min(HADOOP_MB, need));
  }
}
