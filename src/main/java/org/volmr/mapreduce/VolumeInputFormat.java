package org.volmr.mapreduce;

import java.io.IOException;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.BlockLocation;
import org.apache.hadoop.fs.FileStatus;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.InputSplit;
import org.apache.hadoop.mapreduce.JobContext;
import org.apache.hadoop.mapreduce.RecordReader;
import org.apache.hadoop.mapreduce.TaskAttemptContext;
import org.apache.hadoop.mapreduce.lib.input.SequenceFileInputFormat;
import org.volmr.render.RenderKeys;
import org.volmr.render.RenderPlan;
import org.volmr.store.VolumeStore;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.SplitRuns;
import org.volmr.volume.VolumeMeta;

/**
 * Splits a bricked volume (its {@code bricks.seq} SequenceFile, as in Guan's design) into
 * {@link BrickSplit}s of whole bricks, using the record offsets in {@code volume.json}, with the
 * hosts of the block holding most of each split's bytes. A split is a run of consecutive records
 * in the file's {@link org.volmr.volume.BrickOrder} ({@link SplitRuns}): a run along rows of bricks in
 * raster order, whole aligned boxes of bricks in Morton order. Records are (brick, frame) pairs from
 * {@link VolumeRecordReader}. No state is kept between calls.
 */
public final class VolumeInputFormat extends SequenceFileInputFormat<SubVolumeKey, Brick> {

  /** Sets the volume directory the job reads. */
  public static void setVolumeDir(Configuration conf, Path dir) {
    conf.set(JobKeys.VOLUME_DIR.key(), dir.toString());
  }

  public static Path getVolumeDir(Configuration conf) {
    String d = JobKeys.VOLUME_DIR.get(conf::get);
    if (d.isEmpty()) {
      throw new IllegalArgumentException(JobKeys.VOLUME_DIR.key() + " is not set: no volume to render");
    }
    return new Path(d);
  }

  @Override
  public List<InputSplit> getSplits(JobContext job) throws IOException {
    Configuration conf = job.getConfiguration();
    Path dir = getVolumeDir(conf);
    VolumeMeta meta = VolumeStore.readMeta(conf, dir);
    SeriesFrames series = SeriesFrames.of(conf);
    boolean scene = !JobKeys.SCENE.get(conf::get).isEmpty();
    if (!series.isSet()) {
      java.util.Set<Integer> needed = null;
      if (scene) {
        needed = new RenderPlan(RenderJob.getScene(conf), meta, RenderKeys.CULL.getBoolean(conf::get)).neededBricks();
      }
      return splits(conf, dir, meta, JobKeys.BRICKS_PER_SPLIT.getInt(conf::get), needed);
    }
    // a series: each timestep's bricks cut into runs as that timestep alone would be, culled for its frame, and one
    // run's consecutive timesteps grouped into a split (SeriesSplits)
    List<SeriesSplits.Part> parts = new ArrayList<>();
    org.volmr.scene.Scene s = scene ? RenderJob.getScene(conf) : null;
    int[] timesteps = series.timesteps();
    for (int t : timesteps) {
      VolumeMeta m = series.timestepMeta(conf, dir, meta, t);
      java.util.Set<Integer> needed = s == null ? null
          : new RenderPlan(s, m, RenderKeys.CULL.getBoolean(conf::get), series.framesOf(t, s.frames)).neededBricks();
      parts.addAll(parts(conf, VolumeStore.timestepDir(dir, t), m, JobKeys.BRICKS_PER_SPLIT.getInt(conf::get), needed, t));
    }
    return SeriesSplits.group(parts, SeriesSplits.timestepsPerSplit(conf, timesteps.length));
  }

  /**
   * The splits for a volume: {@code perSplit} bricks each, or (0) cut by the bricks file's blocks
   * ({@link SplitRuns}: the bricks starting in one block in raster order, whole aligned boxes near a
   * block's bytes in Morton order).
   */
  static List<InputSplit> splits(Configuration conf, Path dir, VolumeMeta meta, int perSplit) throws IOException {
    return splits(conf, dir, meta, perSplit, null);
  }

