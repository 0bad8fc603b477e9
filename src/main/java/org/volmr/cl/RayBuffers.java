package org.volmr.cl;

import static org.jocl.CL.CL_MEM_READ_ONLY;
import static org.jocl.CL.CL_MEM_WRITE_ONLY;
import static org.jocl.CL.CL_TRUE;

import org.jocl.CL;
import org.jocl.Pointer;
import org.jocl.Sizeof;
import org.jocl.cl_command_queue;
import org.jocl.cl_mem;
import org.volmr.render.BrickRays;
import org.volmr.scene.Projection;

/**
 * The per-ray buffers of a cast: positions, lattice counts, per-ray steps, end weights and the
 * isosurface's previous samples going in (written by the host or by the device's ray set-up), the
 * projection's channels and the samples taken coming out; grown to the largest set of rays seen.
 */
final class RayBuffers {
  private final cl_command_queue queue;
  private final DeviceMemory memory;
  private final Projection projection;
  private final boolean fp64;
  private final boolean perRayStep;
  private final long realBytes;

  private cl_mem pos;
  private cl_mem count;
  private cl_mem step;
  private cl_mem edge;
  private cl_mem prev;
  private cl_mem out;
  private cl_mem taken;
  private long capacity;
  private float[] posF = new float[0];
  private float[] stepF = new float[0];
  private float[] edgeF = new float[0];
  private int[] countBack = new int[0];

  /** Buffers for {@code projection}'s rays, positions in double where {@code fp64}, per-ray steps where {@code perRayStep}. */
  RayBuffers(cl_command_queue queue, DeviceMemory memory, Projection projection, boolean fp64, boolean perRayStep) {
    this.queue = queue;
    this.memory = memory;
    this.projection = projection;
    this.fp64 = fp64;
    this.perRayStep = perRayStep;
    this.realBytes = fp64 ? Sizeof.cl_double : Sizeof.cl_float;
  }

  /** Makes room for {@code n} rays of {@code brick} (its name in messages). */
  void ensure(int n, String brick) {
    if (capacity >= n) {
      return;
    }
    for (cl_mem m : new cl_mem[] {pos, count, out, taken, step, prev, edge}) {
      memory.release(m);
    }
    pos = count = out = taken = step = prev = edge = null;
    capacity = 0;
    String what = "the " + n + " rays of " + brick;
    // positions, counts and end values: written by the host, or by the device's ray set-up
    if (projection.integrates()) {
      edge = memory.buffer(CL.CL_MEM_READ_WRITE, 8L * n, null, what);
    }
    if (projection == Projection.ISO) {
      prev = memory.buffer(CL_MEM_READ_ONLY, 4L * n, null, what);
    }
    if (perRayStep) {
      step = memory.buffer(CL_MEM_READ_ONLY, 4L * n * realBytes, null, what);
    }
    pos = memory.buffer(CL.CL_MEM_READ_WRITE, 3L * n * realBytes, null, what);
    count = memory.buffer(CL.CL_MEM_READ_WRITE, 4L * n, null, what);
    out = memory.buffer(CL_MEM_WRITE_ONLY, 4L * n * projection.channels(), null, what);
    taken = memory.buffer(CL_MEM_WRITE_ONLY, 4L * n, null, what);
    capacity = n;
  }

  /** Writes the per-ray arrays the host set up for {@code rays} ({@code n} of them). */
  void writeFromHost(BrickRays rays, int n) {
    posF = writeReals(pos, rays.positions(), 3 * n, posF);
    if (perRayStep) {
      stepF = writeReals(step, rays.steps(), 4 * n, stepF);
    }
    if (projection == Projection.ISO) {
      CL.clEnqueueWriteBuffer(queue, prev, CL_TRUE, 0, 4L * n, Pointer.to(rays.hasPrevious()), 0, null, null);
    }
    CL.clEnqueueWriteBuffer(queue, count, CL_TRUE, 0, 4L * n, Pointer.to(rays.counts()), 0, null, null);
    if (projection.integrates()) {
      double[] e = rays.edges();
      edgeF = edgeF.length < 2 * n ? new float[2 * n] : edgeF;
      for (int k = 0; k < 2 * n; k++) {
        edgeF[k] = (float) e[k];
      }
      CL.clEnqueueWriteBuffer(queue, edge, CL_TRUE, 0, 8L * n, Pointer.to(edgeF), 0, null, null);
    }
  }

  /** Writes {@code count} reals as double or float; returns the (maybe grown) float scratch array. */
  private float[] writeReals(cl_mem buf, double[] values, int count, float[] scratch) {
    if (fp64) {
      CL.clEnqueueWriteBuffer(queue, buf, CL_TRUE, 0, count * realBytes, Pointer.to(values), 0, null, null);
      return scratch;
    }
    float[] f = scratch.length < count ? new float[count] : scratch;
    for (int i = 0; i < count; i++) {
      f[i] = (float) values[i];
    }
    CL.clEnqueueWriteBuffer(queue, buf, CL_TRUE, 0, count * realBytes, Pointer.to(f), 0, null, null);
    return f;
  }

  /** Reads the cast's results for {@code n} rays: the projection's channels into {@code out}, the samples taken into {@code taken}. */
  void readResults(int n, float[] out, int[] taken) {
    CL.clEnqueueReadBuffer(queue, this.out, CL_TRUE, 0, 4L * n * projection.channels(), Pointer.to(out), 0, null, null);
    CL.clEnqueueReadBuffer(queue, this.taken, CL_TRUE, 0, 4L * n, Pointer.to(taken), 0, null, null);
  }

  /** Gives {@code rays}, set up on the device, the lattice counts the device computed (the host's count, for the counters). */
  void readDeviceCounts(BrickRays rays, int n) {
    countBack = countBack.length < n ? new int[n] : countBack;
    CL.clEnqueueReadBuffer(queue, count, CL_TRUE, 0, 4L * n, Pointer.to(countBack), 0, null, null);
    rays.deviceCounts(countBack);
  }

  cl_mem positions() {
    return pos;
  }

  cl_mem counts() {
    return count;
  }

  cl_mem steps() {
    return step;
  }

  /** The end weights (or pre-integration's end segments), null where the projection does not integrate. */
  cl_mem edges() {
    return edge;
  }

  cl_mem previous() {
    return prev;
  }

  cl_mem out() {
    return out;
  }

  cl_mem taken() {
    return taken;
  }
}
