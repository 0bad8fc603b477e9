package org.volmr.cl;

import static org.jocl.CL.CL_MEM_COPY_HOST_PTR;
import static org.jocl.CL.CL_MEM_READ_ONLY;
import static org.jocl.CL.CL_MEM_WRITE_ONLY;

import java.util.Arrays;
import java.util.Locale;
import java.util.SplittableRandom;
import org.jocl.CL;
import org.jocl.CLException;
import org.jocl.Pointer;
import org.jocl.Sizeof;
import org.jocl.cl_command_queue;
import org.jocl.cl_kernel;
import org.jocl.cl_mem;
import org.volmr.volume.DType;

/**
 * Measures this device's limit for a trilinear sample: raycast.cl's own packet sampler
 * ({@code sampleP}) stepping parallel rays straight through one brick and keeping a maximum, with
 * nothing else (the {@code sampleLimit} kernel). The MIP and DVR kernels' samples per second set
 * against it say how close they come, and what the rest of their work (ray set-up, cell tests,
 * end weights, compositing, early stops) costs.
 */
public final class SampleLimit {
  /** One measurement: the voxel type, the samples one launch takes and the median seconds of a launch. */
  public static final class Result {
    public final DType type;
    public final long samples;
    public final double seconds;
    public final int packet;
    /** Per work-item, the largest sample of its packet's rays (what the kernel computed, for checking it). */
    final float[] maxima;

    Result(DType type, long samples, double seconds, int packet, float[] maxima) {
      this.type = type;
      this.samples = samples;
      this.seconds = seconds;
      this.packet = packet;
      this.maxima = maxima;
    }

    public double samplesPerSecond() {
      return samples / seconds;
    }

    @Override
    public String toString() {
      return String.format(Locale.ROOT, "%s: %.1f M trilinear samples/s (packets of %d, %d samples a launch, median %.4f s)",
          type.id(), samplesPerSecond() / 1e6, packet, samples, seconds);
    }
  }

  private SampleLimit() {}

  /**
   * Times the sampler on a random brick of {@code edge}^3 voxels of {@code type} (float32, or an 8-
   * or 16-bit integer type read as stored), {@code across}^2 rays of {@code edge - 2} samples each,
   * the direction tilted off the y axis; returns the median of {@code launches} launches after one
   * warm-up.
   */
  public static Result measure(ClContext cl, DType type, int edge, int across, int launches) {
    return measure(cl, type, randomVoxels(type, edge), edge, across, launches);
  }

  /** The ray direction: mostly along y, tilted so that the rays cross cells (and cache lines) as an orbit's do. */
  static double[] direction() {
    double[] d = {0.31, 0.9, 0.27};
    double n = Math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return new double[] {d[0] / n, d[1] / n, d[2] / n};
  }

  /** Random voxels of {@code type} in native byte order, padded to whole 32-bit words (floats in [0, 1)). */
  static byte[] randomVoxels(DType type, int edge) {
    checkType(type);
    long voxels = (long) edge * edge * edge;
    int bytesPer = type == DType.FLOAT32 ? 4 : type.bytes();
    byte[] data = new byte[(int) ((voxels * bytesPer + 3) & ~3L)];
    new SplittableRandom(7).nextBytes(data);
    if (type == DType.FLOAT32) {
      // random bytes would make NaNs
      java.nio.FloatBuffer f = java.nio.ByteBuffer.wrap(data).order(java.nio.ByteOrder.nativeOrder()).asFloatBuffer();
      SplittableRandom r = new SplittableRandom(7);
      for (int i = 0; i < voxels; i++) {
        f.put(i, (float) r.nextDouble());
      }
    }
    return data;
  }

  private static void checkType(DType type) {
    if (type != DType.FLOAT32 && type.bytes() > 2) {
      throw new IllegalArgumentException("float32 or an 8- or 16-bit integer type, got " + type);
    }
  }

