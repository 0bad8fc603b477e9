package org.volmr.render;

import java.util.Arrays;
import java.util.Comparator;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Front-to-back rank of every brick for an orthographic view: bricks sorted by the depth of their
 * owned box's centre along the view direction ({@code dot(centre, dir)}), ties broken by brick
 * index. For parallel rays through a regular grid this order holds for every ray, edge bricks of
 * smaller size included: along any ray, the bricks it crosses have increasing centre depth.
 */
public final class DepthOrder {
  private DepthOrder() {}

  /** rank[brick] for view direction {@code dir}. */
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
