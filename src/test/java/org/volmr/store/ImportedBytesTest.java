package org.volmr.store;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.security.MessageDigest;
import java.util.HexFormat;
import java.util.List;
import java.util.SplittableRandom;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.SequenceFile;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.LabelMaps;
import org.volmr.volume.BrickOrder;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;

/**
 * The bytes an import writes, pinned: each case's store (every file but Hadoop's checksum side files, the bricks
 * file with its random sync marker blanked) hashes to the digest the import gave at commit e6a2a40, before the
 * import wrote Morton order over several layers directly, took brick ranges from the cell ranges and imported
 * timesteps several at once. Raster and Morton orders, one and several layers of bricks, a grid whose Morton
 * order is its layer order, labels, integer, float32 and float64 voxels, float32 zeros of both signs (whose order
 * decides a brick's recorded minimum and maximum), series of one and of several timesteps, a value mapping.
 */
class ImportedBytesTest {
  @TempDir
  java.nio.file.Path tmp;

  private final Configuration conf = new Configuration();

  /** Float32 voxels with structure: positive where x is below the middle, negative above, zeros of both signs sprinkled. */
  static ArraySource signedZeros(int[] dims, long seed) {
    SplittableRandom r = new SplittableRandom(seed);
    int n = dims[0] * dims[1] * dims[2];
    byte[] b = new byte[n * 4];
    for (int i = 0; i < n; i++) {
      int x = i % dims[0];
      double v = r.nextDouble();
      double w = x < dims[0] / 2 ? v : -v;
      int pick = r.nextInt(5);
      DType.FLOAT32.put(b, i, pick == 0 ? 0.0 : pick == 1 ? -0.0 : w);
    }
    return new ArraySource(dims, new double[] {1, 0.5, 2}, DType.FLOAT32, b);
  }

  private static BrickImporter.Timesteps steps(int n, int[] dims) {
    return new BrickImporter.Timesteps() {
      @Override
      public int count() {
        return n;
      }

      @Override
      public VolumeSource open(int t) {
        return signedZeros(dims, 100 + t);
      }

      @Override
      public boolean independent() {
        return true;
      }
    };
  }

  /** The store's case name to its digest at e6a2a40. */
  private static final java.util.Map<String, String> PINNED = java.util.Map.ofEntries(
      java.util.Map.entry("raster-layers",
          "0ba1d3da77d05247934738fe79734c64eec679f24c710af8f5197d93b4910928"),
      java.util.Map.entry("morton-layers",
          "17a9c432fbd73ea345973aaab032757358683a00fc925f87fef49e604061acd2"),
      java.util.Map.entry("morton-labels",
          "12729e5224162db687a6fb22dc601b3d18dcf37eaf35ccfbe968155acf70f479"),
      java.util.Map.entry("morton-one-layer",
          "330f8a744de0a7a97a4075d7b5aad4fa9a4d9ac5cb198d0669d8bf25e3de1ab6"),
      java.util.Map.entry("morton-int32",
          "d2e23049638bfa089881cdf020801fa0f52a7f14865264859a0dd5ccc2783bae"),
      java.util.Map.entry("raster-float64",
          "708029af2dbf42b64431311be5a597478ae0e5f5885c93e2e995417b1a7eda2d"),
      java.util.Map.entry("morton-uint8-cube",
          "ec1ba5a2bbb8db966a1977c514ea574a54e51e4472fb3ed5ab213d3df63dd092"),
      java.util.Map.entry("series-morton",
          "ab2833318e250e237c6b2cacc316eca4680a2f9b156f03f4b5744c8726292d80"),
      java.util.Map.entry("series-raster-mapped",
          "42979eb3100d5235e7dbe165ec0b7c6fd998e1d91c59ad387696a48c517dad81"),
      java.util.Map.entry("series-of-one",
          "cf083c6dfc97598a38993f1e6d4e9e0a8d9768d0f04a51f1691cb9219a095476"),
      java.util.Map.entry("series-morton-cube",
          "7535458cf9c30108f9b6ca95a61926142007ef40819025a91eb1158570ab9921"));

