package org.volmr.mapreduce;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.lib.input.FileSplit;

/** A split of whole bricks: the byte range of their records in the bricks file plus their indices. */
public final class BrickSplit extends FileSplit {
  private int[] bricks = new int[0];

  public BrickSplit() {}

  public BrickSplit(Path file, long start, long length, String[] hosts, int[] bricks) {
    super(file, start, length, hosts);
    this.bricks = bricks.clone();
  }

  /** Brick indices in file order. */
  public int[] bricks() {
    return bricks.clone();
  }

  @Override
  public void write(DataOutput out) throws IOException {
    super.write(out);
    out.writeInt(bricks.length);
    for (int b : bricks) {
      out.writeInt(b);
    }
  }

  @Override
  public void readFields(DataInput in) throws IOException {
    super.readFields(in);
    int n = in.readInt();
    bricks = new int[n];
    for (int i = 0; i < n; i++) {
      bricks[i] = in.readInt();
    }
  }

  @Override
  public String toString() {
    return super.toString() + " bricks " + (bricks.length == 0 ? "[]" : "[" + bricks[0] + ".." + bricks[bricks.length - 1] + "]");
  }
}
