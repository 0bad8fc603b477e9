package org.volmr.render;

import java.io.IOException;
import java.util.HashMap;
import java.util.List;
import java.util.Map;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Renders one brick for one frame through a {@link BrickKernel} and cuts the result into
 * fragments on the global tile grid: the work of a map call, shared by the job's mapper and the
 * local renderer. It knows no Hadoop and no OpenCL type. A brick's screen footprint is rendered in
 * tile-aligned chunks of a bounded number of rays ({@link FootprintChunks}), so what it holds is
 * O(brick + chunk), whatever the frame size; the fragments are those of one launch over the whole
 * footprint, bit for bit.
 * Exactly order-free projections (MIP, MinIP, slice, isosurface) give every fragment depth rank 0; DVR gives
 * the brick's front-to-back rank for the frame; average and sum give the brick's index, so the reducer
 * adds a tile's float partial sums in one fixed order whatever the splits, map slots and reducers (float
 * addition does not associate: with rank 0 the order would be that of Hadoop's merge).
 */
public final class BrickRenderer implements AutoCloseable {
  /** Receives the fragments of one brick. The value object is reused after the call returns. */
  public interface FragmentSink {
    void fragment(int frame, int tile, int depthRank, Fragment fragment) throws IOException, InterruptedException;
  }

  private final Scene scene;
  private final VolumeMeta meta;
  private final Projection projection;
  private final int tileSize;
  private final int maxRays;
  private final BrickKernel renderer;
  private final Map<Integer, FrameGeometry> frames = new HashMap<>();
  private final Map<Integer, int[]> ranks = new HashMap<>();
  private final BrickRays rays = new BrickRays();
  private final Fragment fragment = new Fragment();
  private float[] voxels = new float[0];
  private float[] out = new float[0];
  private int[] taken = new int[0];
  private int loadedBrick = -1;
  private int parametersFrame;

  private long latticeSamples;
  private long samplesTaken;
  private long fragments;
  private final StageTimes times = new StageTimes();
  private long bricksLoaded;

  /**
   * A renderer of {@code scene} over {@code meta}'s bricks, cutting fragments on tiles of
   * {@code tileSize}, at most {@link RenderKeys#MAX_RAYS_PER_LAUNCH}'s default rays per launch.
   */
  public BrickRenderer(BrickKernel.Factory kernels, Scene scene, VolumeMeta meta, int tileSize) {
    this(kernels, scene, meta, tileSize, Integer.parseInt(RenderKeys.MAX_RAYS_PER_LAUNCH.defaultValue()));
  }

  /**
   * A renderer of {@code scene} over {@code meta}'s bricks, cutting fragments on tiles of
   * {@code tileSize}; a brick's footprint is rendered in tile-aligned chunks of at most
   * {@code maxRays} rays ({@link FootprintChunks}; one tile at least), so the per-ray arrays here
   * and in the kernel are sized by the chunk, never by the frame.
   */
  public BrickRenderer(BrickKernel.Factory kernels, Scene scene, VolumeMeta meta, int tileSize, int maxRays) {
    if (maxRays < 1 || maxRays > RenderKeys.MAX_RAYS_LIMIT) {
      throw new IllegalArgumentException(RenderKeys.MAX_RAYS_PER_LAUNCH.key() + " must lie in 1.." + RenderKeys.MAX_RAYS_LIMIT
          + ", got " + maxRays);
    }
    if (tileSize < 1) {
      throw new IllegalArgumentException("tile size must be >= 1, got " + tileSize);
    }
    this.maxRays = maxRays;
    this.scene = scene;
    scene.requireServable(meta);
    this.meta = meta;
    this.projection = scene.projectionMode();
    this.tileSize = tileSize;
    this.renderer = kernels.create(kernelSpec(scene, meta));
    if (projection == Projection.ISO) {
      rays.trackPrevious(Scene.boxLo(meta), Scene.boxHi(meta));
    }
    if (projection.integrates()) {
      rays.weightEdges(Scene.boxLo(meta), Scene.boxHi(meta));
    }
  }

