package org.volmr.store;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.util.Arrays;
import java.util.List;
import java.util.SplittableRandom;
import java.util.stream.Collectors;
import java.util.stream.Stream;
import java.util.zip.CRC32C;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.IntWritable;
import org.apache.hadoop.io.SequenceFile;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ArraySource;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickGrid;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;

/**
 * Import of in-memory volumes into bricks: metadata, exact voxels (owned and ghost), record
 * offsets, checksums, and the refusal paths (existing output, NaN) leaving nothing behind.
 */
class BrickImporterTest {
  @TempDir
  java.nio.file.Path dir;

  private final Configuration conf = new Configuration();

  private Path out(String name) {
    return new Path(dir.resolve(name).toUri());
  }

  private static ArraySource uint16Source() {
    return ArraySource.randomInt(new int[] {13, 11, 9}, DType.UINT16, 42);
  }

  private static ArraySource float32Source() {
    return ArraySource.randomFloat(new int[] {10, 7, 12}, new double[] {0.5, 1.25, 2}, 43, -3e3, 7e4);
  }

  /** The bytes of region [so, so + ss) of a whole source volume, x fastest. */
  private static byte[] region(ArraySource src, int[] so, int[] ss) {
    int[] d = src.dims();
    int bpv = src.dtype().bytes();
    byte[] outBytes = new byte[ss[0] * ss[1] * ss[2] * bpv];
    int o = 0;
    for (int z = 0; z < ss[2]; z++) {
      for (int y = 0; y < ss[1]; y++) {
        int from = ((so[0]) + d[0] * ((so[1] + y) + d[1] * (so[2] + z))) * bpv;
        System.arraycopy(src.bytes(), from, outBytes, o, ss[0] * bpv);
        o += ss[0] * bpv;
      }
    }
    return outBytes;
  }

  private static double[] minMax(byte[] data, DType t) {
    double lo = Double.POSITIVE_INFINITY;
    double hi = Double.NEGATIVE_INFINITY;
    for (int i = 0; i < data.length / t.bytes(); i++) {
      double v = t.get(data, i);
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    }
    return new double[] {lo, hi};
  }

  private void checkImport(ArraySource src, int[] brick, int ghost, String name) throws IOException {
    Path o = out(name);
    VolumeMeta returned = new BrickImporter(conf).importVolume(src, brick, ghost, o);
    VolumeMeta meta = VolumeStore.readMeta(conf, o);
    assertEquals(returned.toJson(), meta.toJson(), "volume.json holds what importVolume returned");

    BrickGrid grid = new BrickGrid(src.dims(), brick, ghost);
    assertEquals(VolumeMeta.FORMAT, meta.format);
    assertArrayEquals(src.dims(), meta.dims);
    assertArrayEquals(src.spacing(), meta.spacing);
    assertEquals(src.dtype().id(), meta.dtype);
    assertArrayEquals(grid.brickSize(), meta.brickSize);
    assertEquals(ghost, meta.ghost);
    assertEquals(VolumeMeta.BRICKS_FILE, meta.bricksFile);
    assertArrayEquals(minMax(src.bytes(), src.dtype()), meta.valueRange, "valueRange is the true min/max");
    assertEquals(grid.brickCount(), meta.bricks.size());
    assertTrue(grid.brickCount() > 8, "the brick size cuts the volume into several uneven bricks");

    long end = -1;
    for (int b = 0; b < grid.brickCount(); b++) {
      BrickInfo info = meta.bricks.get(b);
      assertEquals(b, info.index);
      assertArrayEquals(grid.gridCoords(b), info.grid);
      assertArrayEquals(grid.origin(b), info.origin);
      assertArrayEquals(grid.size(b), info.size);
      assertArrayEquals(grid.storedOrigin(b), info.storedOrigin);
      assertArrayEquals(grid.storedSize(b), info.storedSize);
      byte[] expected = region(src, info.storedOrigin, info.storedSize);
      double[] mm = minMax(expected, src.dtype());
      assertEquals(mm[0], info.min, "brick " + b + " min over stored voxels (ghosts included)");
      assertEquals(mm[1], info.max, "brick " + b + " max over stored voxels (ghosts included)");
      CRC32C crc = new CRC32C();
      crc.update(expected);
      assertEquals(crc.getValue(), info.crc32c, "brick " + b + " CRC32C of its stored voxel bytes");
      assertTrue(info.length > expected.length, "brick " + b + " record holds its voxels");
      if (b > 0) {
        assertEquals(meta.bricks.get(b - 1).offset + meta.bricks.get(b - 1).length, info.offset, "records abut");
      }
      end = info.offset + info.length;
    }
    Path bricks = new Path(o, VolumeMeta.BRICKS_FILE);
    assertEquals(bricks.getFileSystem(conf).getFileStatus(bricks).getLen(), end, "the last record ends the file");

    // every stored record equals the source at its stored origin, ghosts included
    IntWritable key = new IntWritable();
    BrickRecord record = new BrickRecord();
    Brick value = record.get();
    int seen = 0;
    try (SequenceFile.Reader r = new SequenceFile.Reader(conf, SequenceFile.Reader.file(bricks))) {
      while (r.next(key, record)) {
        BrickInfo info = meta.bricks.get(key.get());
        assertEquals(key.get(), value.index());
        assertEquals(src.dtype(), value.dtype());
        assertArrayEquals(info.storedSize, value.dims());
        assertArrayEquals(region(src, info.storedOrigin, info.storedSize), Arrays.copyOf(value.data(), value.length()),
            "brick " + key.get() + " stored voxels");
        assertEquals(info.crc32c, value.crc32c());
        seen++;
      }
    }
    assertEquals(grid.brickCount(), seen);

    // the whole volume reassembles exactly
    Volume v = VolumeStore.readVolume(conf, o);
    assertArrayEquals(src.dims(), v.dims());
    assertArrayEquals(src.spacing(), v.spacing());
    float[] data = v.data();
    for (int i = 0; i < data.length; i++) {
      assertEquals((float) src.dtype().get(src.bytes(), i), data[i], "voxel " + i);
    }
  }

