package org.volmr.render;

/**
 * A frame's front-to-back order of the bricks ({@link DepthOrder}) and the nesting that DVR's
 * compositing follows in it, so that where a tile's over-operations happen (in a map task, before
 * the shuffle, or in the reducer) never changes their association, hence never the image's bits.
 *
 * <p>Orthographic frames are nested: the order runs slab by slab (bricks of one {@code k}), and
 * within a slab row by row (one {@code j, k}), each group contiguous in rank. A tile is composited
 * as {@code tile = S1 over S2 over ...}, each slab {@code S = R1 over R2 over ...}, each row
 * {@code R = b1 over b2 over ...}, every sequence folded from its front. Level 0 is the row, 1 the
 * slab, {@link #levels()} (2) the tile. Perspective frames are flat ({@code levels() == 0}): the
 * bricks are folded into the tile one by one, front to back.
 *
 * <p>A piece of a tile composited early carries the level of what it covers: one brick's fragment
 * or a prefix of a row (level 0, its front brick first in its row), whole rows (level 1: one
 * row, or the rows of a slab from its first), whole slabs (level 2: one slab, or the slabs from the
 * first). {@link TileCompositor} folds each piece in at its level, which gives the same floats as
 * folding the bricks it holds one by one.
 *
 * <p>A volume stored in Morton order is nested by boxes instead ({@link DepthOrder}): level
 * {@code l} is an aligned box of {@code 2^(l+1)} bricks a side, {@link #levels()} the bits per axis
 * of its grid; a piece is a prefix of a level-0 box, or whole boxes of a level below the one it carries.
 */
public final class CompositeOrder {
  /** Levels below the tile in a slab-and-row order: row and slab. */
  public static final int NESTED_LEVELS = 2;

  /**
   * Most levels below the tile any order has: a box order's (a volume stored in Morton order) are
   * the bits a brick's grid coordinate needs, at most 19 for {@code BrickGrid.MAX_BRICKS}.
   */
  public static final int MAX_LEVELS = 24;

  private final int[] rank;
  private final int[] brickAt;
  /** [level][rank]: the row (0) and slab (1) of the brick at each rank; null when flat. */
  private final int[][] group;

  CompositeOrder(int[] rank, int[][] groupOfBrick) {
    if (groupOfBrick != null && groupOfBrick.length > MAX_LEVELS) {
      throw new IllegalArgumentException(groupOfBrick.length + " compositing levels, more than " + MAX_LEVELS);
    }
    this.rank = rank;
    int n = rank.length;
    this.brickAt = new int[n];
    for (int b = 0; b < n; b++) {
      brickAt[rank[b]] = b;
    }
    if (groupOfBrick == null) {
      this.group = null;
    } else {
      this.group = new int[groupOfBrick.length][n];
      for (int l = 0; l < groupOfBrick.length; l++) {
        for (int b = 0; b < n; b++) {
          group[l][rank[b]] = groupOfBrick[l][b];
        }
      }
    }
  }

  /** Levels below the tile: above 0 for a nested (orthographic) order ({@link #NESTED_LEVELS} for slabs and rows), 0 for a flat one. */
  public int levels() {
    return group == null ? 0 : group.length;
  }

  /** Bricks in the order. */
  public int bricks() {
    return rank.length;
  }

  /** Front-to-back rank of {@code brick}. */
  public int rank(int brick) {
    return rank[brick];
  }

  /** The brick at {@code rank}. */
  public int brickAt(int rank) {
    return brickAt[rank];
  }

  /** rank[brick] (a copy). */
  public int[] ranks() {
    return rank.clone();
  }

  /**
   * The group at {@code level} (0 row, 1 slab; boxes in a box order; below {@link #levels()}) that the brick at
   * {@code rank} belongs to; a group's ranks are contiguous.
   */
  public int group(int level, int rank) {
    return group[level][rank];
  }
}
