package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.SplittableRandom;
import org.junit.jupiter.api.Test;

/** Brick counts, owned and stored regions, and index arithmetic of {@link BrickGrid}. */
class BrickGridTest {

  @Test
  void unevenEdgeBricks() {
    BrickGrid g = new BrickGrid(new int[] {100, 37, 1}, 37, 0);
    assertArrayEquals(new int[] {3, 1, 1}, g.counts());
    assertEquals(3, g.brickCount());
    assertArrayEquals(new int[] {0, 0, 0}, g.origin(0));
    assertArrayEquals(new int[] {37, 0, 0}, g.origin(1));
    assertArrayEquals(new int[] {74, 0, 0}, g.origin(2));
    assertArrayEquals(new int[] {37, 37, 1}, g.size(0));
    assertArrayEquals(new int[] {37, 37, 1}, g.size(1));
    assertArrayEquals(new int[] {26, 37, 1}, g.size(2));
    assertArrayEquals(new int[] {37, 37, 1}, g.brickSize(), "brick size is clamped to the dims");
  }

  @Test
  void perAxisBrickSizesAndXFastestIndex() {
    BrickGrid g = new BrickGrid(new int[] {10, 9, 7}, new int[] {4, 3, 5}, 1);
    assertArrayEquals(new int[] {3, 3, 2}, g.counts());
    assertEquals(18, g.brickCount());
    // brick (2, 1, 1): x fastest
    int b = g.index(2, 1, 1);
    assertEquals(2 + 3 * (1 + 3 * 1), b);
    assertArrayEquals(new int[] {2, 1, 1}, g.gridCoords(b));
    assertArrayEquals(new int[] {8, 3, 5}, g.origin(b));
    assertArrayEquals(new int[] {2, 3, 2}, g.size(b));
    assertArrayEquals(new int[] {7, 2, 4}, g.storedOrigin(b));
    assertArrayEquals(new int[] {3, 5, 3}, g.storedSize(b));
  }

  @Test
  void ghostsAreClampedAtTheVolumeEdges() {
    BrickGrid g = new BrickGrid(new int[] {100, 5, 5}, new int[] {37, 5, 5}, 2);
    assertArrayEquals(new int[] {0, 0, 0}, g.storedOrigin(0));
    assertArrayEquals(new int[] {39, 5, 5}, g.storedSize(0));
    assertArrayEquals(new int[] {35, 0, 0}, g.storedOrigin(1));
    assertArrayEquals(new int[] {41, 5, 5}, g.storedSize(1));
    assertArrayEquals(new int[] {72, 0, 0}, g.storedOrigin(2));
    assertArrayEquals(new int[] {28, 5, 5}, g.storedSize(2));
    assertEquals(2, g.ghost());

    // a ghost wider than the bricks reaches the volume's ends, no further
    BrickGrid wide = new BrickGrid(new int[] {10, 1, 1}, new int[] {3, 1, 1}, 5);
    assertArrayEquals(new int[] {0, 0, 0}, wide.storedOrigin(1));
    assertArrayEquals(new int[] {10, 1, 1}, wide.storedSize(1));
    assertArrayEquals(new int[] {4, 0, 0}, wide.storedOrigin(3));
    assertArrayEquals(new int[] {6, 1, 1}, wide.storedSize(3));
  }

  @Test
  void singleBrickWhenTheBrickExceedsTheVolume() {
    BrickGrid g = new BrickGrid(new int[] {5, 6, 7}, 64, 2);
    assertEquals(1, g.brickCount());
    assertArrayEquals(new int[] {5, 6, 7}, g.size(0));
    assertArrayEquals(new int[] {0, 0, 0}, g.storedOrigin(0));
    assertArrayEquals(new int[] {5, 6, 7}, g.storedSize(0));
  }

