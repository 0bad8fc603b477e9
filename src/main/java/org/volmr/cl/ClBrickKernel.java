package org.volmr.cl;

import static org.jocl.CL.CL_MEM_READ_ONLY;
import static org.jocl.CL.CL_MEM_WRITE_ONLY;
import static org.jocl.CL.CL_TRUE;

import java.util.ArrayList;
import java.util.Arrays;
import java.util.IdentityHashMap;
import java.util.List;
import java.util.Map;
import org.jocl.CL;
import org.jocl.CLException;
import org.jocl.Pointer;
import org.jocl.Sizeof;
import org.jocl.cl_command_queue;
import org.jocl.cl_image_desc;
import org.jocl.cl_image_format;
import org.jocl.cl_kernel;
import org.jocl.cl_mem;
import org.volmr.render.BrickKernel;
import org.volmr.render.BrickRays;
import org.volmr.volume.CellRanges;
import org.volmr.volume.DType;
import org.volmr.render.KernelSpec;
import org.volmr.render.LightModel;
import org.volmr.render.PreIntegration;
import org.volmr.scene.TransferFunction;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;

/**
 * The OpenCL implementation of the render core's {@link BrickKernel}: runs the segmented
 * ray-casting kernel ({@code raycast.cl}) over bricks. The kernel is built with only the scene's
 * features as {@code -D} options (the isosurface light model from {@link LightModel}). Owns its queue, kernel and buffers and
 * releases them in {@link #close()}, including when the constructor fails part-way.
 */
public final class ClBrickKernel implements BrickKernel {
  private static final int LOCAL_SIZE = 64;

  private final ClContext cl;
  private final Projection projection;
  private final boolean fp64;
  private final String options;
  private cl_command_queue queue;
  /** The kernel of the loaded brick, one of {@link #kernels}. */
  private cl_kernel kernel;
  /** Rays per work-item where packets apply (0: none), and for the kernel now chosen. */
  private final int packet;
  private int kernelPacket;
  /** Kernels by build options: float or stored voxels, with or without skipping. */
  private final java.util.Map<String, cl_kernel> kernels = new java.util.LinkedHashMap<>();
  /** The stored type of the loaded brick, null for floats. */
  private DType loadedType;
  /** Whether the loaded brick's cells make skipping pay ({@link #SKIP_WORTH}). */
  private boolean skipNow;
  /**
   * Renders per upload from which packets compute a brick's cell ranges to skip where the importer
   * stored none: computing them cost about 0.1 s a frame for the 17 M voxels of a 256^3 volume's
   * bricks on this 2-core machine, and skipping saved 0.02-0.04 s a frame (docs/measurements.md).
   */
  static final int PACKET_SKIP_RENDERS = Integer.parseInt(ClKeys.PACKET_SKIP_RENDERS.defaultValue());
  private static final String SKIP_OPTIONS = " -D VOLMR_SKIP -D VOLMR_CELL=" + CellRanges.CELL;
  /**
   * Smallest share of a brick's cells that must be leapable for the kernel to test cells at all:
   * testing costs every ray a few operations per cell, which on noise, where no cell can be
   * leapt, made MIP 15% slower (measured 2026-12-16, docs/measurements.md).
   */
  static final double SKIP_WORTH = 0.25;
  private final boolean stored;
  private final int tile;
  private cl_mem tfValue;
  private cl_mem tfColor;
  private int tfCount;
  /** Pre-integrated DVR: its table on the device (made at each transfer function) and the table's value span. */
  private final boolean preIntegrated;
  private final double[] valueDomain;
  private cl_mem preTable;
  private int preSize;
  private final float opacityRatio;
  private final float ertThreshold;
  private final float sampleLength;
  private final boolean perRayStep;
  private float isoValue;
  private final float[] spacing;
  private cl_mem prevBuf;
  private cl_mem edgeBuf;
  private cl_mem cellBuf;
  private long cellCapacity;
  private final boolean skip;
  /** Whether cell ranges are computed at upload where none come with the brick. */
  private final boolean computeCells;
  private final CellRanges cells = new CellRanges();
  /** Whether {@link #cells} are the loaded brick's. */
  private boolean cellsLoaded;
  private float[] cellKeys = new float[0];
  private double[][] tfPoints;
  private cl_mem stepBuf;
  private float[] stepF = new float[0];

  private cl_mem vox;
  private long voxCapacity;
  private final int[] voxDims = new int[3];
  private cl_mem posBuf;
  private cl_mem countBuf;
  private cl_mem outBuf;
  private cl_mem takenBuf;
  private long rayCapacity;
  private float[] posF = new float[0];
  private float[] edgeF = new float[0];

  private final float sumScale;

  /**
   * Whether this kernel sets up orthographic rays on the device ({@code raysetup.cl}, in double:
   * devices with {@code cl_khr_fp64}), so that the host computes and copies no per-ray array
   * ({@link BrickRays#setUpOnDevice}); {@link ClKeys#DEVICE_RAYS}.
   */
  private boolean deviceRays;
  private cl_kernel setupKernel;
  private cl_mem paramBuf;
  private cl_mem termBuf;
  private long termCapacity;
  private int[] countBack = new int[0];

  private final boolean image;

