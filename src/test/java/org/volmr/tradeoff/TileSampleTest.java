package org.volmr.tradeoff;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.Arrays;
import java.util.Random;
import org.junit.jupiter.api.Test;

/**
 * The error budget's tile sample: which pixels it draws, and that its estimate of a whole image's
 * RMSE is unbiased in the mean square and its upper bound covers the truth as often as it says.
 */
class TileSampleTest {
  @Test
  void drawsTwoTilesOfEachStratumAndAllOfAStratumOfTwo() {
    // 100x60: 13x8 tiles (the last column and the last row of tiles 4 pixels across), 4x2 strata of up to 4x4 tiles
    TileSample s = new TileSample(100, 60, 7);
    assertEquals(13 * 8, s.tiles());
    assertEquals(4 * 2 * 2, s.tilesDrawn(), "two tiles in each of the 4x2 strata");
    boolean[] m = s.mask();
    int marked = 0;
    for (boolean b : m) {
      marked += b ? 1 : 0;
    }
    assertEquals(s.pixels(), marked);
    assertTrue(marked > 16 * 16 && marked <= 16 * 64, "whole tiles, the edge ones smaller: " + marked);
    assertArrayEquals(m, new TileSample(100, 60, 7).mask(), "the same seed draws the same tiles");
    assertFalse(Arrays.equals(m, new TileSample(100, 60, 8).mask()), "another seed draws others");
    // a 16x8 image is one stratum of two tiles: both drawn, every pixel
    TileSample all = new TileSample(16, 8, 1);
    boolean[] every = new boolean[16 * 8];
    Arrays.fill(every, true);
    assertArrayEquals(every, all.mask());
  }

  @Test
  void withEveryTileDrawnTheEstimateIsTheRmseAndTheBoundEqualsIt() {
    TileSample all = new TileSample(16, 8, 3);
    Random r = new Random(5);
    float[] a = new float[16 * 8 * 3];
    float[] b = new float[a.length];
    for (int i = 0; i < a.length; i++) {
      a[i] = r.nextFloat();
      b[i] = r.nextFloat();
    }
    TileSample.Estimate e = all.estimate(a, b, 3, 2);
    double exact = ImageMetrics.rmse(a, b, 16, 8, 3) / 2;
    assertEquals(exact, e.relativeRmse, 1e-12);
    assertEquals(exact, e.normalBound, 1e-12);
  }

  /**
   * An image whose error sits on a ring (a silhouette's kind) and a blob, over 400 seeds: the mean of
   * the squared estimates is the true mean square within four standard errors of that mean (unbiased:
   * drawn tiles weighed by their stratum's size; unweighted, the edge strata's tiles would count as
   * much as the whole strata's); the normal bound alone covers the truth for fewer seeds than its
   * nominal 97.7 per cent (the error sits in few tiles), and the bound used, with the worst tile's, for all.
   */
  @Test
  void theEstimateIsUnbiasedAndTheBoundCoversTheTruth() {
    int w = 160;
    int h = 120;
    float[] test = new float[w * h];
    float[] ref = new float[w * h];
    Random r = new Random(11);
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < w; x++) {
        double rad = Math.hypot(x - 80, y - 60);
        double err = Math.abs(rad - 45) < 2 ? 0.2 : 0.01;
        if (Math.hypot(x - 120, y - 30) < 6) {
          err = 0.5;
        }
        test[y * w + x] = (float) (err * r.nextGaussian());
      }
    }
    double truth = ImageMetrics.rmse(test, ref, w, h, 1);
    int seeds = 400;
    double[] sq = new double[seeds];
    double meanSquare = 0;
    int covered = 0;
    int normalCovered = 0;
    for (int seed = 0; seed < seeds; seed++) {
      TileSample.Estimate e = new TileSample(w, h, seed).estimate(test, ref, 1, 1);
      sq[seed] = e.relativeRmse * e.relativeRmse;
      meanSquare += sq[seed] / seeds;
      covered += e.upperBound >= truth ? 1 : 0;
      normalCovered += e.normalBound >= truth ? 1 : 0;
      assertTrue(e.normalBound >= e.relativeRmse);
      assertEquals(Math.max(e.normalBound, e.worstTile), e.upperBound);
    }
    double var = 0;
    for (double v : sq) {
      var += (v - meanSquare) * (v - meanSquare) / (seeds - 1);
    }
    double se = Math.sqrt(var / seeds);
    assertEquals(truth * truth, meanSquare, 4 * se, "unbiased in the mean square (standard error " + se + ")");
    assertTrue(se < 0.05 * truth * truth, "the test tells a biased estimate apart: standard error " + se);
    System.out.println("tile sample: normal bound covers the truth for " + normalCovered + " of " + seeds + " seeds, the bound used "
        + covered);
    assertTrue(normalCovered < 0.95 * seeds, "normal bound alone: " + normalCovered + " of " + seeds);
    assertEquals(seeds, covered, "the bound used covers the truth for every seed");
  }
}
