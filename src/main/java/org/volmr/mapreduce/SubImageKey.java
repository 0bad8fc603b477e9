package org.volmr.mapreduce;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import org.apache.hadoop.io.WritableComparable;
import org.apache.hadoop.io.WritableComparator;

/**
 * Shuffle key of a fragment: (frame, screen tile, depth rank). The sort is by all three (so a
 * tile's fragments reach the reducer front to back); partitioning and grouping use (frame, tile)
 * only. Serialised as three big-endian ints with the sign bit flipped, so the raw bytes sort in
 * numeric order and {@link Comparator} needs no deserialisation.
 */
public final class SubImageKey implements WritableComparable<SubImageKey> {
  /** Serialised size in bytes. */
  public static final int BYTES = 12;
  /** Bytes of the (frame, tile) prefix used for grouping. */
  public static final int GROUP_BYTES = 8;

  private int frame;
  private int tile;
  private int depthRank;

  public SubImageKey() {}

  public SubImageKey(int frame, int tile, int depthRank) {
    set(frame, tile, depthRank);
  }

  public void set(int frame, int tile, int depthRank) {
    this.frame = frame;
    this.tile = tile;
    this.depthRank = depthRank;
  }

  public int frame() {
    return frame;
  }

  public int tile() {
    return tile;
  }

  public int depthRank() {
    return depthRank;
  }

  @Override
  public void write(DataOutput out) throws IOException {
    out.writeInt(frame ^ Integer.MIN_VALUE);
    out.writeInt(tile ^ Integer.MIN_VALUE);
    out.writeInt(depthRank ^ Integer.MIN_VALUE);
  }

  @Override
  public void readFields(DataInput in) throws IOException {
    frame = in.readInt() ^ Integer.MIN_VALUE;
    tile = in.readInt() ^ Integer.MIN_VALUE;
    depthRank = in.readInt() ^ Integer.MIN_VALUE;
  }

  @Override
  public int compareTo(SubImageKey o) {
    int c = Integer.compare(frame, o.frame);
    if (c == 0) {
      c = Integer.compare(tile, o.tile);
    }
    if (c == 0) {
      c = Integer.compare(depthRank, o.depthRank);
    }
    return c;
  }

  @Override
  public boolean equals(Object o) {
    return o instanceof SubImageKey && compareTo((SubImageKey) o) == 0;
  }

  @Override
  public int hashCode() {
    return (frame * 31 + tile) * 31 + depthRank;
  }

  @Override
  public String toString() {
    return "frame " + frame + " tile " + tile + " rank " + depthRank;
  }

  /** Raw sort comparator: byte order equals {@link #compareTo}. */
  public static final class Comparator extends WritableComparator {
    public Comparator() {
      super(SubImageKey.class);
    }

    @Override
    public int compare(byte[] b1, int s1, int l1, byte[] b2, int s2, int l2) {
      return compareBytes(b1, s1, BYTES, b2, s2, BYTES);
    }
  }

  /** Groups all depth ranks of one (frame, tile) into one reduce call. */
  public static final class GroupComparator extends WritableComparator {
    public GroupComparator() {
      super(SubImageKey.class);
    }

    @Override
    public int compare(byte[] b1, int s1, int l1, byte[] b2, int s2, int l2) {
      return compareBytes(b1, s1, GROUP_BYTES, b2, s2, GROUP_BYTES);
    }

    @Override
    @SuppressWarnings("rawtypes")
    public int compare(WritableComparable a, WritableComparable b) {
      SubImageKey x = (SubImageKey) a;
      SubImageKey y = (SubImageKey) b;
      int c = Integer.compare(x.frame, y.frame);
      return c != 0 ? c : Integer.compare(x.tile, y.tile);
    }
  }

  static {
    WritableComparator.define(SubImageKey.class, new Comparator());
  }
}
