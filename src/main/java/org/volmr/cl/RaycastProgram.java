package org.volmr.cl;

import java.util.LinkedHashMap;
import java.util.Map;
import org.jocl.CL;
import org.jocl.CLException;
import org.jocl.cl_kernel;
import org.volmr.render.KernelSpec;
import org.volmr.render.LightModel;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.volume.CellRanges;
import org.volmr.volume.DType;

/**
 * The ray-casting program ({@code raycast.cl}) for one {@link KernelSpec}: the {@code -D} build
 * options that select only the scene's features, and the program's kernels by variant (voxels
 * as floats or in a stored type, with or without cell tests, packet or scalar), each built on
 * first use (the context caches programs by options) and released in {@link #close}.
 */
final class RaycastProgram implements AutoCloseable {
  /** Edge of the square screen tiles packet kernels take their blocks by (raycast.cl's VOLMR_PACKET_TILE). */
  static final int PACKET_TILE = 32;
  /** Width of a packet's block of pixels (raycast.cl's VOLMR_PACKET_W); its height is the packet over it. */
  static final int PACKET_W = 8;
  /** The options of the variants that test cells ({@link CellRanges}) to leap empty space. */
  private static final String SKIP_OPTIONS = " -D VOLMR_SKIP -D VOLMR_CELL=" + CellRanges.CELL;
  /** Samples of a packet's skip test when the build names none (packets.cl's SKIP_BLOCK). */
  static final int SKIP_BLOCK = 4;

  /** One kernel of the program and the rays each of its work-items casts (0: one, the scalar kernel). */
  record Variant(cl_kernel kernel, int packet) {}

  private final ClContext cl;
  private final String options;
  private final int packet;
  /** Samples of a packet's skip test: 4 or 8. */
  private final int skipBlock;
  /** Whether packet variants prefetch voxels ahead (VOLMR_PREFETCH). */
  private boolean prefetch;
  /** Whether MIP and MinIP packets that skip take every 8th sample first for a bound (else, the fixed choice, VOLMR_SKIP_ONE_PASS). */
  private boolean boundPass;
  /** Whether the projection keeps an extreme (MIP, MinIP): the packets whose skipping has a bound pass. */
  private final boolean extreme;
  /** Kernels by their whole build options. */
  private final Map<String, cl_kernel> kernels = new LinkedHashMap<>();

  /**
   * The program for {@code o} on {@code cl}: positions in double where {@code fp64} (resolved for
   * the device), 2D work-groups where {@code tile} &gt; 0, variants with cell tests where
   * {@code skip}, packets of {@code packet} rays (0: none; {@link #packetWidth} resolved).
   */
  RaycastProgram(ClContext cl, KernelSpec o, boolean fp64, int tile, boolean skip, int packet) {
    this(cl, o, fp64, tile, skip, packet, SKIP_BLOCK);
  }

  /** As above, packets that test cells doing so per {@code skipBlock} samples (4 or 8: the same bits). */
  RaycastProgram(ClContext cl, KernelSpec o, boolean fp64, int tile, boolean skip, int packet, int skipBlock) {
    if (skipBlock != 4 && skipBlock != 8) {
      throw new IllegalArgumentException("a packet's skip test takes 4 or 8 samples, not " + skipBlock);
    }
    this.cl = cl;
    this.options = options(o, fp64, tile, skip);
    this.packet = packet;
    this.skipBlock = skipBlock;
    this.extreme = o.projection() == Projection.MIP || o.projection() == Projection.MINIP;
  }

  /** The build option of packets that prefetch voxels ahead. */
  static final String PREFETCH_OPTION = " -D VOLMR_PREFETCH";

  /** Whether the packet variants built from now on prefetch the voxels of samples ahead (VOLMR_PREFETCH; the same bits). */
  void prefetch(boolean on) {
    this.prefetch = on;
  }

  /** The build option of MIP and MinIP packets that skip in one pass, by their running extreme alone. */
  static final String ONE_PASS_OPTION = " -D VOLMR_SKIP_ONE_PASS";

  /**
   * Whether the MIP and MinIP packet variants that skip, built from now on, take every 8th sample
   * first for a bound (true) or skip by each lane's extreme so far (false, the fixed choice: VOLMR_SKIP_ONE_PASS; the same bits).
   */
  void boundPass(boolean on) {
    this.boundPass = on;
  }

  /** The build option of packets that test cells per {@code block} samples: none for the kernel's own 4. */
  static String skipBlockOptions(int block) {
    return block == SKIP_BLOCK ? "" : " -D VOLMR_SKIP_BLOCK=" + block;
  }

