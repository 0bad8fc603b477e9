package org.volmr.render;

import org.volmr.scene.Projection;

/**
 * Composites the fragments of one screen tile, given in front-to-back order, into the tile's
 * raw pixels: the reducer's (and the MIP combiner's) arithmetic.
 */
public final class TileCompositor {
  private final Projection projection;
  private int x0;
  private int y0;
  private int w;
  private int h;
  private float[] acc = new float[0];

  public TileCompositor(Projection projection) {
    this.projection = projection;
  }

  /** Starts a tile covering rectangle (x0, y0, w, h), all pixels empty. */
  public void begin(int x0, int y0, int w, int h) {
    this.x0 = x0;
    this.y0 = y0;
    this.w = w;
    this.h = h;
    int n = w * h * projection.channels();
    if (acc.length < n) {
      acc = new float[n];
    }
    Compositing.clear(projection, acc, w * h);
  }

  /** Adds the next fragment (behind all earlier ones for DVR). */
  public void add(Fragment f) {
    float[] d = f.data();
    int fw = f.width();
    for (int y = 0; y < f.height(); y++) {
      int ty = f.y0() + y - y0;
      if (ty < 0 || ty >= h) {
        throw new IllegalArgumentException("fragment " + f + " outside tile at (" + x0 + "," + y0 + ") " + w + "x" + h);
      }
      for (int x = 0; x < fw; x++) {
        int tx = f.x0() + x - x0;
        if (tx < 0 || tx >= w) {
          throw new IllegalArgumentException("fragment " + f + " outside tile at (" + x0 + "," + y0 + ") " + w + "x" + h);
        }
        Compositing.under(projection, acc, ty * w + tx, d, y * fw + x);
      }
    }
  }

  /** Writes the tile into {@code out}. */
  public void finish(Fragment out) {
    int ch = projection.channels();
    out.reset(x0, y0, w, h, ch);
    System.arraycopy(acc, 0, out.data(), 0, w * h * ch);
  }
}
