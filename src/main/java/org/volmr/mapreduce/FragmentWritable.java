package org.volmr.mapreduce;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import java.nio.ByteBuffer;
import org.apache.hadoop.io.Writable;

import org.volmr.render.Fragment;

/**
 * A {@link Fragment} as the shuffle carries it: shape (x0, y0, w, h, channels) and the floats,
 * big-endian; the channel count's upper 16 bits carry the fragment's compositing level
 * ({@link Fragment#level}, 0 for one brick's fragment). The wrapped fragment (and its array) is reused across {@link #readFields} calls.
 */
public final class FragmentWritable implements Writable {
  private Fragment fragment;
  /** The floats' bytes, reused between calls (big-endian, as ByteBuffer's default order). */
  private byte[] scratch = new byte[0];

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

  /** Bytes of the shape before the floats: x0, y0, w, h, channels. */
  public static final int HEADER_BYTES = 5 * 4;

  /** Bytes a fragment takes when serialised. */
  public static int serializedBytes(Fragment f) {
    return HEADER_BYTES + f.floatCount() * 4;
  }

  @Override
  public void write(DataOutput out) throws IOException {
    Fragment f = fragment;
    out.writeInt(f.x0());
    out.writeInt(f.y0());
    out.writeInt(f.width());
    out.writeInt(f.height());
    out.writeInt(f.channels() | f.level() << 16);
    int n = f.floatCount();
    byte[] buf = scratch(n);
    ByteBuffer.wrap(buf, 0, n * 4).asFloatBuffer().put(f.data(), 0, n);
    out.write(buf, 0, n * 4);
  }

  private byte[] scratch(int floats) {
    if (scratch.length < floats * 4) {
      scratch = new byte[floats * 4];
    }
    return scratch;
  }

  @Override
  public void readFields(DataInput in) throws IOException {
    int nx = in.readInt();
    int ny = in.readInt();
    int nw = in.readInt();
    int nh = in.readInt();
    int packed = in.readInt();
    int nc = packed & 0xFFFF;
    int level = packed >>> 16;
    if (nw < 0 || nh < 0 || nc < 1 || (long) nw * nh * nc > Integer.MAX_VALUE / 4) {
      throw new IOException("corrupt fragment: shape " + nw + "x" + nh + "x" + nc);
    }
    if (level > org.volmr.render.CompositeOrder.MAX_LEVELS) {
      throw new IOException("corrupt fragment: compositing level " + level);
    }
    fragment.reset(nx, ny, nw, nh, nc);
    fragment.setLevel(level);
    int n = fragment.floatCount();
    byte[] buf = scratch(n);
    in.readFully(buf, 0, n * 4);
    ByteBuffer.wrap(buf, 0, n * 4).asFloatBuffer().get(fragment.data(), 0, n);
  }

  @Override
  public String toString() {
    return fragment.toString();
  }
}
