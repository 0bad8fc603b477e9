package org.volmr.mapreduce;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.InputSplit;
import org.apache.hadoop.mapreduce.RecordReader;
import org.apache.hadoop.mapreduce.TaskAttemptContext;
import org.volmr.render.BrickRays;
import org.volmr.render.FrameGeometry;
import org.volmr.render.RenderKeys;
import org.volmr.render.RenderPlan;
import org.volmr.scene.Scene;
import org.volmr.store.BrickReader;
import org.volmr.store.VolumeStore;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * A thin facade over the store's {@link BrickReader} and the core's {@link RenderPlan}: hands out
 * one (SubVolumeKey, Brick) per brick and frame the plan renders. Each brick is read (and checked)
 * once, then offered for every frame with the same value object; key and value objects are
 * allocated once and reused; progress counts (brick, frame) records.
 */
public final class VolumeRecordReader extends RecordReader<SubVolumeKey, Brick> {
  private BrickReader reader;
  private VolumeMeta meta;
  private Scene scene;
  private RenderPlan plan;
  private int[] bricks;
  private TaskAttemptContext context;
  private final SubVolumeKey key = new SubVolumeKey();
  private final Brick value = new Brick();
  private int brickPos = -1;
  /** The frames the split's bricks serve, and the position in them of the record handed out last. */
  private int[] served;
  private int servedPos;
  private int frame;
  private long readNanos;

  @Override
  public void initialize(InputSplit split, TaskAttemptContext ctx) throws IOException {
    try {
      open(split, ctx);
    } catch (Throwable e) {
      // the task runs this before the mapper: a bad bricks file must reach the client too
      TaskErrors.record(ctx, TaskErrors.mapTask(split), e);
      throw e;
    }
  }

  private void open(InputSplit split, TaskAttemptContext ctx) throws IOException {
    if (!(split instanceof BrickSplit)) {
      throw new IOException("VolumeRecordReader needs a BrickSplit, got " + split.getClass().getName() + ": " + split);
    }
    Configuration conf = ctx.getConfiguration();
    this.context = ctx;
    BrickSplit bs = (BrickSplit) split;
    this.bricks = bs.bricks();
    org.apache.hadoop.fs.Path dir = VolumeInputFormat.getVolumeDir(conf);
    SeriesFrames series = SeriesFrames.of(conf);
    int t = bs.volumeTimestep();
    this.meta = series.timestepMeta(conf, dir, VolumeStore.readMeta(conf, dir), t);
    this.scene = RenderJob.getScene(conf);
    this.served = series.framesOf(t, scene.frames);
    this.plan = new RenderPlan(scene, meta, RenderKeys.CULL.getBoolean(conf::get), served);
    this.reader = new BrickReader(conf, VolumeStore.timestepDir(dir, t), meta, value);
    if (!scene.readsLabels()) {
      // the labels stay on disk unless the scene colours, masks or surfaces by them
      reader.withoutLabels();
    }
  }

  @Override
  public boolean nextKeyValue() throws IOException {
    int frames = served.length;
    BrickInfo b;
    while (true) {
      if (brickPos >= 0 && servedPos + 1 < frames) {
        frame = served[++servedPos];
      } else {
        brickPos++;
        if (brickPos >= bricks.length) {
          return false;
        }
        servedPos = 0;
        if (frames == 0) {
          continue;
        }
        frame = served[0];
        b = meta.bricks.get(bricks[brickPos]);
        if (!plan.neededInAnyFrame(b)) {
          // getSplits already leaves out bricks no frame needs; this covers splits made without a scene
          context.getCounter(RenderCounters.BRICK_FRAMES_CULLED).increment(frames);
          servedPos = frames - 1;
          continue;
        }
        long r0 = System.nanoTime();
        reader.read(b.index);
        readNanos += System.nanoTime() - r0;
        context.getCounter(RenderCounters.BRICKS_READ).increment(1);
      }
      b = meta.bricks.get(bricks[brickPos]);
      if (plan.needed(b, frame)) {
        break;
      }
      context.getCounter(RenderCounters.BRICK_FRAMES_CULLED).increment(1);
    }
    FrameGeometry g = plan.geometry(frame);
    int[] fp = BrickRays.footprint(g.camera(), FrameGeometry.ownedLo(b, meta.spacing), FrameGeometry.ownedHi(b, meta.spacing));
    key.set(frame, b.index, b.origin, b.size, b.storedOrigin, fp, g, scene.interpolationMode(), scene.zoom, scene.scale,
        scene.projectionMode());
    context.getCounter(RenderCounters.BRICK_FRAMES).increment(1);
    return true;
  }

  @Override
  public SubVolumeKey getCurrentKey() {
    return key;
  }

  @Override
  public Brick getCurrentValue() {
    return value;
  }

  @Override
  public float getProgress() {
    if (served == null) {
      return 0f;
    }
    long total = (long) bricks.length * served.length;
    long done = brickPos < 0 ? 0 : (long) brickPos * served.length + servedPos + 1;
    return total == 0 ? 1f : Math.min(1f, done / (float) total);
  }

  @Override
  public void close() throws IOException {
    if (context != null) {
      context.getCounter(RenderCounters.MS_READ).increment(readNanos / 1_000_000);
      readNanos = 0;
    }
    if (reader != null) {
      reader.close();
      reader = null;
    }
  }
}