  /** Bytes this kernel may hold on the device, and the bytes it holds, per buffer. */
  private final long memoryLimit;
  private final boolean memoryCapped;
  private final Map<cl_mem, Long> held = new IdentityHashMap<>();
  private long heldBytes;
  /** What the loaded brick is called in messages. */
  private String brickName = "a brick";

  /**
   * Builds (or takes from the context's cache) the kernel for {@code o} on {@code cl}.
   *
   * @param fp64 compute sample positions in double if the device supports it
   */
  public ClBrickKernel(ClContext cl, KernelSpec o, boolean fp64) {
    this(cl, o, fp64, true, 0, 0, true, ClKeys.PACKET_AUTO);
  }

  /**
   * As {@link #ClBrickKernel(ClContext, KernelSpec, boolean)}, with the settings of
   * {@link ClKernels}: {@code skip} enables empty-space skipping ({@link CellRanges}) where the
   * projection and interpolation allow it (MIP, MinIP and DVR with nearest or trilinear samples);
   * at most {@code maxDeviceMemory} bytes are held on the device (0: the device's global memory;
   * an allocation beyond that, or beyond the device's largest buffer, throws {@link ClException}
   * before OpenCL is called); {@code tile} &gt; 0 launches 2D work-groups of {@code tile x tile}
   * rays over the brick's footprint (0: 1D groups of 64); {@code stored} lets bricks of 8- and
   * 16-bit integers without a value mapping stay in their stored type on the device
   * ({@link #acceptsStored}); {@code packet} rays per work-item in W-wide vector code (8 or 16; 0:
   * one ray per work-item; {@link ClKeys#PACKET_AUTO}: {@link ClKeys#PACKET_CPU} on CPU devices,
   * else 0) where the projection and sampler have a packet kernel ({@link #packetWidth}).
   */
  public ClBrickKernel(ClContext cl, KernelSpec o, boolean fp64, boolean skip, long maxDeviceMemory, int tile, boolean stored,
      int packet) {
    this(cl, o, fp64, skip, maxDeviceMemory, tile, stored, packet, PACKET_SKIP_RENDERS);
  }

  /**
   * As above; packets compute cell ranges to skip, where a brick comes without stored ones, when
   * {@code o.rendersPerUpload() >= packetSkipRenders}.
   */
  public ClBrickKernel(ClContext cl, KernelSpec o, boolean fp64, boolean skip, long maxDeviceMemory, int tile, boolean stored,
      int packet, int packetSkipRenders) {
    if (maxDeviceMemory < 0) {
      throw new IllegalArgumentException(ClKeys.MAX_DEVICE_MEMORY.key() + " must be 0 or more bytes, got " + maxDeviceMemory);
    }
    this.cl = cl;
    this.tile = tile;
    this.stored = stored && !o.image() && cl.littleEndian();
    this.memoryCapped = maxDeviceMemory > 0;
    this.memoryLimit = memoryCapped ? maxDeviceMemory : cl.globalMemBytes() > 0 ? cl.globalMemBytes() : Long.MAX_VALUE;
    this.projection = o.projection();
    this.fp64 = fp64 && cl.supportsFp64();
    this.preIntegrated = o.preIntegrated() && projection == Projection.DVR;
    this.valueDomain = preIntegrated
        ? new double[] {o.valueDomain()[0], PreIntegration.tableHigh(o.valueDomain()[0], o.valueDomain()[1])} : null;
    this.opacityRatio = (float) o.opacityRatio();
    this.ertThreshold = (float) o.ertThreshold();
    this.sampleLength = (float) o.sampleLength();
    this.sumScale = (float) o.sumScale();
    this.perRayStep = o.perRayStep();
    this.isoValue = (float) o.isoValue();
    double[] spacing = o.spacing();
    this.spacing = new float[] {(float) spacing[0], (float) spacing[1], (float) spacing[2]};
    this.image = o.image();
    if (image && !cl.supportsImages()) {
      throw new IllegalArgumentException("--sampler image: OpenCL device " + cl.deviceName() + " has no image support");
    }
    if (image && o.interpolation() == Interpolation.CUBIC) {
      throw new IllegalArgumentException("--sampler image filters nearest or trilinear only, not cubic");
    }
    double[][] tf = o.tf();
    Interpolation interpolation = o.interpolation();
    StringBuilder opt = new StringBuilder("-cl-std=CL1.2");
    opt.append(" -D ").append(projection.define());
    opt.append(" -D ").append(interpolation.define());
    if (image) {
      opt.append(" -D VOLMR_IMAGE");
    }
    if (fp64) {
      opt.append(" -D VOLMR_FP64");
    }
    if (perRayStep) {
      opt.append(" -D VOLMR_PER_RAY_STEP");
    }
    if (o.overflowSafe() && (interpolation == Interpolation.TRILINEAR || interpolation == Interpolation.CUBIC) && !image) {
      opt.append(" -D VOLMR_SAFE_LERP");
    }
    if (projection == Projection.ISO) {
      opt.append(LightModel.defines());
    }
    if (projection.integrates()) {
      opt.append(" -D VOLMR_EDGE_WEIGHTS");
    }
    this.packet = packetWidth(packet, cl.isCpu(), o, tile);
    // packets skip block by block: MIP and MinIP with a bound from every 8th sample, blocks of 8
    // samples leapt when the cells around the packet cannot beat it; DVR where those cells are all
    // transparent (the brain's background: its in-process kernel 20-25% faster, docs/measurements.md).
    // A packet's cell tests save less than one ray's, so where the importer stored no cell ranges,
    // packets skip only where computing them at each upload serves many renders (the job's mappers,
    // not the local path, which uploads every brick again for each frame)
    // (pre-integrated segments ramp between two samples' values, which their cells' ranges need not
    // hold: such DVR does not skip)
    this.skip = skip && interpolation != Interpolation.CUBIC && !preIntegrated
        && (projection == Projection.MIP || projection == Projection.MINIP || projection == Projection.DVR);
    if (preIntegrated) {
      opt.append(" -D VOLMR_PREINT");
    }
    this.computeCells = this.packet == 0 || o.rendersPerUpload() >= packetSkipRenders;
    if (tile > 0) {
      opt.append(" -D VOLMR_TILED");
    }
    if (this.skip) {
      opt.append(SKIP_OPTIONS);
    }
    this.options = opt.toString();
    deviceRays(null);
    boolean ok = false;
    try {
      queue = cl.newQueue();
      // the variant without cell tests: a load picks the one its brick needs, and most bricks test none
      kernel = kernelFor(null, false, null);
      if (projection == Projection.DVR) {
        setTransferFunction(tf);
      }
      ok = true;
    } finally {
      if (!ok) {
        close();
      }
    }
  }

