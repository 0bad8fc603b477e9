package org.volmr.render;

import org.volmr.scene.Projection;

/**
 * Composites the fragments of one screen tile, given in front-to-back order, into the tile's
 * raw pixels: the reducer's (and the MIP combiner's) arithmetic, and a map task's when it
 * composites its own bricks' DVR fragments before the shuffle.
 *
 * <p>DVR with a nested {@link CompositeOrder} keeps one accumulator per level (row, slab, tile):
 * a fragment of rank {@code r} and level {@code L} first closes the open groups below {@code L} and
 * those that {@code r} does not belong to (each folded into the level above), then is folded into
 * level {@code L}'s accumulator (opened empty when closed). Folding a level's accumulator into an
 * empty one copies it exactly ({@code 0 + 1 * x}), so a piece that a map task composited from
 * fragments of whole rows or slabs gives the same floats as those fragments one by one; and so
 * closing a group into a level nothing has reached yet hands its buffer up instead of folding it
 * (the buffers trade places), which keeps a lone fragment's cost that of one fold.
 */
public final class TileCompositor {
  private final Projection projection;
  private int x0;
  private int y0;
  private int w;
  private int h;
  /** The frame's order when DVR is nested, else null (everything folds into the tile's accumulator). */
  private CompositeOrder order;
  /**
   * Accumulators: [0] row, [1] slab, [top] the tile (the only one when flat); a box order has
   * one per level of boxes below the tile. A closed level's buffer is all zeros; all have the
   * same length.
   */
  private float[][] acc = new float[CompositeOrder.NESTED_LEVELS + 1][0];
  private boolean[] open = new boolean[CompositeOrder.NESTED_LEVELS + 1];
  private int[] group = new int[CompositeOrder.NESTED_LEVELS + 1];
  /** A rank in the open group, for the group above. */
  private int[] rank = new int[CompositeOrder.NESTED_LEVELS + 1];
  /** Touched box per level, tile-relative: x0, y0, x1, y1. */
  private int[][] box = new int[CompositeOrder.NESTED_LEVELS + 1][4];
  /** The tile's level: the order's levels when nested, {@link CompositeOrder#NESTED_LEVELS} when flat. */
  private int top = CompositeOrder.NESTED_LEVELS;

  public TileCompositor(Projection projection) {
    this.projection = projection;
  }

  /** Starts a tile covering rectangle (x0, y0, w, h), all pixels empty, fragments folded flat. */
  public void begin(int x0, int y0, int w, int h) {
    begin(x0, y0, w, h, null);
  }

  /**
   * Starts a tile whose fragments come with ranks in {@code order} ({@link #add(Fragment, int)});
   * DVR follows the order's nesting, other projections ignore it.
   */
  public void begin(int x0, int y0, int w, int h, CompositeOrder order) {
    for (int l = 0; l < top; l++) {
      if (open[l]) {
        zero(l); // a previous tile left it open (in its own tile's geometry): the invariant wants zeros
      }
    }
    this.x0 = x0;
    this.y0 = y0;
    this.w = w;
    this.h = h;
    this.order = projection == Projection.DVR && order != null && order.levels() > 0 ? order : null;
    int n = w * h * projection.channels();
    int levels = this.order != null ? this.order.levels() : CompositeOrder.NESTED_LEVELS;
    if (acc.length != levels + 1 || acc[levels].length < n) {
      // fresh buffers (zeros) for another nesting depth or a larger tile
      int len = Math.max(n, acc[acc.length - 1].length);
      top = levels;
      acc = new float[levels + 1][len];
      open = new boolean[levels + 1];
      group = new int[levels + 1];
      rank = new int[levels + 1];
      box = new int[levels + 1][4];
    }
    if (this.order != null) {
      // the whole buffer: it may trade places with a level's, which must be zeros throughout
      java.util.Arrays.fill(acc[top], 0f);
    } else {
      Compositing.clear(projection, acc[top], w * h);
    }
    open[top] = false;
    reset(top);
  }

  private void reset(int l) {
    box[l][0] = w;
    box[l][1] = h;
    box[l][2] = 0;
    box[l][3] = 0;
  }

  /** Adds the next fragment (behind all earlier ones for DVR), folded flat. */
  public void add(Fragment f) {
    if (order != null) {
      throw new IllegalStateException("a nested tile takes fragments with their ranks");
    }
    fold(top, f);
  }

  /**
   * Adds the next fragment, of depth rank {@code rank} (front-to-back order: each call's rank is
   * above the previous one's), at its {@link Fragment#level()}.
   */
  public void add(Fragment f, int rank) {
    if (order == null) {
      if (f.level() != 0) {
        throw new IllegalArgumentException("fragment " + f + " of level " + f.level() + " in a flat tile");
      }
      fold(top, f);
      return;
    }
    int level = f.level();
    if (level < 0 || level > top) {
      throw new IllegalArgumentException("fragment " + f + " has level " + level + ": levels run 0.." + top);
    }
    for (int l = 0; l < top; l++) {
      if (open[l] && (l < level || group[l] != order.group(l, rank))) {
        close(l);
      }
    }
    if (level < top && !open[level]) {
      openLevel(level, order.group(level, rank), rank);
    }
    fold(level, f);
  }

