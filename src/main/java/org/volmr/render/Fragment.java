package org.volmr.render;

/**
 * A rectangle of pixels in image coordinates ({@code x0, y0} top-left, {@code w x h}) that one
 * brick contributes to one screen tile, each pixel carrying only the channels its projection
 * needs (1 float for MIP, premultiplied RGBA for DVR), row-major, channels interleaved. The float
 * array is reused when large enough. A DVR fragment that a map task composited from several bricks
 * carries the {@link CompositeOrder} level of what it covers (0 for one brick's fragment).
 */
public final class Fragment {
  private int x0;
  private int y0;
  private int w;
  private int h;
  private int channels;
  private int level;
  private float[] data = new float[0];

  /** Resizes to the rectangle, at level 0; contents are undefined until written. */
  public void reset(int x0, int y0, int w, int h, int channels) {
    if (w < 0 || h < 0 || channels < 1) {
      throw new IllegalArgumentException("bad fragment shape " + w + "x" + h + "x" + channels);
    }
    this.x0 = x0;
    this.y0 = y0;
    this.w = w;
    this.h = h;
    this.channels = channels;
    this.level = 0;
    int n = w * h * channels;
    if (data.length < n) {
      data = new float[n];
    }
  }

  /** A copy holding exactly this fragment's pixels. */
  public Fragment copy() {
    Fragment f = new Fragment();
    f.reset(x0, y0, w, h, channels);
    f.level = level;
    System.arraycopy(data, 0, f.data, 0, floatCount());
    return f;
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

  /** What a DVR fragment covers in its frame's {@link CompositeOrder}: 0 a brick or a row's front, 1 rows, 2 slabs (boxes in a box order). */
  public int level() {
    return level;
  }

  public void setLevel(int level) {
    if (level < 0 || level > CompositeOrder.MAX_LEVELS) {
      throw new IllegalArgumentException("fragment level " + level + ": levels run 0.." + CompositeOrder.MAX_LEVELS);
    }
    this.level = level;
  }

  /** Pixel data; the first {@code w*h*channels} floats are valid. */
  public float[] data() {
    return data;
  }

  public int floatCount() {
    return w * h * channels;
  }

  @Override
  public String toString() {
    return w + "x" + h + "x" + channels + " at (" + x0 + "," + y0 + ")" + (level == 0 ? "" : " level " + level);
  }
}
