package org.volmr.cl;

import java.util.List;
import java.util.Locale;
import org.volmr.config.ConfigKey;
import org.volmr.config.KeyHolder;

/** Keys choosing the OpenCL device and how its kernels compute sample positions. */
public final class ClKeys implements KeyHolder {
  /** Public because the lookup that finds every layer's keys ({@link KeyHolder}) requires it; nothing makes one. */
  public ClKeys() {}

  public static final ConfigKey PLATFORM = ConfigKey.of("volmr.cl.platform", "",
      "Case-insensitive substring of the OpenCL platform name to use; empty takes any platform.");
  public static final ConfigKey DEVICE_TYPE = ConfigKey.of("volmr.cl.device-type", "auto",
      "OpenCL device type: auto (first GPU, else first device), gpu, cpu, accelerator or all.");
  public static final ConfigKey FP64_POSITIONS = ConfigKey.of("volmr.cl.fp64-positions.enabled", "true",
      "Compute sample positions in double on devices with cl_khr_fp64 (exact lattice); float otherwise.");
  public static final ConfigKey DEVICE_RAYS = ConfigKey.of("volmr.cl.device-rays", "auto",
      "Where orthographic rays (all projections but the isosurface) are set up: true on the device (raysetup.cl, in "
          + "double, devices with cl_khr_fp64; the same positions, counts and end weights as the host's bit for bit, and "
          + "the host computes and copies no per-ray array), false on the host, auto on the device for GPUs and "
          + "accelerators and on the host for CPU devices (which share their cores with the host, whose set-up runs while "
          + "the device casts: no faster there, docs/measurements.md).");

  /** {@link #DEVICE_RAYS}: true, false, or null for auto. */
  public static Boolean deviceRays(ConfigKey.Lookup conf) {
    return DEVICE_RAYS.getAutoBoolean(conf);
  }

  public static final ConfigKey WORK_GROUP_TILE = ConfigKey.of("volmr.cl.work-group.tile", "auto",
      "Edge of the square 2D work-groups over a brick's screen footprint (1..32), or 0 for 1D work-groups of 64 rays "
          + "(a kernel given a tile casts one ray per work-item: no packets); auto takes the device's calibrated tile "
          + "(volmr.cl.tuning.enabled: 0, 8 or 16, the same images) for the kernels that cast one ray per work-item "
          + "anyway, and 1D work-groups for packet kernels.");

  /** {@link #WORK_GROUP_TILE} "auto": the device's tuning decides ({@link DeviceTuning}). */
  public static final int TILE_AUTO = -1;

  /**
   * The configured work-group tile: {@link #TILE_AUTO}, 0 (1D work-groups) or an edge in 1..32.
   *
   * @throws IllegalArgumentException naming the key and the values it takes
   */
  public static int workGroupTile(ConfigKey.Lookup conf) {
    if ("auto".equalsIgnoreCase(WORK_GROUP_TILE.get(conf).trim())) {
      return TILE_AUTO;
    }
    return WORK_GROUP_TILE.getInt(conf, 0, 32);
  }
  public static final ConfigKey STORED_VOXELS = ConfigKey.of("volmr.cl.stored-voxels.enabled", "true",
      "Keep 8- and 16-bit integer bricks without a value mapping in their stored type on the device (a quarter or half "
          + "of a float brick's bytes, no conversion on the host; the same images bit for bit; packet kernels gather them as "
          + "the 32-bit words that hold them); buffer sampling only.");
  public static final ConfigKey EMPTY_SPACE_SKIPPING = ConfigKey.of("volmr.cl.empty-space-skipping.enabled", "true",
      "MIP, MinIP and DVR rays (nearest or trilinear) leap cells of 8^3 voxels that cannot raise the maximum, lower the "
          + "minimum or add opacity; the image is the same bit for bit, only faster where such cells are common. Packet "
          + "kernels (volmr.cl.packet) leap block by block for a packet's rays (MIP, MinIP and DVR); pre-integrated DVR "
          + "evaluates every sample.");
  public static final ConfigKey PACKET_SKIP_RENDERS = ConfigKey.of("volmr.cl.packet-skip.min-renders", "8",
      "Packet kernels (MIP, MinIP, DVR) skip cells (volmr.cl.empty-space-skipping.enabled) with the cell ranges the "
          + "importer stored beside the bricks; for volumes imported without them, they compute the ranges at upload, and "
          + "skip, only when an uploaded brick serves at least this many renders: the job's mappers render every frame of "
          + "a brick per upload, the local path one (1 or more).");
  public static final ConfigKey PACKET_SKIP_BLOCK = ConfigKey.of("volmr.cl.packet-skip.block", "auto",
      "Samples per cell test of packet kernels that skip (volmr.cl.empty-space-skipping.enabled): 4 or 8, the same images "
          + "(the test is exact either way); auto takes the device's calibrated block (volmr.cl.tuning.enabled), else 4.");

