package org.volmr.store;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.Random;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.local.LocalRenderer;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Corrupt;
import org.volmr.testutil.Scenes;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.CellRanges;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * The importer stores each brick's cell ranges (the min/max grid empty-space skipping tests) beside
 * the bricks, and a reader hands them out with the brick: the very ranges a renderer would compute
 * from the brick's voxels, for every stored type and for value-mapped volumes; a corrupt, truncated
 * or missing file fails naming the file and the brick; and a render with stored ranges is the same
 * bits as one that computes them, while the local path's packets, which compute none, skip with
 * stored ones.
 */
class StoredCellRangesTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path blob;
  static VolumeMeta blobMeta;
  static int copies;

  @BeforeAll
  static void importBlob() throws Exception {
    conf = new Configuration();
    // a noisy ball in a zero background (float32), dimensions not multiples of the brick or the cell
    Random rnd = new Random(20261216);
    int[] d = {41, 36, 30};
    byte[] b = new byte[4 * d[0] * d[1] * d[2]];
    for (int z = 0; z < d[2]; z++) {
      for (int y = 0; y < d[1]; y++) {
        for (int x = 0; x < d[0]; x++) {
          double r = Math.hypot(Math.hypot(x - 14, y - 15), z - 13);
          DType.FLOAT32.put(b, x + d[0] * (y + d[1] * z), r < 10 ? 0.3 + 0.7 * rnd.nextDouble() : 0);
        }
      }
    }
    blob = tmp.resolve("blob");
    blobMeta = new BrickImporter(conf).importVolume(new ArraySource(d, new double[] {1, 1, 1}, DType.FLOAT32, b),
        new int[] {20, 20, 20}, 1, hpath(blob));
  }

  static org.apache.hadoop.fs.Path hpath(Path p) {
    return new org.apache.hadoop.fs.Path(p.toUri());
  }

  static Path copy(Path from) throws Exception {
    Path c = tmp.resolve("copy-" + copies++);
    Files.createDirectories(c);
    try (java.util.stream.Stream<Path> files = Files.list(from)) {
      for (Path f : (Iterable<Path>) files::iterator) {
        Files.copy(f, c.resolve(f.getFileName()));
      }
    }
    return c;
  }

  /**
   * The importer's ranges of finite float32 voxels, compared as ordered bits, are the renderer's, bit for bit: zeros
   * of both signs (a cell holding both and nothing below has -0 as its minimum), subnormals, large magnitudes, dims no multiple of a cell.
   */
  @Test
  void theImportersRangesOfFiniteVoxelsAreTheRenderersBitForBit() {
    int[] d = {19, 13, 11};
    Random rnd = new Random(5);
    byte[] b = new byte[4 * d[0] * d[1] * d[2]];
    float[] pick = {0f, -0f, Float.MIN_VALUE, -Float.MIN_VALUE, Float.MAX_VALUE, -Float.MAX_VALUE, 1e-39f, -1e-39f};
    for (int i = 0; i < b.length / 4; i++) {
      float v = rnd.nextInt(3) == 0 ? pick[rnd.nextInt(pick.length)] : (float) ((rnd.nextDouble() - 0.5) * 1e4);
      // the first cells along x hold no negative value but -0
      DType.FLOAT32.put(b, i, i % d[0] < 10 && v < 0 ? -v : v);
    }
    byte[] want = new CellRanges().compute(b, DType.FLOAT32, d).toBytes(7);
    assertArrayEquals(want, new CellRanges().computeFinite(b, DType.FLOAT32, d).toBytes(7));
    byte[] u = new byte[2 * d[0] * d[1] * d[2]];
    rnd.nextBytes(u);
    assertArrayEquals(new CellRanges().compute(u, DType.INT16, d).toBytes(1),
        new CellRanges().computeFinite(u, DType.INT16, d).toBytes(1));
    CellRanges c = new CellRanges().computeFinite(b, DType.FLOAT32, d);
    boolean negativeZero = false;
    for (int i = 0; i < c.cells(); i++) {
      negativeZero |= Float.floatToRawIntBits(c.min()[i]) == 0x80000000;
    }
    assertTrue(negativeZero, "a cell's minimum is -0");
  }

  @Test
  void everyBrickComesWithTheRangesItsVoxelsGive() throws Exception {
    Random rnd = new Random(7);
    int[] d = {23, 19, 27};
    for (DType t : new DType[] {DType.UINT8, DType.INT8, DType.UINT16, DType.INT16, DType.FLOAT32}) {
      byte[] b = new byte[t.bytes() * d[0] * d[1] * d[2]];
      for (int i = 0; i < d[0] * d[1] * d[2]; i++) {
        double v = t.isFloat() ? rnd.nextGaussian() * 100 : rnd.nextInt(256) - (t == DType.INT8 || t == DType.INT16 ? 128 : 0);
        t.put(b, i, v);
      }
      Path dir = tmp.resolve("types-" + t.id());
      VolumeMeta meta = new BrickImporter(conf).importVolume(new ArraySource(d, new double[] {1, 1, 1}, t, b),
          new int[] {10, 9, 16}, 1, hpath(dir));
      assertEquals(VolumeMeta.CELLS_FILE, meta.cellsFile, t.id());
      assertEquals(CellRanges.CELL, meta.cellEdge, t.id());
      assertTrue(Files.exists(dir.resolve(VolumeMeta.CELLS_FILE)), t.id());
      VolumeMeta read = VolumeStore.readMeta(conf, hpath(dir));
      try (BrickReader r = new BrickReader(conf, hpath(dir), read)) {
        for (int i = 0; i < read.bricks.size(); i++) {
          Brick brick = r.read(i);
          CellRanges stored = brick.cells();
          assertNotNull(stored, t.id() + " brick " + i);
          CellRanges computed = new CellRanges().compute(brick.data(), brick.dtype(), brick.dims());
          assertArrayEquals(computed.grid(), stored.grid(), t.id() + " brick " + i);
          int n = computed.cells();
          assertArrayEquals(Arrays.copyOf(computed.min(), n), Arrays.copyOf(stored.min(), n), t.id() + " brick " + i + " minima");
          assertArrayEquals(Arrays.copyOf(computed.max(), n), Arrays.copyOf(stored.max(), n), t.id() + " brick " + i + " maxima");
        }
      }
    }
  }

  @Test
  void mappedRangesAreTheRangesOfTheMappedVoxels() {
    Random rnd = new Random(11);
    int[] d = {17, 12, 25};
    int n = d[0] * d[1] * d[2];
    for (int trial = 0; trial < 20; trial++) {
      float[] raw = new float[n];
      for (int i = 0; i < n; i++) {
        raw[i] = trial % 2 == 0 ? rnd.nextInt(65536) : (float) (rnd.nextGaussian() * Math.pow(10, rnd.nextInt(8) - 4));
      }
      VolumeMeta m = new VolumeMeta();
      m.valueScale = Math.exp(rnd.nextGaussian() * 5);
      m.valueOffset = rnd.nextGaussian() * 1000;
      float[] values = raw.clone();
      m.toValues(values, n);
      CellRanges expected = new CellRanges().compute(values, d);
      CellRanges mapped = new CellRanges().setMapped(new CellRanges().compute(raw, d), m.valueScale, m.valueOffset);
      int c = expected.cells();
      String what = "scale " + m.valueScale + " offset " + m.valueOffset;
      assertArrayEquals(Arrays.copyOf(expected.min(), c), Arrays.copyOf(mapped.min(), c), what);
      assertArrayEquals(Arrays.copyOf(expected.max(), c), Arrays.copyOf(mapped.max(), c), what);
    }
    assertThrows(IllegalArgumentException.class, () -> new CellRanges().setMapped(new CellRanges(), 0, 1));
  }

  static VolumeFormatException readFails(Configuration c, Path dir, VolumeMeta meta, int brick) throws Exception {
    try (BrickReader r = new BrickReader(c, hpath(dir), meta)) {
      return assertThrows(VolumeFormatException.class, () -> r.read(brick));
    }
  }

  @Test
  void aCorruptTruncatedOrMissingCellsFileFailsNamingFileAndBrick() throws Exception {
    BrickInfo b = blobMeta.bricks.get(3);
    // a flipped byte that Hadoop's .crc side file catches first
    Path dir = copy(blob);
    Corrupt.flipByteKeepingCrc(dir.resolve(VolumeMeta.CELLS_FILE), b.cellsOffset + 40, 0x10);
    String m = readFails(conf, dir, blobMeta, 3).getMessage();
    assertTrue(m.contains(VolumeMeta.CELLS_FILE + ": the cell ranges of brick 3 (offset " + b.cellsOffset
        + "): Hadoop's checksum (.cells.bin.crc) fails"), m);
    // without the side file: the CRC32C volume.json records no longer matches
    dir = copy(blob);
    Corrupt.flipByteKeepingCrc(dir.resolve(VolumeMeta.CELLS_FILE), b.cellsOffset + 40, 0x10);
    Files.delete(dir.resolve("." + VolumeMeta.CELLS_FILE + ".crc"));
    m = readFails(conf, dir, blobMeta, 3).getMessage();
    assertTrue(m.contains(VolumeMeta.CELLS_FILE + ": the cell ranges of brick 3 (offset " + b.cellsOffset
        + ") are corrupt: CRC32C"), m);
    try (BrickReader r = new BrickReader(conf, hpath(dir), blobMeta)) {
      assertNotNull(r.read(2).cells(), "the other bricks still read");
    }
    // with checksums off, a record that names another brick is still caught
    Configuration noVerify = new Configuration(conf);
    noVerify.setBoolean(StoreKeys.VERIFY_CHECKSUMS.key(), false);
    dir = copy(blob);
    Corrupt.flipByteKeepingCrc(dir.resolve(VolumeMeta.CELLS_FILE), b.cellsOffset, 0x04);
    Files.delete(dir.resolve("." + VolumeMeta.CELLS_FILE + ".crc"));
    m = readFails(noVerify, dir, blobMeta, 3).getMessage();
    assertTrue(m.contains("the cell ranges of brick 3") && m.contains("cell ranges of brick 7 with"), m);
    // an offset past the end
    VolumeMeta moved = blobMeta.copy();
    moved.bricks.get(3).cellsOffset = Files.size(blob.resolve(VolumeMeta.CELLS_FILE)) - 10;
    m = readFails(conf, blob, moved, 3).getMessage();
    assertTrue(m.contains("the cell ranges of brick 3") && m.contains("lie outside the file"), m);
    // a file that is not a cell ranges file
    dir = copy(blob);
    Corrupt.flipByteKeepingCrc(dir.resolve(VolumeMeta.CELLS_FILE), 0, 0x20);
    Files.delete(dir.resolve("." + VolumeMeta.CELLS_FILE + ".crc"));
    Path bad = dir;
    m = assertThrows(VolumeFormatException.class, () -> new BrickReader(conf, hpath(bad), blobMeta).close()).getMessage();
    assertTrue(m.contains(VolumeMeta.CELLS_FILE) && m.contains("not a cell ranges file"), m);
    // a missing file
    dir = copy(blob);
    Files.delete(dir.resolve(VolumeMeta.CELLS_FILE));
    Files.deleteIfExists(dir.resolve("." + VolumeMeta.CELLS_FILE + ".crc"));
    Path gone = dir;
    m = assertThrows(VolumeFormatException.class, () -> new BrickReader(conf, hpath(gone), blobMeta).close()).getMessage();
    assertTrue(m.contains(VolumeMeta.CELLS_FILE) && m.contains("cell ranges file not found"), m);
    // volume.json naming a path instead of a file beside it
    VolumeMeta escaping = blobMeta.copy();
    escaping.cellsFile = "../cells.bin";
    VolumeStore.writeMeta(conf, hpath(gone), escaping);
    m = assertThrows(VolumeFormatException.class, () -> VolumeStore.readMeta(conf, hpath(gone))).getMessage();
    assertTrue(m.contains("cellsFile is"), m);
  }

  @Test
  void storedRangesRenderTheSameBitsAndLetTheLocalPathsPacketsSkip() throws Exception {
    ClAssume.openClAvailable();
    rendersTheSameBitsAndSkips(blob, true);
    // a value-mapped volume (stored numbers n standing for values -7.5 + 10 n): the renderer maps the
    // stored ranges as it maps the voxels (the ball's stored 60..250, taken as values, would lie in
    // the transfer function's transparent fifth of the values -7.5..2492.5, and DVR would leap it)
    Random rnd = new Random(3);
    int[] d = {33, 30, 28};
    byte[] b = new byte[d[0] * d[1] * d[2]];
    for (int z = 0; z < d[2]; z++) {
      for (int y = 0; y < d[1]; y++) {
        for (int x = 0; x < d[0]; x++) {
          double r = Math.hypot(Math.hypot(x - 12, y - 14), z - 15);
          DType.UINT8.put(b, x + d[0] * (y + d[1] * z), r < 9 ? 60 + rnd.nextInt(191) : 0);
        }
      }
    }
    Path mapped = tmp.resolve("mapped");
    new BrickImporter(conf).importVolume(new ArraySource(d, new double[] {1, 1, 1}, DType.UINT8, b), new int[] {16, 16, 16},
        1, hpath(mapped), 10, -7.5);
    // (its background maps to -7.5, and MIP leaps only cells whose bound, widened for rounding,
    // lies at or below a ray's: a constant non-zero background is not leapt; DVR leaps it)
    rendersTheSameBitsAndSkips(mapped, false);
  }

  private static void rendersTheSameBitsAndSkips(Path volume, boolean mipSkips) throws Exception {
    // the same volume without its cell ranges, as imported before they were stored
    Path without = copy(volume);
    VolumeMeta old = VolumeStore.readMeta(conf, hpath(volume));
    assertEquals(VolumeMeta.CELLS_FILE, old.cellsFile);
    old.cellsFile = null;
    VolumeStore.writeMeta(conf, hpath(without), old);
    for (String proj : new String[] {"mip", "dvr"}) {
      for (String packet : new String[] {"16", "0"}) {
        SceneSpec s = Scenes.spec(proj, "trilinear", "orthographic", "30,20", 0.5, 48, 40);
        if ("dvr".equals(proj)) {
          s.transferFunction = Scenes.normalizedTf(new double[] {0.0, 0, 0, 0, 0}, new double[] {0.2, 0, 0, 0, 0},
              new double[] {1.0, 1, 1, 1, 0.3});
          s.ertThreshold = 1.0;
        }
        Configuration c = new Configuration(conf);
        c.set(org.volmr.cl.ClKeys.PACKET.key(), packet);
        LocalRenderer.Frame stored = new LocalRenderer(c, hpath(volume)).renderFrame(s.build(), 0, 16);
        LocalRenderer.Frame computed = new LocalRenderer(c, hpath(without)).renderFrame(s.build(), 0, 16);
        String what = volume.getFileName() + " " + proj + " packet " + packet;
        assertArrayEquals(computed.raw, stored.raw, what + ": stored ranges changed the image");
        assertEquals(computed.latticeSamples, stored.latticeSamples, what);
        if (mipSkips || "dvr".equals(proj)) {
          assertTrue(stored.samplesTaken < 0.9 * stored.latticeSamples,
              what + ": with stored ranges the kernel skips: " + stored.samplesTaken + " of " + stored.latticeSamples);
        }
        if ("16".equals(packet)) {
          // the local path renders once per upload: without stored ranges its packets compute none
          assertEquals(computed.latticeSamples, computed.samplesTaken, what + ": packets without stored ranges");
        } else {
          assertEquals(computed.samplesTaken, stored.samplesTaken, what + ": one ray per work-item computes the same ranges");
        }
      }
    }
    assertNull(new Brick().cells(), "a brick read from nowhere has no ranges");
  }
}
