package org.volmr.testutil;

import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;

/** Scenes for kernel tests: the few fields they vary, and transfer functions over the normalized value range. */
public final class Scenes {
  private Scenes() {}

  /** A one-frame scene of {@code width x height} pixels; everything else at its default. */
  public static SceneSpec spec(String projection, String interpolation, String camera, String view, double step, int width,
      int height) {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.interpolation = interpolation;
    s.camera = camera;
    s.view = view;
    s.step = step;
    s.width = width;
    s.height = height;
    return s;
  }

  /** A transfer function in the normalized value space from points {value, r, g, b, a}. */
  public static TransferFunction normalizedTf(double[]... points) {
    TransferFunction tf = new TransferFunction();
    tf.space = "normalized";
    for (double[] p : points) {
      tf.points.add(new TransferFunction.Point(p[0], p[1], p[2], p[3], p[4]));
    }
    return tf;
  }
}
