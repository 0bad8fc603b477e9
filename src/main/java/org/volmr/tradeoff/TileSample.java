package org.volmr.tradeoff;

import java.util.ArrayList;
import java.util.List;
import java.util.SplittableRandom;

/**
 * A stratified sample of an image's tiles, rendered at the image's own resolution, and the upper
 * confidence bound on the whole image's RMSE that the squared errors on the sampled tiles give.
 *
 * <p>Tiles are {@link #TILE} x {@link #TILE} pixels (smaller along the right and bottom edges);
 * strata are blocks of {@link #STRATUM} x {@link #STRATUM} tiles (fewer along the edges). In each
 * stratum {@link #PER_STRATUM} tiles are drawn without replacement by a generator seeded with
 * {@code seed} (all of them where the stratum has no more), so about one pixel in eight is
 * sampled. With {@code y_i} a tile's sum of squared differences over its pixels and channels,
 * {@code N_h} a stratum's tiles and {@code n_h} those drawn, the image's sum of squared
 * differences is estimated by {@code T = sum_h N_h / n_h sum_i y_i}, unbiased, with variance
 * estimated by {@code V = sum_h N_h^2 (1 - n_h / N_h) s_h^2 / n_h} ({@code s_h^2} the sample
 * variance of the drawn {@code y_i}); its one-sided normal bound is {@code sqrt((T + Z sqrt(V)) /
 * values)} with {@code Z} = {@link #Z} (nominally 97.7 per cent). Errors that sit in a few tiles (a
 * silhouette, one bright vessel) make that bound miss more often than it says (TileSampleTest
 * measures it), so the bound used is the larger of it and the worst-tile bound: the RMSE of the
 * worst drawn tile, as if every tile were as far off.
 */
public final class TileSample {
  public static final int TILE = 8;
  public static final int STRATUM = 4;
  public static final int PER_STRATUM = 2;
  public static final double Z = 2;

  public final int width;
  public final int height;
  private final boolean[] mask;
  /** Per stratum: its tile count N_h, then the drawn tiles' indices. */
  private final List<int[]> strata = new ArrayList<>();
  private final int tilesX;
  private int drawn;
  private int pixels;

  /** The sample of a {@code width} x {@code height} image drawn with {@code seed}. */
  public TileSample(int width, int height, long seed) {
    if (width < 1 || height < 1) {
      throw new IllegalArgumentException("image size must be positive, got " + width + "x" + height);
    }
    this.width = width;
    this.height = height;
    this.mask = new boolean[width * height];
    tilesX = (width + TILE - 1) / TILE;
    int tilesY = (height + TILE - 1) / TILE;
    SplittableRandom rnd = new SplittableRandom(seed);
    for (int sy = 0; sy < tilesY; sy += STRATUM) {
      for (int sx = 0; sx < tilesX; sx += STRATUM) {
        List<Integer> tiles = new ArrayList<>();
        for (int ty = sy; ty < Math.min(tilesY, sy + STRATUM); ty++) {
          for (int tx = sx; tx < Math.min(tilesX, sx + STRATUM); tx++) {
            tiles.add(ty * tilesX + tx);
          }
        }
        int n = Math.min(PER_STRATUM, tiles.size());
        int[] s = new int[1 + n];
        s[0] = tiles.size();
        for (int i = 0; i < n; i++) {
          // a partial Fisher-Yates shuffle: n distinct tiles
          int j = i + rnd.nextInt(tiles.size() - i);
          Integer t = tiles.get(j);
          tiles.set(j, tiles.get(i));
          tiles.set(i, t);
          s[1 + i] = t;
          markTile(t);
        }
        drawn += n;
        strata.add(s);
      }
    }
  }

  private void markTile(int t) {
    int x0 = (t % tilesX) * TILE;
    int y0 = (t / tilesX) * TILE;
    for (int y = y0; y < Math.min(height, y0 + TILE); y++) {
      for (int x = x0; x < Math.min(width, x0 + TILE); x++) {
        mask[y * width + x] = true;
        pixels++;
      }
    }
  }

