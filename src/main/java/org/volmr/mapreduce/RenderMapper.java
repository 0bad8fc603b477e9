package org.volmr.mapreduce;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Mapper;
import org.volmr.cl.ClKernels;
import org.volmr.cl.SignalChaining;
import org.volmr.render.BrickRenderer;
import org.volmr.render.FragmentGroups;
import org.volmr.render.RenderPlan;
import org.volmr.render.RenderKeys;
import org.volmr.render.StageTimes;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.store.VolumeStore;
import org.volmr.volume.Brick;
import org.volmr.volume.VolumeMeta;

/**
 * Renders each (brick, frame) record with the core's {@link BrickRenderer} on OpenCL and emits its
 * fragments keyed by (frame, tile, depth rank). The OpenCL program is built in {@link #setup} (once
 * per JVM through the shared context), the task's queue, kernel and buffers are released in
 * {@link #cleanup}; a brick is uploaded once and rendered for every frame it serves, the bricks
 * alternating between two renderers so that one uploads and starts while the other casts
 * ({@link org.volmr.render.BrickRendererPair}, {@link RenderKeys#OVERLAP_BRICKS}). For DVR the
 * fragments of the split's own whole rows and slabs of bricks are composited into one piece per
 * tile before they are written ({@link FragmentGroups}, {@link JobKeys#MAP_COMPOSITE_MIB}). A
 * series' split of several timesteps ({@link SeriesSplits}) is rendered part by part: each timestep
 * with a renderer and compositing of its own over its own volume.json, as a task of that timestep
 * alone, the last one's fragments all written before the next one's first brick is loaded.
 */
public final class RenderMapper extends Mapper<SubVolumeKey, Brick, SubImageKey, FragmentWritable> {
  private Configuration conf;
  private org.apache.hadoop.fs.Path dir;
  private SeriesFrames series;
  private VolumeMeta top;
  private Scene scene;
  private ClKernels kernels;
  /** The split, or null where the task's split is not a {@link BrickSplit}. */
  private BrickSplit split;
  /** The part (a series' timestep) being rendered, its volume.json and its renderer. */
  private int part;
  private int timestep;
  private VolumeMeta meta;
  private org.volmr.render.BrickRendererPair renderer;
  private final SubImageKey outKey = new SubImageKey();
  private final FragmentWritable outValue = new FragmentWritable();
  private long fragmentBytes;
  private long fragmentsWritten;
  /** What the renderer hands its fragments to: the task's output, or the map-side compositing in front of it. */
  private BrickRenderer.FragmentSink sink;
  private BrickRenderer.FragmentSink write;
  private FragmentGroups groups;
  private InjectedFaults faults;
  /** A map call failed: cleanup releases the kernel without writing what is still streaming. */
  private boolean failed;
  private boolean firstLoaded;

  @Override
  protected void setup(Context context) throws IOException {
    org.volmr.config.StartupTrace.mark("map task setup");
    conf = context.getConfiguration();
    dir = VolumeInputFormat.getVolumeDir(conf);
    series = SeriesFrames.of(conf);
    top = VolumeStore.readMeta(conf, dir);
    scene = RenderJob.getScene(conf);
    split = context.getInputSplit() instanceof BrickSplit bs ? bs : null;
    kernels = ClKernels.fromConfig(conf::get, false);
    write = (frame, tile, rank, f) -> {
      outKey.set(frame, tile, rank);
      fragmentBytes += FragmentWritable.serializedBytes(f);
      fragmentsWritten++;
      context.write(outKey, outValue.set(f));
    };
    openPart(context, 0);
    context.setStatus(renderer.kernelDescription());
    org.volmr.config.StartupTrace.mark("map renderer ready");
    faults = InjectedFaults.of(conf, context);
    if (!SignalChaining.chained()) {
      context.getCounter(RenderCounters.TASKS_UNCHAINED_SIGNALS).increment(1);
    }
  }

  /**
   * Makes the renderer (and the map-side compositing) of part {@code p} of the split: its timestep's volume.json, the
   * frames it serves and its own bricks, as a task of that timestep alone has them.
   */
  private void openPart(Context context, int p) throws IOException {
    part = p;
    timestep = split == null ? 0 : split.volumeTimestep(p);
    if (split != null) {
      split.working(p);
    }
    meta = series.timestepMeta(conf, dir, top, timestep);
    int[] served = series.framesOf(timestep, scene.frames);
    VolumeMeta partMeta = meta;
    org.volmr.render.RayCache rays = org.volmr.render.RayCache.shared(RenderKeys.rayCacheBytes(conf::get));
    renderer = new org.volmr.render.BrickRendererPair(RenderKeys.overlapBricks(conf::get, served.length,
        twoBricksFit(conf::get, kernels.context().globalMemBytes(), meta)), gate -> new BrickRenderer(kernels,
        scene, partMeta, RenderKeys.tileSize(conf::get), RenderKeys.maxRaysPerLaunch(conf::get),
        RenderKeys.streaming(conf::get), served.length, gate).cacheRays(rays));
    sink = write;
    groups = null;
    long budget = JobKeys.mapCompositeBytes(conf::get);
    if (scene.projectionMode() == Projection.DVR && budget > 0 && split != null) {
      groups = new FragmentGroups(new RenderPlan(scene, meta, RenderKeys.CULL.getBoolean(conf::get), served), meta,
          RenderKeys.tileSize(conf::get), split.bricks(p), budget, write);
      sink = groups;
    }
  }