  /** As above, keeping only the bricks in {@code needed} (all when null). */
  static List<InputSplit> splits(Configuration conf, Path dir, VolumeMeta meta, int perSplit, java.util.Set<Integer> needed)
      throws IOException {
    List<InputSplit> out = new ArrayList<>();
    for (SeriesSplits.Part p : parts(conf, dir, meta, perSplit, needed, -1)) {
      out.add(p.split());
    }
    return out;
  }

  /**
   * As above, each split as a part of a series' timestep {@code timestep} (-1: not a series' job) stored in {@code dir},
   * with the run it is cut from: with {@code perSplit} 0, the whole run before culling (the same bricks in every
   * timestep whose records have the same lengths), else the split's own bricks; outside a series, none.
   */
  static List<SeriesSplits.Part> parts(Configuration conf, Path dir, VolumeMeta meta, int perSplit,
      java.util.Set<Integer> needed, int timestep) throws IOException {
    if (perSplit < 0) {
      throw new IllegalArgumentException(JobKeys.BRICKS_PER_SPLIT.key() + " must be >= 0, got " + perSplit);
    }
    FileStatus st = VolumeStore.bricksFile(conf, dir, meta);
    Path file = new Path(dir, meta.bricksFile);
    BlockLocation[] blocks = file.getFileSystem(conf).getFileBlockLocations(st, 0, st.getLen());
    long blockSize = Math.max(1, st.getBlockSize());
    List<List<BrickInfo>> runs = SplitRuns.of(meta, perSplit, blockSize, b -> needed == null || needed.contains(b.index));
    // the run each brick's split is cut from (none outside a series: nothing groups its splits)
    List<Integer>[] runOf = timestep >= 0 && perSplit == 0 ? uncutRuns(meta, blockSize) : null;
    List<SeriesSplits.Part> out = new ArrayList<>();
    for (List<BrickInfo> run : runs) {
      List<Integer> key = timestep < 0 ? null : runOf != null ? runOf[run.get(0).index] : run.stream().map(b -> b.index).toList();
      out.add(part(file, run, blocks, timestep, key, blockSize));
    }
    return out;
  }

  /** Per brick index, the bricks of the file-block run it lies in before culling. */
  @SuppressWarnings("unchecked")
  private static List<Integer>[] uncutRuns(VolumeMeta meta, long blockSize) {
    List<Integer>[] runOf = new List[meta.bricks.size()];
    for (List<BrickInfo> run : SplitRuns.of(meta, 0, blockSize, b -> true)) {
      List<Integer> ids = run.stream().map(b -> b.index).toList();
      for (int b : ids) {
        runOf[b] = ids;
      }
    }
    return runOf;
  }

  private static SeriesSplits.Part part(Path file, List<BrickInfo> group, BlockLocation[] blocks, int timestep,
      List<Integer> run, long blockSize) throws IOException {
    BrickInfo first = group.get(0);
    BrickInfo lastB = group.get(group.size() - 1);
    long start = first.offset;
    long end = lastB.offset + lastB.length;
    String[] hosts = new String[0];
    long best = -1;
    for (BlockLocation bl : blocks) {
      long overlap = Math.min(end, bl.getOffset() + bl.getLength()) - Math.max(start, bl.getOffset());
      if (overlap > best) {
        best = overlap;
        hosts = bl.getHosts();
      }
    }
    int[] idx = group.stream().mapToInt(b -> b.index).toArray();
    return new SeriesSplits.Part(timestep, run, idx, file, start, end - start, Arrays.copyOf(hosts, hosts.length),
        blockSize);
  }

  @Override
  public RecordReader<SubVolumeKey, Brick> createRecordReader(InputSplit split, TaskAttemptContext context) {
    return new VolumeRecordReader();
  }
}
