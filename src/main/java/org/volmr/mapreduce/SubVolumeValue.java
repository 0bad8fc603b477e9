package org.volmr.mapreduce;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import java.util.zip.CRC32C;
import org.apache.hadoop.io.Writable;
import org.volmr.volume.DType;

/**
 * One brick's stored voxels (ghosts included) in their stored dtype: little-endian, x fastest.
 * The voxel array is reused across {@link #readFields} calls when large enough.
 */
public final class SubVolumeValue implements Writable {
  private int brick;
  private DType dtype = DType.UINT8;
  private final int[] dims = new int[3];
  private byte[] data = new byte[0];
  private int length;

  public SubVolumeValue() {}

  public SubVolumeValue(int brick, DType dtype, int[] dims, byte[] data) {
    set(brick, dtype, dims, data, (int) ((long) dims[0] * dims[1] * dims[2] * dtype.bytes()));
  }

  public void set(int brick, DType dtype, int[] dims, byte[] data, int length) {
    long need = (long) dims[0] * dims[1] * dims[2] * dtype.bytes();
    if (need != length || length > data.length) {
      throw new IllegalArgumentException("brick " + brick + ": " + dims[0] + "x" + dims[1] + "x" + dims[2] + " "
          + dtype + " needs " + need + " bytes, got " + length);
    }
    this.brick = brick;
    this.dtype = dtype;
    System.arraycopy(dims, 0, this.dims, 0, 3);
    this.data = data;
    this.length = length;
  }

  public int brick() {
    return brick;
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

  /** Converts all voxels to float into {@code dst} (at least {@link #voxelCount()} long). */
  public void toFloats(float[] dst) {
    dtype.toFloats(data, 0, voxelCount(), dst, 0);
  }

  @Override
  public void write(DataOutput out) throws IOException {
    out.writeInt(brick);
    out.writeByte(dtype.ordinal());
    for (int d : dims) {
      out.writeInt(d);
    }
    out.writeInt(length);
    out.write(data, 0, length);
  }

  @Override
  public void readFields(DataInput in) throws IOException {
    brick = in.readInt();
    int t = in.readByte();
    if (t < 0 || t >= DType.values().length) {
      throw new IOException("brick record has unknown dtype code " + t);
    }
    dtype = DType.values()[t];
    for (int a = 0; a < 3; a++) {
      dims[a] = in.readInt();
    }
    int n = in.readInt();
    long need = (long) dims[0] * dims[1] * dims[2] * dtype.bytes();
    if (n < 0 || n != need) {
      throw new IOException("brick " + brick + " record holds " + n + " voxel bytes, its dims need " + need);
    }
    if (data.length < n) {
      data = new byte[n];
    }
    in.readFully(data, 0, n);
    length = n;
  }
}