  /**
   * Whether a second renderer's brick and rays fit where the overlap is automatic ({@link RenderKeys#OVERLAP_BRICKS}):
   * no per-kernel cap ({@link org.volmr.cl.ClKeys#MAX_DEVICE_MEMORY}) set, and two of the largest brick's stored voxels
   * as floats, with two streaming slots of the rays' device buffers each (88 bytes a ray at most), within half of
   * {@code deviceBytes} (0: the device did not say).
   */
  static boolean twoBricksFit(org.volmr.config.ConfigKey.Lookup conf, long deviceBytes, VolumeMeta meta) {
    if (org.volmr.cl.ClKeys.maxDeviceMemory(conf) > 0) {
      return false;
    }
    if (deviceBytes <= 0) {
      return true;
    }
    long largest = 0;
    for (org.volmr.volume.BrickInfo b : meta.bricks) {
      largest = Math.max(largest, (long) b.storedSize[0] * b.storedSize[1] * b.storedSize[2]);
    }
    int tile = RenderKeys.tileSize(conf);
    long rays = Math.max((long) RenderKeys.maxRaysPerLaunch(conf), (long) tile * tile);
    long one = 4 * largest + 2 * 88 * rays;
    return 2 * one <= deviceBytes / 2;
  }

  @Override
  public void run(Context context) throws IOException, InterruptedException {
    try {
      // Mapper.run, except that a record the reader could not give (a brick file removed meanwhile) counts as a
      // failure: cleanup then does not finish the fragment groups, whose complaint about the brick never rendered
      // would replace the reader's own error
      setup(context);
      boolean ok = false;
      try {
        while (context.nextKeyValue()) {
          map(context.getCurrentKey(), context.getCurrentValue(), context);
        }
        ok = true;
      } finally {
        failed |= !ok;
        cleanup(context);
      }
    } catch (Throwable e) {
      // every failure, out of memory and FSError (disk full) included, reaches the client as one line
      TaskErrors.record(context, e);
      throw e;
    }
  }

  @Override
  protected void map(SubVolumeKey key, Brick value, Context context) throws IOException, InterruptedException {
    boolean ok = false;
    try {
      int t = series.timestep(key.frame());
      if (t != timestep && split != null) {
        // the split's next timestep: the last one's fragments written and its renderer released first
        int next = split.partOf(t);
        if (next < 0) {
          throw new IllegalStateException("frame " + key.frame() + " renders timestep " + t + ", which this task's split "
              + split + " does not hold");
        }
        split.working(part);
        closePart(context);
        openPart(context, next);
      }
      renderer.loadBrick(value);
      if (!firstLoaded) {
        firstLoaded = true;
        org.volmr.config.StartupTrace.mark("first brick loaded");
      }
      // streamed: this record's fragments are written during the next record's map or in cleanup
      renderer.submit(key.geometry(meta.spacing), key.frame(), meta.bricks.get(key.brick()), sink);
      faults.afterWork(context);
      ok = true;
    } finally {
      failed |= !ok;
    }
  }

  @Override
  protected void cleanup(Context context) throws IOException, InterruptedException {
    if (renderer == null) {
      return;
    }
    if (!failed) {
      org.volmr.config.StartupTrace.mark("map records done");
    }
    closePart(context);
    org.volmr.config.StartupTrace.mark("map fragments written");
    context.getCounter(RenderCounters.FRAGMENTS_WRITTEN).increment(fragmentsWritten);
    context.getCounter(RenderCounters.FRAGMENT_BYTES).increment(fragmentBytes);
  }

  /** Writes what the part's renderer still streams (unless a call failed), counts its work and releases it. */
  private void closePart(Context context) throws IOException, InterruptedException {
    try {
      if (!failed) {
        renderer.flush(); // the last records' fragments
        if (groups != null) {
          groups.finish();
        }
      }
      context.getCounter(RenderCounters.BRICKS_UPLOADED).increment(renderer.bricksLoaded());
      context.getCounter(RenderCounters.SAMPLES_LATTICE).increment(renderer.latticeSamples());
      context.getCounter(RenderCounters.SAMPLES_TAKEN).increment(renderer.samplesTaken());
      context.getCounter(RenderCounters.FRAGMENTS).increment(renderer.fragments());
      if (groups != null) {
        context.getCounter(RenderCounters.MAP_COMPOSITE_SHED).increment(groups.groupsShed());
        context.getCounter(RenderCounters.MS_MAP_COMPOSITE).increment(groups.compositeNanos() / 1_000_000);
      }
      StageTimes t = renderer.times();
      context.getCounter(RenderCounters.MS_CONVERT).increment(t.nanos(StageTimes.Stage.CONVERT) / 1_000_000);
      context.getCounter(RenderCounters.MS_UPLOAD).increment(t.nanos(StageTimes.Stage.UPLOAD) / 1_000_000);
      context.getCounter(RenderCounters.MS_RAY_SETUP).increment(t.nanos(StageTimes.Stage.RAY_SETUP) / 1_000_000);
      context.getCounter(RenderCounters.MS_KERNEL).increment(t.nanos(StageTimes.Stage.KERNEL) / 1_000_000);
      context.getCounter(RenderCounters.MS_FRAGMENT_CUT).increment(t.nanos(StageTimes.Stage.FRAGMENT_CUT) / 1_000_000);
      context.getCounter(RenderCounters.MS_DEVICE_WAIT).increment(t.deviceWaitNanos() / 1_000_000);
    } finally {
      renderer.close();
      renderer = null;
      groups = null;
    }
  }
}