  /** {@link #PACKET_SKIP_BLOCK} "auto": the device's tuning decides. */
  public static final int SKIP_BLOCK_AUTO = -1;

  /**
   * The configured samples per packet skip test: {@link #SKIP_BLOCK_AUTO}, 4 or 8.
   *
   * @throws IllegalArgumentException naming the key and the values it takes
   */
  public static int packetSkipBlock(ConfigKey.Lookup conf) {
    String v = PACKET_SKIP_BLOCK.get(conf).trim().toLowerCase(Locale.ROOT);
    switch (v) {
      case "auto":
        return SKIP_BLOCK_AUTO;
      case "4":
      case "8":
        return Integer.parseInt(v);
      default:
        throw new IllegalArgumentException(PACKET_SKIP_BLOCK.key() + " must be auto, 4 or 8, got '" + PACKET_SKIP_BLOCK.get(conf) + "'");
    }
  }

  public static final ConfigKey PACKET_SKIP_BOUND_PASS = ConfigKey.of("volmr.cl.packet-skip.bound-pass", "auto",
      "MIP and MinIP packet kernels that skip cells (volmr.cl.empty-space-skipping.enabled) take every 8th sample first, "
          + "for a bound their result reaches, then leap the blocks whose cells cannot beat it (true), or take one pass "
          + "that leaps by each ray's extreme so far (false); the same images bit for bit (both take the extreme of all "
          + "samples). auto takes the device's calibrated choice (volmr.cl.tuning.enabled), else false.");

  /**
   * The configured bound pass of MIP and MinIP packets that skip: true, false, or null for auto (the device's tuning).
   *
   * @throws IllegalArgumentException naming the key and the values it takes
   */
  public static Boolean packetSkipBoundPass(ConfigKey.Lookup conf) {
    return PACKET_SKIP_BOUND_PASS.getAutoBoolean(conf);
  }

  public static final ConfigKey PACKET_PREFETCH = ConfigKey.of("volmr.cl.packet.prefetch", "auto",
      "Packet kernels on CPU devices ask the cache, at each sample, for the voxels 8 samples further along their first "
          + "and last rays, so that the gathers find them nearer (bricks larger than the core's L2 cache wait on L3 "
          + "otherwise); the same images bit for bit (a prefetch changes no value). auto takes the device's calibrated "
          + "choice (volmr.cl.tuning.enabled), else false; true or false sets it; other devices never prefetch.");

  /**
   * The configured packet prefetch: true, false, or null for auto (the device's tuning).
   *
   * @throws IllegalArgumentException naming the key and the values it takes
   */
  public static Boolean packetPrefetch(ConfigKey.Lookup conf) {
    return PACKET_PREFETCH.getAutoBoolean(conf);
  }

  public static final ConfigKey PACKET_LEAPS = ConfigKey.of("volmr.cl.packet-skip.leaps.enabled", "true",
      "Where packet kernels skip cells (MIP, MinIP, DVR), they first leap, in one step, the run of samples their rays "
          + "spend in cells far from any cell they may not leap (by each cell's distance to the nearest such cell), "
          + "before testing block by block; the same image bit for bit, fewer samples and tests in sparse volumes.");
  public static final ConfigKey MAX_DEVICE_MEMORY = ConfigKey.of("volmr.cl.max-device-memory", "0",
      "Bytes of device memory one brick kernel (a map task's brick, rays and tables) may hold; an allocation beyond it, or a "
          + "buffer beyond the device's CL_DEVICE_MAX_MEM_ALLOC_SIZE, fails with one line naming the device and the remedy "
          + "before OpenCL is called; 0 takes the device's CL_DEVICE_GLOBAL_MEM_SIZE.");

  public static final ConfigKey BINARY_CACHE = ConfigKey.of("volmr.cl.binary-cache.enabled", "true",
      "Keep each compiled kernel program on disk (volmr.cl.binary-cache.dir) and load it in later processes instead "
          + "of compiling it again, keyed on the kernel source, the build options, the device and its driver and compiler "
          + "versions (a change of any builds anew); a damaged entry is rebuilt and replaced. The same code, so the same "
          + "images; false compiles every program from source.");
  public static final ConfigKey BINARY_CACHE_DIR = ConfigKey.of("volmr.cl.binary-cache.dir", "",
      "Directory of the compiled kernel programs (volmr.cl.binary-cache.enabled); empty: $XDG_CACHE_HOME/volmr/kernels, "
          + "else ~/.cache/volmr/kernels. Created when missing; one that cannot be written only costs the compile.");

