package org.volmr.cl;

import java.util.ArrayList;
import java.util.List;
import org.jocl.CLException;
import org.jocl.cl_command_queue;
import org.volmr.render.BrickKernel;
import org.volmr.render.BrickRays;
import org.volmr.render.KernelSpec;
import org.volmr.render.LightModel;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.volume.CellRanges;
import org.volmr.volume.DType;

/**
 * The OpenCL implementation of the render core's {@link BrickKernel}: runs the segmented
 * ray-casting kernel ({@code raycast.cl}) over bricks. The kernel is built with only the scene's
 * features as {@code -D} options (the isosurface light model from {@link LightModel}). It composes
 * the program and its variants ({@link RaycastProgram}), the device memory it holds
 * ({@link DeviceMemory}: the brick, {@link ResidentBrick}; the rays, {@link RayBuffers}; DVR's
 * {@link DeviceTransferFunction}), the rays' set-up on the device ({@link DeviceRaySetup}) and the
 * launch ({@link RaycastLaunch}). Owns its queue, kernels and buffers and releases them in
 * {@link #close()}, including when the constructor fails part-way.
 */
public final class ClBrickKernel implements BrickKernel {
  /**
   * Renders per upload from which packets compute a brick's cell ranges to skip where the importer
   * stored none: computing them cost about 0.1 s a frame for the 17 M voxels of a 256^3 volume's
   * bricks on this 2-core machine, and skipping saved 0.02-0.04 s a frame (docs/measurements.md).
   */
  static final int PACKET_SKIP_RENDERS = Integer.parseInt(ClKeys.PACKET_SKIP_RENDERS.defaultValue());

