package org.volmr.image;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.InputStream;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.Random;
import java.util.TreeMap;
import java.util.stream.Collectors;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.render.Compositing;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.VolumeMeta;

/**
 * A frame written from raw bands of any height (1 row, a few rows, a tile row, the whole frame)
 * has the same bytes in every file, and its PFM holds exactly the whole-image finished values
 * ({@link Compositing#finishAtOutputSize}): band borders, the 2D scale's row interpolation across
 * them, the ray sum's range pass, DVR's transparent PNG, the isosurface depth image and the
 * viridis map included. Each band is read at most three times a frame (range, PNG, PFM passes).
 */
class FrameWriterBandsTest {
  @TempDir
  Path tmp;

  @Test
  void bandsOfAnyHeightWriteTheSameFrame() throws Exception {
    VolumeMeta meta = TestMetas.of(new int[] {20, 18, 16}, new int[] {8, 8, 8}, new double[] {1, 1, 1});
    meta.valueRange = new double[] {-0.5, 2};
    Object[][] cases = {
        {"mip", 2.5, false, null, 8},
        {"sum", 2.0, false, null, 8},
        {"dvr", 3.0, true, null, 8},
        {"dvr", 1.0, false, null, 16},
        {"iso", 2.0, true, null, 8},
        {"average", 1.0, false, "viridis", 16},
        {"minip", 1.5, true, "viridis", 8},
    };
    Random rnd = new Random(11);
    for (Object[] c : cases) {
      SceneSpec s = new SceneSpec();
      s.projection = (String) c[0];
      s.width = 41;
      s.height = 29;
      s.scale = (Double) c[1];
      s.transparent = (Boolean) c[2];
      s.colormap = (String) c[3];
      s.pngBits = (Integer) c[4];
      Scene scene = s.build();
      Projection p = scene.projectionMode();
      int[] rs = scene.imageSize(meta);
      int rw = rs[0];
      int rh = rs[1];
      float[] raw = randomRaw(p, rw * rh, rnd);
      String name = c[0] + "-s" + c[1] + (s.transparent ? "-t" : "") + (s.colormap != null ? "-v" : "") + "-" + s.pngBits;
      TreeMap<String, byte[]> whole = write(scene, meta, RawBands.of(raw, rw, rh, p.channels(), rh), name + "-whole", rh);
      assertTrue(whole.containsKey("frame-00000.png") && whole.containsKey("frame-00000.pfm"), name + ": " + whole.keySet());
      if (p == Projection.ISO) {
        assertTrue(whole.containsKey("frame-00000-depth.pfm"), name + ": no depth image");
      }
      float[] expected = Compositing.finishAtOutputSize(scene, meta, raw, rw, rh);
      try (InputStream in = new java.io.ByteArrayInputStream(whole.get("frame-00000.pfm"))) {
        assertArrayEquals(expected, PfmReader.read(in, name).data, name + ": PFM differs from the whole-image finished values");
      }
      for (int bh : new int[] {1, 4, 7, 16}) {
        TreeMap<String, byte[]> banded = write(scene, meta, RawBands.of(raw, rw, rh, p.channels(), bh), name + "-b" + bh, bh);
        assertEquals(whole.keySet(), banded.keySet(), name + " bands of " + bh);
        for (String f : whole.keySet()) {
          assertArrayEquals(whole.get(f), banded.get(f), name + " bands of " + bh + ": " + f + " differs");
        }
      }
    }
  }

  /** Hadoop's raw local file system under another class: FrameWriter takes Hadoop's own path through it. */
  public static final class OtherLocalFileSystem extends org.apache.hadoop.fs.RawLocalFileSystem {
  }

