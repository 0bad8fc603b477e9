package org.volmr.render;

import java.io.IOException;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.IntWritable;
import org.apache.hadoop.io.SequenceFile;
import org.volmr.cl.ClContext;
import org.volmr.mapreduce.SubImageValue;
import org.volmr.mapreduce.SubVolumeValue;
import org.volmr.mapreduce.VolmrConfig;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.volume.VolumeMeta;

/**
 * The OpenCL render path without Hadoop: every brick of a bricked volume through
 * {@link BrickRenderEngine}, the fragments sorted by (tile, depth rank) as the shuffle sorts
 * them, and each tile composited with {@link TileCompositor}, as the reducers do. The image is the
 * one the job makes (same kernels, same lattice, same compositing order), without the job's
 * start-up, shuffle and file output, so it serves tests, benchmarks and calibration renders.
 *
 * <p>The bricks are read from {@code bricks.seq} once, when the renderer is made, and kept in
 * memory; each render uploads them to the device again (as a map task does), so a render's time
 * covers upload, kernels and compositing. The OpenCL device is chosen by the same keys as the job
 * ({@code volmr.cl.platform}, {@code volmr.cl.device-type}, {@code volmr.cl.fp64-positions.enabled}).
 */
public final class DirectRenderer {
  private final VolumeMeta meta;
  private final List<SubVolumeValue> bricks;
  private final ClContext cl;
  private final boolean fp64;

  /** One rendered frame: the raw composited pixels (see {@link Compositing}) at the rendered size, and the engine's counts. */
  public static final class Frame {
    public final float[] raw;
    public final int width;
    public final int height;
    /** Samples taken by the kernels (after early ray termination). */
    public final long samplesTaken;
    /** Lattice samples inside the bricks. */
    public final long latticeSamples;

    Frame(float[] raw, int width, int height, long samplesTaken, long latticeSamples) {
      this.raw = raw;
      this.width = width;
      this.height = height;
      this.samplesTaken = samplesTaken;
      this.latticeSamples = latticeSamples;
    }
  }

  /** Reads the volume's metadata and all its bricks into memory and opens the OpenCL device the configuration names. */
  public DirectRenderer(Configuration conf, Path dir) throws IOException {
    this.meta = VolumeMeta.read(conf, dir);
    this.bricks = new ArrayList<>();
    try (SequenceFile.Reader reader = new SequenceFile.Reader(conf, SequenceFile.Reader.file(new Path(dir, meta.bricksFile)))) {
      IntWritable key = new IntWritable();
      SubVolumeValue value = new SubVolumeValue();
      while (reader.next(key, value)) {
        bricks.add(value);
        value = new SubVolumeValue();
      }
    }
    this.cl = ClContext.shared(VolmrConfig.CL_PLATFORM.get(conf), VolmrConfig.CL_DEVICE_TYPE.get(conf));
    this.fp64 = VolmrConfig.CL_FP64_POSITIONS.getBoolean(conf);
  }

  private DirectRenderer(VolumeMeta meta, List<SubVolumeValue> bricks, ClContext cl, boolean fp64) {
    this.meta = meta;
    this.bricks = bricks;
    this.cl = cl;
    this.fp64 = fp64;
  }

  private final java.util.Map<org.volmr.volume.DType, DirectRenderer> requantized = new java.util.HashMap<>();

  /**
   * The same volume as if stored with {@code type}'s integer levels spread linearly over the value
   * range: each voxel moved to the nearest of {@code 2^bits} levels between the volume's minimum and
   * maximum, kept in value units (float32 on the device, as every dtype is), so images compare
   * directly; the renderer is cached per type.
   */
  public DirectRenderer requantized(org.volmr.volume.DType type) {
    return requantized.computeIfAbsent(type, t -> {
      double lo = meta.valueRange[0];
      double hi = meta.valueRange[1];
      double levels = t.max() - t.min();
      double unit = hi > lo ? (hi - lo) / levels : 0;
      List<SubVolumeValue> out = new ArrayList<>();
      for (SubVolumeValue v : bricks) {
        int n = v.voxelCount();
        float[] f = new float[n];
        v.toFloats(f);
        meta.toValues(f, n);
        byte[] b = new byte[4 * n];
        for (int i = 0; i < n; i++) {
          double q = unit > 0 ? lo + Math.rint((f[i] - lo) / unit) * unit : f[i];
          // back to the stored units the engine maps to values again
          org.volmr.volume.DType.FLOAT32.put(b, i, (q - meta.valueOffset) / meta.valueScale);
        }
        out.add(new SubVolumeValue(v.brick(), org.volmr.volume.DType.FLOAT32, v.dims(), b));
      }
      return new DirectRenderer(meta, out, cl, fp64);
    });
  }

  public VolumeMeta meta() {
    return meta;
  }

  /** The OpenCL device in use. */
  public ClContext cl() {
    return cl;
  }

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

  /** Raw composited image of one frame at the rendered size ({@link Scene#imageSize}), with the engine's sample counts. */
  public Frame renderFrame(Scene scene, int frame, int tileSize) throws IOException {
    List<Frag> frags = new ArrayList<>();
    long taken;
    long lattice;
    try (BrickRenderEngine engine = new BrickRenderEngine(cl, scene, meta, tileSize, fp64)) {
      for (SubVolumeValue value : bricks) {
        engine.loadBrick(value);
        engine.render(frame, meta.bricks.get(value.brick()), (f, tile, rank, v) -> frags.add(new Frag(tile, rank, v)));
      }
      taken = engine.samplesTaken();
      lattice = engine.latticeSamples();
    } catch (InterruptedException e) {
      Thread.currentThread().interrupt();
      throw new IOException(e);
    }
    Collections.sort(frags);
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
      grid.place(tileOut, raw, ch);
    }
    return new Frame(raw, size[0], size[1], taken, lattice);
  }

  /** Raw composited image of one frame (see {@link Compositing}) at the rendered size. */
  public float[] renderRaw(Scene scene, int frame, int tileSize) throws IOException {
    return renderFrame(scene, frame, tileSize).raw;
  }

  /** Finished image of one frame (see {@link Compositing#finish}) at the rendered size. */
  public float[] render(Scene scene, int frame, int tileSize) throws IOException {
    Frame f = renderFrame(scene, frame, tileSize);
    return Compositing.finish(scene.projectionMode(), f.raw, f.width * f.height, scene, meta);
  }

  /** Isosurface depth image of one frame at the rendered size (0 where no ray hits). */
  public float[] depth(Scene scene, int frame, int tileSize) throws IOException {
    Frame f = renderFrame(scene, frame, tileSize);
    return Compositing.depth(f.raw, f.width * f.height);
  }

  /**
   * The finished image of a rendered frame at the scene's output size ({@link Scene#outputSize}):
   * a frame rendered below it (2D scale S) is scaled up bilinearly, as the job's frame writer does.
   */
  public float[] finishAtOutputSize(Scene scene, Frame f) {
    return Compositing.finishAtOutputSize(scene, meta, f.raw, f.width, f.height);
  }
}
