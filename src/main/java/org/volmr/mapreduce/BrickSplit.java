package org.volmr.mapreduce;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.lib.input.FileSplit;

/**
 * A split of whole bricks: the byte range of their records in the bricks file plus their indices,
 * and, in a job over a series' timesteps, the timestep whose bricks file they are in.
 */
public final class BrickSplit extends FileSplit {
  private int[] bricks = new int[0];
  /** The series' timestep these bricks belong to, or -1 in a job that renders timestep 0 for every frame. */
  private int timestep = -1;

  public BrickSplit() {}

  public BrickSplit(Path file, long start, long length, String[] hosts, int[] bricks) {
    this(file, start, length, hosts, bricks, -1);
  }

  /** A split of timestep {@code timestep}'s bricks (-1: a job that is not over a series' timesteps). */
  public BrickSplit(Path file, long start, long length, String[] hosts, int[] bricks, int timestep) {
    super(file, start, length, hosts);
    this.bricks = bricks.clone();
    this.timestep = timestep;
  }

  /** The series' timestep of these bricks, or -1 where the job renders timestep 0 for every frame. */
  public int timestep() {
    return timestep;
  }

  /** The timestep whose bricks these are: {@link #timestep}, 0 where that is -1. */
  public int volumeTimestep() {
    return Math.max(0, timestep);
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
    out.writeInt(timestep);
  }

  @Override
  public void readFields(DataInput in) throws IOException {
    super.readFields(in);
    int n = in.readInt();
    bricks = new int[n];
    for (int i = 0; i < n; i++) {
      bricks[i] = in.readInt();
    }
    timestep = in.readInt();
  }

  @Override
  public String toString() {
    return super.toString() + (timestep >= 0 ? " timestep " + timestep : "") + " bricks " + (bricks.length == 0 ? "[]" : "[" + bricks[0] + ".." + bricks[bricks.length - 1] + "]");
  }
}