  @Test
  void importsUint16WithUnevenBricks() throws IOException {
    checkImport(uint16Source(), new int[] {5, 4, 4}, 1, "u16");
  }

  @Test
  void importsUint16WithWideGhosts() throws IOException {
    checkImport(uint16Source(), new int[] {3, 5, 2}, 2, "u16g2");
  }

  @Test
  void importsFloat32WithUnevenBricks() throws IOException {
    checkImport(float32Source(), new int[] {4, 3, 5}, 1, "f32");
  }

  @Test
  void importsFloat32WithTheFewestGhosts() throws IOException {
    checkImport(float32Source(), new int[] {6, 3, 7}, BrickImporter.MIN_GHOST, "f32g1");
  }

  @Test
  void ghostZeroIsRefusedBeforeAnythingIsWritten() {
    // every projection samples a voxel beyond its brick: a volume without ghosts could not be rendered
    Path o = out("f32g0");
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> new BrickImporter(conf).importVolume(float32Source(), new int[] {6, 3, 7}, 0, o));
    assertTrue(e.getMessage().contains("ghost width 0") && e.getMessage().contains("needs at least 1"), e.getMessage());
    assertFalse(Files.exists(dir.resolve("f32g0")), "nothing written");
  }

  @Test
  void spacingOfAnySourceMeetsTheOneRule() {
    ArraySource src = new ArraySource(new int[] {2, 2, 2}, new double[] {1, 1, 1e-5}, DType.UINT8, new byte[8]);
    Path o = out("aniso");
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> new BrickImporter(conf).importVolume(src,
        new int[] {2, 2, 2}, 1, o));
    assertTrue(e.getMessage().contains("100000 times the smallest"), e.getMessage());
    assertFalse(Files.exists(dir.resolve("aniso")), "nothing written");
  }

  @Test
  void recordOffsetsAreSeekable() throws IOException {
    // large enough for SequenceFile to write sync markers between records
    ArraySource src = ArraySource.randomFloat(new int[] {45, 41, 37}, new double[] {1, 1, 1}, 44, 0, 1);
    Path o = out("seek");
    VolumeMeta meta = new BrickImporter(conf).importVolume(src, new int[] {16, 16, 16}, 1, o);
    IntWritable key = new IntWritable();
    BrickRecord record = new BrickRecord();
    Brick value = record.get();
    List<BrickInfo> order = new java.util.ArrayList<>(meta.bricks);
    java.util.Collections.shuffle(order, new java.util.Random(3));
    try (SequenceFile.Reader r = new SequenceFile.Reader(conf, SequenceFile.Reader.file(new Path(o, meta.bricksFile)))) {
      for (BrickInfo info : order) {
        r.seek(info.offset);
        assertTrue(r.next(key, record), "brick " + info.index + " at offset " + info.offset);
        assertEquals(info.index, key.get());
        assertEquals(info.index, value.index());
        assertEquals(info.crc32c, value.crc32c());
        assertEquals(info.offset + info.length, r.getPosition(), "brick " + info.index + " record ends at its length");
      }
    }
  }

  @Test
  void existingOutputIsRefusedAndLeftUntouched() throws IOException {
    java.nio.file.Path existing = Files.createDirectory(dir.resolve("taken"));
    Files.write(existing.resolve("keep.txt"), "mine".getBytes(StandardCharsets.UTF_8));
    Path o = new Path(existing.toUri());
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> new BrickImporter(conf).importVolume(uint16Source(), new int[] {5, 5, 5}, 1, o));
    assertTrue(e.getMessage().contains(o.toString()), e.getMessage());
    try (Stream<java.nio.file.Path> s = Files.list(existing)) {
      assertEquals(List.of("keep.txt"), s.map(p -> p.getFileName().toString()).collect(Collectors.toList()));
    }
    assertEquals("mine", Files.readString(existing.resolve("keep.txt")));
  }

  @Test
  void nanFailsNamingTheVoxelAndLeavesNoOutput() throws IOException {
    ArraySource src = float32Source();
    int[] d = src.dims();
    // in the last slice, so that earlier bricks have been written when it is found
    int x = 3;
    int y = 5;
    int z = d[2] - 1;
    DType.FLOAT32.put(src.bytes(), x + d[0] * (y + d[1] * z), Float.NaN);
    Path o = out("nan");
    IOException e = assertThrows(IOException.class,
        () -> new BrickImporter(conf).importVolume(src, new int[] {4, 4, 4}, 1, o));
    assertTrue(e.getMessage().contains("(" + x + "," + y + "," + z + ")"), e.getMessage());
    assertTrue(e.getMessage().contains("NaN"), e.getMessage());
    assertTrue(e.getMessage().contains(src.name()), e.getMessage());
    assertFalse(Files.exists(dir.resolve("nan")), "no output directory is left behind");
  }

  @Test
  void infinityIsRejectedToo() {
    ArraySource src = float32Source();
    DType.FLOAT32.put(src.bytes(), 0, Float.NEGATIVE_INFINITY);
    IOException e = assertThrows(IOException.class,
        () -> new BrickImporter(conf).importVolume(src, new int[] {4, 4, 4}, 1, out("inf")));
    assertTrue(e.getMessage().contains("(0,0,0)") && e.getMessage().contains("Infinity"), e.getMessage());
    assertFalse(Files.exists(dir.resolve("inf")));
  }

  /** A source whose data ends after {@code slices} of its z-slices, as a truncated file does. */
  private static VolumeSource truncated(ArraySource whole, int slices) {
    return new VolumeSource() {
      private int z;

      @Override
      public int[] dims() {
        return whole.dims();
      }

      @Override
      public double[] spacing() {
        return whole.spacing();
      }

      @Override
      public DType dtype() {
        return whole.dtype();
      }

      @Override
      public String name() {
        return "short.raw";
      }

      @Override
      public void readSlices(int nz, byte[] dst, int offset) throws IOException {
        if (z + nz > slices) {
          throw new java.io.EOFException("short.raw: data ends after slice " + slices);
        }
        whole.readSlices(nz, dst, offset);
        z += nz;
      }

      @Override
      public void close() {}
    };
  }

  @Test
  void truncatedSourceFailsAndLeavesNoOutput() {
    VolumeSource src = truncated(ArraySource.randomInt(new int[] {6, 5, 8}, DType.UINT16, 1), 6);
    IOException e = assertThrows(IOException.class,
        () -> new BrickImporter(conf).importVolume(src, new int[] {4, 4, 4}, 1, out("short")));
    assertTrue(e.getMessage().contains("short.raw"), e.getMessage());
    assertFalse(Files.exists(dir.resolve("short")), "no output directory is left behind");
  }

  @Test
  void readBrickedDetectsAMismatchedChecksum() throws IOException {
    Path o = out("crc");
    VolumeMeta meta = new BrickImporter(conf).importVolume(uint16Source(), new int[] {5, 5, 5}, 1, o);
    meta.bricks.get(2).crc32c ^= 1;
    java.nio.file.Path json = dir.resolve("crc").resolve(VolumeMeta.META_FILE);
    Files.delete(json);
    Files.deleteIfExists(dir.resolve("crc").resolve("." + VolumeMeta.META_FILE + ".crc"));
    VolumeStore.writeMeta(conf, o, meta);
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> VolumeStore.readVolume(conf, o));
    assertTrue(e.getMessage().contains("brick 2") && e.getMessage().contains("CRC32C")
        && e.getMessage().contains(VolumeMeta.BRICKS_FILE), e.getMessage());
  }

  @Test
  void randomBrickingsReassembleExactly() throws IOException {
    SplittableRandom r = new SplittableRandom(77);
    for (int c = 0; c < 6; c++) {
      int[] dims = {1 + r.nextInt(14), 1 + r.nextInt(14), 1 + r.nextInt(14)};
      DType t = c % 2 == 0 ? DType.INT16 : DType.UINT8;
      ArraySource src = ArraySource.randomInt(dims, t, c);
      int[] brick = {1 + r.nextInt(6), 1 + r.nextInt(6), 1 + r.nextInt(6)};
      Path o = out("rnd" + c);
      new BrickImporter(conf).importVolume(src, brick, 1 + r.nextInt(2), o);
      float[] data = VolumeStore.readVolume(conf, o).data();
      for (int i = 0; i < data.length; i++) {
        assertEquals((float) t.get(src.bytes(), i), data[i], "case " + c + " voxel " + i);
      }
    }
  }
}