  /**
   * On the plain local file system frames are written directly (Hadoop's create would run a child process per file to
   * set its permissions where its native library is missing), with the same bytes and names as through Hadoop's layer.
   */
  @Test
  void onTheLocalFileSystemFramesAreWrittenDirectlyWithTheSameBytes() throws Exception {
    VolumeMeta meta = TestMetas.of(new int[] {20, 18, 16}, new int[] {8, 8, 8}, new double[] {1, 1, 1});
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.width = 23;
    s.height = 17;
    Scene scene = s.build();
    float[] raw = randomRaw(scene.projectionMode(), 23 * 17, new Random(3));
    Path direct = tmp.resolve("direct");
    org.apache.hadoop.fs.Path directDir = new org.apache.hadoop.fs.Path(direct.toUri());
    org.apache.hadoop.fs.FileSystem fs = FrameWriter.imageFs(new Configuration(), directDir);
    assertTrue(FrameWriter.Stream.plainLocalFile(fs, directDir) != null, "written directly: " + fs.getClass());
    new FrameWriter(new Configuration(), directDir, scene, meta).write(0, RawBands.of(raw, 23, 17, 1, 17));
    Configuration other = new Configuration();
    other.set("fs.file.impl", OtherLocalFileSystem.class.getName());
    other.setBoolean("fs.file.impl.disable.cache", true);
    Path layered = tmp.resolve("layered");
    org.apache.hadoop.fs.Path layeredDir = new org.apache.hadoop.fs.Path(layered.toUri());
    assertEquals(null, FrameWriter.Stream.plainLocalFile(FrameWriter.imageFs(other, layeredDir), layeredDir));
    new FrameWriter(other, layeredDir, scene, meta).write(0, RawBands.of(raw, 23, 17, 1, 17));
    List<String> names;
    try (Stream<Path> list = Files.list(direct)) {
      names = list.map(f -> f.getFileName().toString()).sorted().collect(Collectors.toList());
    }
    assertEquals(List.of("frame-00000.pfm", "frame-00000.png"), names, "the frames alone, no temporary file");
    try (Stream<Path> list = Files.list(layered)) {
      assertEquals(names, list.map(f -> f.getFileName().toString()).sorted().collect(Collectors.toList()));
    }
    for (String f : names) {
      assertArrayEquals(Files.readAllBytes(layered.resolve(f)), Files.readAllBytes(direct.resolve(f)), f);
    }
  }

  /** Writes frame 0 through a band source that counts its reads; returns file name -> bytes. */
  private TreeMap<String, byte[]> write(Scene scene, VolumeMeta meta, RawBands bands, String name, int bh) throws Exception {
    int bandCount = (bands.height() + bh - 1) / bh;
    int[] reads = new int[bandCount];
    RawBands counting = new RawBands() {
      @Override
      public int width() {
        return bands.width();
      }

      @Override
      public int height() {
        return bands.height();
      }

      @Override
      public int channels() {
        return bands.channels();
      }

      @Override
      public int bandHeight() {
        return bands.bandHeight();
      }

      @Override
      public void readBand(int band, float[] dst) throws java.io.IOException {
        reads[band]++;
        bands.readBand(band, dst);
      }
    };
    Path dir = tmp.resolve(name);
    Files.createDirectories(dir);
    new FrameWriter(new Configuration(), new org.apache.hadoop.fs.Path(dir.toUri()), scene, meta).write(0, counting);
    for (int b = 0; b < bandCount; b++) {
      assertTrue(reads[b] >= 1 && reads[b] <= 3, name + ": band " + b + " read " + reads[b] + " times");
    }
    TreeMap<String, byte[]> files = new TreeMap<>();
    try (Stream<Path> list = Files.list(dir)) {
      List<Path> ps = list.collect(Collectors.toList());
      for (Path f : ps) {
        files.put(f.getFileName().toString(), Files.readAllBytes(f));
      }
    }
    return files;
  }

  /** Raw pixels as the compositor leaves them, empty pixels included. */
  private static float[] randomRaw(Projection p, int px, Random rnd) {
    int ch = p.channels();
    float[] raw = new float[px * ch];
    Compositing.clear(p, raw, px);
    for (int i = 0; i < px; i++) {
      if (rnd.nextInt(5) == 0) {
        continue; // no sample reached this pixel
      }
      switch (p) {
        case DVR: {
          float a = rnd.nextFloat();
          for (int c = 0; c < 3; c++) {
            raw[4 * i + c] = a * rnd.nextFloat();
          }
          raw[4 * i + 3] = a;
          break;
        }
        case ISO:
          raw[2 * i] = 10 + 5 * rnd.nextFloat();
          raw[2 * i + 1] = rnd.nextFloat();
          break;
        case AVERAGE:
        case SLICE:
          raw[2 * i + 1] = 1 + rnd.nextInt(9);
          raw[2 * i] = raw[2 * i + 1] * (rnd.nextFloat() * 2.5f - 0.5f);
          break;
        default:
          raw[i] = rnd.nextFloat() * 2.5f - 0.5f;
      }
    }
    return raw;
  }
}
