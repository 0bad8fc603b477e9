package org.volmr.testutil;

import java.io.IOException;
import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.IntWritable;
import org.apache.hadoop.io.SequenceFile;
import org.volmr.cl.ClContext;
import org.volmr.mapreduce.SubImageValue;
import org.volmr.mapreduce.SubVolumeValue;
import org.volmr.render.BrickRenderEngine;
import org.volmr.render.Compositing;
import org.volmr.render.TileCompositor;
import org.volmr.render.TileGrid;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.volume.VolumeMeta;

/**
 * The OpenCL path without Hadoop: every brick through {@link BrickRenderEngine}, fragments sorted
 * by (tile, rank), composited with {@link TileCompositor}. Lets tests check kernels against the
 * reference on many random inputs quickly; the job itself is tested separately.
 */
public final class InProcessRender {
  private InProcessRender() {}

  private static final class Frag implements Comparable<Frag> {
    final int tile;
    final int rank;
    final SubImageValue v;

    Frag(int tile, int rank, SubImageValue src) {
      this.tile = tile;
      this.rank = rank;
      this.v = new SubImageValue();
      v.reset(src.x0(), src.y0(), src.width(), src.height(), src.channels());
      System.arraycopy(src.data(), 0, v.data(), 0, src.floatCount());
    }

    @Override
    public int compareTo(Frag o) {
      int c = Integer.compare(tile, o.tile);
      return c != 0 ? c : Integer.compare(rank, o.rank);
    }
  }

  /** Final image of one frame. */
  public static float[] render(Configuration conf, Path dir, Scene scene, int frame, int tileSize) throws IOException {
    VolumeMeta meta = VolumeMeta.read(conf, dir);
    int[] size = scene.imageSize(meta);
    return Compositing.finish(scene.projectionMode(), renderRaw(conf, dir, scene, frame, tileSize), size[0] * size[1], scene, meta);
  }

  /** Isosurface depth image of one frame (0 where no hit). */
  public static float[] depth(Configuration conf, Path dir, Scene scene, int frame, int tileSize) throws IOException {
    VolumeMeta meta = VolumeMeta.read(conf, dir);
    int[] size = scene.imageSize(meta);
    return Compositing.depth(renderRaw(conf, dir, scene, frame, tileSize), size[0] * size[1]);
  }

  /** Raw composited image of one frame (see Compositing). */
  public static float[] renderRaw(Configuration conf, Path dir, Scene scene, int frame, int tileSize) throws IOException {
    VolumeMeta meta = VolumeMeta.read(conf, dir);
    ClContext cl = ClContext.shared("", "auto");
    List<Frag> frags = new ArrayList<>();
    try (BrickRenderEngine engine = new BrickRenderEngine(cl, scene, meta, tileSize, true);
        SequenceFile.Reader reader = new SequenceFile.Reader(conf, SequenceFile.Reader.file(new Path(dir, meta.bricksFile)))) {
      IntWritable key = new IntWritable();
      SubVolumeValue value = new SubVolumeValue();
      while (reader.next(key, value)) {
        engine.loadBrick(value);
        engine.render(frame, meta.bricks.get(value.brick()), (f, tile, rank, v) -> frags.add(new Frag(tile, rank, v)));
      }
    } catch (InterruptedException e) {
      Thread.currentThread().interrupt();
      throw new IOException(e);
    }
    java.util.Collections.sort(frags);
    Projection p = scene.projectionMode();
    int[] size = scene.imageSize(meta);
    TileGrid grid = new TileGrid(size[0], size[1], tileSize);
    int ch = p.channels();
    float[] raw = new float[size[0] * size[1] * ch];
    Compositing.clear(p, raw, size[0] * size[1]);
    TileCompositor comp = new TileCompositor(p);
    SubImageValue tileOut = new SubImageValue();
    int i = 0;
    while (i < frags.size()) {
      int tile = frags.get(i).tile;
      int[] r = grid.rect(tile);
      comp.begin(r[0], r[1], r[2], r[3]);
      while (i < frags.size() && frags.get(i).tile == tile) {
        comp.add(frags.get(i).v);
        i++;
      }
      comp.finish(tileOut);
      for (int y = 0; y < r[3]; y++) {
        System.arraycopy(tileOut.data(), y * r[2] * ch, raw, ((r[1] + y) * size[0] + r[0]) * ch, r[2] * ch);
      }
    }
    return raw;
  }
}
