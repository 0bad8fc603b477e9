package org.volmr.cl;

import static org.jocl.CL.CL_MEM_READ_ONLY;
import static org.jocl.CL.CL_TRUE;

import java.util.Arrays;
import org.jocl.CL;
import org.jocl.Pointer;
import org.jocl.cl_command_queue;
import org.jocl.cl_image_desc;
import org.jocl.cl_image_format;
import org.jocl.cl_mem;
import org.volmr.scene.Projection;
import org.volmr.volume.CellDistances;
import org.volmr.volume.CellRanges;
import org.volmr.volume.DType;

/**
 * The brick on the device: its voxels (floats or 8- and 16-bit integers as stored in a buffer, or
 * floats in a 3D image), kept and reused while the next brick fits, and, where the kernel skips
 * empty space, its cells' keys ({@link CellRanges}) and whether testing them pays for this brick.
 */
final class ResidentBrick {
  /**
   * Smallest share of a brick's cells that must be leapable for the kernel to test cells at all:
   * testing costs every ray a few operations per cell, which on noise, where no cell can be
   * leapt, made MIP 15% slower (measured 2026-12-16, docs/measurements.md).
   */
  static final double SKIP_WORTH = 0.25;

  private final ClContext cl;
  private final cl_command_queue queue;
  private final DeviceMemory memory;
  private final Projection projection;
  private final boolean image;
  private final boolean skip;
  /** Whether cell ranges are computed at upload where none come with the brick. */
  private final boolean computeCells;

  private cl_mem vox;
  private cl_mem labelBuf;
  private long labelCapacity;
  private long voxCapacity;
  private final int[] dims = new int[3];
  /** The stored type of the loaded brick, null for floats. */
  private DType type;
  /** What the loaded brick is called in messages. */
  private String name = "a brick";

  private final CellRanges cells = new CellRanges();
  /** Whether {@link #cells} are the loaded brick's. */
  private boolean cellsLoaded;
  /** Whether the loaded brick's cells make skipping pay ({@link #SKIP_WORTH}). */
  private boolean skipNow;
  private float[] cellKeys = new float[0];
  /** Whether packets leap by the cells' distances ({@link ClKeys#PACKET_LEAPS}). */
  private boolean leaps = true;
  private cl_mem cellBuf;
  private long cellCapacity;

  /**
   * A brick of {@code cl}'s device uploaded through {@code queue} into {@code memory}: in a 3D
   * image where {@code image}; with cell keys where {@code skip}, computed at upload where a brick
   * comes without stored ranges only where {@code computeCells}.
   */
  ResidentBrick(ClContext cl, cl_command_queue queue, DeviceMemory memory, Projection projection, boolean image, boolean skip,
      boolean computeCells) {
    this.cl = cl;
    this.queue = queue;
    this.memory = memory;
    this.projection = projection;
    this.image = image;
    this.skip = skip;
    this.computeCells = computeCells;
  }

  /** Whether packets leap runs of cells by their distances ({@link ClKeys#PACKET_LEAPS}), from the next upload on. */
  void leaps(boolean on) {
    this.leaps = on;
  }

  /** Names the brick now loading, for messages. */
  void name(String name) {
    this.name = name;
  }

  String name() {
    return name;
  }

  /** The voxels on the device, null before the first load. */
  cl_mem voxels() {
    return vox;
  }

  /** The loaded brick's voxels per axis (ghosts included). */
  int[] dims() {
    return dims;
  }

  /** The loaded brick's stored type, null for floats. */
  DType type() {
    return type;
  }

  /** Whether the kernel tests the loaded brick's cells. */
  boolean skipsCells() {
    return skipNow;
  }

  /** The cells' keys on the device (while {@link #skipsCells}). */
  cl_mem cellKeys() {
    return cellBuf;
  }

  /** Cells per axis of the loaded brick's keys. */
  int[] cellGrid() {
    return cells.grid();
  }

