package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.SplittableRandom;
import java.util.TreeSet;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.FrameWriter;
import org.volmr.render.Compositing;
import org.volmr.render.Fragment;
import org.volmr.render.TileGrid;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.VolumeMeta;

/**
 * A reducer that writes its own frames ({@link FrameFlow}): it writes exactly its share (frame mod
 * reducers), the frames that got no tile as empty ones, each the same bytes as the client's
 * assembly writes from the same tiles; a tile outside its share, or of a frame already written, is
 * an error naming the frame.
 */
class FrameFlowTest {
  @TempDir
  Path tmp;

  private static Scene scene(int frames) {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.width = 37;
    s.height = 29;
    s.frames = frames;
    s.orbit = 90;
    s.outputs = new java.util.ArrayList<>(java.util.List.of("png", "pfm"));
    return s.build();
  }

  private static Fragment randomTile(SplittableRandom r, TileGrid grid, int tile) {
    int[] rect = grid.rect(tile);
    Fragment f = new Fragment();
    f.reset(rect[0], rect[1], rect[2], rect[3], 4);
    for (int i = 0; i < f.floatCount(); i += 4) {
      float a = (float) r.nextDouble();
      f.data()[i] = a * (float) r.nextDouble();
      f.data()[i + 1] = a * (float) r.nextDouble();
      f.data()[i + 2] = a * (float) r.nextDouble();
      f.data()[i + 3] = a;
    }
    return f;
  }

  private static TreeSet<String> names(Path dir) throws Exception {
    try (Stream<Path> s = Files.list(dir)) {
      return s.map(p -> p.getFileName().toString()).collect(java.util.stream.Collectors.toCollection(TreeSet::new));
    }
  }

  @Test
  void writesItsShareEmptyFramesIncludedAsTheAssemblyWould() throws Exception {
    Configuration conf = new Configuration();
    VolumeMeta meta = TestMetas.of(new int[] {8, 8, 8}, new int[] {4, 4, 4}, new double[] {1, 1, 1});
    Scene scene = scene(8);
    TileGrid grid = new TileGrid(37, 29, 8);
    SplittableRandom r = new SplittableRandom(4);
    Path flowDir = tmp.resolve("flow");
    Path wantDir = tmp.resolve("want");
    Files.createDirectories(flowDir);
    Files.createDirectories(wantDir);
    // reducer 1 of 3: frames 1, 4, 7; tiles for frame 4 only (some of its tiles), nothing for 1 and 7
    FrameFlow flow = new FrameFlow(new FrameWriter(conf, new org.apache.hadoop.fs.Path(flowDir.toUri()), scene, meta),
        Projection.DVR, grid, 8, 1, 3, 2);
    float[] frame4 = new float[37 * 29 * 4];
    Compositing.clear(Projection.DVR, frame4, 37 * 29);
    for (int t = 0; t < grid.tileCount(); t += 2) {
      Fragment tile = randomTile(r, grid, t);
      grid.place(tile, frame4, 4);
      flow.tile(4, tile);
    }
    flow.finish();
    FrameWriter want = new FrameWriter(conf, new org.apache.hadoop.fs.Path(wantDir.toUri()), scene, meta);
    float[] empty = new float[37 * 29 * 4];
    Compositing.clear(Projection.DVR, empty, 37 * 29);
    want.write(1, empty, 37, 29);
    want.write(4, frame4, 37, 29);
    want.write(7, empty, 37, 29);
    assertEquals(names(wantDir), names(flowDir), "the share's frames, no others");
    assertEquals(6, names(flowDir).size(), "PNG and PFM of frames 1, 4 and 7: " + names(flowDir));
    for (String n : names(wantDir)) {
      assertArrayEquals(Files.readAllBytes(wantDir.resolve(n)), Files.readAllBytes(flowDir.resolve(n)), n);
    }
    assertFalse(Files.readAllBytes(flowDir.resolve(FrameWriter.stem(4) + ".pfm")).length == 0);
  }

  @Test
  void aTileOutsideTheShareOrAfterItsFrameIsAnError() throws Exception {
    Configuration conf = new Configuration();
    VolumeMeta meta = TestMetas.of(new int[] {8, 8, 8}, new int[] {4, 4, 4}, new double[] {1, 1, 1});
    TileGrid grid = new TileGrid(37, 29, 8);
    SplittableRandom r = new SplittableRandom(5);
    FrameFlow flow = new FrameFlow(new FrameWriter(conf, new org.apache.hadoop.fs.Path(tmp.toUri()), scene(8), meta),
        Projection.DVR, grid, 8, 0, 2, 1);
    java.io.IOException e = assertThrows(java.io.IOException.class, () -> flow.tile(3, randomTile(r, grid, 0)));
    assertTrue(e.getMessage().contains("frame 3") && e.getMessage().contains("not its share"), e.getMessage());
    flow.tile(2, randomTile(r, grid, 0));
    flow.tile(4, randomTile(r, grid, 0));
    e = assertThrows(java.io.IOException.class, () -> flow.tile(2, randomTile(r, grid, 1)));
    assertTrue(e.getMessage().contains("frame 2") && e.getMessage().contains("after that frame was written"), e.getMessage());
    flow.abort();
    assertThrows(IllegalArgumentException.class, () -> new FrameFlow(null, Projection.DVR, grid, 8, 2, 2, 1));
  }
}
