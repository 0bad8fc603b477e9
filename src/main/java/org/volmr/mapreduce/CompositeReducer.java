package org.volmr.mapreduce;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Reducer;
import org.volmr.render.CompositeOrder;
import org.volmr.render.DepthOrder;
import org.volmr.render.RenderKeys;
import org.volmr.render.TileCompositor;
import org.volmr.render.TileGrid;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.store.VolumeStore;
import org.volmr.volume.VolumeMeta;

/**
 * Composites all fragments of one (frame, tile), which arrive front to back (sorted by depth
 * rank), into the finished tile: over for DVR, nested by the frame's {@link CompositeOrder} (so a
 * piece a map task composited from its own rows or slabs folds in as its fragments would); max, min or sum for the order-free projections, for
 * which the same class runs as the combiner (those are associative and order-free), so its output
 * is again a fragment of the tile.
 *
 * <p>When the job's reducers write the frames ({@link JobKeys#FRAMES_IN_REDUCERS}), each reducer
 * gets whole frames (frame mod R), places its finished tiles into the frame, and hands each frame,
 * when its last tile is in, to encoder threads ({@link FrameFlow}) that write it into the task's
 * work directory (committed with the task, moved into place by the client) while it composites the
 * next; frames of its share with no tile at all are written empty. When they write large frames in bands
 * ({@link BandPlan}), it writes its bands' parts ({@link BandFlow}). Otherwise it writes the tiles.
 * Either way it notes its shuffle bytes beside them ({@link ReducerShuffle}).
 */
public final class CompositeReducer extends Reducer<SubImageKey, FragmentWritable, SubImageKey, FragmentWritable> {
  private TileCompositor compositor;
  private TileGrid grid;
  private Scene scene;
  /** DVR: the volume, for each frame's nested order; null for the other projections. */
  private VolumeMeta meta;
  private int orderFrame = -1;
  private CompositeOrder order;
  private final SubImageKey outKey = new SubImageKey();
  private final FragmentWritable out = new FragmentWritable();
  private long compositeNanos;
  private InjectedFaults faults;
  /** The frames this reducer writes, or null when it writes tiles (and as the combiner). */
  private FrameFlow frames;
  /** The bands this reducer writes, or null when it does not write bands. */
  private BandFlow bands;
  /** A reduce call failed: cleanup stops the encoders without writing the rest. */
  private boolean failed;

  @Override
  protected void setup(Context context) throws IOException, InterruptedException {
    org.volmr.config.StartupTrace.mark("reduce/combine setup");
    Configuration conf = context.getConfiguration();
    scene = RenderJob.getScene(conf);
    Projection p = scene.projectionMode();
    boolean reduce = context.getTaskAttemptID().getTaskType() == org.apache.hadoop.mapreduce.TaskType.REDUCE;
    boolean writeFrames = reduce && RenderJob.framesInReducers(conf);
    VolumeMeta volume = p == Projection.DVR || writeFrames ? VolumeStore.readMeta(conf, VolumeInputFormat.getVolumeDir(conf)) : null;
    meta = p == Projection.DVR ? volume : null;
    int[] size = RenderJob.getImageSize(conf);
    compositor = new TileCompositor(p);
    grid = new TileGrid(size[0], size[1], RenderKeys.tileSize(conf::get));
    faults = InjectedFaults.of(conf, context);
    if (writeFrames) {
      SeriesFrames series = SeriesFrames.of(conf);
      org.volmr.image.FrameWriter writer = new org.volmr.image.FrameWriter(conf,
          org.apache.hadoop.mapreduce.lib.output.FileOutputFormat.getWorkOutputPath(context), scene,
          frame -> series.frameMeta(volume, frame));
      frames = new FrameFlow(writer, p, grid, scene.frames, context.getTaskAttemptID().getTaskID().getId(),
          context.getNumReduceTasks(), RenderJob.writeThreads(conf, scene, size));
    }
    BandPlan bandPlan = reduce && !writeFrames ? BandPlan.of(conf, grid) : null;
    if (bandPlan != null) {
      VolumeMeta top = VolumeStore.readMeta(conf, VolumeInputFormat.getVolumeDir(conf));
      SeriesFrames series = SeriesFrames.of(conf);
      org.apache.hadoop.fs.Path work = org.apache.hadoop.mapreduce.lib.output.FileOutputFormat.getWorkOutputPath(context);
      org.volmr.image.FrameWriter writer = new org.volmr.image.FrameWriter(conf, work, scene,
          frame -> series.frameMeta(top, frame));
      bands = new BandFlow(writer, org.volmr.image.FrameWriter.imageFs(conf, work), work, p, grid, bandPlan, scene.frames,
          context.getTaskAttemptID().getTaskID().getId());
    }
  }

