package org.volmr.cl;

import static org.jocl.CL.CL_MEM_READ_ONLY;

import org.jocl.CL;
import org.jocl.Pointer;
import org.jocl.cl_mem;
import org.volmr.render.PreIntegration;
import org.volmr.scene.TransferFunction;

/**
 * DVR's transfer function on the device: its points' values with each segment's inverse span,
 * their colours, and for pre-integrated DVR the table of segments over the spec's value span
 * ({@link PreIntegration}), made again at each new transfer function.
 */
final class DeviceTransferFunction {
  private final DeviceMemory memory;
  /** The pre-integration table's value span (its low end and the high end the table reaches), null without it. */
  private final double[] valueDomain;
  private cl_mem values;
  private cl_mem colors;
  private int count;
  private double[][] points;
  private cl_mem preTable;
  private cl_mem labelTable;
  private int labelCount;
  private int preSize;
  private cl_mem gradientOpacity;
  private int gradientOpacityCount;

  /** A transfer function held in {@code memory}; pre-integrated over {@code valueDomain} (lo, hi) unless that is null. */
  DeviceTransferFunction(DeviceMemory memory, double[] valueDomain) {
    this.memory = memory;
    this.valueDomain = valueDomain == null ? null
        : new double[] {valueDomain[0], PreIntegration.tableHigh(valueDomain[0], valueDomain[1])};
  }

  /** Uploads the points (v, r, g, b, a), replacing the last ones. */
  void set(double[][] tf) {
    memory.release(values);
    memory.release(colors);
    values = colors = null;
    if (tf.length == 0) {
      throw new IllegalArgumentException("a transfer function needs at least one point");
    }
    // the points' values, then each segment's inverse span (raycast.cl's transfer: a product per
    // sample, not a division; 0 for a segment of no width); points float cannot hold as they are
    // (beyond its range, spans wider than it) resampled at floats with the same function
    double[][] fp = TransferFunction.forFloats(tf);
    count = fp.length;
    float[] v = new float[2 * count];
    float[] c = new float[4 * count];
    for (int i = 0; i < count; i++) {
      v[i] = (float) fp[i][0];
      for (int k = 0; k < 4; k++) {
        c[4 * i + k] = (float) fp[i][k + 1];
      }
    }
    for (int i = 0; i + 1 < count; i++) {
      double span = (double) v[i + 1] - v[i];
      v[count + i] = span > 0 ? (float) (1 / span) : 0f;
    }
    values = memory.buffer(CL_MEM_READ_ONLY | CL.CL_MEM_COPY_HOST_PTR, 8L * count, Pointer.to(v), "the transfer function");
    colors = memory.buffer(CL_MEM_READ_ONLY | CL.CL_MEM_COPY_HOST_PTR, 16L * count, Pointer.to(c), "the transfer function");
    points = new double[tf.length][];
    for (int i = 0; i < tf.length; i++) {
      points[i] = tf[i].clone();
    }
    if (valueDomain != null) {
      memory.release(preTable);
      preTable = null;
      preSize = PreIntegration.tableSize(points, valueDomain[0], valueDomain[1]);
      float[] table = new PreIntegration(points).table(valueDomain[0], valueDomain[1], preSize);
      preTable = memory.buffer(CL_MEM_READ_ONLY | CL.CL_MEM_COPY_HOST_PTR, 4L * table.length, Pointer.to(table),
          "the pre-integration table");
    }
  }

  /**
   * Uploads a gradient opacity's points (magnitude, opacity) ({@link org.volmr.scene.Shading}),
   * replacing the last: as raycast.cl's gradientOpacity reads them, the magnitudes, each segment's
   * inverse span (a product per sample, not a division), then the opacities.
   */
  void setGradientOpacity(double[][] pts) {
    memory.release(gradientOpacity);
    gradientOpacity = null;
    int n = pts.length;
    float[] t = new float[3 * n - 1];
    for (int i = 0; i < n; i++) {
      t[i] = (float) pts[i][0];
      t[2 * n - 1 + i] = (float) pts[i][1];
    }
    for (int i = 0; i + 1 < n; i++) {
      double span = (double) t[i + 1] - t[i];
      t[n + i] = span > 0 && Double.isFinite(span) ? (float) (1 / span) : 0f;
    }
    gradientOpacityCount = n;
    gradientOpacity = memory.buffer(CL_MEM_READ_ONLY | CL.CL_MEM_COPY_HOST_PTR, 4L * t.length, Pointer.to(t),
        "the gradient opacity");
  }

  /** The gradient opacity's table and its points, null and 0 before {@link #setGradientOpacity}. */
  cl_mem gradientOpacity() {
    return gradientOpacity;
  }

  int gradientOpacityCount() {
    return gradientOpacityCount;
  }

  /** The points last set, null before the first. */
  double[][] points() {
    return points;
  }

  /** Uploads DVR's label table ({@link org.volmr.scene.LabelTable#packed}: r, g, b, opacity factor per label). */
  void setLabels(float[] packed) {
    memory.release(labelTable);
    labelTable = null;
    labelTable = memory.buffer(CL_MEM_READ_ONLY | CL.CL_MEM_COPY_HOST_PTR, 4L * packed.length, Pointer.to(packed),
        "the label table");
    labelCount = packed.length / 4;
  }

  cl_mem labelTable() {
    return labelTable;
  }

  int labelCount() {
    return labelCount;
  }

  cl_mem values() {
    return values;
  }

  cl_mem colors() {
    return colors;
  }

  int count() {
    return count;
  }

  /** The pre-integration table, its entries per axis, its span's low end and entries per value unit. */
  cl_mem preTable() {
    return preTable;
  }

  int preSize() {
    return preSize;
  }

  float preLow() {
    return (float) valueDomain[0];
  }

  float preScale() {
    return (float) ((preSize - 1) / (valueDomain[1] - valueDomain[0]));
  }
}
