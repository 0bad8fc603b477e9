package org.volmr.render;

import java.io.IOException;
import java.util.HashMap;
import java.util.Map;
import org.volmr.cl.ClBrickRenderer;
import org.volmr.cl.ClContext;
import org.volmr.mapreduce.SubImageValue;
import org.volmr.mapreduce.SubVolumeValue;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Renders one brick for one frame with OpenCL and cuts the result into fragments on the global
 * tile grid: the work of a map call, free of Hadoop so tests and benchmarks can drive it too.
 * Exactly order-free projections (MIP, MinIP, slice, isosurface) give every fragment depth rank 0; DVR gives
 * the brick's front-to-back rank for the frame; average and sum give the brick's index, so the reducer
 * adds a tile's float partial sums in one fixed order whatever the splits, map slots and reducers (float
 * addition does not associate: with rank 0 the order would be that of Hadoop's merge).
 */
public final class BrickRenderEngine implements AutoCloseable {
  /** Receives the fragments of one brick. The value object is reused after the call returns. */
  public interface FragmentSink {
    void fragment(int frame, int tile, int depthRank, SubImageValue value) throws IOException, InterruptedException;
  }

  private final Scene scene;
  private final VolumeMeta meta;
  private final Projection projection;
  private final int tileSize;
  private final ClBrickRenderer renderer;
  private final Map<Integer, FrameGeometry> frames = new HashMap<>();
  private final Map<Integer, int[]> ranks = new HashMap<>();
  private final BrickRays rays = new BrickRays();
  private final SubImageValue fragment = new SubImageValue();
  private float[] voxels = new float[0];
  private float[] out = new float[0];
  private int[] taken = new int[0];
  private int loadedBrick = -1;
  private int parametersFrame;

  private long latticeSamples;
  private long samplesTaken;
  private long fragments;
  private long fragmentBytes;
  private long bricksLoaded;

  public BrickRenderEngine(ClContext cl, Scene scene, VolumeMeta meta, int tileSize, boolean fp64) {
    this.scene = scene.validate();
    checkGhost(scene, meta);
    this.meta = meta;
    this.projection = scene.projectionMode();
    this.tileSize = tileSize;
    double[][] tf = null;
    double ratio = 0;
    if (projection == Projection.DVR) {
      TransferFunction t = scene.transferFunctionOrDefault();
      tf = scene.transferPoints(meta, 0);
      ratio = scene.step / t.unitDistance;
    }
    this.renderer = new ClBrickRenderer(cl, new ClBrickRenderer.Options(projection, scene.interpolationMode(), tf, ratio,
        scene.ertThreshold, scene.worldStep(meta), scene.cameraKind() == org.volmr.scene.Camera.Kind.PERSPECTIVE,
        scene.isoValue(meta, 0), meta.spacing, fp64, scene.imageSampler(), Compositing.sumScale(scene, meta)));
    if (projection == Projection.ISO) {
      rays.trackPrevious(Scene.boxLo(meta), Scene.boxHi(meta));
    }
  }

  /** Kernel build options in use (the scene's features as -D flags). */
  public String kernelOptions() {
    return renderer.options();
  }

  /** Uploads a brick unless it is the one already on the device. */
  public void loadBrick(SubVolumeValue value) {
    if (value.brick() == loadedBrick) {
      return;
    }
    int n = value.voxelCount();
    if (voxels.length < n) {
      voxels = new float[n];
    }
    value.toFloats(voxels);
    meta.toValues(voxels, n);
    renderer.loadBrick(voxels, value.dims());
    loadedBrick = value.brick();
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
    if (frame != parametersFrame && scene.sweep != null) {
      // per-frame parameters of a sweep (the slice position travels in the frame's lattice)
      if (projection == Projection.ISO) {
        renderer.setIsoValue(scene.isoValue(meta, frame));
      } else if (projection == Projection.DVR) {
        renderer.setTransferFunction(scene.transferPoints(meta, frame));
      }
      parametersFrame = frame;
    }
    rays.compute(g, b);
    latticeSamples += rays.samples();
    if (rays.samples() == 0) {
      return;
    }
    int n = rays.rays();
    int ch = projection.channels();
    if (out.length < n * ch) {
      out = new float[n * ch];
      taken = new int[n];
    }
    renderer.render(rays, out, taken);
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
          fragmentBytes += fragment.serializedBytes();
          sink.fragment(frame, ty * tiles.tilesX() + tx, rank, fragment);
        }
      }
    }
  }

  /**
   * Ghost voxels a scene needs: 1 for nearest and trilinear, 2 for cubic; isosurfaces read one
   * sample before each brick and central differences one voxel around each hit, so one more (and
   * steps of at most one voxel).
   */
  public static void checkGhost(Scene scene, VolumeMeta meta) {
    boolean cubic = scene.interpolationMode() == org.volmr.scene.Interpolation.CUBIC;
    boolean iso = scene.projectionMode() == Projection.ISO;
    // a sample reads 1 voxel beyond its position (2 for cubic); isosurfaces also read one step and one voxel further
    int need = (cubic ? 2 : 1) + (iso ? 1 : 0);
    if (meta.ghost < need) {
      throw new IllegalArgumentException((iso ? "--projection iso" : "") + (iso && cubic ? " with " : "")
          + (cubic ? "--interpolation cubic" : "") + " needs bricks with " + need + " ghost voxels, this volume has "
          + meta.ghost + ": import it again with --ghost " + need);
    }
    if (iso) {
      if (scene.step > 1) {
        throw new IllegalArgumentException("--projection iso needs --step <= 1 voxel (ghost voxels cover one step), got "
            + scene.step);
      }
    }
  }

  private FrameGeometry geometry(int frame) {
    return frames.computeIfAbsent(frame, f -> new FrameGeometry(scene, f, meta));
  }

  /** Lattice samples inside the bricks rendered so far. */
  public long latticeSamples() {
    return latticeSamples;
  }

  /** Samples actually taken (early ray termination skips some). */
  public long samplesTaken() {
    return samplesTaken;
  }

  public long fragments() {
    return fragments;
  }

  public long fragmentBytes() {
    return fragmentBytes;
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
