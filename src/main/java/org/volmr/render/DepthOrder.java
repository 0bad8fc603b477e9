package org.volmr.render;

import java.util.Arrays;
import java.util.Comparator;
import org.volmr.scene.Camera;
import org.volmr.volume.BrickOrder;
import org.volmr.volume.VolumeMeta;

/**
 * Front-to-back rank of every brick for a frame, ties broken by brick index.
 *
 * <p>Orthographic: the grid's bricks slab by slab ({@code k}), row by row ({@code j}) within a slab,
 * brick by brick ({@code i}) within a row, each axis walked in the direction the view moves along
 * it ({@code dir[a] >= 0}: increasing index). A parallel ray moves monotonically along every axis
 * of a rectilinear grid, edge bricks of smaller size included, so the bricks it crosses come in
 * increasing rank; and each slab and each row is a contiguous run of ranks, which
 * {@link CompositeOrder} nests DVR's compositing by (so a map task holding whole rows or slabs can
 * composite them before the shuffle without changing a bit). Earlier orders sorted by the depth of
 * the bricks' centres, which is valid too but scatters a slab's bricks.
 *
 * <p>Perspective: distance from the eye to brick centres is wrong for uneven edge bricks and for an
 * eye inside the volume. Instead each axis counts slabs away from the slab holding the eye: a ray
 * leaving the eye moves away from it along every axis, so along any ray that count never falls on
 * any axis and rises on the axis whose face it crosses. Sorting by the sum over the three axes
 * therefore orders every ray's bricks front to back, the eye inside a brick included.
 *
 * <p>A volume stored in Morton order ({@link BrickOrder}) is nested by boxes instead of slabs and
 * rows for orthographic views (its runs of records, a split's bricks, are boxes): its images agree
 * with the raster store's within float rounding, not bit for bit, since the over-operations
 * associate differently; they are the same bits whatever the splits, as the slab and row nesting's are.
 */
public final class DepthOrder {
  private DepthOrder() {}

  /** rank[brick] for a frame's camera. */
  public static int[] ranks(VolumeMeta meta, Camera camera) {
    return order(meta, camera).ranks();
  }

  /** The frame's order and nesting: nested for orthographic cameras, flat for perspective ones. */
  public static CompositeOrder order(VolumeMeta meta, Camera camera) {
    if (!camera.isPerspective()) {
      return order(meta, camera.dir());
    }
    return new CompositeOrder(perspectiveRanks(meta, camera), null);
  }

  private static int[] perspectiveRanks(VolumeMeta meta, Camera camera) {
    double[] eye = camera.eye();
    int[] counts = meta.grid().counts();
    int[] bs = meta.grid().brickSize();
    int[] eyeSlab = new int[3];
    for (int a = 0; a < 3; a++) {
      // owned boxes start at (origin - 0.5) * spacing: slab i covers [(i*B - 0.5) s, ((i+1)*B - 0.5) s)
      double v = Math.floor((eye[a] / meta.spacing[a] + 0.5) / bs[a]);
      eyeSlab[a] = (int) Math.max(-1, Math.min(counts[a], v));
    }
    int n = meta.bricks.size();
    long[] key = new long[n];
    Integer[] order = new Integer[n];
    for (int i = 0; i < n; i++) {
      int[] g = meta.bricks.get(i).grid;
      key[i] = Math.abs(g[0] - eyeSlab[0]) + Math.abs(g[1] - eyeSlab[1]) + Math.abs(g[2] - eyeSlab[2]);
      order[i] = i;
    }
    Arrays.sort(order, Comparator.<Integer>comparingLong(i -> key[i]).thenComparingInt(i -> i));
    int[] rank = new int[n];
    for (int r = 0; r < n; r++) {
      rank[order[r]] = r;
    }
    return rank;
  }

  /** rank[brick] for an orthographic view along {@code dir}. */
  public static int[] ranks(VolumeMeta meta, double[] dir) {
    return order(meta, dir).ranks();
  }

  /**
   * The nested order of an orthographic view along {@code dir}: slabs and rows, or for a volume
   * stored in Morton order ({@link BrickOrder}) its boxes.
   */
  public static CompositeOrder order(VolumeMeta meta, double[] dir) {
    int[] c = meta.grid().counts();
    int n = meta.bricks.size();
    if (n != c[0] * c[1] * c[2]) {
      throw new IllegalArgumentException("volume lists " + n + " bricks, its grid has " + c[0] * c[1] * c[2]);
    }
    if (BrickOrder.isMorton(meta.brickOrder)) {
      return boxes(c, dir);
    }
    int[] rank = new int[n];
    int[][] group = new int[CompositeOrder.NESTED_LEVELS][n];
    for (int b = 0; b < n; b++) {
      int[] g = meta.bricks.get(b).grid;
      int i = dir[0] >= 0 ? g[0] : c[0] - 1 - g[0];
      int j = dir[1] >= 0 ? g[1] : c[1] - 1 - g[1];
      int k = dir[2] >= 0 ? g[2] : c[2] - 1 - g[2];
      rank[b] = i + c[0] * (j + c[1] * k);
      group[0][b] = j + c[1] * k;
      group[1][b] = k;
    }
    return new CompositeOrder(rank, group);
  }

  /**
   * The box nesting of a grid stored in Morton order: ranks by Morton code with each axis the view
   * walks downwards flipped, so the bricks of every aligned box of 2^(l+1) bricks a side (clipped
   * to the grid) are one contiguous run, the group at level {@code l}. Sibling boxes come in the
   * order of their Morton digit, which grows along every axis the view moves along, so a parallel
   * ray meets its bricks in increasing rank (as a k-d tree walked near side first). At least one
   * level: the top one (the whole grid) is folded into the empty tile, which copies it.
   */
  private static CompositeOrder boxes(int[] counts, double[] dir) {
    long[] code = BrickOrder.codes(counts, new boolean[] {dir[0] < 0, dir[1] < 0, dir[2] < 0});
    int[] seq = BrickOrder.byCode(code);
    int n = seq.length;
    int[] rank = new int[n];
    for (int r = 0; r < n; r++) {
      rank[seq[r]] = r;
    }
    int levels = Math.max(1, BrickOrder.bits(counts));
    int[][] group = new int[levels][n];
    for (int l = 0; l < levels; l++) {
      int shift = 3 * (l + 1);
      int id = 0;
      for (int r = 0; r < n; r++) {
        if (r > 0 && code[seq[r]] >>> shift != code[seq[r - 1]] >>> shift) {
          id++;
        }
        group[l][seq[r]] = id;
      }
    }
    return new CompositeOrder(rank, group);
  }
}
