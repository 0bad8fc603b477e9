package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertInstanceOf;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotEquals;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.util.Arrays;
import java.util.SplittableRandom;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.io.DataInputBuffer;
import org.apache.hadoop.io.DataOutputBuffer;
import org.apache.hadoop.io.Writable;
import org.apache.hadoop.io.WritableComparator;
import org.junit.jupiter.api.Test;
import org.volmr.render.FrameGeometry;
import org.volmr.scene.Camera;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.scene.ViewSpec;
import org.volmr.volume.DType;
import org.volmr.render.Fragment;
import org.volmr.store.BrickRecord;
import org.volmr.volume.Brick;

/**
 * The shuffle and input writables: exact round trips, buffer reuse, the raw comparators against
 * the object order, grouping on (frame, tile), and the tile partitioner.
 */
class WritablesTest {
  private static final int[] EXTREMES = {
    Integer.MIN_VALUE, Integer.MIN_VALUE + 1, -65536, -256, -1, 0, 1, 255, 256, 65535, Integer.MAX_VALUE - 1,
    Integer.MAX_VALUE
  };

  private static byte[] serialize(Writable w) throws IOException {
    DataOutputBuffer out = new DataOutputBuffer();
    w.write(out);
    return Arrays.copyOf(out.getData(), out.getLength());
  }

  /** Reads {@code bytes} into {@code w}, checking every byte is consumed. */
  private static <T extends Writable> T deserialize(byte[] bytes, T w) throws IOException {
    DataInputBuffer in = new DataInputBuffer();
    in.reset(bytes, bytes.length);
    w.readFields(in);
    assertEquals(bytes.length, in.getPosition(), "readFields consumes exactly what write wrote");
    return w;
  }

  private static int randomInt(SplittableRandom r) {
    switch (r.nextInt(4)) {
      case 0:
        return EXTREMES[r.nextInt(EXTREMES.length)];
      case 1:
        return r.nextInt(-3, 4); // many ties
      default:
        return r.nextInt();
    }
  }

  // ---- SubVolumeKey -------------------------------------------------------------------------

