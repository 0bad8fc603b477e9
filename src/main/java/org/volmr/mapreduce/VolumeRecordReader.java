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
 * allocated once and reused; progress counts (brick, frame) records. A series' split of several
 * timesteps ({@link BrickSplit#parts}) is read part by part, each with its own timestep's
 * volume.json, plan and bricks file, as a split of that timestep alone would be.
 */
public final class VolumeRecordReader extends RecordReader<SubVolumeKey, Brick> {
  private BrickReader reader;
  private VolumeMeta meta;
  private Scene scene;
  private RenderPlan plan;
  private int[] bricks;
  private TaskAttemptContext context;
  private Configuration conf;
  private BrickSplit split;
  private org.apache.hadoop.fs.Path dir;
  private SeriesFrames series;
  private VolumeMeta top;
  /** The part being read, and the (brick, frame) records of the parts before it. */
  private int part = -1;
  private long recordsBefore;
  private long records;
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
    this.conf = ctx.getConfiguration();
    this.context = ctx;
    this.split = (BrickSplit) split;
    this.dir = VolumeInputFormat.getVolumeDir(conf);
    this.series = SeriesFrames.of(conf);
    this.top = VolumeStore.readMeta(conf, dir);
    this.scene = RenderJob.getScene(conf);
    for (int p = 0; p < this.split.parts(); p++) {
      // every part's (brick, frame) records, for the progress
      records += (long) this.split.bricks(p).length * series.framesOf(this.split.volumeTimestep(p), scene.frames).length;
    }
    openPart(0);
  }

  /** Opens part {@code p}: its timestep's volume.json, plan and bricks file. */
  private void openPart(int p) throws IOException {
    if (reader != null) {
      reader.close();
      reader = null;
    }
    recordsBefore += part < 0 ? 0 : (long) bricks.length * served.length;
    part = p;
    split.working(p);
    int t = split.volumeTimestep(p);
    this.bricks = split.bricks(p);
    this.meta = series.timestepMeta(conf, dir, top, t);
    this.served = series.framesOf(t, scene.frames);
    this.plan = new RenderPlan(scene, meta, RenderKeys.CULL.getBoolean(conf::get), served);
    this.reader = new BrickReader(conf, VolumeStore.timestepDir(dir, t), meta, value);
    if (!scene.readsLabels()) {
      // the labels stay on disk unless the scene colours, masks or surfaces by them
      reader.withoutLabels();
    }
    brickPos = -1;
    servedPos = 0;
  }

  @Override
  public boolean nextKeyValue() throws IOException {
    BrickInfo b;
    while (true) {
      int frames = served.length;
      if (brickPos >= 0 && servedPos + 1 < frames) {
        frame = served[++servedPos];
      } else {
        brickPos++;
        if (brickPos >= bricks.length) {
          if (part + 1 >= split.parts()) {
            return false;
          }
          openPart(part + 1);
          continue;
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
    long done = recordsBefore + (brickPos < 0 ? 0 : (long) brickPos * served.length + servedPos + 1);
    return records == 0 ? 1f : Math.min(1f, done / (float) records);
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