  @Override
  public void run(Context context) throws IOException, InterruptedException {
    try {
      super.run(context);
    } catch (Throwable e) {
      // every failure, out of memory and FSError (disk full) included, reaches the client as one line
      TaskErrors.record(context, e);
      throw e;
    }
  }

  @Override
  protected void reduce(SubImageKey key, Iterable<FragmentWritable> values, Context context) throws IOException, InterruptedException {
    boolean ok = false;
    try {
      reduceTile(key, values, context);
      ok = true;
    } finally {
      failed |= !ok;
    }
  }

  private void reduceTile(SubImageKey key, Iterable<FragmentWritable> values, Context context) throws IOException, InterruptedException {
    if (compositeNanos == 0) {
      org.volmr.config.StartupTrace.mark("first tile");
    }
    int frame = key.frame();
    int tile = key.tile();
    if (tile < 0 || tile >= grid.tileCount()) {
      throw new IOException("fragment for tile " + tile + " of frame " + frame + ": the image has " + grid.tileCount() + " tiles");
    }
    int rank = key.depthRank();
    int[] r = grid.rect(tile);
    long t0 = System.nanoTime();
    compositor.begin(r[0], r[1], r[2], r[3], order(frame));
    for (FragmentWritable v : values) {
      // the key follows the values: each fragment's own rank
      compositor.add(v.get(), key.depthRank());
    }
    compositor.finish(out.get());
    compositeNanos += System.nanoTime() - t0;
    if (bands != null) {
      bands.tile(frame, tile, out.get());
      context.getCounter(RenderCounters.TILES_COMPOSITED).increment(1);
      faults.afterWork(context);
      return;
    }
    if (frames != null) {
      frames.tile(frame, out.get());
      context.getCounter(RenderCounters.TILES_COMPOSITED).increment(1);
      faults.afterWork(context);
      return;
    }
    // keep the group's first rank: as the combiner, a group is one full key (average and sum
    // fragments of different bricks keep their own ranks, so the reducer adds them in rank order)
    outKey.set(frame, tile, rank);
    context.write(outKey, out);
    if (context.getTaskAttemptID().getTaskType() == org.apache.hadoop.mapreduce.TaskType.REDUCE) {
      context.getCounter(RenderCounters.TILES_COMPOSITED).increment(1);
      faults.afterWork(context);
    }
  }

  /** DVR's nested order for {@code frame} (keys arrive frame by frame, so one is kept), else null. */
  private CompositeOrder order(int frame) {
    if (meta == null) {
      return null;
    }
    if (frame != orderFrame) {
      if (frame < 0 || frame >= scene.frames) {
        throw new IllegalArgumentException("fragment for frame " + frame + ": the scene has " + scene.frames + " frames");
      }
      order = DepthOrder.order(meta, scene.camera(frame, meta));
      orderFrame = frame;
    }
    return order;
  }

  @Override
  protected void cleanup(Context context) throws IOException, InterruptedException {
    org.volmr.config.StartupTrace.mark("tiles composited");
    if (context.getTaskAttemptID().getTaskType() == org.apache.hadoop.mapreduce.TaskType.REDUCE) {
      context.getCounter(RenderCounters.MS_COMPOSITE).increment(compositeNanos / 1_000_000);
      if (!failed) {
        ReducerShuffle.record(context);
      }
    }
    if (bands != null) {
      BandFlow b = bands;
      bands = null;
      if (failed) {
        b.abort();
      } else {
        b.finish(); // the last rows, and the empty ones of this reducer's share
      }
    }
    if (frames != null) {
      FrameFlow f = frames;
      frames = null;
      if (failed) {
        f.abort();
      } else {
        f.finish(); // the last frames, and the empty ones of this reducer's share
        org.volmr.config.StartupTrace.mark("frames written");
      }
    }
  }
}