  /** What the scene asks of the kernel for frame 0 (sweeps change the iso value or transfer function per frame). */
  public static KernelSpec kernelSpec(Scene scene, VolumeMeta meta) {
    Projection projection = scene.projectionMode();
    double[][] tf = null;
    double ratio = 0;
    if (projection == Projection.DVR) {
      TransferFunction t = scene.transferFunctionOrDefault();
      tf = scene.transferPoints(meta, 0);
      ratio = scene.step / t.unitDistance;
    }
    return new KernelSpec(projection, scene.interpolationMode(), tf, ratio, scene.ertThreshold, scene.worldStep(meta),
        scene.cameraKind() == org.volmr.scene.Camera.Kind.PERSPECTIVE, scene.isoValue(meta, 0), meta.spacing,
        scene.imageSampler(), Compositing.sumScale(scene, meta), KernelSpec.needsOverflowSafeArithmetic(
            Math.max(Math.abs(meta.valueRange[0]), Math.abs(meta.valueRange[1]))));
  }

  /** The kernel in use: its device and build options (the scene's features). */
  public String kernelDescription() {
    return renderer.describe();
  }

  /** Uploads a brick unless it is the one already on the device. */
  public void loadBrick(Brick value) {
    if (value.index() == loadedBrick) {
      return;
    }
    int n = value.voxelCount();
    long t0 = System.nanoTime();
    long t1;
    if (!meta.mapped() && renderer.acceptsStored(value.dtype())) {
      // the stored numbers are the values: the device takes them as they are
      t1 = t0;
      renderer.loadStored(value.data(), value.dtype(), value.dims(), value.index());
    } else {
      if (voxels.length < n) {
        voxels = new float[n];
      }
      value.toFloats(voxels);
      meta.toValues(voxels, n);
      t1 = System.nanoTime();
      renderer.load(voxels, value.dims(), value.index());
    }
    times.add(StageTimes.Stage.CONVERT, t1 - t0);
    times.add(StageTimes.Stage.UPLOAD, System.nanoTime() - t1);
    loadedBrick = value.index();
    bricksLoaded++;
  }

  /** Renders the loaded brick (which must be {@code b}) for {@code frame}, handing fragments to {@code sink}. */
  public void render(int frame, BrickInfo b, FragmentSink sink) throws IOException, InterruptedException {
    render(geometry(frame), frame, b, sink);
  }

  /** As {@link #render(int, BrickInfo, FragmentSink)} with the frame's lattice given (from a SubVolumeKey). */
  public void render(FrameGeometry g, int frame, BrickInfo b, FragmentSink sink) throws IOException, InterruptedException {
    if (b.index != loadedBrick) {
      throw new IllegalStateException("brick " + b.index + " is not loaded (loaded: " + loadedBrick + ")");
    }
    if (frame != parametersFrame && scene.sweepParameter() != null) {
      // per-frame parameters of a sweep (the slice position travels in the frame's lattice)
      if (projection == Projection.ISO) {
        renderer.setIsoValue(scene.isoValue(meta, frame));
      } else if (projection == Projection.DVR) {
        renderer.setTransferFunction(scene.transferPoints(meta, frame));
      }
      parametersFrame = frame;
    }
    long t0 = System.nanoTime();
    int[] fp = BrickRays.footprint(g, b);
    List<int[]> chunks = FootprintChunks.of(fp, tileSize, maxRays);
    times.add(StageTimes.Stage.RAY_SETUP, System.nanoTime() - t0);
    for (int[] c : chunks) {
      renderChunk(g, frame, b, c, sink);
    }
  }