  private void openLevel(int l, int g, int r) {
    open[l] = true;
    group[l] = g;
    rank[l] = r;
    reset(l);
  }

  /** Folds level {@code l}'s accumulator into the level above (or hands its buffer up) and closes it. */
  private void close(int l) {
    open[l] = false;
    int[] b = box[l];
    if (b[2] <= b[0]) {
      return;
    }
    int up = l + 1;
    boolean upEmpty = up == top ? !open[top] : !open[up];
    if (up < top && !open[up]) {
      openLevel(up, order.group(up, rank[l]), rank[l]);
    }
    open[top] |= up == top;
    int[] ub = box[up];
    if (upEmpty) {
      // the level above holds nothing (zeros): folding would copy, so the buffers trade places
      float[] t = acc[up];
      acc[up] = acc[l];
      acc[l] = t;
      System.arraycopy(b, 0, ub, 0, 4);
      reset(l);
      return;
    }
    ub[0] = Math.min(ub[0], b[0]);
    ub[1] = Math.min(ub[1], b[1]);
    ub[2] = Math.max(ub[2], b[2]);
    ub[3] = Math.max(ub[3], b[3]);
    float[] src = acc[l];
    float[] dst = acc[up];
    for (int y = b[1]; y < b[3]; y++) {
      int i = 4 * (y * w + b[0]);
      int end = 4 * (y * w + b[2]);
      for (; i < end; i += 4) {
        float t = 1f - dst[i + 3];
        dst[i] += t * src[i];
        dst[i + 1] += t * src[i + 1];
        dst[i + 2] += t * src[i + 2];
        dst[i + 3] += t * src[i + 3];
      }
      java.util.Arrays.fill(src, 4 * (y * w + b[0]), end, 0f);
    }
    reset(l);
  }

  /** Zeros level {@code l}'s touched box and closes it. */
  private void zero(int l) {
    int[] b = box[l];
    for (int y = b[1]; y < b[3]; y++) {
      java.util.Arrays.fill(acc[l], 4 * (y * w + b[0]), 4 * (y * w + b[2]), 0f);
    }
    open[l] = false;
    reset(l);
  }

  /** Folds {@code f} behind what level {@code l} holds. */
  private void fold(int l, Fragment f) {
    int fx = f.x0() - x0;
    int fy = f.y0() - y0;
    int fw = f.width();
    int fh = f.height();
    if (fx < 0 || fy < 0 || fx + fw > w || fy + fh > h) {
      throw new IllegalArgumentException("fragment " + f + " outside tile at (" + x0 + "," + y0 + ") " + w + "x" + h);
    }
    if (fw == 0 || fh == 0) {
      return;
    }
    int[] b = box[l];
    b[0] = Math.min(b[0], fx);
    b[1] = Math.min(b[1], fy);
    b[2] = Math.max(b[2], fx + fw);
    b[3] = Math.max(b[3], fy + fh);
    if (l == top) {
      open[top] = true;
    }
    float[] d = f.data();
    float[] dst = acc[l];
    if (projection == Projection.DVR) {
      for (int y = 0; y < fh; y++) {
        int i = 4 * ((fy + y) * w + fx);
        int s = 4 * y * fw;
        for (int x = 0; x < fw; x++, i += 4, s += 4) {
          float t = 1f - dst[i + 3];
          dst[i] += t * d[s];
          dst[i + 1] += t * d[s + 1];
          dst[i + 2] += t * d[s + 2];
          dst[i + 3] += t * d[s + 3];
        }
      }
      return;
    }
    for (int y = 0; y < fh; y++) {
      for (int x = 0; x < fw; x++) {
        Compositing.under(projection, dst, (fy + y) * w + fx + x, d, y * fw + x);
      }
    }
  }

  /** Writes the finished tile into {@code out}. */
  public void finish(Fragment out) {
    closeBelow(top);
    int ch = projection.channels();
    out.reset(x0, y0, w, h, ch);
    System.arraycopy(acc[top], 0, out.data(), 0, w * h * ch);
  }

  /**
   * Writes what has been added, composited up to {@code level} (a piece for a later
   * {@link #add(Fragment, int)} at that level), into {@code out}, cropped to the box that fragments
   * covered; false (and {@code out} untouched) when none did. Nested DVR only.
   */
  public boolean finishPiece(int level, Fragment out) {
    if (order == null) {
      throw new IllegalStateException("pieces are made of nested DVR tiles");
    }
    if (level < 0 || level > top) {
      throw new IllegalArgumentException("level " + level + ": levels run 0.." + top);
    }
    closeBelow(level);
    int[] b = box[level];
    if (!open[level] || b[2] <= b[0] || b[3] <= b[1]) {
      return false;
    }
    int cw = b[2] - b[0];
    out.reset(x0 + b[0], y0 + b[1], cw, b[3] - b[1], 4);
    out.setLevel(level);
    float[] src = acc[level];
    float[] dst = out.data();
    for (int y = b[1]; y < b[3]; y++) {
      System.arraycopy(src, (y * w + b[0]) * 4, dst, (y - b[1]) * cw * 4, cw * 4);
    }
    if (level < top) {
      zero(level);
    }
    return true;
  }

  private void closeBelow(int level) {
    if (order == null) {
      return;
    }
    for (int l = 0; l < level; l++) {
      if (open[l]) {
        close(l);
      }
    }
  }
}
