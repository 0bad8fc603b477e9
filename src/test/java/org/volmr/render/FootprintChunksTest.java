package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.List;
import java.util.Random;
import org.junit.jupiter.api.Test;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * A brick's footprint cut into launches ({@link FootprintChunks}) covers every footprint pixel
 * exactly once, in tile-aligned rectangles of at most max(N, T^2) rays, one chunk when the
 * footprint fits, whole-width bands when a tile row fits; and {@link BrickRays} prepares the same
 * rays, bit for bit, for a pixel in any sub-rectangle as over the whole footprint.
 */
class FootprintChunksTest {
  @Test
  void chunksCoverTheFootprintOnceOnTileBoundsWithinTheBound() {
    Random rnd = new Random(20261216);
    int cases = 0;
    for (int k = 0; k < 3000; k++) {
      int tile = 1 + rnd.nextInt(k % 3 == 0 ? 4 : 40);
      int imageW = 1 + rnd.nextInt(300);
      int imageH = 1 + rnd.nextInt(300);
      int x0 = rnd.nextInt(imageW);
      int y0 = rnd.nextInt(imageH);
      int w = 1 + rnd.nextInt(imageW - x0);
      int h = 1 + rnd.nextInt(imageH - y0);
      long max = 1 + rnd.nextInt(rnd.nextBoolean() ? 200 : 20000);
      int[] fp = {x0, y0, w, h};
      List<int[]> chunks = FootprintChunks.of(fp, tile, max);
      String what = "footprint " + w + "x" + h + " at (" + x0 + "," + y0 + "), tile " + tile + ", max " + max;
      int[] cover = new int[w * h];
      long bound = Math.max(max, (long) tile * tile);
      int top = -1;
      int left = -1;
      for (int[] c : chunks) {
        assertTrue(c[2] > 0 && c[3] > 0, what + ": empty chunk");
        assertTrue((long) c[2] * c[3] <= bound, what + ": chunk " + c[2] + "x" + c[3] + " beyond max(N, T^2) = " + bound);
        // tile-aligned: every edge is the footprint's or on the tile grid
        assertTrue(c[0] == x0 || c[0] % tile == 0, what + ": left edge " + c[0]);
        assertTrue(c[1] == y0 || c[1] % tile == 0, what + ": top edge " + c[1]);
        assertTrue(c[0] + c[2] == x0 + w || (c[0] + c[2]) % tile == 0, what + ": right edge " + (c[0] + c[2]));
        assertTrue(c[1] + c[3] == y0 + h || (c[1] + c[3]) % tile == 0, what + ": bottom edge " + (c[1] + c[3]));
        // row by row, left to right
        assertTrue(c[1] > top || (c[1] == top && c[0] > left), what + ": chunk order");
        top = c[1];
        left = c[0];
        if ((long) Math.min(h, tile) * w <= max) {
          assertEquals(w, c[2], what + ": a tile row fits, so the chunks are whole-width bands");
        }
        for (int y = c[1]; y < c[1] + c[3]; y++) {
          for (int x = c[0]; x < c[0] + c[2]; x++) {
            assertTrue(x >= x0 && x < x0 + w && y >= y0 && y < y0 + h, what + ": pixel outside the footprint");
            cover[(y - y0) * w + (x - x0)]++;
          }
        }
      }
      for (int i = 0; i < cover.length; i++) {
        assertEquals(1, cover[i], what + ": pixel " + i + " covered " + cover[i] + " times");
      }
      if ((long) w * h <= max) {
        assertEquals(1, chunks.size(), what + ": the whole footprint fits one launch");
        assertArrayEquals(fp, chunks.get(0), what);
      } else {
        boolean oneTile = x0 / tile == (x0 + w - 1) / tile && y0 / tile == (y0 + h - 1) / tile;
        assertEquals(oneTile, chunks.size() == 1, what + ": more than one launch unless the footprint lies in one tile");
      }
      cases++;
    }
    assertEquals(3000, cases);
    assertEquals(List.of(), FootprintChunks.of(new int[] {3, 4, 0, 7}, 8, 10), "an off-screen footprint has no chunks");
  }

  @Test
  void aTinyBoundGivesOneTilePerChunkAndAMiddleOneBandsOfRows() {
    // footprint 100x70 at (5, 3) on tiles of 16: tile rows of 13, 16, 16, 16, 9 pixels
    int[] fp = {5, 3, 100, 70};
    List<int[]> single = FootprintChunks.of(fp, 16, 1);
    assertEquals(7 * 5, single.size(), "one chunk per tile met (7 columns, 5 rows)");
    assertArrayEquals(new int[] {5, 3, 11, 13}, single.get(0));
    assertArrayEquals(new int[] {96, 64, 9, 9}, single.get(single.size() - 1));
    List<int[]> bands = FootprintChunks.of(fp, 16, 3000);
    assertEquals(3, bands.size());
    assertArrayEquals(new int[] {5, 3, 100, 29}, bands.get(0), "two tile rows: 2900 rays");
    assertArrayEquals(new int[] {5, 32, 100, 16}, bands.get(1), "two more rows would make 3200");
    assertArrayEquals(new int[] {5, 48, 100, 25}, bands.get(2));
    List<int[]> runs = FootprintChunks.of(fp, 16, 700);
    assertArrayEquals(new int[] {5, 3, 43, 13}, runs.get(0), "a row of 1300 rays in runs of tiles: 43 x 13 = 559");
    assertArrayEquals(new int[] {48, 3, 48, 13}, runs.get(1));
    assertArrayEquals(new int[] {96, 3, 9, 13}, runs.get(2));
    assertArrayEquals(new int[] {5, 16, 43, 16}, runs.get(3), "688 rays");
  }

