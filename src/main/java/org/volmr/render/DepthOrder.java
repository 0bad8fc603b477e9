package org.volmr.render;

import java.util.Arrays;
import java.util.Comparator;
import org.volmr.scene.Camera;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Front-to-back rank of every brick for a frame, ties broken by brick index.
 *
 * <p>Orthographic: bricks sorted by the depth of their owned box's centre along the view direction
 * ({@code dot(centre, dir)}). For parallel rays through a regular grid this order holds for every
 * ray, edge bricks of smaller size included: along any ray, the bricks it crosses have increasing
 * centre depth.
 *
 * <p>Perspective: distance from the eye to brick centres is wrong for uneven edge bricks and for an
 * eye inside the volume. Instead each axis counts slabs away from the slab holding the eye: a ray
 * leaving the eye moves away from it along every axis, so along any ray that count never falls on
 * any axis and rises on the axis whose face it crosses. Sorting by the sum over the three axes
 * therefore orders every ray's bricks front to back, the eye inside a brick included.
 */
public final class DepthOrder {
  private DepthOrder() {}

  /** rank[brick] for a frame's camera. */
  public static int[] ranks(VolumeMeta meta, Camera camera) {
    if (!camera.isPerspective()) {
      return ranks(meta, camera.dir());
    }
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
    int n = meta.bricks.size();
    double[] depth = new double[n];
    Integer[] order = new Integer[n];
    for (int i = 0; i < n; i++) {
      BrickInfo b = meta.bricks.get(i);
      double d = 0;
      for (int a = 0; a < 3; a++) {
        double c = (b.origin[a] + 0.5 * b.size[a] - 0.5) * meta.spacing[a];
        d += c * dir[a];
      }
      depth[i] = d;
      order[i] = i;
    }
    Arrays.sort(order, Comparator.<Integer>comparingDouble(i -> depth[i]).thenComparingInt(i -> i));
    int[] rank = new int[n];
    for (int r = 0; r < n; r++) {
      rank[order[r]] = r;
    }
    return rank;
  }
}
