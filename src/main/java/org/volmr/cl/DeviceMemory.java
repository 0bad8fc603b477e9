package org.volmr.cl;

import java.util.ArrayList;
import java.util.IdentityHashMap;
import java.util.List;
import java.util.Map;
import java.util.function.Supplier;
import org.jocl.CL;
import org.jocl.CLException;
import org.jocl.Pointer;
import org.jocl.cl_mem;

/**
 * The device memory one kernel holds: every buffer and image it makes is checked against the
 * device's largest buffer and the kernel's limit before OpenCL is called (a refusal is one line
 * naming what it was for and the remedy), counted, and released here, the rest in {@link #close}.
 */
final class DeviceMemory implements AutoCloseable {
  private final ClContext cl;
  private final long limit;
  private final boolean capped;
  private final Map<cl_mem, Long> held = new IdentityHashMap<>();
  private long heldBytes;

  /** At most {@code maxDeviceMemory} bytes on {@code cl}'s device (0: the device's global memory). */
  DeviceMemory(ClContext cl, long maxDeviceMemory) {
    if (maxDeviceMemory < 0) {
      throw new IllegalArgumentException(ClKeys.MAX_DEVICE_MEMORY.key() + " must be 0 or more bytes, got " + maxDeviceMemory);
    }
    this.cl = cl;
    this.capped = maxDeviceMemory > 0;
    this.limit = capped ? maxDeviceMemory : cl.globalMemBytes() > 0 ? cl.globalMemBytes() : Long.MAX_VALUE;
  }

  /** A device buffer of {@code bytes} for {@code what}, within the limit. */
  cl_mem buffer(long flags, long bytes, Pointer host, String what) {
    return allocate(bytes, what, () -> CL.clCreateBuffer(cl.context(), flags, bytes, host, null));
  }

  /**
   * Makes a memory object of {@code bytes} for {@code what} with {@code create}, after checking it
   * against the device's largest buffer and the limit; counts it and its bytes.
   */
  cl_mem allocate(long bytes, String what, Supplier<cl_mem> create) {
    long maxAlloc = cl.maxAllocBytes();
    if (maxAlloc > 0 && bytes > maxAlloc) {
      throw outOfMemory(bytes, what, "the device's largest buffer, CL_DEVICE_MAX_MEM_ALLOC_SIZE, is " + ClContext.bytes(maxAlloc));
    }
    if (bytes > limit - heldBytes) {
      throw outOfMemory(bytes, what, ClContext.bytes(heldBytes) + " held, limit " + ClContext.bytes(limit) + " ("
          + (capped ? ClKeys.MAX_DEVICE_MEMORY.key() : "CL_DEVICE_GLOBAL_MEM_SIZE") + ")");
    }
    cl_mem m;
    try {
      m = create.get();
    } catch (CLException e) {
      throw cl.failure(e, "allocating " + ClContext.bytes(bytes) + " for " + what);
    }
    held.put(m, bytes);
    heldBytes += bytes;
    ClObjects.created(ClObjects.Kind.MEM);
    return m;
  }

  private ClException outOfMemory(long bytes, String what, String limit) {
    return new ClException(cl.label() + " ran out of memory allocating " + ClContext.bytes(bytes) + " for " + what + " (" + limit
        + "): " + cl.memoryRemedy());
  }

  /** Releases {@code m} (null: nothing), made by this. */
  void release(cl_mem m) {
    if (m != null) {
      Long bytes = held.remove(m);
      heldBytes -= bytes == null ? 0 : bytes;
      ClObjects.released(ClObjects.Kind.MEM);
      CL.clReleaseMemObject(m);
    }
  }

  /** Releases every memory object still held; the first failure is thrown after all were tried. */
  @Override
  public void close() {
    List<RuntimeException> errors = new ArrayList<>();
    for (cl_mem m : new ArrayList<>(held.keySet())) {
      try {
        release(m);
      } catch (RuntimeException e) {
        errors.add(e);
      }
    }
    if (!errors.isEmpty()) {
      throw errors.get(0);
    }
  }
}