  @Test
  void badBoundsAreRefused() {
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> RenderKeys.maxRaysPerLaunch(k -> RenderKeys.MAX_RAYS_PER_LAUNCH.key().equals(k) ? "0" : null));
    assertEquals("volmr.render.max-rays-per-launch must lie in 1..268435456, got 0", e.getMessage());
    e = assertThrows(IllegalArgumentException.class,
        () -> RenderKeys.maxRaysPerLaunch(k -> RenderKeys.MAX_RAYS_PER_LAUNCH.key().equals(k) ? "1m" : null));
    assertEquals("volmr.render.max-rays-per-launch must be an integer, got '1m'", e.getMessage());
    assertEquals(512 * 512, RenderKeys.maxRaysPerLaunch(k -> null), "the default: a 512x512 frame in one launch per brick");
    assertThrows(IllegalArgumentException.class, () -> FootprintChunks.of(new int[] {0, 0, 4, 4}, 4, 0));
  }

  /**
   * The rays of a sub-rectangle are those of the whole footprint at the same pixels: start
   * positions, counts, per-ray steps, edge weights, previous-sample flags and depths, for
   * orthographic and perspective cameras.
   */
  @Test
  void subRectangleRaysAreTheWholeFootprintsBitForBit() {
    VolumeMeta meta = TestMetas.of(new int[] {37, 30, 34}, new int[] {13, 13, 13}, new double[] {1, 0.8, 1.3});
    Random rnd = new Random(7);
    int compared = 0;
    for (String camera : new String[] {"orthographic", "perspective"}) {
      SceneSpec s = new SceneSpec();
      s.projection = "average";
      s.camera = camera;
      s.view = "37,-21";
      s.width = 71;
      s.height = 57;
      s.step = 0.6;
      Scene scene = s.build();
      FrameGeometry g = new FrameGeometry(scene, 0, meta);
      for (BrickInfo b : meta.bricks) {
        BrickRays whole = new BrickRays().trackPrevious(Scene.boxLo(meta), Scene.boxHi(meta))
            .weightEdges(Scene.boxLo(meta), Scene.boxHi(meta)).compute(g, b);
        int[] fp = BrickRays.footprint(g, b);
        assertEquals(fp[0], whole.x0());
        assertEquals(fp[2] * fp[3], whole.rays());
        BrickRays part = new BrickRays().trackPrevious(Scene.boxLo(meta), Scene.boxHi(meta))
            .weightEdges(Scene.boxLo(meta), Scene.boxHi(meta));
        long samples = 0;
        for (int[] c : FootprintChunks.of(fp, 8, 1 + rnd.nextInt(300))) {
          part.compute(g, b, c[0], c[1], c[2], c[3]);
          samples += part.samples();
          assertArrayEquals(whole.step(), part.step());
          for (int y = 0; y < c[3]; y++) {
            for (int x = 0; x < c[2]; x++) {
              int i = y * c[2] + x;
              int j = (c[1] + y - fp[1]) * fp[2] + (c[0] + x - fp[0]);
              String what = camera + " brick " + b.index + " pixel (" + (c[0] + x) + "," + (c[1] + y) + ")";
              assertEquals(whole.counts()[j], part.counts()[i], what);
              assertEquals(whole.hasPrevious()[j], part.hasPrevious()[i], what);
              assertEquals(whole.depth(j, 1.5), part.depth(i, 1.5), 0, what);
              for (int a = 0; a < 3; a++) {
                assertEquals(whole.positions()[3 * j + a], part.positions()[3 * i + a], 0, what);
              }
              if (whole.perRayStep()) {
                for (int a = 0; a < 4; a++) {
                  assertEquals(whole.steps()[4 * j + a], part.steps()[4 * i + a], 0, what);
                }
              }
              for (int a = 0; a < 2; a++) {
                assertEquals(whole.edges()[2 * j + a], part.edges()[2 * i + a], 0, what);
              }
              compared++;
            }
          }
        }
        assertEquals(whole.samples(), samples, camera + " brick " + b.index + ": the chunks' samples add up");
      }
    }
    assertTrue(compared > 10000, "pixels compared: " + compared);
    SceneSpec small = new SceneSpec();
    small.width = 10;
    small.height = 10;
    FrameGeometry g = new FrameGeometry(small.build(), 0, meta);
    BrickRays r = new BrickRays();
    assertThrows(IllegalArgumentException.class, () -> r.compute(g, meta.bricks.get(0), 5, 0, 6, 4), "a rectangle beyond the image");
    assertEquals(4 * 6, r.compute(g, meta.bricks.get(0), 4, 0, 6, 4).rays());
  }
}
