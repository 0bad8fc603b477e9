package org.volmr.store;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import org.apache.hadoop.io.Writable;
import org.apache.hadoop.io.WritableName;
import org.volmr.volume.Brick;
import org.volmr.volume.DType;

/**
 * A record of {@code bricks.seq}: one {@link Brick} as a Writable (index, dtype code, stored dims,
 * byte count, voxel bytes). The brick's array is reused across {@link #readFields} calls. The
 * record length is checked against the dims before anything is allocated.
 */
public final class BrickRecord implements Writable {
  static {
    // volumes imported before the store layer existed name their value class by its old name
    WritableName.addName(BrickRecord.class, "org.volmr.mapreduce.SubVolumeValue");
  }

  private final Brick brick;
  private DType expectedType;
  private int[] expectedDims;

  public BrickRecord() {
    this(new Brick());
  }

  public BrickRecord(Brick brick) {
    this.brick = brick;
  }

  /**
   * Makes the next {@link #readFields} refuse, before it allocates, a record whose dtype or stored
   * dims are not these (the reader knows them from volume.json); null for any.
   */
  void expect(DType dtype, int[] dims) {
    this.expectedType = dtype;
    this.expectedDims = dims;
  }

  public Brick get() {
    return brick;
  }

  @Override
  public void write(DataOutput out) throws IOException {
    out.writeInt(brick.index());
    out.writeByte(brick.dtype().ordinal());
    for (int d : brick.dims()) {
      out.writeInt(d);
    }
    out.writeInt(brick.length());
    out.write(brick.data(), 0, brick.length());
  }

  @Override
  public void readFields(DataInput in) throws IOException {
    int index = in.readInt();
    int t = in.readByte();
    if (t < 0 || t >= DType.values().length) {
      throw new IOException("brick record " + index + " has unknown dtype code " + t);
    }
    DType dtype = DType.values()[t];
    int[] dims = new int[3];
    for (int a = 0; a < 3; a++) {
      dims[a] = in.readInt();
      if (dims[a] < 1) {
        throw new IOException("brick record " + index + " has dimension " + dims[a] + " on axis " + a);
      }
    }
    if (expectedDims != null && (dtype != expectedType || !java.util.Arrays.equals(dims, expectedDims))) {
      throw new IOException("brick record " + index + " holds " + dims[0] + "x" + dims[1] + "x" + dims[2] + " " + dtype.id()
          + " voxels, volume.json says " + expectedDims[0] + "x" + expectedDims[1] + "x" + expectedDims[2] + " "
          + expectedType.id());
    }
    int n = in.readInt();
    long need = Brick.bytesFor(dtype, dims);
    if (n < 0 || n != need) {
      throw new IOException("brick " + index + " record holds " + n + " voxel bytes, its dims need " + need);
    }
    in.readFully(brick.reset(index, dtype, dims), 0, n);
  }
}
