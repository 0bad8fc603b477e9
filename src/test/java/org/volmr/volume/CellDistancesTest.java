package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertEquals;

import java.util.Random;
import org.junit.jupiter.api.Test;

/**
 * Each cell's distance to the nearest cell a ray may not leap, along the largest axis, is the one
 * a search over every pair of cells finds (grids of uneven edges, sparse and dense blocked cells),
 * 0 on blocked cells, and {@link CellDistances#MAX} where no cell is blocked.
 */
class CellDistancesTest {
  @Test
  void theLeastLargestAxisDistanceToABlockedCell() {
    Random rnd = new Random(20261224);
    int cases = 0;
    for (int[] g : new int[][] {{1, 1, 1}, {9, 9, 9}, {17, 5, 3}, {4, 11, 7}}) {
      for (double blocked : new double[] {0, 0.02, 0.3, 1}) {
        int n = g[0] * g[1] * g[2];
        boolean[] open = new boolean[n];
        for (int i = 0; i < n; i++) {
          open[i] = rnd.nextDouble() >= blocked;
        }
        float[] out = new float[n + 3];
        CellDistances.chebyshev(open, g, out, 3);
        for (int i = 0; i < n; i++) {
          int want = CellDistances.MAX;
          for (int j = 0; j < n; j++) {
            if (!open[j]) {
              int dx = Math.abs(i % g[0] - j % g[0]);
              int dy = Math.abs(i / g[0] % g[1] - j / g[0] % g[1]);
              int dz = Math.abs(i / (g[0] * g[1]) - j / (g[0] * g[1]));
              want = Math.min(want, Math.max(dx, Math.max(dy, dz)));
            }
          }
          assertEquals(want, out[3 + i], "cell " + i + " of grid " + g[0] + "x" + g[1] + "x" + g[2] + ", blocked " + blocked);
        }
        assertEquals(0f, out[0]);
        cases++;
      }
    }
    assertEquals(16, cases);
  }
}