  private final ClContext cl;
  private final Projection projection;
  private final boolean perRayStep;
  private final boolean preIntegrated;
  /** Whether bricks of 8- and 16-bit integers may stay in their stored type on the device. */
  private final boolean stored;
  private final DeviceMemory memory;
  private final RaycastProgram program;
  private final RaycastLaunch launch;
  private cl_command_queue queue;
  private ResidentBrick brick;
  private RayBuffers rayBuffers;
  private DeviceTransferFunction tf;
  private final DeviceLight light = new DeviceLight();
  /** Whether the kernel lights DVR samples or weighs them by a gradient opacity: it renders only after {@link #setShading}. */
  private final boolean shaded;
  private final boolean gradientOpacity;
  private boolean shadingSet;
  private DeviceRaySetup raySetup;
  /** The variant for the loaded brick. */
  private RaycastProgram.Variant variant;
  private float isoValue;
  /**
   * Whether this kernel sets up orthographic rays on the device ({@code raysetup.cl}, in double:
   * devices with {@code cl_khr_fp64}), so that the host computes and copies no per-ray array
   * ({@link BrickRays#setUpOnDevice}); {@link ClKeys#DEVICE_RAYS}.
   */
  private boolean deviceRays;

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
   * else 0) where the projection and sampler have a packet kernel ({@link RaycastProgram#packetWidth}).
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
    this(cl, o, fp64, skip, maxDeviceMemory, tile, stored, packet, packetSkipRenders, RaycastProgram.SKIP_BLOCK);
  }

  /** As above; packets that skip test their cells per {@code skipBlock} samples (4 or 8, the same bits; {@link ClKeys#PACKET_SKIP_BLOCK}). */
  public ClBrickKernel(ClContext cl, KernelSpec o, boolean fp64, boolean skip, long maxDeviceMemory, int tile, boolean stored,
      int packet, int packetSkipRenders, int skipBlock) {
    this.memory = new DeviceMemory(cl, maxDeviceMemory);
    this.cl = cl;
    this.stored = stored && !o.image() && cl.littleEndian();
    this.projection = o.projection();
    boolean realFp64 = fp64 && cl.supportsFp64();
    this.preIntegrated = o.preIntegrated() && projection == Projection.DVR;
    this.perRayStep = o.perRayStep();
    this.isoValue = (float) o.isoValue();
    this.shaded = o.shaded();
    this.gradientOpacity = o.gradientOpacity();
    if (o.image() && !cl.supportsImages()) {
      throw new IllegalArgumentException("--sampler image: OpenCL device " + cl.deviceName() + " has no image support");
    }
    if (o.image() && o.interpolation() == Interpolation.CUBIC) {
      throw new IllegalArgumentException("--sampler image filters nearest or trilinear only, not cubic");
    }
    int lanes = RaycastProgram.packetWidth(packet, cl.isCpu(), o, tile);
    // packets skip block by block: MIP and MinIP with a bound from every 8th sample, blocks of 8
    // samples leapt when the cells around the packet cannot beat it; DVR where those cells are all
    // transparent (the brain's background: its in-process kernel 20-25% faster, docs/measurements.md).
    // A packet's cell tests save less than one ray's, so where the importer stored no cell ranges,
    // packets skip only where computing them at each upload serves many renders (the job's mappers,
    // not the local path, which uploads every brick again for each frame)
    // (pre-integrated segments ramp between two samples' values, which their cells' ranges need not
    // hold: such DVR does not skip)
    boolean skips = skip && o.interpolation() != Interpolation.CUBIC && !preIntegrated
        && (projection == Projection.MIP || projection == Projection.MINIP || projection == Projection.DVR);
    boolean computeCells = lanes == 0 || o.rendersPerUpload() >= packetSkipRenders;
    this.program = new RaycastProgram(cl, o, realFp64, tile, skips, lanes, skipBlock);
    this.launch = new RaycastLaunch(o, realFp64, preIntegrated, tile);
    deviceRays(null);
    boolean ok = false;
    try {
      queue = cl.newQueue();
      brick = new ResidentBrick(cl, queue, memory, projection, o.image(), skips, computeCells);
      rayBuffers = new RayBuffers(queue, memory, projection, realFp64, perRayStep);
      raySetup = new DeviceRaySetup(cl, queue, memory, projection, realFp64);
      tf = new DeviceTransferFunction(memory, preIntegrated ? o.valueDomain() : null);
      // the variant without cell tests: a load picks the one its brick needs, and most bricks test none
      variant = program.variant(null, false, null);
      if (projection == Projection.DVR) {
        setTransferFunction(o.tf());
      }
      if (o.labelled() || o.masked()) {
        tf.setLabels(o.labels());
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
  public void setTransferFunction(double[][] points) {
    if (projection != Projection.DVR) {
      throw new IllegalStateException("a transfer function applies to DVR only");
    }
    tf.set(points);
    brick.transferFunction(tf.points());
    chooseVariant();
  }

  @Override
  public void setShading(org.volmr.scene.Shading shading, org.volmr.scene.Camera cam) {
    if (shading.shade != shaded || shading.hasGradientOpacity() != gradientOpacity) {
      throw new IllegalArgumentException("shading " + shading.shade + " and gradient opacity " + shading.hasGradientOpacity()
          + " for a kernel built with " + shaded + " and " + gradientOpacity);
    }
    if (shaded) {
      light.set(shading, cam);
    }
    if (gradientOpacity) {
      tf.setGradientOpacity(shading.gradientOpacityPoints());
    }
    shadingSet = true;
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

  /**
   * Whether packets leap runs of cells by their distances to the nearest cell they may not leap
   * ({@link ClKeys#PACKET_LEAPS}; default true), from the next brick uploaded; returns this.
   */
  public ClBrickKernel packetLeaps(boolean on) {
    brick.leaps(on);
    return this;
  }

  /**
   * Whether packet kernels prefetch the voxels of samples ahead ({@link ClKeys#PACKET_PREFETCH}; CPU
   * devices only, the same bits either way; default false), for the kernels built from now on; returns this.
   */
  public ClBrickKernel prefetch(boolean on) {
    program.prefetch(on && cl.isCpu());
    return this;
  }

  /**
   * Whether MIP and MinIP packets that skip take every 8th sample first for a bound (true) or leap
   * by each lane's extreme so far (false, the default; {@link ClKeys#PACKET_SKIP_BOUND_PASS}; the
   * same bits either way), for the kernels built from now on; returns this.
   */
  public ClBrickKernel boundPass(boolean on) {
    program.boundPass(on);
    return this;
  }

  /** The build options the kernel was compiled with. */
  public String options() {
    return program.options();
  }

  @Override
  public String describe() {
    return "OpenCL " + cl + ", kernel " + options();
  }

  @Override
  public void load(float[] voxels, int[] dims) {
    try {
      brick.loadFloats(voxels, dims, null, tf.points());
      chooseVariant();
    } catch (CLException e) {
      throw cl.failure(e, "uploading " + brick.name());
    }
  }

  @Override
  public void load(float[] voxels, int[] dims, int brick) {
    load(voxels, dims, brick, null);
  }

  @Override
  public void load(float[] voxels, int[] dims, int index, CellRanges cells) {
    brick.name("brick " + index);
    try {
      brick.loadFloats(voxels, dims, cells, tf.points());
      chooseVariant();
    } catch (CLException e) {
      throw cl.failure(e, "uploading " + brick.name());
    }
  }

  @Override
  public void loadLabels(short[] labels, int[] dims) {
    try {
      brick.loadLabels(labels, dims);
    } catch (CLException e) {
      throw cl.failure(e, "uploading the labels of " + brick.name());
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
  public void loadStored(byte[] data, DType type, int[] dims, int index, CellRanges cells) {
    brick.name("brick " + index);
    if (!acceptsStored(type)) {
      throw new IllegalArgumentException(describe() + " does not take " + type + " voxels as stored");
    }
    try {
      brick.loadStored(data, type, dims, cells, tf.points());
      chooseVariant();
    } catch (CLException e) {
      throw cl.failure(e, "uploading " + brick.name());
    }
  }

  /** The variant for the loaded brick's voxel type, cell tests and size. */
  private void chooseVariant() {
    if (brick.voxels() != null) {
      variant = program.variant(brick.type(), brick.skipsCells(), brick.dims());
    }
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
      throw cl.failure(e, "rendering the rays of " + brick.name());
    }
  }

  private void renderRays(BrickRays rays, float[] out, int[] taken) {
    if (brick.voxels() == null) {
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
    if ((shaded || gradientOpacity) && !shadingSet) {
      throw new IllegalStateException("a kernel that shades renders after setShading");
    }
    rayBuffers.ensure(n, brick.name());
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
      raySetup.setUp(rays, n, rayBuffers, brick.name());
    } else {
      rayBuffers.writeFromHost(rays, n);
    }
    launch.enqueue(queue, variant, brick, rays, n, rayBuffers, tf, light, isoValue);
    rayBuffers.readResults(n, out, taken);
    if (rays.onDevice()) {
      rayBuffers.readDeviceCounts(rays, n);
    }
  }

  /** For tests: sets up {@code rays} (left to the device) on the device and reads back what the cast would read. */
  DeviceRaySetup.DeviceRays deviceSetUpForTest(BrickRays rays) {
    int n = rays.rays();
    rayBuffers.ensure(n, brick.name());
    raySetup.setUp(rays, n, rayBuffers, brick.name());
    return raySetup.readBack(rays, n, rayBuffers);
  }

  @Override
  public void close() {
    List<RuntimeException> errors = new ArrayList<>();
    try {
      memory.close();
    } catch (RuntimeException e) {
      errors.add(e);
    }
    if (raySetup != null) {
      raySetup.close();
    }
    program.close();
    variant = null;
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
