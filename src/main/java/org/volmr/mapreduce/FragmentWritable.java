package org.volmr.mapreduce;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import org.apache.hadoop.io.Writable;

import org.volmr.render.Fragment;

/**
 * A {@link Fragment} as the shuffle carries it: shape (x0, y0, w, h, channels) and the floats,
 * big-endian. The wrapped fragment (and its array) is reused across {@link #readFields} calls.
 */
public final class FragmentWritable implements Writable {
  private Fragment fragment;

  public FragmentWritable() {
    this(new Fragment());
  }

  public FragmentWritable(Fragment fragment) {
    this.fragment = fragment;
  }

  public Fragment get() {
    return fragment;
  }

  /** Wraps {@code f} (for writing without a copy). */
  public FragmentWritable set(Fragment f) {
    this.fragment = f;
    return this;
  }

  /** Bytes a fragment takes when serialised. */
  public static int serializedBytes(Fragment f) {
    return 5 * 4 + f.floatCount() * 4;
  }

  @Override
  public void write(DataOutput out) throws IOException {
    Fragment f = fragment;
    out.writeInt(f.x0());
    out.writeInt(f.y0());
    out.writeInt(f.width());
    out.writeInt(f.height());
    out.writeInt(f.channels());
    int n = f.floatCount();
    float[] data = f.data();
    byte[] buf = new byte[n * 4];
    for (int i = 0, o = 0; i < n; i++, o += 4) {
      int b = Float.floatToRawIntBits(data[i]);
      buf[o] = (byte) (b >>> 24);
      buf[o + 1] = (byte) (b >>> 16);
      buf[o + 2] = (byte) (b >>> 8);
      buf[o + 3] = (byte) b;
    }
    out.write(buf);
  }

  @Override
  public void readFields(DataInput in) throws IOException {
    int nx = in.readInt();
    int ny = in.readInt();
    int nw = in.readInt();
    int nh = in.readInt();
    int nc = in.readInt();
    if (nw < 0 || nh < 0 || nc < 1 || (long) nw * nh * nc > Integer.MAX_VALUE / 4) {
      throw new IOException("corrupt fragment: shape " + nw + "x" + nh + "x" + nc);
    }
    fragment.reset(nx, ny, nw, nh, nc);
    int n = fragment.floatCount();
    float[] data = fragment.data();
    byte[] buf = new byte[n * 4];
    in.readFully(buf);
    for (int i = 0, o = 0; i < n; i++, o += 4) {
      data[i] = Float.intBitsToFloat(((buf[o] & 0xff) << 24) | ((buf[o + 1] & 0xff) << 16)
          | ((buf[o + 2] & 0xff) << 8) | (buf[o + 3] & 0xff));
    }
  }

  @Override
  public String toString() {
    return fragment.toString();
  }
}
