package org.volmr.mapreduce;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import java.util.Arrays;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.lib.input.FileSplit;

/**
 * A split of whole bricks: the byte range of their records in the bricks file plus their indices,
 * and, in a job over a series' timesteps, the timestep whose bricks file they are in. A series'
 * split may hold the same run of bricks in several timesteps ({@link SeriesSplits}): one part per
 * timestep, each that timestep's bricks of the run (culled for its frame), in frame order; its file
 * and start are its first part's, its length the bytes of every part's records.
 */
public final class BrickSplit extends FileSplit {
  /** Per part, the series' timestep (-1 in a job that renders timestep 0 for every frame: one part). */
  private int[] timesteps = {-1};
  /** Per part, its brick indices in file order. */
  private int[][] bricks = {new int[0]};
  /** The part the task works on now (not written: each task's own), for its error messages. */
  private int working;

  public BrickSplit() {}

  public BrickSplit(Path file, long start, long length, String[] hosts, int[] bricks) {
    this(file, start, length, hosts, bricks, -1);
  }

  /** A split of timestep {@code timestep}'s bricks (-1: a job that is not over a series' timesteps). */
  public BrickSplit(Path file, long start, long length, String[] hosts, int[] bricks, int timestep) {
    this(file, start, length, hosts, new int[] {timestep}, new int[][] {bricks});
  }

  /** A split of several timesteps' bricks: part {@code p} is timestep {@code timesteps[p]}'s bricks {@code bricks[p]}. */
  public BrickSplit(Path file, long start, long length, String[] hosts, int[] timesteps, int[][] bricks) {
    super(file, start, length, hosts);
    if (timesteps.length == 0 || timesteps.length != bricks.length) {
      throw new IllegalArgumentException("a split needs one brick list per timestep, got " + timesteps.length
          + " timesteps and " + bricks.length + " brick lists");
    }
    this.timesteps = timesteps.clone();
    this.bricks = new int[bricks.length][];
    for (int p = 0; p < bricks.length; p++) {
      this.bricks[p] = bricks[p].clone();
    }
  }

  /** How many timesteps' bricks this split holds (1 outside a series). */
  public int parts() {
    return timesteps.length;
  }

  /** Part {@code p}'s series timestep, or -1 where the job renders timestep 0 for every frame. */
  public int timestep(int p) {
    return timesteps[p];
  }

  /** The timestep whose bricks part {@code p} holds: {@link #timestep(int)}, 0 where that is -1. */
  public int volumeTimestep(int p) {
    return Math.max(0, timesteps[p]);
  }

  /** Part {@code p}'s brick indices in file order. */
  public int[] bricks(int p) {
    return bricks[p].clone();
  }

  /** The part of timestep {@code volumeTimestep} ({@link #volumeTimestep(int)}), or -1 where the split holds none. */
  public int partOf(int volumeTimestep) {
    for (int p = 0; p < timesteps.length; p++) {
      if (volumeTimestep(p) == volumeTimestep) {
        return p;
      }
    }
    return -1;
  }

  /** The series' timestep of a split of one part, or -1 where the job renders timestep 0 for every frame. */
  public int timestep() {
    return timesteps[0];
  }

  /** The timestep whose bricks a split of one part holds. */
  public int volumeTimestep() {
    return volumeTimestep(0);
  }

  /** Brick indices: a split of one part's in file order; of several, every part's, ascending. */
  public int[] bricks() {
    if (bricks.length == 1) {
      return bricks[0].clone();
    }
    return Arrays.stream(bricks).flatMapToInt(Arrays::stream).distinct().sorted().toArray();
  }

  /** Says that the task now reads or renders part {@code p} (its errors name that part's timestep). */
  void working(int p) {
    working = p;
  }

  /** The series' timestep the task works on now ({@link #working}), or -1 outside a series. */
  int workingTimestep() {
    return timesteps[working];
  }

  @Override
  public void write(DataOutput out) throws IOException {
    super.write(out);
    out.writeInt(timesteps.length);
    for (int p = 0; p < timesteps.length; p++) {
      out.writeInt(timesteps[p]);
      out.writeInt(bricks[p].length);
      for (int b : bricks[p]) {
        out.writeInt(b);
      }
    }
  }

  @Override
  public void readFields(DataInput in) throws IOException {
    super.readFields(in);
    int parts = in.readInt();
    timesteps = new int[parts];
    bricks = new int[parts][];
    for (int p = 0; p < parts; p++) {
      timesteps[p] = in.readInt();
      int n = in.readInt();
      bricks[p] = new int[n];
      for (int i = 0; i < n; i++) {
        bricks[p][i] = in.readInt();
      }
    }
    working = 0;
  }

  @Override
  public String toString() {
    int[] b = bricks();
    String steps = timesteps[0] < 0 ? "" : parts() == 1 ? " timestep " + timesteps[0]
        : " timesteps " + TaskErrors.ranges(timesteps);
    return super.toString() + steps + " bricks " + (b.length == 0 ? "[]" : "[" + b[0] + ".." + b[b.length - 1] + "]");
  }
}