  /**
   * Renders one chunk of the brick's footprint ({@link FootprintChunks}: tile-aligned, so the
   * tiles it meets are cut whole) and hands its fragments to {@code sink}.
   */
  private void renderChunk(FrameGeometry g, int frame, BrickInfo b, int[] c, FragmentSink sink)
      throws IOException, InterruptedException {
    long t0 = System.nanoTime();
    rays.compute(g, b, c[0], c[1], c[2], c[3]);
    times.add(StageTimes.Stage.RAY_SETUP, System.nanoTime() - t0);
    latticeSamples += rays.samples();
    if (rays.samples() == 0) {
      return; // every ray misses the brick's samples: the kernel would leave each pixel empty
    }
    int n = rays.rays();
    int ch = projection.channels();
    if (out.length < n * ch) {
      out = new float[n * ch];
      taken = new int[n];
    }
    long k0 = System.nanoTime();
    renderer.render(rays, out, taken);
    long k1 = System.nanoTime();
    times.add(StageTimes.Stage.KERNEL, k1 - k0);
    long sinkNanos = 0;
    if (projection == Projection.ISO) {
      // fractional sample index -> depth along the view direction from the eye
      for (int i = 0; i < n; i++) {
        if (Float.isFinite(out[2 * i])) {
          out[2 * i] = (float) rays.depth(i, out[2 * i]);
        }
      }
    }
    for (int i = 0; i < n; i++) {
      samplesTaken += taken[i];
    }
    int rank = projection.ordered() ? ranks.computeIfAbsent(frame, f -> DepthOrder.ranks(meta, g.camera())) [b.index]
        : projection.exactlyOrderFree() ? 0 : b.index;
    TileGrid tiles = new TileGrid(g.camera().pixelsX(), g.camera().pixelsY(), tileSize);
    int fx0 = rays.x0();
    int fy0 = rays.y0();
    int fw = rays.width();
    int fh = rays.height();
    int tx0 = fx0 / tileSize;
    int tx1 = (fx0 + fw - 1) / tileSize;
    int ty0 = fy0 / tileSize;
    int ty1 = (fy0 + fh - 1) / tileSize;
    for (int ty = ty0; ty <= ty1; ty++) {
      for (int tx = tx0; tx <= tx1; tx++) {
        int x0 = Math.max(fx0, tx * tileSize);
        int y0 = Math.max(fy0, ty * tileSize);
        int x1 = Math.min(fx0 + fw, Math.min(tiles.width(), (tx + 1) * tileSize));
        int y1 = Math.min(fy0 + fh, Math.min(tiles.height(), (ty + 1) * tileSize));
        if (x1 <= x0 || y1 <= y0) {
          continue;
        }
        fragment.reset(x0, y0, x1 - x0, y1 - y0, ch);
        float[] dst = fragment.data();
        boolean any = false;
        int di = 0;
        for (int y = y0; y < y1; y++) {
          for (int x = x0; x < x1; x++) {
            int si = (y - fy0) * fw + (x - fx0);
            if (!Compositing.isEmpty(projection, out, si)) {
              any = true;
            }
            System.arraycopy(out, si * ch, dst, di * ch, ch);
            di++;
          }
        }
        if (any) {
          fragments++;
          long s0 = System.nanoTime();
          sink.fragment(frame, ty * tiles.tilesX() + tx, rank, fragment);
          sinkNanos += System.nanoTime() - s0;
        }
      }
    }
    // the fragment cut: depth conversion, ranks and copying into tiles, without the sink's own time
    times.add(StageTimes.Stage.FRAGMENT_CUT, System.nanoTime() - k1 - sinkNanos);
  }

  /** Time spent so far per stage (convert, upload, ray set-up, kernel, fragment cut). */
  public StageTimes times() {
    return times;
  }

  private FrameGeometry geometry(int frame) {
    return frames.computeIfAbsent(frame, f -> new FrameGeometry(scene, f, meta));
  }

  /** Lattice samples inside the bricks rendered so far. */
  public long latticeSamples() {
    return latticeSamples;
  }

  /** Samples actually evaluated (early ray termination and empty-space skipping leave out the rest). */
  public long samplesTaken() {
    return samplesTaken;
  }

  public long fragments() {
    return fragments;
  }

  /** Bricks uploaded to the device. */
  public long bricksLoaded() {
    return bricksLoaded;
  }

  @Override
  public void close() {
    renderer.close();
  }
}