  @Test
  void ownedRegionsTileTheVolumeAndStoredRegionsAreGhostWidened() {
    SplittableRandom r = new SplittableRandom(31);
    for (int c = 0; c < 300; c++) {
      int[] dims = {1 + r.nextInt(30), 1 + r.nextInt(30), 1 + r.nextInt(30)};
      int[] bs = {1 + r.nextInt(12), 1 + r.nextInt(12), 1 + r.nextInt(12)};
      int ghost = r.nextInt(4);
      BrickGrid g = new BrickGrid(dims, bs, ghost);
      int[] counts = g.counts();
      for (int a = 0; a < 3; a++) {
        int b = Math.min(bs[a], dims[a]);
        assertEquals((dims[a] + b - 1) / b, counts[a], "count along " + a);
      }
      int[] owner = new int[dims[0] * dims[1] * dims[2]];
      java.util.Arrays.fill(owner, -1);
      for (int i = 0; i < g.brickCount(); i++) {
        int[] o = g.origin(i);
        int[] s = g.size(i);
        int[] so = g.storedOrigin(i);
        int[] ss = g.storedSize(i);
        for (int a = 0; a < 3; a++) {
          assertTrue(s[a] >= 1 && s[a] <= Math.min(bs[a], dims[a]), "case " + c + " brick " + i + " size");
          assertEquals(Math.max(0, o[a] - ghost), so[a], "stored origin");
          assertEquals(Math.min(dims[a], o[a] + s[a] + ghost), so[a] + ss[a], "stored end");
        }
        for (int z = o[2]; z < o[2] + s[2]; z++) {
          for (int y = o[1]; y < o[1] + s[1]; y++) {
            for (int x = o[0]; x < o[0] + s[0]; x++) {
              int v = x + dims[0] * (y + dims[1] * z);
              assertEquals(-1, owner[v], "case " + c + ": voxel (" + x + "," + y + "," + z + ") owned twice");
              owner[v] = i;
            }
          }
        }
      }
      for (int v = 0; v < owner.length; v++) {
        assertTrue(owner[v] >= 0, "case " + c + ": voxel " + v + " owned by no brick");
      }
    }
  }

  @Test
  void indexAndGridCoordsRoundTrip() {
    SplittableRandom r = new SplittableRandom(32);
    for (int c = 0; c < 100; c++) {
      int[] dims = {1 + r.nextInt(200), 1 + r.nextInt(200), 1 + r.nextInt(200)};
      BrickGrid g = new BrickGrid(dims, new int[] {1 + r.nextInt(20), 1 + r.nextInt(20), 1 + r.nextInt(20)}, 1);
      int[] n = g.counts();
      for (int k = 0; k < n[2]; k += 1 + r.nextInt(3)) {
        for (int j = 0; j < n[1]; j += 1 + r.nextInt(3)) {
          for (int i = 0; i < n[0]; i += 1 + r.nextInt(3)) {
            int idx = g.index(i, j, k);
            assertTrue(idx >= 0 && idx < g.brickCount());
            assertArrayEquals(new int[] {i, j, k}, g.gridCoords(idx));
          }
        }
      }
      for (int t = 0; t < 50; t++) {
        int idx = r.nextInt(g.brickCount());
        int[] ijk = g.gridCoords(idx);
        assertEquals(idx, g.index(ijk[0], ijk[1], ijk[2]));
      }
    }
  }

  @Test
  void accessorsReturnCopies() {
    int[] dims = {8, 8, 8};
    BrickGrid g = new BrickGrid(dims, 4, 1);
    dims[0] = 1;
    g.dims()[1] = 1;
    g.counts()[2] = 9;
    g.brickSize()[0] = 9;
    assertArrayEquals(new int[] {8, 8, 8}, g.dims());
    assertArrayEquals(new int[] {2, 2, 2}, g.counts());
    assertArrayEquals(new int[] {4, 4, 4}, g.brickSize());
  }

