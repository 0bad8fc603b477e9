package org.volmr.mapreduce;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import org.apache.hadoop.io.Writable;

/**
 * A rectangle of pixels in image coordinates ({@code x0, y0} top-left, {@code w x h}), each
 * carrying only the channels its projection needs (1 float for MIP, premultiplied RGBA for DVR),
 * row-major, channels interleaved. The float array is reused across {@link #readFields} calls.
 */
public final class SubImageValue implements Writable {
  private int x0;
  private int y0;
  private int w;
  private int h;
  private int channels;
  private float[] data = new float[0];

  public SubImageValue() {}

  /** Resizes to the rectangle; contents are undefined until written. */
  public void reset(int x0, int y0, int w, int h, int channels) {
    if (w < 0 || h < 0 || channels < 1) {
      throw new IllegalArgumentException("bad fragment shape " + w + "x" + h + "x" + channels);
    }
    this.x0 = x0;
    this.y0 = y0;
    this.w = w;
    this.h = h;
    this.channels = channels;
    int n = w * h * channels;
    if (data.length < n) {
      data = new float[n];
    }
  }

  public int x0() {
    return x0;
  }

  public int y0() {
    return y0;
  }

  public int width() {
    return w;
  }

  public int height() {
    return h;
  }

  public int channels() {
    return channels;
  }

  /** Pixel data; the first {@code w*h*channels} floats are valid. */
  public float[] data() {
    return data;
  }

  public int floatCount() {
    return w * h * channels;
  }

  /** Bytes this value takes when serialised. */
  public int serializedBytes() {
    return 5 * 4 + floatCount() * 4;
  }

  @Override
  public void write(DataOutput out) throws IOException {
    out.writeInt(x0);
    out.writeInt(y0);
    out.writeInt(w);
    out.writeInt(h);
    out.writeInt(channels);
    int n = floatCount();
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
    reset(nx, ny, nw, nh, nc);
    int n = floatCount();
    byte[] buf = new byte[n * 4];
    in.readFully(buf);
    for (int i = 0, o = 0; i < n; i++, o += 4) {
      data[i] = Float.intBitsToFloat(((buf[o] & 0xff) << 24) | ((buf[o + 1] & 0xff) << 16)
          | ((buf[o + 2] & 0xff) << 8) | (buf[o + 3] & 0xff));
    }
  }

  @Override
  public String toString() {
    return w + "x" + h + "x" + channels + " at (" + x0 + "," + y0 + ")";
  }
}