  @Override
  public void setIsoValue(double iso) {
    this.isoValue = (float) iso;
  }

  @Override
  public void setTransferFunction(double[][] tf) {
    if (projection != Projection.DVR) {
      throw new IllegalStateException("a transfer function applies to DVR only");
    }
    release(tfValue);
    release(tfColor);
    tfValue = tfColor = null;
    if (tf.length == 0) {
      throw new IllegalArgumentException("a transfer function needs at least one point");
    }
    // the points' values, then each segment's inverse span (raycast.cl's transfer: a product per
    // sample, not a division; 0 for a segment of no width); points float cannot hold as they are
    // (beyond its range, spans wider than it) resampled at floats with the same function
    double[][] fp = TransferFunction.forFloats(tf);
    tfCount = fp.length;
    float[] v = new float[2 * tfCount];
    float[] c = new float[4 * tfCount];
    for (int i = 0; i < tfCount; i++) {
      v[i] = (float) fp[i][0];
      for (int k = 0; k < 4; k++) {
        c[4 * i + k] = (float) fp[i][k + 1];
      }
    }
    for (int i = 0; i + 1 < tfCount; i++) {
      double span = (double) v[i + 1] - v[i];
      v[tfCount + i] = span > 0 ? (float) (1 / span) : 0f;
    }
    tfValue = buffer(CL_MEM_READ_ONLY | CL.CL_MEM_COPY_HOST_PTR, 8L * tfCount, Pointer.to(v), "the transfer function");
    tfColor = buffer(CL_MEM_READ_ONLY | CL.CL_MEM_COPY_HOST_PTR, 16L * tfCount, Pointer.to(c), "the transfer function");
    tfPoints = new double[tf.length][];
    for (int i = 0; i < tf.length; i++) {
      tfPoints[i] = tf[i].clone();
    }
    if (preIntegrated) {
      release(preTable);
      preTable = null;
      preSize = PreIntegration.tableSize(tfPoints, valueDomain[0], valueDomain[1]);
      float[] table = new PreIntegration(tfPoints).table(valueDomain[0], valueDomain[1], preSize);
      preTable = buffer(CL_MEM_READ_ONLY | CL.CL_MEM_COPY_HOST_PTR, 4L * table.length, Pointer.to(table),
          "the pre-integration table");
    }
    if (skip && vox != null && cellsLoaded) {
      uploadCellKeys();
    }
  }

  @Override
  public boolean setsUpRays() {
    return deviceRays;
  }

  /**
   * Sets up orthographic rays on the device ({@code true}, where the device and the scene allow
   * it), on the host ({@code false}), or as {@link ClKeys#DEVICE_RAYS}'s auto does ({@code null},
   * the default: on GPUs and accelerators); returns this.
   */
  public ClBrickKernel deviceRays(Boolean on) {
    boolean want = on != null ? on : !cl.isCpu();
    this.deviceRays = want && cl.supportsFp64() && !perRayStep && projection != Projection.ISO;
    return this;
  }

  /** The build options the kernel was compiled with. */
  public String options() {
    return options;
  }

  @Override
  public String describe() {
    return "OpenCL " + cl + ", kernel " + options;
  }


  @Override
  public void load(float[] voxels, int[] dims, int brick) {
    load(voxels, dims, brick, null);
  }

  @Override
  public void load(float[] voxels, int[] dims, int brick, CellRanges stored) {
    brickName = "brick " + brick;
    try {
      loadVoxels(voxels, dims, stored);
    } catch (CLException e) {
      throw cl.failure(e, "uploading " + brickName);
    }
  }

  @Override
  public void load(float[] voxels, int[] dims) {
    try {
      loadVoxels(voxels, dims, null);
    } catch (CLException e) {
      throw cl.failure(e, "uploading " + brickName);
    }
  }