  @Test
  void badArgumentsAreRefusedWithTheValue() {
    IllegalArgumentException e;
    e = assertThrows(IllegalArgumentException.class, () -> new BrickGrid(new int[] {4, 4}, 2, 0));
    assertTrue(e.getMessage().contains("3 components"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class, () -> new BrickGrid(new int[] {4, 4, 4}, new int[] {2, 2}, 0));
    assertTrue(e.getMessage().contains("3 components"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class, () -> new BrickGrid(new int[] {4, 4, 4}, 2, -1));
    assertTrue(e.getMessage().contains("ghost") && e.getMessage().contains("-1"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class, () -> new BrickGrid(new int[] {4, 0, 4}, 2, 0));
    assertTrue(e.getMessage().contains("dims") && e.getMessage().contains("axis y"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class, () -> new BrickGrid(new int[] {4, 4, 4}, new int[] {2, 2, 0}, 0));
    assertTrue(e.getMessage().contains("brick size") && e.getMessage().contains("0"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class,
        () -> new BrickGrid(new int[] {1 << 20, 1 << 20, 1 << 20}, 1, 0));
    assertTrue(e.getMessage().contains("too many bricks"), e.getMessage());
    BrickGrid g = new BrickGrid(new int[] {10, 10, 10}, 5, 0);
    e = assertThrows(IllegalArgumentException.class, () -> g.gridCoords(8));
    assertTrue(e.getMessage().contains("8") && e.getMessage().contains("0..7"), e.getMessage());
    assertThrows(IllegalArgumentException.class, () -> g.origin(-1));
    assertThrows(IllegalArgumentException.class, () -> g.storedSize(8));
  }

  @Test
  void brickCountsAreComputedWithoutOverflowAndBoundedByWhatVolumeJsonHolds() {
    // (2^31 - 1 + 2 - 1) / 2 overflowed an int: the count came out negative and passed the bound
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> new BrickGrid(new int[] {Integer.MAX_VALUE, 1, 1}, 2, 1));
    assertTrue(e.getMessage().contains("make 1073741824 bricks (1073741824x1x1), more than the " + BrickGrid.MAX_BRICKS)
        && e.getMessage().contains("use a larger brick size") && !e.getMessage().contains("-"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class, () -> new BrickGrid(new int[] {1000, 401, 1}, 1, 1));
    assertTrue(e.getMessage().contains("make 401000 bricks"), e.getMessage());
    assertEquals(BrickGrid.MAX_BRICKS, new BrickGrid(new int[] {1000, 400, 1}, 1, 1).brickCount());
    // three counts of 2.5e8 make 1.6e25 bricks, past a long: the product wrapped to a count that passed the bound
    e = assertThrows(IllegalArgumentException.class, () -> new BrickGrid(new int[] {2_000_000_000, 2_000_000_000,
        2_000_000_000}, 8, 1));
    assertTrue(e.getMessage().contains("make 1.56e+25 bricks (250000000x250000000x250000000)"), e.getMessage());
    BrickGrid big = new BrickGrid(new int[] {Integer.MAX_VALUE, 1, 1}, Integer.MAX_VALUE / 4, 1);
    assertEquals(5, big.brickCount());
  }

  @Test
  void theMostBricksFitTheLargestVolumeJson() throws Exception {
    // every number of an entry at its longest: the bound on bricks keeps volume.json readable
    VolumeMeta m = new VolumeMeta();
    m.source = "x".repeat(4096);
    m.dims = new int[] {Integer.MAX_VALUE, Integer.MAX_VALUE, Integer.MAX_VALUE};
    m.spacing = new double[] {1.2345678901234567e-10, 1.2345678901234567e-10, 1.2345678901234567e-10};
    m.dtype = "float32";
    m.valueRange = new double[] {-1.2345678901234567e-300, 1.2345678901234567e300};
    m.brickSize = new int[] {Integer.MAX_VALUE, Integer.MAX_VALUE, Integer.MAX_VALUE};
    m.cellsFile = VolumeMeta.CELLS_FILE;
    m.cellEdge = 8;
    java.util.List<BrickInfo> bricks = new java.util.ArrayList<>();
    m.bricks = bricks;
    int base = m.toJson().getBytes(java.nio.charset.StandardCharsets.UTF_8).length;
    for (int k = 0; k < 2; k++) {
      BrickInfo b = new BrickInfo();
      b.index = Integer.MAX_VALUE;
      int n = -Integer.MAX_VALUE;
      b.grid = new int[] {n, n, n};
      b.origin = new int[] {n, n, n};
      b.size = new int[] {n, n, n};
      b.storedOrigin = new int[] {n, n, n};
      b.storedSize = new int[] {n, n, n};
      b.min = -1.2345678901234567e-300;
      b.max = -1.2345678901234567e300;
      b.crc32c = Long.MIN_VALUE;
      b.offset = Long.MIN_VALUE;
      b.length = Long.MIN_VALUE;
      b.cellsOffset = Long.MIN_VALUE;
      b.cellsCrc32c = Long.MIN_VALUE;
      bricks.add(b);
    }
    int two = m.toJson().getBytes(java.nio.charset.StandardCharsets.UTF_8).length;
    long perBrick = (two - base) / 2 + 1;
    assertTrue(base + perBrick * BrickGrid.MAX_BRICKS <= StrictJson.MAX_VOLUME_JSON_BYTES,
        perBrick + " bytes a brick, " + BrickGrid.MAX_BRICKS + " bricks");
  }
}
