package org.volmr.local;

import java.io.IOException;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.volmr.cl.ClContext;
import org.volmr.cl.ClKernels;
import org.volmr.render.BrickRenderer;
import org.volmr.render.DeviceGate;
import org.volmr.render.Compositing;
import org.volmr.render.Fragment;
import org.volmr.render.FrameGeometry;
import org.volmr.render.RenderKeys;
import org.volmr.render.RenderPlan;
import org.volmr.render.StageTimes;
import org.volmr.render.CompositeOrder;
import org.volmr.render.DepthOrder;
import org.volmr.render.TileCompositor;
import org.volmr.render.TileGrid;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.store.BrickReader;
import org.volmr.store.VolumeStore;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.Requantization;
import org.volmr.volume.VolumeMeta;

/**
 * The render job's pipeline in process, without Hadoop's tasks: the same {@link RenderPlan}
 * (culling included, {@link RenderKeys#CULL}), the same checked brick reads ({@link BrickReader}:
 * CRC32C as {@code volmr.input.verify-checksums.enabled} says), the same {@link BrickRenderer} and
 * kernels, fragments sorted by (tile, depth rank) as the shuffle sorts them, each tile composited
 * by the reducers' {@link TileCompositor} and placed with {@link TileGrid#place}. The image is the
 * one the job makes, without the job's start-up, shuffle and file output, so it serves the
 * trade-off harness, the error budget, tests and benchmarks.
 *
 * <p>{@link #renderFrame} reads its bricks from the store again for each frame, so a frame's time
 * covers reading, upload, kernels and compositing. A {@link #sequence} of one scene's frames keeps
 * the bricks that fit {@link RenderKeys#RESIDENT_MIB} on the device from frame to frame, as a map
 * task keeps its brick for every frame. The OpenCL device is chosen by the job's keys.
 *
 * <p>Unlike the job, it holds each whole raw frame in memory (O(frame), fine for the harness's
 * image sizes; see docs/design.md, Memory): large frames belong to the job.
 */
public final class LocalRenderer {
  private final Configuration conf;
  private final Path dir;
  private final VolumeMeta meta;
  private final ClKernels kernels;
  private final boolean cull;
  private final int maxRays;
  private final boolean streaming;
  /** Requantised views only: the bricks in their requantised levels, made once. */
  private final Map<Integer, Brick> held;
  private final Map<DType, LocalRenderer> requantized = new HashMap<>();

  /** One rendered frame: the raw composited pixels (see {@link Compositing}) at the rendered size, and the renderer's counts. */
  public static final class Frame {
    public final float[] raw;
    public final int width;
    public final int height;
    /** Samples evaluated by the kernels (after early ray termination and empty-space skipping). */
    public final long samplesTaken;
    /** Lattice samples inside the bricks. */
    public final long latticeSamples;
    /** Bricks read for this frame (the plan's, after culling). */
    public final int bricksRead;
    /** Fragments the bricks contributed. */
    public final int fragments;
    /** Time per stage: read, convert, upload, ray set-up, kernel, fragment cut, composite (the shuffle's sort counts as composite). */
    public final StageTimes times;

    Frame(float[] raw, int width, int height, long samplesTaken, long latticeSamples, int bricksRead, int fragments,
        StageTimes times) {
      this.raw = raw;
      this.width = width;
      this.height = height;
      this.samplesTaken = samplesTaken;
      this.latticeSamples = latticeSamples;
      this.bricksRead = bricksRead;
      this.fragments = fragments;
      this.times = times;
    }
  }

  /** Reads the volume's metadata and opens the OpenCL device the configuration names. */
  public LocalRenderer(Configuration conf, Path dir) throws IOException {
    this(conf, dir, VolumeStore.readMeta(conf, dir), ClKernels.fromConfig(conf::get), null);
    VolumeStore.bricksFile(conf, dir, meta);
  }

  private LocalRenderer(Configuration conf, Path dir, VolumeMeta meta, ClKernels kernels, Map<Integer, Brick> held) {
    this.conf = conf;
    this.dir = dir;
    this.meta = meta;
    this.kernels = kernels;
    this.cull = RenderKeys.CULL.getBoolean(conf::get);
    this.maxRays = RenderKeys.maxRaysPerLaunch(conf::get);
    this.streaming = RenderKeys.streaming(conf::get);
    this.held = held;
  }

  public VolumeMeta meta() {
    return meta;
  }

  /** The OpenCL device in use. */
  public ClContext cl() {
    return kernels.context();
  }