  /**
   * The build options of every variant before its voxel type and packet width (each option
   * listed in {@link RaycastDefines}), in the order the kernel was always built with.
   */
  static String options(KernelSpec o, boolean fp64, int tile, boolean skip) {
    Projection projection = o.projection();
    Interpolation interpolation = o.interpolation();
    StringBuilder opt = new StringBuilder("-cl-std=CL1.2");
    opt.append(" -D ").append(projection.define());
    opt.append(" -D ").append(interpolation.define());
    if (o.image()) {
      opt.append(" -D VOLMR_IMAGE");
    }
    if (fp64) {
      opt.append(" -D VOLMR_FP64");
    }
    if (o.perRayStep()) {
      opt.append(" -D VOLMR_PER_RAY_STEP");
    }
    if (o.overflowSafe() && (interpolation == Interpolation.TRILINEAR || interpolation == Interpolation.CUBIC) && !o.image()) {
      opt.append(" -D VOLMR_SAFE_LERP");
    }
    if (projection == Projection.ISO) {
      opt.append(LightModel.defines());
    }
    if (projection.integrates()) {
      opt.append(" -D VOLMR_EDGE_WEIGHTS");
    }
    if (o.preIntegrated() && projection == Projection.DVR) {
      opt.append(" -D VOLMR_PREINT");
    }
    if (o.shaded()) {
      opt.append(" -D VOLMR_SHADE");
    }
    if (o.gradientOpacity()) {
      opt.append(" -D VOLMR_GRADIENT_OPACITY");
    }
    if (o.labelled()) {
      opt.append(" -D VOLMR_LABELS");
    }
    if (o.masked()) {
      opt.append(" -D VOLMR_MASK");
    }
    if (tile > 0) {
      opt.append(" -D VOLMR_TILED");
    }
    if (skip) {
      opt.append(SKIP_OPTIONS);
    }
    return opt.toString();
  }

  /**
   * The options every variant shares, with the cell tests where the kernel skips: what the kernel
   * reports it was built with (each variant adds its voxel type and packet width).
   */
  String options() {
    return options;
  }

  /**
   * The packet width a kernel for {@code o} takes: 0 for isosurfaces, labelled or masked renders, cubic samples, the image
   * sampler and 2D work-groups (which have no packet kernel), else {@code packet} resolved
   * ({@link ClKeys#PACKET_AUTO}: {@link ClKeys#PACKET_CPU} on a CPU device, 0 elsewhere: GPUs
   * spread work-items over their SIMD lanes themselves).
   */
  static int packetWidth(int packet, boolean cpuDevice, KernelSpec o, int tile) {
    boolean has = !o.image() && tile == 0 && o.projection() != Projection.ISO && o.interpolation() != Interpolation.CUBIC
        && o.labels() == null;
    if (!has) {
      return 0;
    }
    return packet == ClKeys.PACKET_AUTO ? (cpuDevice ? ClKeys.PACKET_CPU : 0) : packet;
  }

  /** Build options of a packet kernel of {@code packet} lanes: the width, its blocks and tiles ({@link RaycastLaunch#packetCount}). */
  static String packetOptions(int packet) {
    return " -D VOLMR_PACKET=" + packet + " -D VOLMR_PACKET_W=" + PACKET_W + " -D VOLMR_PACKET_TILE=" + PACKET_TILE;
  }

  /** The build options for voxels read in their stored {@code type}: its OpenCL type, its bits and whether it is signed. */
  static String storedVoxelOptions(DType type) {
    return " -D VOLMR_VOXEL_T=" + clType(type) + " -D VOLMR_VOXEL_BITS=" + (8 * type.bytes())
        + (type == DType.INT8 || type == DType.INT16 ? " -D VOLMR_VOXEL_SIGNED" : "");
  }

  private static String clType(DType type) {
    switch (type) {
      case UINT8:
        return "uchar";
      case INT8:
        return "char";
      case UINT16:
        return "ushort";
      case INT16:
        return "short";
      default:
        throw new IllegalArgumentException(type + " is not stored on the device as it is");
    }
  }

  /**
   * The kernel for voxels of {@code stored} type (null: floats), testing cells or not, for a brick
   * of {@code dims} voxels (null: none loaded yet); built on first use.
   */
  Variant variant(DType stored, boolean skipCells, int[] dims) {
    int lanes = lanes(dims);
    String opts = variantOptions(stored, skipCells, dims);
    cl_kernel k = kernels.get(opts);
    if (k == null) {
      try {
        k = CL.clCreateKernel(cl.program("raycast.cl", opts), "raycast", null);
      } catch (CLException e) {
        throw cl.failure(e, "creating kernel raycast" + (stored == null ? "" : " for " + stored + " voxels"));
      }
      ClObjects.created(ClObjects.Kind.KERNEL);
      kernels.put(opts, k);
    }
    return new Variant(k, lanes);
  }

  /** The rays a work-item of the variant for a brick of {@code dims} casts: packets index voxels with int, so bricks of 2^31 voxels or more take the scalar kernel. */
  private int lanes(int[] dims) {
    return packet > 0 && (dims == null || (long) dims[0] * dims[1] * dims[2] < (1L << 31)) ? packet : 0;
  }

  /** The whole build options of {@link #variant}'s kernel for these arguments. */
  String variantOptions(DType stored, boolean skipCells, int[] dims) {
    String opts = skipCells ? options : options.replace(SKIP_OPTIONS, "");
    if (stored != null) {
      opts += storedVoxelOptions(stored);
    }
    int lanes = lanes(dims);
    if (lanes > 0) {
      opts += packetOptions(lanes);
      if (skipCells) {
        opts += skipBlockOptions(skipBlock);
        if (!boundPass && extreme) {
          opts += ONE_PASS_OPTION;
        }
      }
      if (prefetch) {
        opts += PREFETCH_OPTION;
      }
    }
    return opts;
  }

  /** Releases the kernels built (the context owns the programs). */
  @Override
  public void close() {
    for (cl_kernel k : kernels.values()) {
      ClObjects.released(ClObjects.Kind.KERNEL);
      CL.clReleaseKernel(k);
    }
    kernels.clear();
  }
}
