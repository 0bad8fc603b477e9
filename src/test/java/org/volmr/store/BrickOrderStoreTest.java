package org.volmr.store;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.LabelMaps;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.BrickOrder;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * A store imported in Morton order against the same source imported in raster order: every brick
 * index names the same brick (geometry, range, CRC32C, voxels, cell ranges, labels), only the
 * records' offsets differ, and they follow the Morton sequence; volume.json records the order, and a
 * store without the field (every store imported before it) is raster.
 */
class BrickOrderStoreTest {
  @TempDir
  static java.nio.file.Path tmp;

  private static final Configuration CONF = new Configuration();
  private static final int[] DIMS = {29, 21, 18};
  private static Path rasterDir;
  private static Path mortonDir;
  private static VolumeMeta raster;
  private static VolumeMeta morton;

  private static VolumeMeta importAs(String order, Path dir) throws IOException {
    ArraySource labels = new ArraySource(DIMS, new double[] {1, 1, 1}, DType.UINT16, LabelMaps.random(DIMS, 5));
    return new BrickImporter(CONF).withLabels(labels).withBrickOrder(order)
        .importVolume(ArraySource.randomInt(DIMS, DType.UINT16, 17), new int[] {4, 5, 6}, 2, dir);
  }

  @BeforeAll
  static void importBoth() throws IOException {
    rasterDir = new Path(tmp.resolve("raster").toUri());
    mortonDir = new Path(tmp.resolve("morton").toUri());
    raster = importAs(BrickOrder.RASTER, rasterDir);
    morton = importAs(BrickOrder.MORTON, mortonDir);
  }

  @Test
  void volumeJsonRecordsTheOrderAndRasterStaysWithoutIt() throws IOException {
    String m = Files.readString(tmp.resolve("morton").resolve(VolumeMeta.META_FILE), StandardCharsets.UTF_8);
    String r = Files.readString(tmp.resolve("raster").resolve(VolumeMeta.META_FILE), StandardCharsets.UTF_8);
    assertTrue(m.contains("\"brickOrder\" : \"morton\""), m.substring(0, Math.min(600, m.length())));
    assertTrue(!r.contains("brickOrder"), "a raster store's volume.json is as before: no brickOrder");
    assertEquals(BrickOrder.MORTON, VolumeStore.readMeta(CONF, mortonDir).brickOrder);
    assertNull(VolumeStore.readMeta(CONF, rasterDir).brickOrder);
    try (var files = Files.list(tmp.resolve("morton"))) {
      assertTrue(files.noneMatch(p -> p.getFileName().toString().contains("raster")), "no raster copy left behind");
    }
  }

  @Test
  void everyIndexNamesTheSameBrickAndRecordsFollowTheMortonSequence() throws IOException {
    assertEquals(raster.bricks.size(), morton.bricks.size());
    int[] seq = morton.storageSequence();
    assertArrayEquals(BrickOrder.sequence(BrickOrder.MORTON, morton.grid().counts()), seq);
    assertTrue(seq[1] != 1 || seq[2] != 2, "the Morton sequence is not index order here");
    for (int p = 1; p < seq.length; p++) {
      BrickInfo prev = morton.bricks.get(seq[p - 1]);
      assertEquals(prev.offset + prev.length, morton.bricks.get(seq[p]).offset, "record " + p + " follows record " + (p - 1));
    }
    int moved = 0;
    try (BrickReader rr = new BrickReader(CONF, rasterDir, raster); BrickReader mr = new BrickReader(CONF, mortonDir, morton)) {
      for (int i = 0; i < raster.bricks.size(); i++) {
        BrickInfo a = raster.bricks.get(i);
        BrickInfo b = morton.bricks.get(i);
        assertArrayEquals(a.grid, b.grid, "brick " + i);
        assertArrayEquals(a.origin, b.origin, "brick " + i);
        assertArrayEquals(a.storedSize, b.storedSize, "brick " + i);
        assertEquals(a.min, b.min, "brick " + i);
        assertEquals(a.max, b.max, "brick " + i);
        assertEquals(a.crc32c, b.crc32c, "brick " + i);
        assertArrayEquals(a.labels, b.labels, "brick " + i);
        moved += a.offset != b.offset ? 1 : 0;
        Brick x = rr.read(i);
        byte[] xd = java.util.Arrays.copyOf(x.data(), x.length());
        short[] xl = x.labels().clone();
        byte[] xc = x.cells().toBytes(i);
        Brick y = mr.read(i);
        assertEquals(i, y.index());
        assertArrayEquals(xd, java.util.Arrays.copyOf(y.data(), y.length()), "brick " + i + " voxels");
        assertArrayEquals(xl, y.labels(), "brick " + i + " labels");
        assertArrayEquals(xc, y.cells().toBytes(i), "brick " + i + " cell ranges");
      }
    }
    assertTrue(moved > raster.bricks.size() / 2, "records that lie elsewhere in the file: " + moved);
    assertArrayEquals(VolumeStore.readVolume(CONF, rasterDir).data(), VolumeStore.readVolume(CONF, mortonDir).data());
    for (String file : new String[] {VolumeMeta.BRICKS_FILE, VolumeMeta.CELLS_FILE, VolumeMeta.LABELS_FILE}) {
      assertEquals(Files.size(tmp.resolve("raster").resolve(file)), Files.size(tmp.resolve("morton").resolve(file)),
          file + ": the same records, so the same bytes in all");
    }
  }