  /** The build options of the sampleLimit kernel for voxels of {@code type}, positions in double where {@code fp64}. */
  static String options(DType type, boolean fp64) {
    StringBuilder opts = new StringBuilder("-cl-std=CL1.2 -D VOLMR_MIP -D VOLMR_TRILINEAR -D VOLMR_LIMIT"
        + RaycastProgram.packetOptions(ClKeys.PACKET_CPU));
    if (fp64) {
      opts.append(" -D VOLMR_FP64");
    }
    if (type != DType.FLOAT32) {
      opts.append(RaycastProgram.storedVoxelOptions(type));
    }
    return opts.toString();
  }

  static Result measure(ClContext cl, DType type, byte[] data, int edge, int across, int launches) {
    if (edge < 8 || across < 4 || launches < 1) {
      throw new IllegalArgumentException("edge >= 8, across >= 4 and launches >= 1, got " + edge + ", " + across + ", " + launches);
    }
    checkType(type);
    int packet = ClKeys.PACKET_CPU;
    String opts = options(type, cl.supportsFp64());
    int rays = across * across;
    int items = (rays + packet - 1) / packet;
    int steps = edge - 2;
    cl_command_queue q = cl.newQueue();
    cl_mem vox = null;
    cl_mem out = null;
    cl_kernel k = null;
    try {
      vox = CL.clCreateBuffer(cl.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, data.length, Pointer.to(data), null);
      ClObjects.created(ClObjects.Kind.MEM);
      out = CL.clCreateBuffer(cl.context(), CL_MEM_WRITE_ONLY, (long) items * Sizeof.cl_float, null, null);
      ClObjects.created(ClObjects.Kind.MEM);
      k = CL.clCreateKernel(cl.program("raycast.cl", opts), "sampleLimit", null);
      ClObjects.created(ClObjects.Kind.KERNEL);
      int a = 0;
      CL.clSetKernelArg(k, a++, Sizeof.cl_mem, Pointer.to(vox));
      for (int v : new int[] {edge, edge, edge, across}) {
        CL.clSetKernelArg(k, a++, Sizeof.cl_int, Pointer.to(new int[] {v}));
      }
      for (double s : direction()) {
        if (cl.supportsFp64()) {
          CL.clSetKernelArg(k, a++, Sizeof.cl_double, Pointer.to(new double[] {s}));
        } else {
          CL.clSetKernelArg(k, a++, Sizeof.cl_float, Pointer.to(new float[] {(float) s}));
        }
      }
      CL.clSetKernelArg(k, a++, Sizeof.cl_int, Pointer.to(new int[] {steps}));
      CL.clSetKernelArg(k, a, Sizeof.cl_mem, Pointer.to(out));
      double[] times = new double[launches];
      for (int i = -1; i < launches; i++) {
        long t0 = System.nanoTime();
        CL.clEnqueueNDRangeKernel(q, k, 1, null, new long[] {items}, null, 0, null, null);
        CL.clFinish(q);
        if (i >= 0) {
          times[i] = (System.nanoTime() - t0) / 1e9;
        }
      }
      float[] maxima = new float[items];
      CL.clEnqueueReadBuffer(q, out, CL.CL_TRUE, 0, (long) items * Sizeof.cl_float, Pointer.to(maxima), 0, null, null);
      Arrays.sort(times);
      return new Result(type, (long) items * packet * steps, times[launches / 2], packet, maxima);
    } catch (CLException e) {
      throw cl.failure(e, "measuring the sample limit for " + type.id() + " voxels");
    } finally {
      if (k != null) {
        CL.clReleaseKernel(k);
        ClObjects.released(ClObjects.Kind.KERNEL);
      }
      for (cl_mem m : new cl_mem[] {vox, out}) {
        if (m != null) {
          CL.clReleaseMemObject(m);
          ClObjects.released(ClObjects.Kind.MEM);
        }
      }
      ClContext.releaseQueue(q);
    }
  }
}
