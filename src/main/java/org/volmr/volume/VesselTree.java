package org.volmr.volume;

import java.util.ArrayDeque;
import java.util.ArrayList;
import java.util.List;
import java.util.SplittableRandom;

/**
 * The {@code vessels} shape of {@link VolumeGenerator}: a tree of thin tubes grown from a seed, bright
 * on a zero background like an angiogram, about {@value #TARGET_FRACTION} of the voxels non-zero.
 *
 * <p>In normalised coordinates ([-1, 1] on each axis, {@link VolumeGenerator#coordinate}): a trunk of
 * radius {@value #TRUNK_RADIUS} starts at the bottom centre ({@code z = -0.9}) heading up; each branch
 * walks in steps of {@value #STEP}, its direction turned a little at random at each step, its radius
 * shrinking by {@value #TAPER} a step; with probability {@value #BRANCH_PROBABILITY} a step forks a
 * child of 0.75 of the radius heading off at a random angle. A branch turns back at 0.95 from the
 * box's centre and ends below radius {@value #MIN_RADIUS}; branches grow breadth-first until the tubes' summed volume reaches
 * {@value #TARGET_FRACTION} of the box (overlaps make the non-zero fraction a little less: about 1.05 %
 * from 64^3 to 256^3, VolumeGeneratorTest). A voxel's value is the largest over the segments of
 * {@code peak (1 - (d / r)^2)}, {@code d} its distance to the segment's axis, {@code r} the radius
 * there, {@code peak} a branch's brightness in [0.6, 1]; 0 outside every tube. The tree depends only
 * on the seed (the voxel counts only sample it), so every slice can be made on its own.
 */
final class VesselTree {
  static final double TARGET_FRACTION = 0.011;
  static final double TRUNK_RADIUS = 0.045;
  static final double MIN_RADIUS = 0.008;
  static final double STEP = 0.03;
  static final double TAPER = 0.996;
  static final double BRANCH_PROBABILITY = 0.1;
  /** Segments as {x0, y0, z0, x1, y1, z1, r0, r1, peak}. */
  private final double[][] segments;

  private VesselTree(double[][] segments) {
    this.segments = segments;
  }

  /** The tree grown from {@code seed}. */
  static VesselTree grow(long seed) {
    SplittableRandom rnd = new SplittableRandom(seed ^ 0x5eed7ee5L);
    List<double[]> out = new ArrayList<>();
    ArrayDeque<double[]> branches = new ArrayDeque<>(); // {x, y, z, dx, dy, dz, r, peak}
    branches.add(new double[] {0, 0, -0.9, 0, 0, 1, TRUNK_RADIUS, 1.0});
    double volume = 0;
    double target = TARGET_FRACTION * 8; // the box [-1, 1]^3
    while (!branches.isEmpty() && volume < target) {
      double[] b = branches.poll();
      double x = b[0], y = b[1], z = b[2], dx = b[3], dy = b[4], dz = b[5], r = b[6];
      double peak = b[7];
      while (r >= MIN_RADIUS && volume < target) {
        dx += 0.35 * (rnd.nextDouble() - 0.5);
        dy += 0.35 * (rnd.nextDouble() - 0.5);
        dz += 0.35 * (rnd.nextDouble() - 0.5);
        double n = Math.sqrt(dx * dx + dy * dy + dz * dz);
        dx /= n;
        dy /= n;
        dz /= n;
        double nx = x + STEP * dx, ny = y + STEP * dy, nz = z + STEP * dz;
        double nr = r * TAPER;
        if (Math.abs(nx) > 0.95 || Math.abs(ny) > 0.95 || Math.abs(nz) > 0.95) {
          // turned back at the box's edge
          dx = Math.abs(nx) > 0.95 ? -dx : dx;
          dy = Math.abs(ny) > 0.95 ? -dy : dy;
          dz = Math.abs(nz) > 0.95 ? -dz : dz;
          continue;
        }
        out.add(new double[] {x, y, z, nx, ny, nz, r, nr, peak});
        volume += Math.PI * r * r * STEP;
        x = nx;
        y = ny;
        z = nz;
        r = nr;
        if (rnd.nextDouble() < BRANCH_PROBABILITY) {
          double ex = rnd.nextDouble() - 0.5, ey = rnd.nextDouble() - 0.5, ez = rnd.nextDouble() - 0.5;
          double cp = 0.6 + 0.4 * rnd.nextDouble();
          branches.add(new double[] {x, y, z, dx + 1.5 * ex, dy + 1.5 * ey, dz + 1.5 * ez, 0.75 * r, cp});
        }
      }
    }
    return new VesselTree(out.toArray(new double[0][]));
  }

  /** The values of z-slice {@code z} of a volume of {@code dims}, x fastest, into {@code dst} (overwritten). */
  void slice(int[] dims, int z, double[] dst) {
    int nx = dims[0], ny = dims[1];
    java.util.Arrays.fill(dst, 0, nx * ny, 0.0);
    double cz = VolumeGenerator.coordinate(z, dims[2]);
    for (double[] s : segments) {
      double rmax = Math.max(s[6], s[7]);
      if (cz < Math.min(s[2], s[5]) - rmax || cz > Math.max(s[2], s[5]) + rmax) {
        continue;
      }
      int x0 = Math.max(0, index(Math.min(s[0], s[3]) - rmax, nx));
      int x1 = Math.min(nx - 1, index(Math.max(s[0], s[3]) + rmax, nx) + 1);
      int y0 = Math.max(0, index(Math.min(s[1], s[4]) - rmax, ny));
      int y1 = Math.min(ny - 1, index(Math.max(s[1], s[4]) + rmax, ny) + 1);
      double ax = s[3] - s[0], ay = s[4] - s[1], az = s[5] - s[2];
      double len2 = ax * ax + ay * ay + az * az;
      for (int y = y0; y <= y1; y++) {
        double cy = VolumeGenerator.coordinate(y, ny);
        for (int x = x0; x <= x1; x++) {
          double cx = VolumeGenerator.coordinate(x, nx);
          double px = cx - s[0], py = cy - s[1], pz = cz - s[2];
          double t = Math.max(0, Math.min(1, (px * ax + py * ay + pz * az) / len2));
          double qx = px - t * ax, qy = py - t * ay, qz = pz - t * az;
          double r = s[6] + t * (s[7] - s[6]);
          double q = (qx * qx + qy * qy + qz * qz) / (r * r);
          if (q < 1) {
            int i = y * nx + x;
            dst[i] = Math.max(dst[i], s[8] * (1 - q));
          }
        }
      }
    }
  }

  /** The voxel (of {@code n}) whose cell holds normalised coordinate {@code c}, unclamped. */
  private static int index(double c, int n) {
    return (int) Math.floor((c + 1) * n / 2);
  }
}