  private void loadVoxels(float[] voxels, int[] dims, CellRanges stored) {
    long n = (long) dims[0] * dims[1] * dims[2];
    if (voxels.length < n) {
      throw new IllegalArgumentException("brick needs " + n + " voxels, got " + voxels.length);
    }
    loadedType = null;
    kernel = kernelFor(null, false, dims);
    if (image) {
      loadImage(voxels, dims, stored);
      return;
    }
    ensureVoxelBuffer(n * 4, dims);
    CL.clEnqueueWriteBuffer(queue, vox, CL_TRUE, 0, n * 4, Pointer.to(voxels), 0, null, null);
    System.arraycopy(dims, 0, voxDims, 0, 3);
    loadCells(voxels, null, null, dims, stored);
  }

  private void ensureVoxelBuffer(long bytes, int[] dims) {
    bytes = Math.max(4, bytes);
    if (vox == null || voxCapacity < bytes) {
      release(vox);
      vox = null;
      vox = buffer(CL_MEM_READ_ONLY, bytes, null, brickName + " (" + dims[0] + "x" + dims[1] + "x" + dims[2] + " voxels)");
      voxCapacity = bytes;
    }
  }

  /** 8- and 16-bit integers, on a little-endian device, buffer sampling, when enabled. */
  @Override
  public boolean acceptsStored(DType type) {
    return stored && (type == DType.UINT8 || type == DType.INT8 || type == DType.UINT16 || type == DType.INT16);
  }

  @Override
  public void loadStored(byte[] data, DType type, int[] dims, int brick) {
    loadStored(data, type, dims, brick, null);
  }

  @Override
  public void loadStored(byte[] data, DType type, int[] dims, int brick, CellRanges stored) {
    brickName = "brick " + brick;
    try {
      loadStoredVoxels(data, type, dims, stored);
    } catch (CLException e) {
      throw cl.failure(e, "uploading " + brickName);
    }
  }

  /**
   * Uploads the stored bytes as they are; the kernel built for their type (VOLMR_VOXEL_T, built on
   * the first such brick) converts each voxel it reads to float, which gives the very floats the
   * host conversion would (the values are small integers), so images are the same bit for bit.
   */
  private void loadStoredVoxels(byte[] data, DType type, int[] dims, CellRanges stored) {
    if (!acceptsStored(type)) {
      throw new IllegalArgumentException(describe() + " does not take " + type + " voxels as stored");
    }
    long n = (long) dims[0] * dims[1] * dims[2];
    long bytes = n * type.bytes();
    if (data.length < bytes) {
      throw new IllegalArgumentException("brick needs " + bytes + " bytes, got " + data.length);
    }
    loadedType = type;
    kernel = kernelFor(type, false, dims);
    // whole 32-bit words: packet kernels gather 8- and 16-bit voxels as the words that hold them
    ensureVoxelBuffer((bytes + 3) & ~3L, dims);
    CL.clEnqueueWriteBuffer(queue, vox, CL_TRUE, 0, bytes, Pointer.to(data), 0, null, null);
    System.arraycopy(dims, 0, voxDims, 0, 3);
    loadCells(null, data, type, dims, stored);
  }

  /**
   * The packet width a kernel for {@code o} takes: 0 for isosurfaces, cubic samples, the image
   * sampler and 2D work-groups (which have no packet kernel), else {@code packet} resolved
   * ({@link ClKeys#PACKET_AUTO}: {@link ClKeys#PACKET_CPU} on a CPU device, 0 elsewhere: GPUs
   * spread work-items over their SIMD lanes themselves).
   */
  static int packetWidth(int packet, boolean cpuDevice, KernelSpec o, int tile) {
    boolean has = !o.image() && tile == 0 && o.projection() != Projection.ISO && o.interpolation() != Interpolation.CUBIC;
    if (!has) {
      return 0;
    }
    return packet == ClKeys.PACKET_AUTO ? (cpuDevice ? ClKeys.PACKET_CPU : 0) : packet;
  }