  private Path store(String name) {
    return new Path(tmp.resolve(name).toUri());
  }

  /** Every case imported, each store's digest against the pinned one (all listed before any assertion fails). */
  @Test
  void everyStoreHasTheBytesItHadBefore() throws Exception {
    int[] layers = {29, 21, 18};
    int[] bs = {4, 5, 6};
    java.util.Map<String, String> got = new java.util.TreeMap<>();
    new BrickImporter(conf).withBrickOrder(BrickOrder.RASTER)
        .importVolume(signedZeros(layers, 1), bs, 2, store("raster-layers"));
    new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON)
        .importVolume(signedZeros(layers, 1), bs, 2, store("morton-layers"));
    ArraySource labels = new ArraySource(layers, new double[] {1, 1, 1}, DType.UINT16, LabelMaps.random(layers, 5));
    new BrickImporter(conf).withLabels(labels).withBrickOrder(BrickOrder.MORTON)
        .importVolume(ArraySource.randomInt(layers, DType.UINT16, 17), bs, 2, store("morton-labels"));
    new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON)
        .importVolume(signedZeros(new int[] {29, 21, 6}, 2), bs, 2, store("morton-one-layer"));
    new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON)
        .importVolume(ArraySource.randomInt(layers, DType.INT32, 3), bs, 1, store("morton-int32"));
    new BrickImporter(conf).withBrickOrder(BrickOrder.RASTER)
        .importVolume(float64(layers, 4), bs, 3, store("raster-float64"));
    new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON)
        .importVolume(ArraySource.randomInt(new int[] {16, 16, 16}, DType.UINT8, 5), new int[] {8, 8, 8}, 2,
            store("morton-uint8-cube"));
    int[] sd = {23, 17, 20};
    new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON)
        .importSeries(steps(4, sd), new int[] {8, 8, 6}, 2, store("series-morton"), 1, 0, null);
    new BrickImporter(conf).withBrickOrder(BrickOrder.RASTER)
        .importSeries(steps(3, sd), new int[] {8, 8, 6}, 2, store("series-raster-mapped"), 0.5, -3, new double[] {0.5, 1, 4});
    new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON)
        .importSeries(steps(1, sd), new int[] {8, 8, 6}, 2, store("series-of-one"), 1, 0, null);
    new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON)
        .importSeries(steps(5, new int[] {16, 16, 16}), new int[] {8, 8, 8}, 2, store("series-morton-cube"), 1, 0, null);
    for (String name : PINNED.keySet()) {
      got.put(name, digest(tmp.resolve(name)));
    }
    StringBuilder all = new StringBuilder();
    got.forEach((k, v) -> all.append(k).append(' ').append(v).append('\n'));
    for (String name : PINNED.keySet()) {
      assertEquals(PINNED.get(name), got.get(name), name + "'s store differs from the pinned bytes; all digests:\n" + all);
    }
  }

  /**
   * The two ways a Morton store's records reach the store's order give the pinned bytes: appended in that order as
   * the bricks are cut (the default where the bricks waiting fit the buffer) and, with no buffer, written layer by
   * layer and copied afterwards; and a series' timesteps imported one at a time and three at once.
   */
  @Test
  void writingMortonOrderDirectlyAndCopyingItGiveTheSameBytes() throws Exception {
    int[] layers = {29, 21, 18};
    int[] bs = {4, 5, 6};
    org.volmr.volume.BrickGrid grid = new org.volmr.volume.BrickGrid(layers, bs, 2);
    long held = BrickImporter.heldBytes(grid, BrickOrder.sequence(BrickOrder.MORTON, grid.counts()), 4);
    assertTrue(held > 0 && held <= BrickImporter.defaultMortonBuffer(1), "bricks held to write Morton order directly: " + held);
    String[] names = {"morton-layers", "series-morton"};
    for (long buffer : new long[] {0, held - 1, held}) {
      int threads = buffer == held ? 3 : 1;
      Path one = store("buffer-" + buffer + "-" + names[0]);
      Path series = store("buffer-" + buffer + "-" + names[1]);
      new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON).withMortonBuffer(buffer)
          .importVolume(signedZeros(layers, 1), bs, 2, one);
      new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON).withMortonBuffer(buffer).withThreads(threads)
          .importSeries(steps(4, new int[] {23, 17, 20}), new int[] {8, 8, 6}, 2, series, 1, 0, null);
      assertEquals(PINNED.get(names[0]), digest(tmp.resolve(one.getName())), "buffer " + buffer + ", " + names[0]);
      assertEquals(PINNED.get(names[1]), digest(tmp.resolve(series.getName())), "buffer " + buffer + ", " + threads
          + " thread(s), " + names[1]);
      try (Stream<java.nio.file.Path> s = Files.walk(tmp.resolve(series.getName()))) {
        assertTrue(s.noneMatch(p -> p.getFileName().toString().contains("raster")), "no layer-order copy left behind");
      }
    }
  }

  private static ArraySource float64(int[] dims, long seed) {
    SplittableRandom r = new SplittableRandom(seed);
    int n = dims[0] * dims[1] * dims[2];
    byte[] b = new byte[n * 8];
    for (int i = 0; i < n; i++) {
      DType.FLOAT64.put(b, i, (r.nextDouble() - 0.5) * 1e-3 + 1e12 * r.nextInt(2));
    }
    return new ArraySource(dims, new double[] {1, 1, 1}, DType.FLOAT64, b);
  }

  /**
   * SHA-256 over the store's files (by relative path, Hadoop's .crc side files left out), the bricks files with every
   * copy of their sync marker (16 random bytes each file draws) blanked.
   */
  static String digest(java.nio.file.Path dir) throws Exception {
    MessageDigest all = MessageDigest.getInstance("SHA-256");
    List<java.nio.file.Path> files;
    try (Stream<java.nio.file.Path> s = Files.walk(dir)) {
      files = s.filter(Files::isRegularFile).filter(p -> !p.getFileName().toString().endsWith(".crc")).sorted().toList();
    }
    assertTrue(files.stream().anyMatch(p -> p.getFileName().toString().equals(VolumeMeta.BRICKS_FILE)), dir + ": " + files);
    for (java.nio.file.Path f : files) {
      byte[] b = Files.readAllBytes(f);
      if (f.getFileName().toString().equals(VolumeMeta.BRICKS_FILE)) {
        blankSync(f, b);
      }
      all.update(dir.relativize(f).toString().getBytes(StandardCharsets.UTF_8));
      all.update((byte) 0);
      all.update(MessageDigest.getInstance("SHA-256").digest(b));
    }
    return HexFormat.of().formatHex(all.digest());
  }

  /** Zeroes every copy of the bricks file's sync marker (the header's last 16 bytes) in {@code b}. */
  private static void blankSync(java.nio.file.Path f, byte[] b) throws IOException {
    long headerEnd;
    try (SequenceFile.Reader r = new SequenceFile.Reader(new Configuration(),
        SequenceFile.Reader.file(new Path(f.toUri())))) {
      headerEnd = r.getPosition();
    }
    byte[] sync = java.util.Arrays.copyOfRange(b, (int) headerEnd - 16, (int) headerEnd);
    int found = 0;
    for (int i = 0; i + 16 <= b.length; i++) {
      if (java.util.Arrays.equals(b, i, i + 16, sync, 0, 16)) {
        java.util.Arrays.fill(b, i, i + 16, (byte) 0);
        found++;
        i += 15;
      }
    }
    assertTrue(found >= 1, f + ": no sync marker found");
  }
}
