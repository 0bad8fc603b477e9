package org.volmr.cl;

import static org.jocl.CL.CL_MEM_READ_ONLY;
import static org.jocl.CL.CL_TRUE;

import org.jocl.CL;
import org.jocl.CLException;
import org.jocl.Pointer;
import org.jocl.Sizeof;
import org.jocl.cl_command_queue;
import org.jocl.cl_kernel;
import org.jocl.cl_mem;
import org.volmr.render.BrickRays;
import org.volmr.scene.Projection;

/**
 * Orthographic rays set up on the device ({@code raysetup.cl}, in double): from what the rays
 * share (their origin terms per column and row, the boxes, the lattice) it fills the position,
 * count and end buffers the cast then reads, as the host would have. The kernel is built on first
 * use and released in {@link #close}; its buffers are {@link DeviceMemory}'s.
 */
final class DeviceRaySetup implements AutoCloseable {
  /** What the device's ray set-up wrote: positions (as doubles), counts, end values (2 per ray, zeros without them). */
  record DeviceRays(double[] positions, int[] counts, float[] edges) {}

  private final ClContext cl;
  private final cl_command_queue queue;
  private final DeviceMemory memory;
  private final Projection projection;
  private final boolean fp64;
  private cl_kernel kernel;
  private cl_mem params;
  private cl_mem terms;
  private long termCapacity;

  DeviceRaySetup(ClContext cl, cl_command_queue queue, DeviceMemory memory, Projection projection, boolean fp64) {
    this.cl = cl;
    this.queue = queue;
    this.memory = memory;
    this.projection = projection;
    this.fp64 = fp64;
  }

  /** Enqueues the set-up of {@code rays} ({@code n} of them, of brick {@code brick}) into {@code buffers}. */
  void setUp(BrickRays rays, int n, RayBuffers buffers, String brick) {
    if (kernel == null) {
      try {
        StringBuilder opts = new StringBuilder("-cl-std=CL1.2").append(fp64 ? " -D VOLMR_FP64" : "");
        BrickRays.deviceParamLayout().forEach((name, at) -> opts.append(" -D ").append(name).append('=').append(at));
        kernel = CL.clCreateKernel(cl.program("raysetup.cl", opts.toString()), "raysetup", null);
      } catch (CLException e) {
        throw cl.failure(e, "creating kernel raysetup");
      }
      ClObjects.created(ClObjects.Kind.KERNEL);
    }
    if (params == null) {
      params = memory.buffer(CL_MEM_READ_ONLY, 8L * BrickRays.DEVICE_PARAMS, null, "the ray set-up's parameters");
    }
    int w = rays.width();
    int h = rays.height();
    long count = 3L * (w + h);
    if (termCapacity < count) {
      memory.release(terms);
      terms = null;
      termCapacity = 0;
      terms = memory.buffer(CL_MEM_READ_ONLY, 8 * count, null, "the ray origins' terms of " + brick);
      termCapacity = count;
    }
    CL.clEnqueueWriteBuffer(queue, params, CL_TRUE, 0, 8L * BrickRays.DEVICE_PARAMS, Pointer.to(rays.deviceParams()), 0, null,
        null);
    CL.clEnqueueWriteBuffer(queue, terms, CL_TRUE, 0, 24L * w, Pointer.to(rays.columnTerms()), 0, null, null);
    CL.clEnqueueWriteBuffer(queue, terms, CL_TRUE, 24L * w, 24L * h, Pointer.to(rays.rowTerms()), 0, null, null);
    long[] clip = rays.deviceClip();
    // bit 2: short chords take their midpoint sample (BrickRays.shortChords)
    int edges = (!projection.integrates() ? 0 : rays.hasSegmentEdges() ? 2 : 1) | (rays.deviceShortChords() ? 4 : 0);
    int a = 0;
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(params));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(terms));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_long, Pointer.to(new long[] {clip[0]}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_long, Pointer.to(new long[] {clip[1]}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {rays.deviceAhead() ? 1 : 0}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {rays.devicePlanes() ? 1 : 0}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {edges}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {w}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {n}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.positions()));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.counts()));
    // without end weights the kernel writes none: any buffer stands in for the argument
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(buffers.edges() != null ? buffers.edges() : buffers.counts()));
    long global = ((n + RaycastLaunch.LOCAL_SIZE - 1) / RaycastLaunch.LOCAL_SIZE) * (long) RaycastLaunch.LOCAL_SIZE;
    CL.clEnqueueNDRangeKernel(queue, kernel, 1, null, new long[] {global}, new long[] {RaycastLaunch.LOCAL_SIZE}, 0, null, null);
  }

  /** For tests: reads back what {@link #setUp} wrote for {@code rays} ({@code n}) and gives the rays their counts. */
  DeviceRays readBack(BrickRays rays, int n, RayBuffers buffers) {
    double[] pos = new double[3 * n];
    if (fp64) {
      CL.clEnqueueReadBuffer(queue, buffers.positions(), CL_TRUE, 0, 24L * n, Pointer.to(pos), 0, null, null);
    } else {
      float[] f = new float[3 * n];
      CL.clEnqueueReadBuffer(queue, buffers.positions(), CL_TRUE, 0, 12L * n, Pointer.to(f), 0, null, null);
      for (int i = 0; i < 3 * n; i++) {
        pos[i] = f[i];
      }
    }
    int[] count = new int[n];
    CL.clEnqueueReadBuffer(queue, buffers.counts(), CL_TRUE, 0, 4L * n, Pointer.to(count), 0, null, null);
    float[] edge = new float[2 * n];
    if (buffers.edges() != null) {
      CL.clEnqueueReadBuffer(queue, buffers.edges(), CL_TRUE, 0, 8L * n, Pointer.to(edge), 0, null, null);
    }
    rays.deviceCounts(count);
    return new DeviceRays(pos, count, edge);
  }

  /** Releases the kernel, if built (its buffers go with {@link DeviceMemory}). */
  @Override
  public void close() {
    params = terms = null;
    termCapacity = 0;
    if (kernel != null) {
      ClObjects.released(ClObjects.Kind.KERNEL);
      CL.clReleaseKernel(kernel);
      kernel = null;
    }
  }
}