  /**
   * The same volume as a requantising import ({@code import --requantize TYPE}) over the volume's
   * value range would have stored it ({@link Requantization}): the bricks in {@code type}'s levels,
   * volume.json's value mapping and brick ranges as that import records them. Its bricks are read
   * (and checked) once and held in memory; the view is cached per type.
   */
  public LocalRenderer requantized(DType type) throws IOException {
    LocalRenderer r = requantized.get(type);
    if (r != null) {
      return r;
    }
    Requantization q = new Requantization(type, meta.valueRange[0], meta.valueRange[1]);
    Map<Integer, Brick> bricks = new HashMap<>();
    try (BrickReader reader = new BrickReader(conf, dir, meta)) {
      for (BrickInfo b : meta.bricks) {
        Brick out = new Brick();
        Brick in = reader.read(b.index);
        q.apply(in, meta, out);
        short[] labels = in.labels();
        if (labels != null) {
          // the labels stay as they are: only the values are requantised
          System.arraycopy(labels, 0, out.labelsToFill(), 0, out.voxelCount());
          out.labelsRead();
        }
        bricks.put(b.index, out);
      }
    }
    r = new LocalRenderer(conf, dir, q.mapped(meta), kernels, bricks);
    requantized.put(type, r);
    return r;
  }

  /**
   * Raw composited image of one frame at the rendered size ({@link Scene#imageSize}), with the
   * renderer's counts: a sequence of one frame that keeps no brick, so every brick is read and
   * uploaded, streamed through one renderer.
   */
  public Frame renderFrame(Scene scene, int frame, int tileSize) throws IOException {
    try (Sequence one = new Sequence(scene, tileSize, 0)) {
      return one.render(frame);
    }
  }

  /**
   * The frames of one scene rendered in turn, as an orbit or a sweep is: bricks within
   * {@link RenderKeys#RESIDENT_MIB} stay on the device from the first frame that needs them to the
   * sequence's close, each with a kernel of its own told it renders the scene's frames per upload
   * (as a map task's is), so they are read, checked, converted and uploaded once; the other bricks
   * go through one streaming renderer every frame, as {@link #renderFrame}'s do. Every frame is
   * the image {@link #renderFrame} makes, bit for bit. Close it to release the resident bricks.
   */
  public Sequence sequence(Scene scene, int tileSize) throws IOException {
    // at most half the device's memory, whatever the key says: the streaming renderer and the
    // kernels' ray buffers need the rest
    long budget = Math.min(RenderKeys.residentBytes(conf::get), kernels.context().globalMemBytes() / 2);
    return new Sequence(scene, tileSize, budget);
  }

  /** See {@link #sequence}. Not thread-safe; frames may come in any order. */
  public final class Sequence implements AutoCloseable {
    /** Counted per ray of a resident brick's footprint: its host arrays over two slots and its device buffers, rounded up. */
    static final long BYTES_PER_RAY = 320;
    private final Scene scene;
    private final int tileSize;
    private final RenderPlan plan;
    private final long budget;
    private long residentBytes;
    private final Map<Integer, BrickRenderer> resident = new HashMap<>();
    /** Bricks that did not fit: rendered through {@link #streamer} every frame. */
    private final java.util.Set<Integer> passing = new java.util.HashSet<>();
    private BrickRenderer streamer;
    private BrickReader reader;
    /**
     * The sequence's renderers cast on threads of their own, at most {@link RenderKeys#KERNELS_AT_ONCE}
     * chunks at once: on PoCL the next kernel fills the cores while one starts and ends its
     * work-groups (2026-12-16 at 603ffbb, docs/bench/history-2026-12-16.md).
     */
    private final DeviceGate gate = new DeviceGate(RenderKeys.kernelsAtOnce(conf::get));

    private Sequence(Scene scene, int tileSize, long budget) {
      this.scene = scene;
      this.tileSize = tileSize;
      this.plan = new RenderPlan(scene, meta, cull);
      this.budget = budget;
    }

    /** Bricks on the device for the whole sequence so far. */
    public int residentBricks() {
      return resident.size();
    }

    /** Bytes those bricks are counted at against the budget. */
    public long residentBytes() {
      return residentBytes;
    }