  /**
   * A grid of one layer of bricks is written in Morton order as the import goes (the layer is in memory
   * whole): its records, and its cell ranges and labels beside them, follow the Morton sequence, and
   * every brick is the raster store's.
   */
  @Test
  void oneLayerOfBricksIsWrittenInMortonOrderDirectly() throws IOException {
    int[] dims = {29, 21, 6};
    Path[] dirs = {new Path(tmp.resolve("layer-raster").toUri()), new Path(tmp.resolve("layer-morton").toUri())};
    VolumeMeta[] metas = new VolumeMeta[2];
    for (int o = 0; o < 2; o++) {
      ArraySource labels = new ArraySource(dims, new double[] {1, 1, 1}, DType.UINT16, LabelMaps.random(dims, 5));
      metas[o] = new BrickImporter(CONF).withLabels(labels).withBrickOrder(o == 0 ? BrickOrder.RASTER : BrickOrder.MORTON)
          .importVolume(ArraySource.randomInt(dims, DType.UINT16, 17), new int[] {4, 5, 6}, 2, dirs[o]);
    }
    VolumeMeta m = metas[1];
    assertEquals(1, m.grid().counts()[2], "one layer of bricks");
    assertEquals(BrickOrder.MORTON, m.brickOrder);
    int[] seq = m.storageSequence();
    assertTrue(seq[1] != 1 || seq[2] != 2, "the Morton sequence is not index order here");
    for (int p = 1; p < seq.length; p++) {
      BrickInfo prev = m.bricks.get(seq[p - 1]);
      BrickInfo cur = m.bricks.get(seq[p]);
      assertEquals(prev.offset + prev.length, cur.offset, "record " + p + " follows record " + (p - 1));
      assertTrue(prev.cellsOffset < cur.cellsOffset, "cell ranges " + p + " written after " + (p - 1));
      assertTrue(prev.labelsOffset < cur.labelsOffset, "labels " + p + " written after " + (p - 1));
    }
    try (BrickReader rr = new BrickReader(CONF, dirs[0], metas[0]); BrickReader mr = new BrickReader(CONF, dirs[1], m)) {
      for (int i = 0; i < m.bricks.size(); i++) {
        Brick x = rr.read(i);
        byte[] xd = java.util.Arrays.copyOf(x.data(), x.length());
        short[] xl = x.labels().clone();
        byte[] xc = x.cells().toBytes(i);
        Brick y = mr.read(i);
        assertArrayEquals(xd, java.util.Arrays.copyOf(y.data(), y.length()), "brick " + i + " voxels");
        assertArrayEquals(xl, y.labels(), "brick " + i + " labels");
        assertArrayEquals(xc, y.cells().toBytes(i), "brick " + i + " cell ranges");
        assertEquals(metas[0].bricks.get(i).crc32c, m.bricks.get(i).crc32c, "brick " + i);
      }
    }
  }

