package org.volmr.mapreduce;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Reducer;
import org.volmr.render.RenderKeys;
import org.volmr.render.TileCompositor;
import org.volmr.render.TileGrid;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;

/**
 * Composites all fragments of one (frame, tile), which arrive front to back (sorted by depth
 * rank), into the finished tile: over for DVR; max, min or sum for the order-free projections, for
 * which the same class runs as the combiner (those are associative and order-free), so its output
 * is again a fragment of the tile.
 */
public final class CompositeReducer extends Reducer<SubImageKey, FragmentWritable, SubImageKey, FragmentWritable> {
  private TileCompositor compositor;
  private TileGrid grid;
  private final SubImageKey outKey = new SubImageKey();
  private final FragmentWritable out = new FragmentWritable();
  private long compositeNanos;
  private InjectedFaults faults;

  @Override
  protected void setup(Context context) {
    Configuration conf = context.getConfiguration();
    Scene scene = RenderJob.getScene(conf);
    Projection p = scene.projectionMode();
    int[] size = RenderJob.getImageSize(conf);
    compositor = new TileCompositor(p);
    grid = new TileGrid(size[0], size[1], RenderKeys.tileSize(conf::get));
    faults = InjectedFaults.of(conf, context);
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
    int frame = key.frame();
    int tile = key.tile();
    if (tile < 0 || tile >= grid.tileCount()) {
      throw new IOException("fragment for tile " + tile + " of frame " + frame + ": the image has " + grid.tileCount() + " tiles");
    }
    int rank = key.depthRank();
    int[] r = grid.rect(tile);
    long t0 = System.nanoTime();
    compositor.begin(r[0], r[1], r[2], r[3]);
    for (FragmentWritable v : values) {
      compositor.add(v.get());
    }
    compositor.finish(out.get());
    compositeNanos += System.nanoTime() - t0;
    // keep the group's first rank: as the combiner, a group is one full key (average and sum
    // fragments of different bricks keep their own ranks, so the reducer adds them in rank order)
    outKey.set(frame, tile, rank);
    context.write(outKey, out);
    if (context.getTaskAttemptID().getTaskType() == org.apache.hadoop.mapreduce.TaskType.REDUCE) {
      context.getCounter(RenderCounters.TILES_COMPOSITED).increment(1);
      faults.afterWork(context);
    }
  }

  @Override
  protected void cleanup(Context context) {
    if (context.getTaskAttemptID().getTaskType() == org.apache.hadoop.mapreduce.TaskType.REDUCE) {
      context.getCounter(RenderCounters.MS_COMPOSITE).increment(compositeNanos / 1_000_000);
    }
  }
}