  /**
   * The kernel for voxels of {@code stored} type (null: floats), testing cells or not, for a brick
   * of {@code dims} voxels (null: none loaded yet); built on first use (the context caches programs
   * by options).
   */
  private cl_kernel kernelFor(DType stored, boolean skipCells, int[] dims) {
    String opts = skipCells ? options : options.replace(SKIP_OPTIONS, "");
    if (stored != null) {
      opts += storedVoxelOptions(stored);
    }
    // packets index voxels with int: bricks of 2^31 voxels or more take the scalar kernel
    kernelPacket = packet > 0 && (dims == null || (long) dims[0] * dims[1] * dims[2] < (1L << 31)) ? packet : 0;
    if (kernelPacket > 0) {
      opts += packetOptions(kernelPacket);
    }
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
    return k;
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
   * The skipping grid of a newly loaded brick ({@code voxels}, or {@code data} of {@code type}): the
   * ranges stored with it where they fit its cells, else computed where that pays
   * ({@link #computeCells}), else none (the kernel without cell tests).
   */
  private void loadCells(float[] voxels, byte[] data, DType type, int[] dims, CellRanges stored) {
    cellsLoaded = false;
    skipNow = false;
    if (!skip) {
      return;
    }
    if (stored != null && Arrays.equals(stored.grid(), CellRanges.gridOf(dims))) {
      cells.set(stored);
    } else if (computeCells) {
      if (voxels != null) {
        cells.compute(voxels, dims);
      } else {
        cells.compute(data, type, dims);
      }
    } else {
      return; // the kernel chosen at upload tests no cells
    }
    cellsLoaded = true;
    uploadCellKeys();
  }

  /**
   * Per cell the key the kernel compares (see raycast.cl, VOLMR_SKIP): an upper bound of its
   * samples for MIP, a lower bound for MinIP, 1 where the transfer function gives every sample in
   * it zero opacity for DVR.
   */
  private void uploadCellKeys() {
    int n = cells.cells();
    if (cellKeys.length < n) {
      cellKeys = new float[n];
    }
    float[] lo = cells.min();
    float[] hi = cells.max();
    float bmin = Float.POSITIVE_INFINITY;
    float bmax = Float.NEGATIVE_INFINITY;
    for (int i = 0; i < n; i++) {
      bmin = Math.min(bmin, lo[i]);
      bmax = Math.max(bmax, hi[i]);
    }
    // a cell a ray may leap: for MIP one whose bound lies in the lower 95% of the brick's range
    // (a ray that has met the brick's higher values leaps it) or a constant one (background: leapt
    // once the ray has met its value), for MinIP the mirror, for DVR a transparent one; noise,
    // whose every cell reaches the brick's extremes, has none
    float high = bmin + 0.95f * (bmax - bmin);
    float low = bmin + 0.05f * (bmax - bmin);
    int leapable = 0;
    for (int i = 0; i < n; i++) {
      float mag = Math.max(Math.abs(lo[i]), Math.abs(hi[i]));
      switch (projection) {
        case MIP:
          cellKeys[i] = CellRanges.widen(hi[i], mag, true);
          leapable += hi[i] < high || hi[i] == lo[i] ? 1 : 0;
          break;
        case MINIP:
          cellKeys[i] = CellRanges.widen(lo[i], mag, false);
          leapable += lo[i] > low || hi[i] == lo[i] ? 1 : 0;
          break;
        default:
          cellKeys[i] = tfPoints != null
              && CellRanges.transparent(tfPoints, CellRanges.widen(lo[i], mag, false), CellRanges.widen(hi[i], mag, true)) ? 1f : 0f;
          leapable += cellKeys[i] > 0 ? 1 : 0;
      }
    }
    // a constant brick: after its first sample a MIP or MinIP ray leaps every cell
    skipNow = leapable >= SKIP_WORTH * n || (projection != Projection.DVR && !(bmax > bmin));
    kernel = kernelFor(loadedType, skipNow, voxDims);
    if (!skipNow) {
      return; // the kernel without cell tests reads no keys
    }
    long bytes = 4L * Math.max(1, n);
    if (cellBuf == null || cellCapacity < bytes) {
      release(cellBuf);
      cellBuf = null;
      cellBuf = buffer(CL_MEM_READ_ONLY, bytes, null, "the skipping cells of " + brickName);
      cellCapacity = bytes;
    }
    CL.clEnqueueWriteBuffer(queue, cellBuf, CL_TRUE, 0, 4L * n, Pointer.to(cellKeys), 0, null, null);
  }

  private void loadImage(float[] voxels, int[] dims, CellRanges stored) {
    long[] max = cl.image3dMax();
    for (int a = 0; a < 3; a++) {
      if (dims[a] > max[a]) {
        throw new IllegalArgumentException("brick of " + dims[0] + "x" + dims[1] + "x" + dims[2] + " voxels exceeds the device's 3D image "
            + "limit " + max[0] + "x" + max[1] + "x" + max[2] + ": import with a smaller --brick or use --sampler buffer");
      }
    }
    if (vox == null || voxDims[0] != dims[0] || voxDims[1] != dims[1] || voxDims[2] != dims[2]) {
      release(vox);
      vox = null;
      cl_image_format format = new cl_image_format();
      format.image_channel_order = CL.CL_R;
      format.image_channel_data_type = CL.CL_FLOAT;
      cl_image_desc desc = new cl_image_desc();
      desc.image_type = CL.CL_MEM_OBJECT_IMAGE3D;
      desc.image_width = dims[0];
      desc.image_height = dims[1];
      desc.image_depth = dims[2];
      vox = allocate(4L * dims[0] * dims[1] * dims[2], brickName + " (" + dims[0] + "x" + dims[1] + "x" + dims[2]
          + " voxels, image)", () -> CL.clCreateImage(cl.context(), CL_MEM_READ_ONLY, format, desc, null, null));
    }
    CL.clEnqueueWriteImage(queue, vox, CL_TRUE, new long[] {0, 0, 0}, new long[] {dims[0], dims[1], dims[2]}, 0, 0,
        Pointer.to(voxels), 0, null, null);
    System.arraycopy(dims, 0, voxDims, 0, 3);
    loadCells(voxels, null, null, dims, stored);
  }

  /**
   * Casts the rays through the loaded brick.
   *
   * @param out per ray: the projection's channels (see {@link org.volmr.render.Compositing})
   * @param taken per ray: samples actually taken (fewer than counted after early termination)
   */
  @Override
  public void render(BrickRays rays, float[] out, int[] taken) {
    try {
      renderRays(rays, out, taken);
    } catch (CLException e) {
      throw cl.failure(e, "rendering the rays of " + brickName);
    }
  }

  private void renderRays(BrickRays rays, float[] out, int[] taken) {
    if (vox == null) {
      throw new IllegalStateException("no brick loaded");
    }
    int n = rays.rays();
    if (n == 0) {
      return;
    }
    if (rays.perRayStep() != perRayStep) {
      throw new IllegalArgumentException("rays " + (rays.perRayStep() ? "have" : "lack") + " per-ray steps, the kernel was built "
          + (perRayStep ? "with" : "without"));
    }
    int ch = projection.channels();
    long realBytes = fp64 ? Sizeof.cl_double : Sizeof.cl_float;
    ensureRayBuffers(n, realBytes, ch);
    if (projection.integrates() && !rays.hasEdgeWeights()) {
      throw new IllegalArgumentException("rays for " + projection + " need the edge weights of their chords (BrickRays.weightEdges)");
    }
    if (rays.hasSegmentEdges() != preIntegrated) {
      throw new IllegalArgumentException("rays " + (rays.hasSegmentEdges() ? "have" : "lack") + " the end segments of "
          + "pre-integration (BrickRays.segmentEdges), the kernel was built " + (preIntegrated ? "with" : "without") + " it");
    }
    // packets take blocks of neighbouring pixels tile by tile (the kernel's packet index), so the
    // rays keep their order here
    if (rays.onDevice()) {
      if (!deviceRays) {
        throw new IllegalArgumentException("rays left to the device's set-up, which this kernel does not do (" + describe() + ")");
      }
      setUpRays(rays, n);
    } else {
      posF = writeReals(posBuf, rays.positions(), 3 * n, realBytes, posF);
      if (perRayStep) {
        stepF = writeReals(stepBuf, rays.steps(), 4 * n, realBytes, stepF);
      }
      if (projection == Projection.ISO) {
        CL.clEnqueueWriteBuffer(queue, prevBuf, CL_TRUE, 0, 4L * n, Pointer.to(rays.hasPrevious()), 0, null, null);
      }
      CL.clEnqueueWriteBuffer(queue, countBuf, CL_TRUE, 0, 4L * n, Pointer.to(rays.counts()), 0, null, null);
      if (projection.integrates()) {
        double[] e = rays.edges();
        edgeF = edgeF.length < 2 * n ? new float[2 * n] : edgeF;
        for (int k = 0; k < 2 * n; k++) {
          edgeF[k] = (float) e[k];
        }
        CL.clEnqueueWriteBuffer(queue, edgeBuf, CL_TRUE, 0, 8L * n, Pointer.to(edgeF), 0, null, null);
      }
    }
    int a = 0;
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(vox));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {voxDims[0]}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {voxDims[1]}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {voxDims[2]}));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(posBuf));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(countBuf));
    if (perRayStep) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(stepBuf));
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
    if (tile > 0 || kernelPacket > 0) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {rays.width()}));
    }
    if (projection.integrates()) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(edgeBuf));
    }
    if (skip && skipNow) {
      int[] g = cells.grid();
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(cellBuf));
      for (int k = 0; k < 3; k++) {
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {g[k]}));
      }
    }
    if (projection == Projection.DVR) {
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(tfValue));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(tfColor));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {tfCount}));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {opacityRatio}));
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {ertThreshold}));
      if (preIntegrated) {
        int tn = preSize;
        double lo = valueDomain[0];
        double hi = valueDomain[1];
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(preTable));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_int, Pointer.to(new int[] {tn}));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {(float) lo}));
        CL.clSetKernelArg(kernel, a++, Sizeof.cl_float, Pointer.to(new float[] {(float) ((tn - 1) / (hi - lo))}));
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
      CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(prevBuf));
    }
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(outBuf));
    CL.clSetKernelArg(kernel, a++, Sizeof.cl_mem, Pointer.to(takenBuf));
    if (tile > 0) {
      long gw = ((rays.width() + tile - 1) / tile) * (long) tile;
      long gh = ((rays.height() + tile - 1) / tile) * (long) tile;
      CL.clEnqueueNDRangeKernel(queue, kernel, 2, null, new long[] {gw, gh}, new long[] {tile, tile}, 0, null, null);
    } else {
      long items = kernelPacket > 0 ? packetCount(rays.width(), rays.height(), kernelPacket) : n;
      long global = ((items + LOCAL_SIZE - 1) / LOCAL_SIZE) * (long) LOCAL_SIZE;
      CL.clEnqueueNDRangeKernel(queue, kernel, 1, null, new long[] {global}, new long[] {LOCAL_SIZE}, 0, null, null);
    }
    CL.clEnqueueReadBuffer(queue, outBuf, CL_TRUE, 0, 4L * n * ch, Pointer.to(out), 0, null, null);
    CL.clEnqueueReadBuffer(queue, takenBuf, CL_TRUE, 0, 4L * n, Pointer.to(taken), 0, null, null);
    if (rays.onDevice()) {
      // the lattice's samples (the host's count, for the counters) from the device's counts
      countBack = countBack.length < n ? new int[n] : countBack;
      CL.clEnqueueReadBuffer(queue, countBuf, CL_TRUE, 0, 4L * n, Pointer.to(countBack), 0, null, null);
      rays.deviceCounts(countBack);
    }
  }

  /**
   * Enqueues raysetup.cl over {@code rays} (orthographic, set up on the device): it fills the
   * position, count and end buffers the cast then reads, as the host would have.
   */
  private void setUpRays(BrickRays rays, int n) {
    if (setupKernel == null) {
      try {
        StringBuilder opts = new StringBuilder("-cl-std=CL1.2").append(fp64 ? " -D VOLMR_FP64" : "");
        BrickRays.deviceParamLayout().forEach((name, at) -> opts.append(" -D ").append(name).append('=').append(at));
        setupKernel = CL.clCreateKernel(cl.program("raysetup.cl", opts.toString()), "raysetup", null);
      } catch (CLException e) {
        throw cl.failure(e, "creating kernel raysetup");
      }
      ClObjects.created(ClObjects.Kind.KERNEL);
    }
    if (paramBuf == null) {
      paramBuf = buffer(CL_MEM_READ_ONLY, 8L * BrickRays.DEVICE_PARAMS, null, "the ray set-up's parameters");
    }
    int w = rays.width();
    int h = rays.height();
    long terms = 3L * (w + h);
    if (termCapacity < terms) {
      release(termBuf);
      termBuf = null;
      termCapacity = 0;
      termBuf = buffer(CL_MEM_READ_ONLY, 8 * terms, null, "the ray origins' terms of " + brickName);
      termCapacity = terms;
    }
    CL.clEnqueueWriteBuffer(queue, paramBuf, CL_TRUE, 0, 8L * BrickRays.DEVICE_PARAMS, Pointer.to(rays.deviceParams()), 0, null,
        null);
    CL.clEnqueueWriteBuffer(queue, termBuf, CL_TRUE, 0, 24L * w, Pointer.to(rays.columnTerms()), 0, null, null);
    CL.clEnqueueWriteBuffer(queue, termBuf, CL_TRUE, 24L * w, 24L * h, Pointer.to(rays.rowTerms()), 0, null, null);
    long[] clip = rays.deviceClip();
    int edges = !projection.integrates() ? 0 : rays.hasSegmentEdges() ? 2 : 1;
    int a = 0;
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_mem, Pointer.to(paramBuf));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_mem, Pointer.to(termBuf));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_long, Pointer.to(new long[] {clip[0]}));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_long, Pointer.to(new long[] {clip[1]}));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_int, Pointer.to(new int[] {rays.deviceAhead() ? 1 : 0}));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_int, Pointer.to(new int[] {rays.devicePlanes() ? 1 : 0}));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_int, Pointer.to(new int[] {edges}));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_int, Pointer.to(new int[] {w}));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_int, Pointer.to(new int[] {n}));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_mem, Pointer.to(posBuf));
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_mem, Pointer.to(countBuf));
    // without end weights the kernel writes none: any buffer stands in for the argument
    CL.clSetKernelArg(setupKernel, a++, Sizeof.cl_mem, Pointer.to(edgeBuf != null ? edgeBuf : countBuf));
    long global = ((n + LOCAL_SIZE - 1) / LOCAL_SIZE) * (long) LOCAL_SIZE;
    CL.clEnqueueNDRangeKernel(queue, setupKernel, 1, null, new long[] {global}, new long[] {LOCAL_SIZE}, 0, null, null);
  }

  /** What the device's ray set-up wrote: positions (as doubles), counts, end values (2 per ray, zeros without them). */
  record DeviceRays(double[] positions, int[] counts, float[] edges) {}

  /** For tests: sets up {@code rays} (left to the device) on the device and reads back what the cast would read. */
  DeviceRays deviceSetUpForTest(BrickRays rays) {
    int n = rays.rays();
    long realBytes = fp64 ? Sizeof.cl_double : Sizeof.cl_float;
    ensureRayBuffers(n, realBytes, projection.channels());
    setUpRays(rays, n);
    double[] pos = new double[3 * n];
    if (fp64) {
      CL.clEnqueueReadBuffer(queue, posBuf, CL_TRUE, 0, 24L * n, Pointer.to(pos), 0, null, null);
    } else {
      float[] f = new float[3 * n];
      CL.clEnqueueReadBuffer(queue, posBuf, CL_TRUE, 0, 12L * n, Pointer.to(f), 0, null, null);
      for (int i = 0; i < 3 * n; i++) {
        pos[i] = f[i];
      }
    }
    int[] count = new int[n];
    CL.clEnqueueReadBuffer(queue, countBuf, CL_TRUE, 0, 4L * n, Pointer.to(count), 0, null, null);
    float[] edge = new float[2 * n];
    if (edgeBuf != null) {
      CL.clEnqueueReadBuffer(queue, edgeBuf, CL_TRUE, 0, 8L * n, Pointer.to(edge), 0, null, null);
    }
    rays.deviceCounts(count);
    return new DeviceRays(pos, count, edge);
  }

  /** Edge of the square screen tiles packet kernels take their blocks by (raycast.cl's VOLMR_PACKET_TILE). */
  static final int PACKET_TILE = 32;
  /** Width of a packet's block of pixels (raycast.cl's VOLMR_PACKET_W); its height is the packet over it. */
  static final int PACKET_W = 8;

  /** Build options of a packet kernel of {@code packet} lanes: the width, its blocks and tiles ({@link #packetCount}). */
  static String packetOptions(int packet) {
    return " -D VOLMR_PACKET=" + packet + " -D VOLMR_PACKET_W=" + PACKET_W + " -D VOLMR_PACKET_TILE=" + PACKET_TILE;
  }

  /**
   * Work-items a packet kernel of {@code packet} lanes launches for a {@code width x height}
   * rectangle of rays: one per block of pixels over whole tiles (raycast.cl's packet index), so
   * blocks of the right and bottom tiles may lie partly or wholly outside the rectangle.
   */
  static long packetCount(int width, int height, int packet) {
    long tiles = (long) ((width + PACKET_TILE - 1) / PACKET_TILE) * ((height + PACKET_TILE - 1) / PACKET_TILE);
    return tiles * (PACKET_TILE / PACKET_W) * (PACKET_TILE / (packet / PACKET_W));
  }

  /** Writes {@code count} reals as double or float; returns the (maybe grown) float scratch array. */
  private float[] writeReals(cl_mem buf, double[] values, int count, long realBytes, float[] scratch) {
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

  private void ensureRayBuffers(int n, long realBytes, int ch) {
    if (rayCapacity >= n) {
      return;
    }
    release(posBuf);
    release(countBuf);
    release(outBuf);
    release(takenBuf);
    release(stepBuf);
    release(prevBuf);
    release(edgeBuf);
    posBuf = countBuf = outBuf = takenBuf = stepBuf = prevBuf = edgeBuf = null;
    rayCapacity = 0;
    String what = "the " + n + " rays of " + brickName;
    // positions, counts and end values: written by the host, or by the device's ray set-up
    if (projection.integrates()) {
      edgeBuf = buffer(CL.CL_MEM_READ_WRITE, 8L * n, null, what);
    }
    if (projection == Projection.ISO) {
      prevBuf = buffer(CL_MEM_READ_ONLY, 4L * n, null, what);
    }
    if (perRayStep) {
      stepBuf = buffer(CL_MEM_READ_ONLY, 4L * n * realBytes, null, what);
    }
    posBuf = buffer(CL.CL_MEM_READ_WRITE, 3L * n * realBytes, null, what);
    countBuf = buffer(CL.CL_MEM_READ_WRITE, 4L * n, null, what);
    outBuf = buffer(CL_MEM_WRITE_ONLY, 4L * n * ch, null, what);
    takenBuf = buffer(CL_MEM_WRITE_ONLY, 4L * n, null, what);
    rayCapacity = n;
  }

  /** A device buffer of {@code bytes} for {@code what}, within this kernel's memory limit. */
  private cl_mem buffer(long flags, long bytes, Pointer host, String what) {
    return allocate(bytes, what, () -> CL.clCreateBuffer(cl.context(), flags, bytes, host, null));
  }

  /**
   * Makes a memory object of {@code bytes} for {@code what} with {@code create}, after checking it
   * against the device's largest buffer and this kernel's limit; counts it and its bytes.
   */
  private cl_mem allocate(long bytes, String what, java.util.function.Supplier<cl_mem> create) {
    long maxAlloc = cl.maxAllocBytes();
    if (maxAlloc > 0 && bytes > maxAlloc) {
      throw outOfMemory(bytes, what, "the device's largest buffer, CL_DEVICE_MAX_MEM_ALLOC_SIZE, is " + ClContext.bytes(maxAlloc));
    }
    if (bytes > memoryLimit - heldBytes) {
      throw outOfMemory(bytes, what, ClContext.bytes(heldBytes) + " held, limit " + ClContext.bytes(memoryLimit) + " ("
          + (memoryCapped ? ClKeys.MAX_DEVICE_MEMORY.key() : "CL_DEVICE_GLOBAL_MEM_SIZE") + ")");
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

  /** Bytes this kernel holds on the device. */
  long heldBytes() {
    return heldBytes;
  }

  private void release(cl_mem m) {
    if (m != null) {
      Long bytes = held.remove(m);
      heldBytes -= bytes == null ? 0 : bytes;
      ClObjects.released(ClObjects.Kind.MEM);
      CL.clReleaseMemObject(m);
    }
  }

  @Override
  public void close() {
    List<RuntimeException> errors = new ArrayList<>();
    for (cl_mem m : new cl_mem[] {vox, posBuf, countBuf, outBuf, takenBuf, stepBuf, prevBuf, edgeBuf, cellBuf, tfValue, tfColor,
        preTable, paramBuf, termBuf}) {
      try {
        release(m);
      } catch (RuntimeException e) {
        errors.add(e);
      }
    }
    vox = posBuf = countBuf = outBuf = takenBuf = stepBuf = prevBuf = edgeBuf = cellBuf = tfValue = tfColor = preTable = null;
    paramBuf = termBuf = null;
    termCapacity = 0;
    if (setupKernel != null) {
      ClObjects.released(ClObjects.Kind.KERNEL);
      CL.clReleaseKernel(setupKernel);
      setupKernel = null;
    }
    for (cl_kernel k : kernels.values()) {
      ClObjects.released(ClObjects.Kind.KERNEL);
      CL.clReleaseKernel(k);
    }
    kernels.clear();
    kernel = null;
    if (queue != null) {
      cl_command_queue q = queue;
      queue = null;
      ClContext.releaseQueue(q);
    }
    if (!errors.isEmpty()) {
      throw errors.get(0);
    }
  }
}