    /** Raw composited image of {@code frame}, with the counts and stage times of this frame alone. */
    public Frame render(int frame) throws IOException {
      List<BrickInfo> bricks = plan.bricks(frame);
      FrameGeometry g = plan.geometry(frame);
      List<Keyed> frags = new ArrayList<>();
      StageTimes times = new StageTimes();
      long taken = 0;
      long lattice = 0;
      long readNanos = 0;
      long busy0 = gate.busyNanos();
      // the renderers this frame uses, each with its counts before it: the frame's are the difference
      Map<BrickRenderer, Counts> before = new java.util.LinkedHashMap<>();
      BrickRenderer.FragmentSink sink = (f, tile, rank, v) -> frags.add(new Keyed(tile, rank, v.copy()));
      try {
        for (BrickInfo b : bricks) {
          BrickRenderer r = resident.get(b.index);
          boolean load = false;
          if (r == null && budget > 0 && !passing.contains(b.index)) {
            long bytes = deviceBytes(b, g);
            if (residentBytes + bytes <= budget) {
              r = new BrickRenderer(kernels, scene, meta, tileSize, maxRays, streaming, Math.max(1, scene.frames), gate);
              resident.put(b.index, r);
              residentBytes += bytes;
              load = true;
            } else {
              passing.add(b.index);
            }
          }
          if (r == null) {
            if (streamer == null) {
              streamer = new BrickRenderer(kernels, scene, meta, tileSize, maxRays, streaming, 1, gate);
            }
            r = streamer;
            load = true;
          }
          before.computeIfAbsent(r, Counts::of);
          if (load) {
            long r0 = System.nanoTime();
            Brick brick;
            if (held != null) {
              brick = held.get(b.index);
            } else {
              if (reader == null) {
                reader = new BrickReader(conf, dir, meta);
                if (!scene.readsLabels()) {
                  // the labels stay on disk unless the scene colours, masks or surfaces by them
                  reader.withoutLabels();
                }
              }
              // the reader reuses its brick: loadBrick has uploaded it (and the kernel copied its cells) when it returns
              brick = reader.read(b.index);
            }
            readNanos += System.nanoTime() - r0;
            r.loadBrick(brick);
          }
          r.submit(g, frame, b, sink);
        }
        for (BrickRenderer r : before.keySet()) {
          r.flush();
        }
      } catch (InterruptedException e) {
        Thread.currentThread().interrupt();
        throw new IOException("interrupted while rendering frame " + frame, e);
      }
      for (Map.Entry<BrickRenderer, Counts> e : before.entrySet()) {
        BrickRenderer r = e.getKey();
        taken += r.samplesTaken() - e.getValue().taken;
        lattice += r.latticeSamples() - e.getValue().lattice;
        times.addAll(r.times());
        times.subtract(e.getValue().times);
      }
      if (streaming) {
        // kernels of several renderers may overlap: the stage is the wall time the device was casting
        times.add(StageTimes.Stage.KERNEL, gate.busyNanos() - busy0 - times.nanos(StageTimes.Stage.KERNEL));
      }
      times.add(StageTimes.Stage.READ, readNanos);
      return composite(scene, frame, tileSize, frags, taken, lattice, bricks.size(), times);
    }

    /** A renderer's cumulative counts at some moment. */
    private record Counts(long taken, long lattice, StageTimes times) {
      static Counts of(BrickRenderer r) {
        return new Counts(r.samplesTaken(), r.latticeSamples(), r.times().copy());
      }
    }

    /** What a resident brick is counted at: 4 bytes a voxel, ghosts included, and its footprint's rays in this frame. */
    private long deviceBytes(BrickInfo b, FrameGeometry g) {
      long voxels = 1;
      for (int a = 0; a < 3; a++) {
        voxels *= b.size[a] + 2L * meta.ghost;
      }
      int[] fp = org.volmr.render.BrickRays.footprint(g, b);
      long rays = Math.min((long) fp[2] * fp[3], maxRays);
      return 4 * voxels + BYTES_PER_RAY * rays;
    }

    @Override
    public void close() throws IOException {
      RuntimeException failed = null;
      List<AutoCloseable> all = new ArrayList<>(resident.values());
      if (streamer != null) {
        all.add(streamer);
      }
      resident.clear();
      streamer = null;
      for (AutoCloseable c : all) {
        try {
          c.close();
        } catch (Exception e) {
          if (failed == null) {
            failed = e instanceof RuntimeException ? (RuntimeException) e : new IllegalStateException(e);
          } else {
            failed.addSuppressed(e);
          }
        }
      }
      if (reader != null) {
        reader.close();
        reader = null;
      }
      if (failed != null) {
        throw failed;
      }
    }
  }

  /** Sorts a frame's fragments as the shuffle does and composites them tile by tile, as the reducers do. */
  private Frame composite(Scene scene, int frame, int tileSize, List<Keyed> frags, long taken, long lattice, int bricksRead,
      StageTimes times) {
    long c0 = System.nanoTime();
    // the shuffle's order: by tile, then depth rank (a stable sort keeps bricks in index order within a rank)
    frags.sort((a, b) -> a.tile != b.tile ? Integer.compare(a.tile, b.tile) : Integer.compare(a.rank, b.rank));
    Projection p = scene.projectionMode();
    int[] size = scene.imageSize(meta);
    TileGrid grid = new TileGrid(size[0], size[1], tileSize);
    int ch = p.channels();
    float[] raw = new float[size[0] * size[1] * ch];
    Compositing.clear(p, raw, size[0] * size[1]);
    TileCompositor comp = new TileCompositor(p);
    // DVR folds in the frame's nested order, as the reducers do (the same floats)
    CompositeOrder order = p == Projection.DVR ? DepthOrder.order(meta, scene.camera(frame, meta)) : null;
    Fragment tileOut = new Fragment();
    int i = 0;
    while (i < frags.size()) {
      int tile = frags.get(i).tile;
      int[] r = grid.rect(tile);
      comp.begin(r[0], r[1], r[2], r[3], order);
      while (i < frags.size() && frags.get(i).tile == tile) {
        comp.add(frags.get(i).fragment, frags.get(i).rank);
        i++;
      }
      comp.finish(tileOut);
      grid.place(tileOut, raw, ch);
    }
    times.add(StageTimes.Stage.COMPOSITE, System.nanoTime() - c0);
    return new Frame(raw, size[0], size[1], taken, lattice, bricksRead, frags.size(), times);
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

  /** A fragment with its shuffle key. */
  private record Keyed(int tile, int rank, Fragment fragment) {}
}
