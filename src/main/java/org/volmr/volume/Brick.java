package org.volmr.volume;

import java.util.zip.CRC32C;

/**
 * One brick's stored voxels (ghosts included) in their stored dtype, little-endian, x fastest:
 * the plain data every layer passes around (the store's record and the job's map input wrap it).
 * The byte array may be longer than the voxels and is reused by readers.
 */
public final class Brick {
  private int index;
  private DType dtype = DType.UINT8;
  private final int[] dims = new int[3];
  private byte[] data = new byte[0];
  private int length;
  private final CellRanges cells = new CellRanges();
  private boolean hasCells;
  private short[] labels = new short[0];
  private boolean hasLabels;

  public Brick() {}

  public Brick(int index, DType dtype, int[] dims, byte[] data) {
    set(index, dtype, dims, data, byteCount(dtype, dims));
  }

  /** Bytes the voxels of a brick of {@code dims} take in {@code dtype}. */
  public static long bytesFor(DType dtype, int[] dims) {
    return (long) dims[0] * dims[1] * dims[2] * dtype.bytes();
  }

  private static int byteCount(DType dtype, int[] dims) {
    long n = bytesFor(dtype, dims);
    if (n > Integer.MAX_VALUE - 8) {
      throw new IllegalArgumentException("a brick of " + dims[0] + "x" + dims[1] + "x" + dims[2] + " " + dtype
          + " takes " + n + " bytes, more than one array holds");
    }
    return (int) n;
  }

  public void set(int index, DType dtype, int[] dims, byte[] data, int length) {
    long need = bytesFor(dtype, dims);
    if (need != length || length > data.length) {
      throw new IllegalArgumentException("brick " + index + ": " + dims[0] + "x" + dims[1] + "x" + dims[2] + " " + dtype
          + " needs " + need + " bytes, got " + length);
    }
    this.index = index;
    this.dtype = dtype;
    System.arraycopy(dims, 0, this.dims, 0, 3);
    this.data = data;
    this.length = length;
    this.hasCells = false;
    this.hasLabels = false;
  }

  /**
   * Makes room for a brick of {@code dims} in {@code dtype} (reusing the array when large enough)
   * and returns the array to fill; its first {@link #length()} bytes are the voxels.
   */
  public byte[] reset(int index, DType dtype, int[] dims) {
    int n = byteCount(dtype, dims);
    if (data.length < n) {
      data = new byte[n];
    }
    this.index = index;
    this.dtype = dtype;
    System.arraycopy(dims, 0, this.dims, 0, 3);
    this.length = n;
    this.hasCells = false;
    this.hasLabels = false;
    return data;
  }

  /**
   * The brick's cell ranges over its stored numbers, as the importer stored them beside the bricks
   * (read with the brick), or null where the volume has none or they were not read; a new
   * {@link #set} or {@link #reset} drops them.
   */
  public CellRanges cells() {
    return hasCells ? cells : null;
  }

  /** Ranges to fill for this brick's cells ({@link #cells()} returns them once {@link #cellsRead()}). */
  public CellRanges cellsToFill() {
    hasCells = false;
    return cells;
  }

  /** Marks the ranges of {@link #cellsToFill()} as read. */
  public void cellsRead() {
    hasCells = true;
  }

  /**
   * The brick's label map (unsigned 16-bit labels, one per stored voxel, x fastest, ghosts
   * included) as the importer stored it beside the voxels, or null where the volume has none or it
   * was not read; a new {@link #set} or {@link #reset} drops it. Read a label as {@code l & 0xffff}.
   */
  public short[] labels() {
    return hasLabels ? labels : null;
  }

  /** An array of at least {@link #voxelCount()} labels to fill; {@link #labels()} returns it once {@link #labelsRead()}. */
  public short[] labelsToFill() {
    hasLabels = false;
    if (labels.length < voxelCount()) {
      labels = new short[voxelCount()];
    }
    return labels;
  }

  /** Marks the labels of {@link #labelsToFill()} as read. */
  public void labelsRead() {
    hasLabels = true;
  }

  public int index() {
    return index;
  }

  public DType dtype() {
    return dtype;
  }

  /** Stored voxels per axis (ghosts included). */
  public int[] dims() {
    return dims.clone();
  }

  public int voxelCount() {
    return dims[0] * dims[1] * dims[2];
  }

  /** The voxel bytes; only the first {@link #length()} are valid. */
  public byte[] data() {
    return data;
  }

  public int length() {
    return length;
  }

  public long crc32c() {
    CRC32C crc = new CRC32C();
    crc.update(data, 0, length);
    return crc.getValue();
  }

  /** Converts all voxels to float into {@code dst} (at least {@link #voxelCount()} long), in stored units. */
  public void toFloats(float[] dst) {
    dtype.toFloats(data, 0, voxelCount(), dst, 0);
  }

  @Override
  public String toString() {
    return "brick " + index + " (" + dims[0] + "x" + dims[1] + "x" + dims[2] + " " + dtype + ")";
  }
}
