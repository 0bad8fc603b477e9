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
 * fragments of whole rows or slabs gives the same floats as those fragments one by one.
 */
public final class TileCompositor {
  private final Projection projection;
  private int x0;
  private int y0;
  private int w;
  private int h;
  private float[] acc = new float[0];
  /** The frame's order when DVR is nested, else null (everything folds into {@link #acc}). */
  private CompositeOrder order;
  /** Accumulators of the levels below the tile (row, slab), each with its group and touched box. */
  private final Level[] levels = {new Level(), new Level()};

  private static final class Level {
    float[] acc = new float[0];
    boolean open;
    int group;
    /** A rank in the open group, for the group above. */
    int rank;
    int bx0;
    int by0;
    int bx1;
    int by1;
  }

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
    this.x0 = x0;
    this.y0 = y0;
    this.w = w;
    this.h = h;
    int n = w * h * projection.channels();
    if (acc.length < n) {
      acc = new float[n];
    }
    Compositing.clear(projection, acc, w * h);
    this.order = projection == Projection.DVR && order != null && order.levels() > 0 ? order : null;
    if (this.order != null) {
      for (Level l : levels) {
        if (l.acc.length < n) {
          l.acc = new float[n];
        }
        java.util.Arrays.fill(l.acc, 0, n, 0f);
        l.open = false;
      }
    }
  }

  /** Adds the next fragment (behind all earlier ones for DVR), folded flat. */
  public void add(Fragment f) {
    if (order != null) {
      throw new IllegalStateException("a nested tile takes fragments with their ranks");
    }
    fold(acc, f);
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
      fold(acc, f);
      return;
    }
    int level = f.level();
    if (level < 0 || level > levels.length) {
      throw new IllegalArgumentException("fragment " + f + " has level " + level + ": levels run 0.." + levels.length);
    }
    for (int l = 0; l < levels.length; l++) {
      Level lv = levels[l];
      if (lv.open && (l < level || lv.group != order.group(l, rank))) {
        close(l);
      }
    }
    if (level == levels.length) {
      fold(acc, f);
      return;
    }
    Level lv = levels[level];
    if (!lv.open) {
      open(lv, order.group(level, rank), rank);
    }
    fold(lv.acc, f);
    lv.bx0 = Math.min(lv.bx0, f.x0() - x0);
    lv.by0 = Math.min(lv.by0, f.y0() - y0);
    lv.bx1 = Math.max(lv.bx1, f.x0() - x0 + f.width());
    lv.by1 = Math.max(lv.by1, f.y0() - y0 + f.height());
  }

  private void open(Level lv, int group, int rank) {
    lv.open = true;
    lv.group = group;
    lv.rank = rank;
    lv.bx0 = w;
    lv.by0 = h;
    lv.bx1 = 0;
    lv.by1 = 0;
  }

  /** Folds level {@code l}'s accumulator into the level above and empties it. */
  private void close(int l) {
    Level lv = levels[l];
    lv.open = false;
    if (lv.bx1 <= lv.bx0) {
      return;
    }
    float[] dst;
    if (l + 1 < levels.length) {
      Level up = levels[l + 1];
      if (!up.open) {
        open(up, order.group(l + 1, lv.rank), lv.rank);
      }
      up.bx0 = Math.min(up.bx0, lv.bx0);
      up.by0 = Math.min(up.by0, lv.by0);
      up.bx1 = Math.max(up.bx1, lv.bx1);
      up.by1 = Math.max(up.by1, lv.by1);
      dst = up.acc;
    } else {
      dst = acc;
    }
    float[] src = lv.acc;
    for (int y = lv.by0; y < lv.by1; y++) {
      for (int x = lv.bx0; x < lv.bx1; x++) {
        int i = y * w + x;
        Compositing.under(projection, dst, i, src, i);
        int o = 4 * i;
        src[o] = 0f;
        src[o + 1] = 0f;
        src[o + 2] = 0f;
        src[o + 3] = 0f;
      }
    }
  }

  private void fold(float[] dst, Fragment f) {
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
        Compositing.under(projection, dst, ty * w + tx, d, y * fw + x);
      }
    }
  }

  /** Writes the finished tile into {@code out}. */
  public void finish(Fragment out) {
    closeBelow(levels.length);
    int ch = projection.channels();
    out.reset(x0, y0, w, h, ch);
    System.arraycopy(acc, 0, out.data(), 0, w * h * ch);
  }

  /**
   * Writes what has been added, composited up to {@code level} (a piece for a later
   * {@link #add(Fragment, int)} at that level), into {@code out}, cropped to the pixels that
   * fragments covered; false (and {@code out} untouched) when none did. Nested DVR only.
   */
  public boolean finishPiece(int level, Fragment out) {
    if (order == null) {
      throw new IllegalStateException("pieces are made of nested DVR tiles");
    }
    if (level < 0 || level > levels.length) {
      throw new IllegalArgumentException("level " + level + ": levels run 0.." + levels.length);
    }
    closeBelow(level);
    float[] src;
    int bx0;
    int by0;
    int bx1;
    int by1;
    if (level < levels.length) {
      Level lv = levels[level];
      if (!lv.open) {
        return false;
      }
      src = lv.acc;
      bx0 = lv.bx0;
      by0 = lv.by0;
      bx1 = lv.bx1;
      by1 = lv.by1;
    } else {
      src = acc;
      bx0 = w;
      by0 = h;
      bx1 = 0;
      by1 = 0;
      for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++) {
          if (!Compositing.isEmpty(projection, acc, y * w + x)) {
            bx0 = Math.min(bx0, x);
            bx1 = Math.max(bx1, x + 1);
            by0 = Math.min(by0, y);
            by1 = y + 1;
          }
        }
      }
    }
    if (bx1 <= bx0 || by1 <= by0) {
      return false;
    }
    int cw = bx1 - bx0;
    out.reset(x0 + bx0, y0 + by0, cw, by1 - by0, 4);
    out.setLevel(level);
    float[] dst = out.data();
    for (int y = by0; y < by1; y++) {
      System.arraycopy(src, (y * w + bx0) * 4, dst, (y - by0) * cw * 4, cw * 4);
    }
    return true;
  }

  private void closeBelow(int level) {
    if (order == null) {
      return;
    }
    for (int l = 0; l < level; l++) {
      if (levels[l].open) {
        close(l);
      }
    }
  }
}