  /**
   * What writing Morton order directly holds in memory, from the grid alone: nothing where the order is the layer
   * order (raster, one layer, 2 x 2 x 2 and 1 x 1 x n bricks); for 4 x 4 x 4 bricks the twelve bricks of a layer past
   * its first 2 x 2 (their records follow the next layer's first four), at most those of the third layer (its
   * bricks, between the volume's faces, are the deepest); for a cube of 8 x 8 x 8 at most
   * half the volume's bricks.
   */
  @Test
  void theBricksHeldToWriteMortonOrderDirectlyFollowFromTheGrid() {
    for (int[] dims : new int[][] {{29, 21, 18}, {29, 21, 6}, {16, 16, 16}, {8, 8, 40}}) {
      org.volmr.volume.BrickGrid g = new org.volmr.volume.BrickGrid(dims, new int[] {8, 8, 8}, 2);
      assertEquals(0, BrickImporter.heldBytes(g, BrickOrder.sequence(BrickOrder.RASTER, g.counts()), 4), "raster");
      boolean layerOrder = g.counts()[2] == 1 || g.counts()[0] * g.counts()[1] == 1 || dims[0] == 16;
      if (layerOrder) {
        assertEquals(0, BrickImporter.heldBytes(g, BrickOrder.sequence(BrickOrder.MORTON, g.counts()), 4),
            java.util.Arrays.toString(g.counts()));
      }
    }
    org.volmr.volume.BrickGrid cube4 = new org.volmr.volume.BrickGrid(new int[] {16, 16, 16}, new int[] {4, 4, 4}, 1);
    long want = 0;
    for (int b = 32; b < 48; b++) {
      int[] ijk = cube4.gridCoords(b);
      if (ijk[0] >= 2 || ijk[1] >= 2) {
        int[] ss = cube4.storedSize(b);
        want += (long) ss[0] * ss[1] * ss[2] * 2;
      }
    }
    assertEquals(want, BrickImporter.heldBytes(cube4, BrickOrder.sequence(BrickOrder.MORTON, cube4.counts()), 2));
    org.volmr.volume.BrickGrid cube8 = new org.volmr.volume.BrickGrid(new int[] {64, 64, 64}, new int[] {8, 8, 8}, 2);
    long all = 0;
    for (int b = 0; b < cube8.brickCount(); b++) {
      int[] ss = cube8.storedSize(b);
      all += (long) ss[0] * ss[1] * ss[2];
    }
    long held = BrickImporter.heldBytes(cube8, BrickOrder.sequence(BrickOrder.MORTON, cube8.counts()), 1);
    assertTrue(held > all / 4 && held <= all / 2, held + " of " + all);
  }

  @Test
  void aBadOrderIsRefusedNamingTheFieldAndTheImportFlag() throws IOException {
    VolumeMeta m = morton.copy();
    m.brickOrder = "hilbert";
    VolumeFormatException e = assertThrows(VolumeFormatException.class,
        () -> VolumeMeta.read(new java.io.ByteArrayInputStream(m.toJson().getBytes(StandardCharsets.UTF_8)), "volume.json"));
    assertTrue(e.getMessage().contains("brickOrder is 'hilbert', expected 'raster' or 'morton'"), e.getMessage());
    assertThrows(IllegalArgumentException.class, () -> new BrickImporter(CONF).withBrickOrder("zorder"));
    // a Morton store's records read in raster order no longer follow each other: validation walks the recorded order
    VolumeMeta asRaster = morton.copy();
    asRaster.brickOrder = null;
    VolumeFormatException o = assertThrows(VolumeFormatException.class,
        () -> VolumeMeta.read(new java.io.ByteArrayInputStream(asRaster.toJson().getBytes(StandardCharsets.UTF_8)), "volume.json"));
    assertTrue(o.getMessage().contains("overlap the previous record"), o.getMessage());
  }
}
