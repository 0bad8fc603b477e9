package org.volmr.cl;

import org.volmr.config.ConfigKey;
import org.volmr.render.BrickKernel;
import org.volmr.render.KernelSpec;

/**
 * Makes the render core's brick kernels on the OpenCL device the configuration names
 * ({@link ClKeys}): one JVM-wide context per (platform, device type), whose programs are built
 * once per option set; each kernel owns its queue and buffers.
 */
public final class ClKernels implements BrickKernel.Factory {
  private final ClContext cl;
  private final boolean fp64;
  private final boolean skip;
  private final int tile;
  private final boolean stored;
  private final long maxDeviceMemory;
  private final int packet;
  private final int packetSkipRenders;
  /** {@link ClKeys#DEVICE_RAYS}: true, false, null for auto. */
  private Boolean deviceRays;
  /** What {@link ClKeys#PACKET_AUTO}, {@link ClKeys#TILE_AUTO} and {@link ClKeys#SKIP_BLOCK_AUTO} take; null: the fixed choices. */
  private DeviceTuning tuning;
  /** Samples per packet skip test ({@link ClKeys#PACKET_SKIP_BLOCK}): 4, 8 or {@link ClKeys#SKIP_BLOCK_AUTO}. */
  private int skipBlock = ClKeys.SKIP_BLOCK_AUTO;
  /** {@link ClKeys#PACKET_LEAPS}. */
  private boolean packetLeaps = true;
  /** {@link ClKeys#PACKET_PREFETCH}: true, false, null for auto (the tuning's, else false). */
  private Boolean prefetch;
  /** {@link ClKeys#PACKET_SKIP_BOUND_PASS}: true, false, null for auto (the tuning's, else false). */
  private Boolean boundPass;

  public ClKernels(ClContext cl, boolean fp64, boolean skip) {
    this(cl, fp64, skip, 0);
  }

  /**
   * @param skip empty-space skipping where the projection allows it ({@link ClKeys#EMPTY_SPACE_SKIPPING})
   * @param maxDeviceMemory bytes each kernel may hold on the device, 0 for the device's own ({@link ClKeys#MAX_DEVICE_MEMORY})
   */
  public ClKernels(ClContext cl, boolean fp64, boolean skip, long maxDeviceMemory) {
    this(cl, fp64, skip, maxDeviceMemory, 0, true);
  }

  /**
   * @param tile edge of the 2D work-groups over a brick's footprint, 0 for 1D groups, {@link ClKeys#TILE_AUTO} for the
   *     tuning's ({@link ClKeys#WORK_GROUP_TILE})
   * @param stored 8- and 16-bit bricks stay in their stored type on the device ({@link ClKeys#STORED_VOXELS})
   */
  public ClKernels(ClContext cl, boolean fp64, boolean skip, long maxDeviceMemory, int tile, boolean stored) {
    this(cl, fp64, skip, maxDeviceMemory, tile, stored, ClKeys.PACKET_AUTO);
  }

  /** @param packet rays per work-item in vector code: 0, 8, 16 or {@link ClKeys#PACKET_AUTO} ({@link ClKeys#PACKET}) */
  public ClKernels(ClContext cl, boolean fp64, boolean skip, long maxDeviceMemory, int tile, boolean stored, int packet) {
    this(cl, fp64, skip, maxDeviceMemory, tile, stored, packet, ClBrickKernel.PACKET_SKIP_RENDERS);
  }

  /** @param packetSkipRenders renders per upload from which MIP and MinIP packets skip ({@link ClKeys#PACKET_SKIP_RENDERS}) */
  public ClKernels(ClContext cl, boolean fp64, boolean skip, long maxDeviceMemory, int tile, boolean stored, int packet,
      int packetSkipRenders) {
    this.packetSkipRenders = packetSkipRenders;
    this.packet = packet;
    this.cl = cl;
    this.fp64 = fp64;
    this.skip = skip;
    this.maxDeviceMemory = maxDeviceMemory;
    this.tile = tile;
    this.stored = stored;
  }

  /**
   * Whether the kernels set up orthographic rays on the device where it can ({@link ClKeys#DEVICE_RAYS}):
   * true, false, or null for auto (GPUs and accelerators, not CPU devices); returns this.
   */
  public ClKernels deviceRays(Boolean on) {
    this.deviceRays = on;
    return this;
  }

  /**
   * The tuning that {@link ClKeys#PACKET_AUTO}, {@link ClKeys#TILE_AUTO} and {@link ClKeys#SKIP_BLOCK_AUTO}
   * take (null: the fixed choices, packets of {@link ClKeys#PACKET_CPU} on CPU devices, 1D work-groups,
   * skip tests per 4 samples); returns this.
   */
  public ClKernels tuning(DeviceTuning t) {
    this.tuning = t;
    return this;
  }

