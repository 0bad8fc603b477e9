package org.volmr.mapreduce;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Mapper;
import org.volmr.cl.ClContext;
import org.volmr.render.BrickRenderEngine;
import org.volmr.scene.Scene;
import org.volmr.volume.VolumeMeta;

/**
 * Renders each (brick, frame) record with the OpenCL kernel and emits its fragments keyed by
 * (frame, tile, depth rank). The OpenCL program is built in {@link #setup} (once per JVM through
 * the shared context), the task's queue, kernel and buffers are released in {@link #cleanup}; a
 * brick is uploaded once and rendered for every frame it serves.
 */
public final class RenderMapper extends Mapper<SubVolumeKey, SubVolumeValue, SubImageKey, SubImageValue> {
  private VolumeMeta meta;
  private BrickRenderEngine engine;
  private final SubImageKey outKey = new SubImageKey();

  @Override
  protected void setup(Context context) throws IOException {
    Configuration conf = context.getConfiguration();
    meta = VolumeMeta.read(conf, VolumeInputFormat.getVolumeDir(conf));
    Scene scene = RenderJob.getScene(conf);
    ClContext cl = ClContext.shared(VolmrConfig.CL_PLATFORM.get(conf), VolmrConfig.CL_DEVICE_TYPE.get(conf));
    engine = new BrickRenderEngine(cl, scene, meta, VolmrConfig.tileSize(conf), VolmrConfig.CL_FP64_POSITIONS.getBoolean(conf));
    context.setStatus("OpenCL " + cl + ", kernel " + engine.kernelOptions());
  }

  @Override
  public void run(Context context) throws IOException, InterruptedException {
    try {
      super.run(context);
    } catch (IOException | RuntimeException e) {
      TaskErrors.record(context, e);
      throw e;
    }
  }

  @Override
  protected void map(SubVolumeKey key, SubVolumeValue value, Context context) throws IOException, InterruptedException {
    engine.loadBrick(value);
    engine.render(key.geometry(meta.spacing), key.frame(), meta.bricks.get(key.brick()), (frame, tile, rank, v) -> {
      outKey.set(frame, tile, rank);
      context.write(outKey, v);
    });
  }

  @Override
  protected void cleanup(Context context) {
    if (engine == null) {
      return;
    }
    try {
      context.getCounter(RenderCounters.BRICKS_UPLOADED).increment(engine.bricksLoaded());
      context.getCounter(RenderCounters.SAMPLES_LATTICE).increment(engine.latticeSamples());
      context.getCounter(RenderCounters.SAMPLES_TAKEN).increment(engine.samplesTaken());
      context.getCounter(RenderCounters.FRAGMENTS).increment(engine.fragments());
      context.getCounter(RenderCounters.FRAGMENT_BYTES).increment(engine.fragmentBytes());
    } finally {
      engine.close();
      engine = null;
    }
  }
}