  /** Which pixels the sample holds (row-major, one per pixel); a copy. */
  public boolean[] mask() {
    return mask.clone();
  }

  /** Tiles drawn. */
  public int tilesDrawn() {
    return drawn;
  }

  /** Tiles in the image. */
  public int tiles() {
    return tilesX * ((height + TILE - 1) / TILE);
  }

  /** Pixels the drawn tiles hold. */
  public int pixels() {
    return pixels;
  }

  /** The values of {@code img} (row-major, {@code ch} channels) on the sampled pixels, in order. */
  public float[] sampled(float[] img, int ch) {
    float[] out = new float[pixels * ch];
    int k = 0;
    for (int i = 0; i < mask.length; i++) {
      if (mask[i]) {
        System.arraycopy(img, i * ch, out, k, ch);
        k += ch;
      }
    }
    return out;
  }

  /** The estimate of the whole image's RMSE and its upper bounds, all divided by a peak. */
  public static final class Estimate {
    public final double relativeRmse;
    /** The stratified estimate's one-sided normal bound. */
    public final double normalBound;
    /** The worst drawn tile's RMSE. */
    public final double worstTile;
    /** The larger of the two bounds. */
    public final double upperBound;

    Estimate(double relativeRmse, double normalBound, double worstTile) {
      this.relativeRmse = relativeRmse;
      this.normalBound = normalBound;
      this.worstTile = worstTile;
      this.upperBound = Math.max(normalBound, worstTile);
    }
  }

  /**
   * The estimate for {@code test} against {@code ref}, both whole images ({@code ch} channels; only
   * the sampled pixels of {@code ref} are read), divided by {@code peak}.
   */
  public Estimate estimate(float[] test, float[] ref, int ch, double peak) {
    int n = width * height * ch;
    if (test.length != n || ref.length != n) {
      throw new IllegalArgumentException("images must hold " + width + "x" + height + "x" + ch + " = " + n + " values, got "
          + test.length + " and " + ref.length);
    }
    double total = 0;
    double var = 0;
    double worst = 0;
    for (int[] s : strata) {
      int nh = s.length - 1;
      double[] y = new double[nh];
      double sum = 0;
      for (int i = 0; i < nh; i++) {
        y[i] = tileSse(s[1 + i], test, ref, ch);
        sum += y[i];
        worst = Math.max(worst, y[i] / (tileValues(s[1 + i]) * ch));
      }
      double bigN = s[0];
      total += bigN / nh * sum;
      if (nh > 1 && nh < bigN) {
        double mean = sum / nh;
        double ss = 0;
        for (double v : y) {
          ss += (v - mean) * (v - mean);
        }
        var += bigN * bigN * (1 - nh / bigN) * (ss / (nh - 1)) / nh;
      }
    }
    return new Estimate(Math.sqrt(total / n) / peak, Math.sqrt((total + Z * Math.sqrt(var)) / n) / peak, Math.sqrt(worst) / peak);
  }

  /** Pixels in tile {@code t}. */
  private int tileValues(int t) {
    int x0 = (t % tilesX) * TILE;
    int y0 = (t / tilesX) * TILE;
    return (Math.min(width, x0 + TILE) - x0) * (Math.min(height, y0 + TILE) - y0);
  }

  private double tileSse(int t, float[] test, float[] ref, int ch) {
    int x0 = (t % tilesX) * TILE;
    int y0 = (t / tilesX) * TILE;
    double s = 0;
    for (int y = y0; y < Math.min(height, y0 + TILE); y++) {
      for (int x = x0; x < Math.min(width, x0 + TILE); x++) {
        int base = (y * width + x) * ch;
        for (int c = 0; c < ch; c++) {
          double d = (double) test[base + c] - ref[base + c];
          s += d * d;
        }
      }
    }
    return s;
  }
}
