package org.volmr.cl;

import org.jocl.CL;
import org.jocl.Pointer;
import org.jocl.Sizeof;
import org.jocl.cl_command_queue;
import org.jocl.cl_kernel;
import org.volmr.render.BrickRays;
import org.volmr.render.KernelSpec;
import org.volmr.scene.Projection;

/**
 * One launch of the ray-casting kernel: its arguments in the order {@code raycast.cl}'s entry
 * kernel declares them for the build's options (the brick, the rays, the cells where it skips,
 * the projection's own), and the work-groups over the rays: 1D groups of {@link #LOCAL_SIZE} rays
 * or packets, or 2D tiles over the brick's footprint.
 */
final class RaycastLaunch {
  /** Work-items per 1D work-group. */
  static final int LOCAL_SIZE = 64;

  private final Projection projection;
  private final boolean fp64;
  private final boolean perRayStep;
  private final boolean preIntegrated;
  private final int tile;
  private final float opacityRatio;
  private final float ertThreshold;
  private final float sampleLength;
  private final float sumScale;
  private final float[] spacing;
  private final boolean shaded;
  private final boolean labelled;
  private final boolean masked;
  private final boolean gradientOpacity;

  /**
   * Launches for {@code o}, positions in double where {@code fp64} (resolved for the device),
   * pre-integrated where {@code preIntegrated}, in {@code tile x tile} work-groups where
   * {@code tile} &gt; 0.
   */
  RaycastLaunch(KernelSpec o, boolean fp64, boolean preIntegrated, int tile) {
    this.projection = o.projection();
    this.fp64 = fp64;
    this.perRayStep = o.perRayStep();
    this.preIntegrated = preIntegrated;
    this.tile = tile;
    this.opacityRatio = (float) o.opacityRatio();
    this.ertThreshold = (float) o.ertThreshold();
    this.sampleLength = (float) o.sampleLength();
    this.sumScale = (float) o.sumScale();
    double[] s = o.spacing();
    this.spacing = new float[] {(float) s[0], (float) s[1], (float) s[2]};
    this.shaded = o.shaded();
    this.labelled = o.labelled();
    this.masked = o.masked();
    this.gradientOpacity = o.gradientOpacity();
  }

  /**
   * Work-items a packet kernel of {@code packet} lanes launches for a {@code width x height}
   * rectangle of rays: one per block of pixels over whole tiles (raycast.cl's packet index), so
   * blocks of the right and bottom tiles may lie partly or wholly outside the rectangle.
   */
  static long packetCount(int width, int height, int packet) {
    int t = RaycastProgram.PACKET_TILE;
    long tiles = (long) ((width + t - 1) / t) * ((height + t - 1) / t);
    return tiles * (t / RaycastProgram.PACKET_W) * (t / (packet / RaycastProgram.PACKET_W));
  }

  /**
   * Sets {@code variant}'s arguments for the {@code n} rays of {@code rays} through {@code brick}
   * and enqueues it on {@code queue}; {@code tf} for DVR (with its gradient opacity), {@code light}
   * for shaded DVR ({@link DeviceLight}), {@code isoValue} for isosurfaces.
   */
  void enqueue(cl_command_queue queue, RaycastProgram.Variant variant, ResidentBrick brick, BrickRays rays, int n,
      RayBuffers buffers, DeviceTransferFunction tf, DeviceLight light, float isoValue) {
    cl_kernel kernel = variant.kernel();
    int[] dims = brick.dims();
    int a = 0;
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(brick.voxels()));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {dims[0]}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {dims[1]}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {dims[2]}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.positions()));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.counts()));
    if (perRayStep) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.steps()));
    } else {
      double[] st = rays.step();
      for (int k = 0; k < 3; k++) {
        if (fp64) {
          CL.clSetKernelArg(kernel, a++, Sizeof.cl_double, Pointer.to(new double[] {st[k]}));
        } else {
          CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {(float) st[k]}));
        }
      }
    }
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {n}));
    if (tile > 0 || variant.packet() > 0) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {rays.width()}));
    }
    if (projection.integrates()) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.edges()));
    }
    if (brick.skipsCells()) {
      int[] g = brick.cellGrid();
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(brick.cellKeys()));
      for (int k = 0; k < 3; k++) {
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {g[k]}));
      }
    }
    if (projection == Projection.DVR) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(tf.values()));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(tf.colors()));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {tf.count()}));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {opacityRatio}));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {ertThreshold}));
      if (labelled) {
        if (brick.labels() == null) {
          throw new IllegalStateException("a kernel with labels renders after loadLabels");
        }
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(brick.labels()));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(tf.labelTable()));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {tf.labelCount()}));
      }
      if (preIntegrated) {
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(tf.preTable()));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {tf.preSize()}));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {tf.preLow()}));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {tf.preScale()}));
      }
      if (gradientOpacity) {
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(tf.gradientOpacity()));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {tf.gradientOpacityCount()}));
      }
      if (shaded) {
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_float4, Pointer.to(light.coefficients()));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_float4, Pointer.to(light.light()));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_float4, Pointer.to(light.halfway()));
      }
      if (shaded || gradientOpacity) {
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_float4, Pointer.to(new float[] {spacing[0], spacing[1], spacing[2], 0f}));
      }
    } else if (projection == Projection.SUM) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {sampleLength}));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {sumScale}));
    } else if (projection == Projection.AVERAGE || projection == Projection.SLICE) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {sumScale}));
    } else if (projection == Projection.ISO) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {isoValue}));
      for (int k = 0; k < 3; k++) {
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {spacing[k]}));
      }
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.previous()));
    }
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.out()));
    if (masked) {
      if (brick.labels() == null) {
        throw new IllegalStateException("a kernel with a label mask renders after loadLabels");
      }
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(brick.labels()));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(tf.labelTable()));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {tf.labelCount()}));
    }
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.taken()));
    if (tile > 0) {
      long gw = ((rays.width() + tile - 1) / tile) * (long) tile;
      long gh = ((rays.height() + tile - 1) / tile) * (long) tile;
      CL.clEnqueueNDRangeKernel(queue, kernel, 2, null, new long[] {gw, gh}, new long[] {tile, tile}, 0, null, null);
    } else {
      long items = variant.packet() > 0 ? packetCount(rays.width(), rays.height(), variant.packet()) : n;
      long global = ((items + LOCAL_SIZE - 1) / LOCAL_SIZE) * (long) LOCAL_SIZE;
      CL.clEnqueueNDRangeKernel(queue, kernel, 1, null, new long[] {global}, new long[] {LOCAL_SIZE}, 0, null, null);
    }
  }
}