  /**
   * Uploads {@code voxels} of {@code dims} with their stored cell ranges (or null); {@code tf}, the
   * transfer function's points (or null), decides DVR's transparent cells.
   */
  void loadFloats(float[] voxels, int[] dims, CellRanges stored, double[][] tf) {
    long n = (long) dims[0] * dims[1] * dims[2];
    if (voxels.length < n) {
      throw new IllegalArgumentException("brick needs " + n + " voxels, got " + voxels.length);
    }
    type = null;
    if (image) {
      loadImage(voxels, dims);
    } else {
      ensureVoxelBuffer(n * 4, dims);
      CL.clEnqueueWriteBuffer(queue, vox, CL_TRUE, 0, n * 4, Pointer.to(voxels), 0, null, null);
      System.arraycopy(dims, 0, this.dims, 0, 3);
    }
    loadCells(voxels, null, null, dims, stored, tf);
  }

  /**
   * Uploads the stored bytes of {@code type} as they are; the kernel built for their type
   * (VOLMR_VOXEL_T) converts each voxel it reads to float, which gives the very floats the host
   * conversion would (the values are small integers), so images are the same bit for bit.
   */
  void loadStored(byte[] data, DType type, int[] dims, CellRanges stored, double[][] tf) {
    long n = (long) dims[0] * dims[1] * dims[2];
    long bytes = n * type.bytes();
    if (data.length < bytes) {
      throw new IllegalArgumentException("brick needs " + bytes + " bytes, got " + data.length);
    }
    this.type = type;
    // whole 32-bit words: packet kernels gather 8- and 16-bit voxels as the words that hold them
    ensureVoxelBuffer((bytes + 3) & ~3L, dims);
    CL.clEnqueueWriteBuffer(queue, vox, CL_TRUE, 0, bytes, Pointer.to(data), 0, null, null);
    System.arraycopy(dims, 0, this.dims, 0, 3);
    loadCells(null, data, type, dims, stored, tf);
  }

  /** A new transfer function's points: DVR's transparent cells change with them. */
  void transferFunction(double[][] tf) {
    if (skip && vox != null && cellsLoaded) {
      uploadCellKeys(tf);
    }
  }

  /** The loaded brick's labels (unsigned 16-bit, one per stored voxel), or null before {@link #loadLabels}. */
  cl_mem labels() {
    return labelBuf;
  }

  /**
   * Uploads the brick's labels ({@link org.volmr.volume.Brick#labels}), one per stored voxel of the
   * loaded brick, for DVR with a label table (VOLMR_LABELS).
   */
  void loadLabels(short[] labels, int[] dims) {
    long n = (long) dims[0] * dims[1] * dims[2];
    if (labels.length < n) {
      throw new IllegalArgumentException(name + " needs " + n + " labels, got " + labels.length);
    }
    long bytes = Math.max(4, n * 2);
    if (labelBuf == null || labelCapacity < bytes) {
      memory.release(labelBuf);
      labelBuf = null;
      labelBuf = memory.buffer(CL_MEM_READ_ONLY, bytes, null, "the labels of " + name);
      labelCapacity = bytes;
    }
    CL.clEnqueueWriteBuffer(queue, labelBuf, CL_TRUE, 0, n * 2, Pointer.to(labels), 0, null, null);
  }

  private void ensureVoxelBuffer(long bytes, int[] dims) {
    bytes = Math.max(4, bytes);
    if (vox == null || voxCapacity < bytes) {
      memory.release(vox);
      vox = null;
      vox = memory.buffer(CL_MEM_READ_ONLY, bytes, null, name + " (" + dims[0] + "x" + dims[1] + "x" + dims[2] + " voxels)");
      voxCapacity = bytes;
    }
  }