  /** Samples per cell test of packets that skip: 4, 8 or {@link ClKeys#SKIP_BLOCK_AUTO} (the tuning's, else 4); returns this. */
  public ClKernels skipBlock(int samples) {
    this.skipBlock = samples;
    return this;
  }

  /** Whether packet kernels prefetch voxels ahead on CPU devices: true, false or null for auto ({@link ClKeys#PACKET_PREFETCH}); returns this. */
  public ClKernels prefetch(Boolean on) {
    this.prefetch = on;
    return this;
  }

  /**
   * Whether MIP and MinIP packets that skip take a bound pass first: true, false or null for auto
   * ({@link ClKeys#PACKET_SKIP_BOUND_PASS}); returns this.
   */
  public ClKernels boundPass(Boolean on) {
    this.boundPass = on;
    return this;
  }

  /** Whether packets leap runs of cells by their distances ({@link ClKeys#PACKET_LEAPS}); returns this. */
  public ClKernels packetLeaps(boolean on) {
    this.packetLeaps = on;
    return this;
  }

  /** Kernels on the shared context for the configured platform and device type, calibrating the device where it must ({@link DeviceTuning}). */
  public static ClKernels fromConfig(ConfigKey.Lookup conf) {
    return fromConfig(conf, true);
  }

  /**
   * As {@link #fromConfig(ConfigKey.Lookup)}; where not {@code mayCalibrate} (a map task), the tuning
   * is the job client's, the cached one, or the fixed one, never a calibration of its own.
   */
  public static ClKernels fromConfig(ConfigKey.Lookup conf, boolean mayCalibrate) {
    ClContext cl = ClContext.shared(ClKeys.PLATFORM.get(conf), ClKeys.deviceType(conf));
    cl.binaryCache(KernelBinaryCache.of(conf));
    int packet = ClKeys.packet(conf);
    int tile = ClKeys.workGroupTile(conf);
    int block = ClKeys.packetSkipBlock(conf);
    Boolean prefetch = ClKeys.packetPrefetch(conf);
    Boolean boundPass = ClKeys.packetSkipBoundPass(conf);
    DeviceTuning t = packet == ClKeys.PACKET_AUTO || tile == ClKeys.TILE_AUTO || block == ClKeys.SKIP_BLOCK_AUTO
        || prefetch == null || boundPass == null ? DeviceTuning.forDevice(conf, cl, mayCalibrate) : null;
    return new ClKernels(cl,
        ClKeys.FP64_POSITIONS.getBoolean(conf), ClKeys.EMPTY_SPACE_SKIPPING.getBoolean(conf), ClKeys.maxDeviceMemory(conf),
        tile, ClKeys.STORED_VOXELS.getBoolean(conf), packet,
        ClKeys.PACKET_SKIP_RENDERS.getInt(conf, 1, Integer.MAX_VALUE)).deviceRays(ClKeys.deviceRays(conf)).tuning(t)
        .skipBlock(block).packetLeaps(ClKeys.PACKET_LEAPS.getBoolean(conf)).prefetch(prefetch).boundPass(boundPass);
  }

  /** The device kernels run on. */
  public ClContext context() {
    return cl;
  }

  @Override
  public BrickKernel create(KernelSpec spec) {
    int[] c = choices(spec);
    return new ClBrickKernel(cl, spec, fp64, skip, maxDeviceMemory, c[1], stored, c[0], packetSkipRenders, c[2])
        .deviceRays(deviceRays).packetLeaps(packetLeaps).prefetch(c[3] == 1).boundPass(c[4] == 1);
  }

  /**
   * The packet width (or {@link ClKeys#PACKET_AUTO}), work-group tile, samples per packet skip
   * test, prefetch (1 on, 0 off; CPU devices only) and bound pass of packets that skip (1 on, 0 off) a kernel for
   * {@code spec} is given: the keys', else the tuning's.
   */
  int[] choices(KernelSpec spec) {
    int p = packet;
    if (p == ClKeys.PACKET_AUTO && tuning != null) {
      p = tuning.autoPacket(spec);
    }
    int t = tile;
    if (t == ClKeys.TILE_AUTO) {
      // the tuned tile only where the kernel casts one ray per work-item anyway: a tile would take a packet kernel's packets away
      boolean packets = RaycastProgram.packetWidth(p, cl.isCpu(), spec, 0) > 0;
      t = tuning == null || packets ? 0 : tuning.tile;
    }
    int b = skipBlock != ClKeys.SKIP_BLOCK_AUTO ? skipBlock : tuning != null ? tuning.skipBlock : RaycastProgram.SKIP_BLOCK;
    boolean f = cl.isCpu() && (prefetch != null ? prefetch : tuning != null && tuning.prefetch);
    boolean bp = boundPass != null ? boundPass : tuning != null && tuning.boundPass;
    return new int[] {p, t, b, f ? 1 : 0, bp ? 1 : 0};
  }
}