  public static final ConfigKey PACKET = ConfigKey.of("volmr.cl.packet", "auto",
      "Rays per work-item cast together in vector code (MIP, MinIP, average, sum, slice and DVR with nearest or trilinear "
          + "buffer sampling): 8 or 16, 0 for one ray per work-item, auto for 16 on CPU devices (whose OpenCL runs a "
          + "work-item's ray loop scalar) and 0 on GPUs; the same images either way (DVR within 2e-6: vector and "
          + "scalar exp and log1p may round differently, and DVR packets add each block of 8 samples plainly, or multiply "
          + "unit-thick samples' 1 - a in double, and the blocks with compensation; trilinear DVR, sum and average step positions in float between double "
          + "ones every 8 samples, within 1e-6 of the range). Where packets are taken, auto uses the device's calibrated "
          + "width (volmr.cl.tuning.enabled: 8 or 16, the same images; 16 for DVR with double positions, whose bits depend on "
          + "the width).");

  public static final ConfigKey TUNING = ConfigKey.of("volmr.cl.tuning.enabled", "true",
      "Choose what volmr.cl.packet, volmr.cl.work-group.tile, volmr.cl.packet-skip.block, volmr.cl.packet-skip.bound-pass "
          + "and volmr.cl.packet.prefetch leave at auto by a short "
          + "calibration the first time a device is used (a few renders of a small synthetic brick with each alternative, "
          + "of a 128^3 one for the prefetch; a second or two on a 2-core CPU, more where its nine kernels are not compiled yet), kept per device, driver "
          + "and kernel source in volmr.cl.tuning.dir; it chooses only among alternatives that render the same image "
          + "bytes. false takes the fixed choices (packets of 16 on CPU devices, 1D work-groups, skip tests per 4 "
          + "samples in one pass, no prefetch). A JVM system property of this name sets the default.");
  public static final ConfigKey TUNING_DIR = ConfigKey.of("volmr.cl.tuning.dir", "",
      "Directory of the devices' calibrated choices (volmr.cl.tuning.enabled), one small file per device; empty: "
          + "$XDG_CACHE_HOME/volmr/tuning, else ~/.cache/volmr/tuning. A damaged file is calibrated anew; one that cannot "
          + "be written only costs the next process its calibration. A JVM system property of this name sets the default.");
  public static final ConfigKey TUNING_CHOSEN = ConfigKey.internal("volmr.cl.tuning.chosen",
      "The tuning the job's client chose for its device (DeviceTuning's encoded form), which its map tasks on that device "
          + "take instead of calibrating.");

  /** {@link #PACKET} "auto", resolved per device by the kernel. */
  public static final int PACKET_AUTO = -1;
  /** The packet width "auto" takes on CPU devices (measured: docs/measurements.md). */
  public static final int PACKET_CPU = 16;

  /**
   * The configured packet width: {@link #PACKET_AUTO}, 0, 8 or 16.
   *
   * @throws IllegalArgumentException naming the key and the values it takes
   */
  public static int packet(ConfigKey.Lookup conf) {
    String v = PACKET.get(conf).trim().toLowerCase(Locale.ROOT);
    switch (v) {
      case "auto":
        return PACKET_AUTO;
      case "0":
      case "8":
      case "16":
        return Integer.parseInt(v);
      default:
        throw new IllegalArgumentException(PACKET.key() + " must be auto, 0, 8 or 16, got '" + PACKET.get(conf) + "'");
    }
  }

  /** The device types {@link #DEVICE_TYPE} takes. */
  public static final List<String> DEVICE_TYPES = List.of("auto", "gpu", "cpu", "accelerator", "all");

  /**
   * The configured device type, checked; a job's driver calls this so that a bad value is a bad
   * parameter before any task starts (exit 2), not a failed task.
   *
   * @throws IllegalArgumentException naming the key and the types it takes
   */
  public static String deviceType(ConfigKey.Lookup conf) {
    String t = DEVICE_TYPE.get(conf).trim().toLowerCase(Locale.ROOT);
    if (!DEVICE_TYPES.contains(t)) {
      throw new IllegalArgumentException(DEVICE_TYPE.key() + ": unknown OpenCL device type '" + DEVICE_TYPE.get(conf)
          + "': expected " + String.join(", ", DEVICE_TYPES));
    }
    return t;
  }

  /**
   * The configured device memory cap in bytes (0: the device's own), checked.
   *
   * @throws IllegalArgumentException for a value that is not a whole number of bytes, or negative
   */
  public static long maxDeviceMemory(ConfigKey.Lookup conf) {
    String v = MAX_DEVICE_MEMORY.get(conf).trim();
    long n;
    try {
      n = Long.parseLong(v);
    } catch (NumberFormatException e) {
      throw new IllegalArgumentException(MAX_DEVICE_MEMORY.key() + " must be a number of bytes, got '" + v + "'");
    }
    if (n < 0) {
      throw new IllegalArgumentException(MAX_DEVICE_MEMORY.key() + " must be 0 (the device's own) or more bytes, got " + n);
    }
    return n;
  }
}