  private void loadImage(float[] voxels, int[] dims) {
    long[] max = cl.image3dMax();
    for (int a = 0; a < 3; a++) {
      if (dims[a] > max[a]) {
        throw new IllegalArgumentException("brick of " + dims[0] + "x" + dims[1] + "x" + dims[2] + " voxels exceeds the device's 3D image "
            + "limit " + max[0] + "x" + max[1] + "x" + max[2] + ": import with a smaller --brick or use --sampler buffer");
      }
    }
    if (vox == null || this.dims[0] != dims[0] || this.dims[1] != dims[1] || this.dims[2] != dims[2]) {
      memory.release(vox);
      vox = null;
      cl_image_format format = new cl_image_format();
      format.image_channel_order = CL.CL_R;
      format.image_channel_data_type = CL.CL_FLOAT;
      cl_image_desc desc = new cl_image_desc();
      desc.image_type = CL.CL_MEM_OBJECT_IMAGE3D;
      desc.image_width = dims[0];
      desc.image_height = dims[1];
      desc.image_depth = dims[2];
      vox = memory.allocate(4L * dims[0] * dims[1] * dims[2], name + " (" + dims[0] + "x" + dims[1] + "x" + dims[2]
          + " voxels, image)", () -> CL.clCreateImage(cl.context(), CL_MEM_READ_ONLY, format, desc, null, null));
    }
    CL.clEnqueueWriteImage(queue, vox, CL_TRUE, new long[] {0, 0, 0}, new long[] {dims[0], dims[1], dims[2]}, 0, 0,
        Pointer.to(voxels), 0, null, null);
    System.arraycopy(dims, 0, this.dims, 0, 3);
  }

  /**
   * The skipping grid of a newly loaded brick ({@code voxels}, or {@code data} of {@code type}): the
   * ranges stored with it where they fit its cells, else computed where that pays
   * ({@link #computeCells}), else none (the kernel without cell tests).
   */
  private void loadCells(float[] voxels, byte[] data, DType type, int[] dims, CellRanges stored, double[][] tf) {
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
    uploadCellKeys(tf);
  }

  /**
   * Per cell the key the kernel compares (see raycast.cl, VOLMR_SKIP): an upper bound of its
   * samples for MIP, a lower bound for MinIP, 1 where the transfer function ({@code tf}) gives
   * every sample in it zero opacity for DVR; and whether testing them pays. After the n keys, for
   * the packets' leaps (packets.cl, distanceRun): each cell's {@link CellDistances} to the nearest
   * cell not leapable at a fixed level (MIP: the least key, which a packet's bound must reach;
   * MinIP: the greatest; DVR: not transparent), then the level, then 1 where packets leap so.
   */
  private void uploadCellKeys(double[][] tf) {
    int n = cells.cells();
    int len = 2 * n + 2;
    if (cellKeys.length < len) {
      cellKeys = new float[len];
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
          cellKeys[i] = tf != null
              && CellRanges.transparent(tf, CellRanges.widen(lo[i], mag, false), CellRanges.widen(hi[i], mag, true)) ? 1f : 0f;
          leapable += cellKeys[i] > 0 ? 1 : 0;
      }
    }
    // a constant brick: after its first sample a MIP or MinIP ray leaps every cell
    skipNow = leapable >= SKIP_WORTH * n || (projection != Projection.DVR && !(bmax > bmin));
    if (!skipNow) {
      return; // the kernel without cell tests reads no keys
    }
    float level = 0;
    if (projection == Projection.MIP || projection == Projection.MINIP) {
      level = cellKeys[0];
      for (int i = 1; i < n; i++) {
        level = projection == Projection.MIP ? Math.min(level, cellKeys[i]) : Math.max(level, cellKeys[i]);
      }
    }
    boolean[] open = new boolean[n];
    for (int i = 0; i < n; i++) {
      open[i] = projection == Projection.MIP ? cellKeys[i] <= level
          : projection == Projection.MINIP ? cellKeys[i] >= level : cellKeys[i] > 0;
    }
    CellDistances.chebyshev(open, cells.grid(), cellKeys, n);
    cellKeys[2 * n] = level;
    cellKeys[2 * n + 1] = leaps ? 1 : 0;
    long bytes = 4L * len;
    if (cellBuf == null || cellCapacity < bytes) {
      memory.release(cellBuf);
      cellBuf = null;
      cellBuf = memory.buffer(CL_MEM_READ_ONLY, bytes, null, "the skipping cells of " + name);
      cellCapacity = bytes;
    }
    CL.clEnqueueWriteBuffer(queue, cellBuf, CL_TRUE, 0, bytes, Pointer.to(cellKeys), 0, null, null);
  }
}