  private static SubVolumeKey volumeKey(long seed) {
    SplittableRandom r = new SplittableRandom(seed);
    Camera cam = Camera.frame(ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 170 - 85),
        new double[] {-0.5, -0.25, -1}, new double[] {40.5, 20.75, 33}, 17 + r.nextInt(50), 9 + r.nextInt(50),
        0.5 + r.nextDouble());
    FrameGeometry g = new FrameGeometry(cam, new double[] {1, 0.5, 2}, 0.1 + r.nextDouble(), r.nextDouble() * 100 - 50);
    SubVolumeKey k = new SubVolumeKey();
    k.set(r.nextInt(100), r.nextInt(10_000), new int[] {r.nextInt(99), r.nextInt(99), r.nextInt(99)},
        new int[] {1 + r.nextInt(64), 1 + r.nextInt(64), 1 + r.nextInt(64)},
        new int[] {r.nextInt(99), r.nextInt(99), r.nextInt(99)},
        new int[] {r.nextInt(500), r.nextInt(500), r.nextInt(500), r.nextInt(500)}, g,
        Interpolation.values()[r.nextInt(Interpolation.values().length)], 0.25 + r.nextDouble(),
        0.5 + r.nextDouble(), Projection.values()[r.nextInt(Projection.values().length)]);
    return k;
  }

  private static void assertSameVolumeKey(SubVolumeKey a, SubVolumeKey b) {
    assertEquals(a.frame(), b.frame());
    assertEquals(a.brick(), b.brick());
    assertArrayEquals(a.brickOrigin(), b.brickOrigin());
    assertArrayEquals(a.brickSize(), b.brickSize());
    assertArrayEquals(a.storedOrigin(), b.storedOrigin());
    assertArrayEquals(a.footprint(), b.footprint());
    assertSame(a.resampling(), b.resampling());
    assertSame(a.projection(), b.projection());
    assertEquals(a.zoom(), b.zoom());
    assertEquals(a.scale(), b.scale());
    Camera ca = a.camera();
    Camera cb = b.camera();
    assertArrayEquals(ca.dir(), cb.dir());
    assertArrayEquals(ca.right(), cb.right());
    assertArrayEquals(ca.up(), cb.up());
    assertArrayEquals(ca.centre(), cb.centre());
    assertEquals(ca.width(), cb.width());
    assertEquals(ca.height(), cb.height());
    assertEquals(ca.pixelsX(), cb.pixelsX());
    assertEquals(ca.pixelsY(), cb.pixelsY());
    assertEquals(ca.distance(), cb.distance());
    double[] sp = {1, 0.5, 2};
    assertEquals(a.geometry(sp).t0(), b.geometry(sp).t0());
    assertEquals(a.geometry(sp).dt(), b.geometry(sp).dt());
    assertEquals(a.geometry(sp).isJittered(), b.geometry(sp).isJittered());
    assertEquals(a.geometry(sp).jitterSeed(), b.geometry(sp).jitterSeed());
    assertEquals(a, b);
  }

  @Test
  void subVolumeKeyRoundTripsEveryField() throws IOException {
    SubVolumeKey reused = new SubVolumeKey();
    for (long seed = 1; seed <= 20; seed++) {
      SubVolumeKey k = volumeKey(seed);
      SubVolumeKey fresh = deserialize(serialize(k), new SubVolumeKey());
      assertSameVolumeKey(k, fresh);
      // a reused key takes every field of the new record
      deserialize(serialize(k), reused);
      assertSameVolumeKey(k, reused);
      assertEquals(0, k.compareTo(reused));
    }
  }

  /** A jittered lattice reaches the mapper whole: its frame and seed, so every ray's offset is the driver's. */
  @Test
  void subVolumeKeyCarriesTheJitter() throws IOException {
    Camera cam = Camera.frame(ViewSpec.of(33, -21), new double[] {-0.5, -0.5, -0.5}, new double[] {9.5, 7.5, 5.5},
        31, 23, 1);
    FrameGeometry g = new FrameGeometry(cam, new double[] {1, 1, 1}, 0.37, -12.125).jittered(3, Integer.MAX_VALUE);
    SubVolumeKey k = new SubVolumeKey();
    k.set(3, 7, new int[] {1, 2, 3}, new int[] {4, 5, 6}, new int[] {0, 1, 2}, new int[] {5, 6, 7, 8}, g,
        Interpolation.NEAREST, 2.0, 1.0, Projection.DVR);
    SubVolumeKey b = deserialize(serialize(k), new SubVolumeKey());
    FrameGeometry gb = b.geometry(new double[] {1, 1, 1});
    assertTrue(gb.isJittered());
    assertEquals(3, gb.jitterFrame());
    assertEquals(Integer.MAX_VALUE, gb.jitterSeed());
    for (int row = 0; row < 23; row++) {
      for (int col = 0; col < 31; col++) {
        assertEquals(g.ray(col, row).t0(), gb.ray(col, row).t0(), 0, "pixel " + col + "," + row);
      }
    }
    SubVolumeKey plain = new SubVolumeKey();
    plain.set(3, 7, new int[] {1, 2, 3}, new int[] {4, 5, 6}, new int[] {0, 1, 2}, new int[] {5, 6, 7, 8},
        new FrameGeometry(cam, new double[] {1, 1, 1}, 0.37, -12.125), Interpolation.NEAREST, 2.0, 1.0, Projection.DVR);
    assertFalse(deserialize(serialize(plain), new SubVolumeKey()).geometry(new double[] {1, 1, 1}).isJittered());
    assertNotEquals(plain, b, "keys of jittered and plain lattices differ");
  }

  @Test
  void subVolumeKeyCarriesTheFrameGeometry() throws IOException {
    Camera cam = Camera.frame(ViewSpec.of(33, -21), new double[] {-0.5, -0.5, -0.5}, new double[] {9.5, 7.5, 5.5},
        31, 23, 1);
    FrameGeometry g = new FrameGeometry(cam, new double[] {1, 1, 1}, 0.37, -12.125);
    SubVolumeKey k = new SubVolumeKey();
    k.set(3, 7, new int[] {1, 2, 3}, new int[] {4, 5, 6}, new int[] {0, 1, 2}, new int[] {5, 6, 7, 8}, g,
        Interpolation.NEAREST, 2.0, 1.0, Projection.DVR);
    SubVolumeKey b = deserialize(serialize(k), new SubVolumeKey());
    FrameGeometry gb = b.geometry(new double[] {1, 1, 1});
    assertEquals(-12.125, gb.t0());
    assertEquals(0.37, gb.dt());
    assertArrayEquals(cam.dir(), gb.camera().dir());
    double[] o1 = new double[3];
    double[] o2 = new double[3];
    cam.rayOrigin(30, 22, o1);
    gb.camera().rayOrigin(30, 22, o2);
    assertArrayEquals(o1, o2, "a deserialised camera casts the same rays");
  }

  @Test
  void subVolumeKeyOrdersByFrameThenBrick() {
    SubVolumeKey a = volumeKey(1);
    SubVolumeKey b = volumeKey(2);
    SubVolumeKey[] keys = {a, b};
    int[][] fb = {{0, 5}, {1, 0}};
    for (int i = 0; i < 2; i++) {
      SubVolumeKey k = keys[i];
      k.set(fb[i][0], fb[i][1], k.brickOrigin(), k.brickSize(), k.storedOrigin(), k.footprint(),
          k.geometry(new double[] {1, 1, 1}), k.resampling(), k.zoom(), k.scale(), k.projection());
    }
    assertTrue(a.compareTo(b) < 0, "frame 0 brick 5 sorts before frame 1 brick 0");
    assertTrue(b.compareTo(a) > 0);
  }

  // ---- BrickRecord (bricks.seq's value) -------------------------------------------------------

  @Test
  void brickRecordRoundTripsEveryDtype() throws IOException {
    SplittableRandom r = new SplittableRandom(7);
    BrickRecord reused = new BrickRecord();
    for (DType t : DType.values()) {
      for (int[] dims : new int[][] {{3, 4, 5}, {1, 1, 1}, {7, 2, 9}, {2, 3, 1}}) {
        int n = dims[0] * dims[1] * dims[2] * t.bytes();
        byte[] data = new byte[n];
        for (int i = 0; i < n; i++) {
          data[i] = (byte) r.nextInt(256);
        }
        int brick = r.nextInt(1 << 20);
        Brick v = new Brick(brick, t, dims, data);
        for (BrickRecord rec : new BrickRecord[] {deserialize(serialize(new BrickRecord(v)), new BrickRecord()),
            deserialize(serialize(new BrickRecord(v)), reused)}) {
          Brick back = rec.get();
          assertEquals(brick, back.index());
          assertSame(t, back.dtype());
          assertArrayEquals(dims, back.dims());
          assertEquals(n, back.length());
          assertEquals(dims[0] * dims[1] * dims[2], back.voxelCount());
          assertArrayEquals(data, Arrays.copyOf(back.data(), back.length()), t + " voxel bytes");
          assertEquals(v.crc32c(), back.crc32c());
        }
      }
    }
  }

  @Test
  void brickCrcCoversOnlyValidBytes() throws IOException {
    byte[] big = new byte[64];
    Arrays.fill(big, (byte) 9);
    BrickRecord rec = deserialize(serialize(new BrickRecord(new Brick(0, DType.UINT8, new int[] {4, 4, 4}, big))),
        new BrickRecord());
    byte[] small = {1, 2, 3, 4, 5, 6};
    Brick s = new Brick(1, DType.UINT16, new int[] {3, 1, 1}, small);
    deserialize(serialize(new BrickRecord(s)), rec);
    Brick reused = rec.get();
    assertEquals(6, reused.length());
    assertEquals(64, reused.data().length, "the larger array is reused");
    assertEquals(s.crc32c(), reused.crc32c(), "stale bytes past length() must not enter the checksum");
    java.util.zip.CRC32C c = new java.util.zip.CRC32C();
    c.update(small);
    assertEquals(c.getValue(), reused.crc32c());
    float[] f = new float[3];
    reused.toFloats(f);
    assertArrayEquals(new float[] {0x0201, 0x0403, 0x0605}, f, "little-endian uint16");
  }

  @Test
  void brickRecordRefusesALengthItsDimsDoNotNeed() throws IOException {
    byte[] b = serialize(new BrickRecord(new Brick(3, DType.UINT16, new int[] {2, 2, 2}, new byte[16])));
    // the int after index, dtype code and three dims is the byte count: make it disagree
    java.nio.ByteBuffer.wrap(b).putInt(4 + 1 + 12, 15);
    IOException e = org.junit.jupiter.api.Assertions.assertThrows(IOException.class, () -> deserialize(b, new BrickRecord()));
    assertTrue(e.getMessage().contains("brick 3") && e.getMessage().contains("need 16"), e.getMessage());
  }

  // ---- SubImageKey / FragmentWritable ----------------------------------------------------------

  @Test
  void subImageKeyRoundTripsExtremeInts() throws IOException {
    SubImageKey reused = new SubImageKey();
    for (int f : EXTREMES) {
      for (int t : EXTREMES) {
        for (int d : new int[] {Integer.MIN_VALUE, -1, 0, 7, Integer.MAX_VALUE}) {
          SubImageKey k = new SubImageKey(f, t, d);
          byte[] b = serialize(k);
          assertEquals(SubImageKey.BYTES, b.length);
          deserialize(b, reused);
          assertEquals(f, reused.frame());
          assertEquals(t, reused.tile());
          assertEquals(d, reused.depthRank());
          assertEquals(k, reused);
          assertEquals(k.hashCode(), reused.hashCode());
        }
      }
    }
  }

  private static Fragment imageValue(SplittableRandom r, int w, int h, int c) {
    Fragment v = new Fragment();
    v.reset(r.nextInt(-5, 1000), r.nextInt(-5, 1000), w, h, c);
    float[] specials = {Float.NaN, -0.0f, Float.POSITIVE_INFINITY, Float.MIN_VALUE, -Float.MAX_VALUE};
    for (int i = 0; i < v.floatCount(); i++) {
      v.data()[i] = r.nextInt(8) == 0 ? specials[r.nextInt(specials.length)] : (float) (r.nextDouble() * 200 - 100);
    }
    return v;
  }

  private static void assertSameImage(Fragment a, Fragment b) {
    assertEquals(a.x0(), b.x0());
    assertEquals(a.y0(), b.y0());
    assertEquals(a.width(), b.width());
    assertEquals(a.height(), b.height());
    assertEquals(a.channels(), b.channels());
    assertEquals(a.level(), b.level(), "compositing level");
    assertEquals(a.floatCount(), b.floatCount());
    for (int i = 0; i < a.floatCount(); i++) {
      assertEquals(Float.floatToRawIntBits(a.data()[i]), Float.floatToRawIntBits(b.data()[i]), "float " + i);
    }
  }

  @Test
  void fragmentWritableRoundTripsAndReusesItsBuffer() throws IOException {
    SplittableRandom r = new SplittableRandom(11);
    FragmentWritable reusedW = new FragmentWritable();
    Fragment reused = reusedW.get();
    int[][] shapes = {{5, 4, 4}, {2, 1, 1}, {7, 6, 4}, {0, 3, 1}, {3, 3, 1}, {16, 9, 4}};
    for (int[] s : shapes) {
      Fragment v = imageValue(r, s[0], s[1], s[2]);
      v.setLevel(r.nextInt(3)); // a map-side piece's level rides in the channel field's upper half
      if (v.floatCount() > 1) {
        v.data()[0] = Float.intBitsToFloat(0x7fc00123); // a NaN's payload travels too
        v.data()[1] = -0.0f;
      }
      byte[] b = serialize(new FragmentWritable(v));
      assertEquals(FragmentWritable.serializedBytes(v), b.length);
      java.nio.ByteBuffer wire = java.nio.ByteBuffer.wrap(b);
      for (int i = 0; i < v.floatCount(); i++) {
        assertEquals(Float.floatToRawIntBits(v.data()[i]), wire.getInt(20 + 4 * i), "float " + i + " big-endian on the wire");
      }
      assertSameImage(v, deserialize(b, new FragmentWritable()).get());
      float[] before = reused.data();
      deserialize(b, reusedW);
      assertSameImage(v, reused);
      assertTrue(reused.data().length >= reused.floatCount());
      if (before.length >= v.floatCount()) {
        assertSame(before, reused.data(), "a large enough buffer is reused for " + Arrays.toString(s));
      }
    }
  }

  @Test
  void aCorruptFragmentLevelIsRefused() throws IOException {
    Fragment v = imageValue(new SplittableRandom(3), 2, 2, 4);
    byte[] b = serialize(new FragmentWritable(v));
    int level = org.volmr.render.CompositeOrder.MAX_LEVELS + 1; // past any order's levels (a box order's are up to 19)
    java.nio.ByteBuffer.wrap(b).putInt(16, 4 | level << 16);
    IOException e = org.junit.jupiter.api.Assertions.assertThrows(IOException.class, () -> deserialize(b, new FragmentWritable()));
    assertTrue(e.getMessage().contains("compositing level " + level), e.getMessage());
  }

  // ---- BrickSplit ---------------------------------------------------------------------------

  @Test
  void brickSplitRoundTrips() throws IOException {
    Path p = new Path("file:///tmp/vol/bricks.seq");
    BrickSplit reused = new BrickSplit(new Path("file:///x"), 1, 2, new String[0], new int[] {1, 2, 3, 4, 5, 6, 7});
    for (int[] bricks : new int[][] {{4, 5, 6, 7}, {0}, {}, {123456789, Integer.MAX_VALUE}}) {
      long start = 1L << 33;
      BrickSplit s = new BrickSplit(p, start, 98765, new String[] {"h1", "h2"}, bricks);
      for (BrickSplit back : new BrickSplit[] {deserialize(serialize(s), new BrickSplit()), deserialize(serialize(s), reused)}) {
        assertEquals(p, back.getPath());
        assertEquals(start, back.getStart());
        assertEquals(98765, back.getLength());
        assertArrayEquals(bricks, back.bricks());
      }
    }
  }

  @Test
  void brickSplitDoesNotShareItsArray() {
    int[] bricks = {1, 2, 3};
    BrickSplit s = new BrickSplit(new Path("file:///a"), 0, 1, new String[0], bricks);
    bricks[0] = 99;
    s.bricks()[1] = 99;
    assertArrayEquals(new int[] {1, 2, 3}, s.bricks());
  }

  // ---- comparators --------------------------------------------------------------------------

  @Test
  void registeredComparatorIsTheRawOne() {
    assertInstanceOf(SubImageKey.Comparator.class, WritableComparator.get(SubImageKey.class));
  }

  @Test
  void rawComparatorAgreesWithCompareTo() throws IOException {
    WritableComparator raw = WritableComparator.get(SubImageKey.class);
    SplittableRandom r = new SplittableRandom(2024);
    int n = 12_000;
    SubImageKey[] keys = new SubImageKey[n];
    SubImageKey[] others = new SubImageKey[n];
    for (int i = 0; i < n; i++) {
      SubImageKey a = new SubImageKey(randomInt(r), randomInt(r), randomInt(r));
      keys[i] = a;
      switch (r.nextInt(5)) {
        case 0:
          others[i] = new SubImageKey(a.frame(), a.tile(), a.depthRank()); // equal
          break;
        case 1:
          others[i] = new SubImageKey(a.frame(), a.tile(), randomInt(r)); // differs in rank only
          break;
        case 2:
          others[i] = new SubImageKey(a.frame(), randomInt(r), randomInt(r)); // same frame
          break;
        default:
          others[i] = new SubImageKey(randomInt(r), randomInt(r), randomInt(r));
          break;
      }
    }
    int[] seen = new int[3];
    for (int i = 0; i < n; i++) {
      byte[] bi = serialize(keys[i]);
      // the second key sits at an offset, as in a sort buffer
      int off = r.nextInt(5);
      byte[] buf = new byte[off + SubImageKey.BYTES + 3];
      System.arraycopy(serialize(others[i]), 0, buf, off, SubImageKey.BYTES);
      int expected = Integer.signum(keys[i].compareTo(others[i]));
      int got = Integer.signum(raw.compare(bi, 0, SubImageKey.BYTES, buf, off, SubImageKey.BYTES));
      assertEquals(expected, got, keys[i] + " vs " + others[i]);
      assertEquals(-expected, Integer.signum(raw.compare(buf, off, SubImageKey.BYTES, bi, 0, SubImageKey.BYTES)));
      seen[expected + 1]++;
    }
    assertTrue(seen[0] > 1000 && seen[2] > 1000 && seen[1] > 1000, "both orders and ties occur: " + Arrays.toString(seen));
  }

  @Test
  void rawComparatorOrdersSignedIntsNumerically() throws IOException {
    WritableComparator raw = WritableComparator.get(SubImageKey.class);
    for (int a = 0; a < EXTREMES.length; a++) {
      for (int b = 0; b < EXTREMES.length; b++) {
        for (int field = 0; field < 3; field++) {
          int[] x = {5, 5, 5};
          int[] y = {5, 5, 5};
          x[field] = EXTREMES[a];
          y[field] = EXTREMES[b];
          byte[] bx = serialize(new SubImageKey(x[0], x[1], x[2]));
          byte[] by = serialize(new SubImageKey(y[0], y[1], y[2]));
          assertEquals(Integer.signum(Integer.compare(a, b)), Integer.signum(raw.compare(bx, 0, 12, by, 0, 12)),
              "field " + field + ": " + EXTREMES[a] + " vs " + EXTREMES[b]);
        }
      }
    }
  }

  @Test
  void groupComparatorGroupsExactlyOnFrameAndTile() throws IOException {
    SubImageKey.GroupComparator g = new SubImageKey.GroupComparator();
    SplittableRandom r = new SplittableRandom(99);
    int equalGroups = 0;
    for (int i = 0; i < 10_000; i++) {
      SubImageKey a = new SubImageKey(randomInt(r), randomInt(r), randomInt(r));
      SubImageKey b;
      switch (r.nextInt(3)) {
        case 0:
          b = new SubImageKey(a.frame(), a.tile(), randomInt(r)); // same group, other rank
          break;
        case 1:
          b = new SubImageKey(a.frame(), randomInt(r), a.depthRank());
          break;
        default:
          b = new SubImageKey(randomInt(r), a.tile(), a.depthRank());
          break;
      }
      int c = Integer.compare(a.frame(), b.frame());
      int expected = Integer.signum(c != 0 ? c : Integer.compare(a.tile(), b.tile()));
      byte[] ba = serialize(a);
      byte[] bb = serialize(b);
      assertEquals(expected, Integer.signum(g.compare(ba, 0, ba.length, bb, 0, bb.length)), "raw: " + a + " vs " + b);
      assertEquals(expected, Integer.signum(g.compare(a, b)), "object: " + a + " vs " + b);
      if (expected == 0) {
        equalGroups++;
        if (a.depthRank() != b.depthRank()) {
          assertNotEquals(0, WritableComparator.get(SubImageKey.class).compare(ba, 0, 12, bb, 0, 12),
              "the sort comparator still orders ranks within a group");
        }
      }
    }
    assertTrue(equalGroups > 3000, "same-group pairs were exercised: " + equalGroups);
  }

  // ---- TilePartitioner ----------------------------------------------------------------------

  @Test
  void partitionerKeepsAllRanksOfATileTogether() {
    TilePartitioner p = new TilePartitioner();
    SplittableRandom r = new SplittableRandom(5);
    for (int i = 0; i < 2000; i++) {
      int frame = randomInt(r);
      int tile = randomInt(r);
      int parts = 1 + r.nextInt(97);
      int first = p.getPartition(new SubImageKey(frame, tile, randomInt(r)), null, parts);
      for (int k = 0; k < 5; k++) {
        assertEquals(first, p.getPartition(new SubImageKey(frame, tile, randomInt(r)), null, parts),
            "frame " + frame + " tile " + tile);
      }
    }
  }

  @Test
  void partitionerDealsWholeFramesWhenTheReducersWriteThem() {
    TilePartitioner p = new TilePartitioner();
    Configuration c = new Configuration(false);
    c.setBoolean(JobKeys.FRAMES_IN_REDUCERS.key(), true);
    p.setConf(c);
    SplittableRandom r = new SplittableRandom(7);
    for (int i = 0; i < 2000; i++) {
      int frame = r.nextInt(100_000);
      int parts = 1 + r.nextInt(97);
      assertEquals(frame % parts, p.getPartition(new SubImageKey(frame, randomInt(r), randomInt(r)), null, parts),
          "frame " + frame + " of " + parts + " reducers");
    }
    c.setBoolean(JobKeys.FRAMES_IN_REDUCERS.key(), false);
    p.setConf(c);
    for (int t = 0; t < 7; t++) {
      assertEquals(ReducerPlan.hash(3, t, 7), p.getPartition(new SubImageKey(3, t, 0), null, 7),
          "tiles spread again when the client assembles (hashed without a plan)");
    }
  }

  @Test
  void partitionerStaysInRange() {
    TilePartitioner p = new TilePartitioner();
    SplittableRandom r = new SplittableRandom(6);
    for (int i = 0; i < 20_000; i++) {
      int parts = i % 4 == 0 ? 1 + r.nextInt(3) : 1 + r.nextInt(5000);
      SubImageKey k = new SubImageKey(randomInt(r), randomInt(r), randomInt(r));
      int part = p.getPartition(k, null, parts);
      assertTrue(part >= 0 && part < parts, k + " -> " + part + " of " + parts);
    }
  }
}
