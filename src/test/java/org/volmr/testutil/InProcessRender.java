package org.volmr.testutil;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.volmr.local.LocalRenderer;
import org.volmr.scene.Scene;

/**
 * The OpenCL path without Hadoop, for tests: a thin delegate to {@link LocalRenderer} (every
 * brick through the engine, fragments sorted by (tile, rank), composited per tile). Lets tests
 * check kernels against the reference on many random inputs quickly; the job itself is tested
 * separately.
 */
public final class InProcessRender {
  private InProcessRender() {}

  /** Final image of one frame. */
  public static float[] render(Configuration conf, Path dir, Scene scene, int frame, int tileSize) throws IOException {
    return new LocalRenderer(conf, dir).render(scene, frame, tileSize);
  }

  /** Isosurface depth image of one frame (0 where no hit). */
  public static float[] depth(Configuration conf, Path dir, Scene scene, int frame, int tileSize) throws IOException {
    return new LocalRenderer(conf, dir).depth(scene, frame, tileSize);
  }

  /** Raw composited image of one frame (see Compositing). */
  public static float[] renderRaw(Configuration conf, Path dir, Scene scene, int frame, int tileSize) throws IOException {
    return new LocalRenderer(conf, dir).renderRaw(scene, frame, tileSize);
  }
}
