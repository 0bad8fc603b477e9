package org.volmr.render;

import java.util.ArrayList;
import java.util.List;

/**
 * Cuts a brick's screen footprint into the rectangles one kernel launch renders, so that a map
 * task's per-ray arrays and device buffers stay bounded whatever the frame size
 * ({@link RenderKeys#MAX_RAYS_PER_LAUNCH}). Chunks are aligned to the global tile grid, so every
 * tile of the footprint lies in exactly one chunk and the fragment cut is the same as over the
 * whole footprint: the whole footprint when it has at most {@code maxRays} rays; else bands of
 * whole tile rows across the footprint, as many rows as fit; a tile row that alone has too many
 * rays in runs of whole tiles, as many as fit. One tile is the smallest chunk, so a chunk has at
 * most {@code max(maxRays, tileSize^2)} rays. Chunks come row by row, left to right.
 */
public final class FootprintChunks {
  private FootprintChunks() {}

  /**
   * The chunks (x0, y0, w, h) of footprint {@code fp} (x0, y0, w, h, inside the image) on tiles
   * of {@code tileSize} with at most {@code maxRays} rays each (or one tile); none for an empty
   * footprint.
   */
  public static List<int[]> of(int[] fp, int tileSize, long maxRays) {
    if (tileSize < 1) {
      throw new IllegalArgumentException("tile size must be >= 1, got " + tileSize);
    }
    if (maxRays < 1) {
      throw new IllegalArgumentException(RenderKeys.MAX_RAYS_PER_LAUNCH.key() + " must be >= 1, got " + maxRays);
    }
    List<int[]> out = new ArrayList<>();
    int fx0 = fp[0];
    int fy0 = fp[1];
    int fw = fp[2];
    int fh = fp[3];
    if (fw <= 0 || fh <= 0) {
      return out;
    }
    if ((long) fw * fh <= maxRays) {
      out.add(new int[] {fx0, fy0, fw, fh});
      return out;
    }
    int fx1 = fx0 + fw;
    int fy1 = fy0 + fh;
    int tx0 = fx0 / tileSize;
    int tx1 = (fx1 - 1) / tileSize;
    int ty0 = fy0 / tileSize;
    int ty1 = (fy1 - 1) / tileSize;
    int ty = ty0;
    while (ty <= ty1) {
      int top = Math.max(fy0, ty * tileSize);
      int end = ty;
      while (end < ty1 && (long) (bottom(end + 1, tileSize, fy1) - top) * fw <= maxRays) {
        end++;
      }
      int h = bottom(end, tileSize, fy1) - top;
      if ((long) h * fw <= maxRays) {
        out.add(new int[] {fx0, top, fw, h});
      } else {
        // one tile row alone has too many rays: runs of whole tiles along it
        int tx = tx0;
        while (tx <= tx1) {
          int left = Math.max(fx0, tx * tileSize);
          int last = tx;
          while (last < tx1 && (long) (bottom(last + 1, tileSize, fx1) - left) * h <= maxRays) {
            last++;
          }
          out.add(new int[] {left, top, bottom(last, tileSize, fx1) - left, h});
          tx = last + 1;
        }
      }
      ty = end + 1;
    }
    return out;
  }

  /** End (exclusive) of tile {@code t}'s pixels along one axis, clipped to the footprint's end {@code end}. */
  private static int bottom(int t, int tileSize, int end) {
    return (int) Math.min(end, (t + 1L) * tileSize);
  }
}
