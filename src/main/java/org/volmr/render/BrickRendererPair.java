package org.volmr.render;

import java.io.IOException;
import java.util.ArrayList;
import java.util.List;
import java.util.function.Function;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;

/**
 * A map task's bricks handed to two {@link BrickRenderer}s in turn, each with its own device thread,
 * queue and brick on the device ({@link RenderKeys#OVERLAP_BRICKS}): a new brick is uploaded
 * to the other renderer, and its rays set up and its first chunk started, while the brick before it
 * still casts on its own renderer, whose last chunk is cut only then. So the upload and ray set-up
 * of a brick no longer wait for the kernel before it, and the device has the next kernel before
 * the last one ends (on PoCL it fills the cores while one kernel ends its work-groups). The sinks
 * get every fragment and brick's end in the order one renderer hands them, bit for bit: what a new
 * brick's first submit hands on before the brick before it is cut is held and handed on after it.
 * Without overlap it is one renderer.
 *
 * <p>When streaming, the kernel stage counts the device's busy wall time
 * ({@link DeviceGate#busyNanos}), not the sum of overlapping kernels.
 */
public final class BrickRendererPair implements AutoCloseable {
  private final List<BrickRenderer> renderers = new ArrayList<>();
  private final DeviceGate gate;
  /** The renderer holding the current brick (-1: none yet), and the one before it while it holds an uncut chunk (-1: none). */
  private int current = -1;
  private int previous = -1;
  private int loadedBrick = -1;

  /**
   * Two renderers made by {@code make} where {@code overlap}, else one; {@code make} must hand the
   * gate it is given to the renderer it makes (their kernels' busy time is the kernel stage).
   */
  public BrickRendererPair(boolean overlap, Function<DeviceGate, BrickRenderer> make) {
    int count = overlap ? 2 : 1;
    this.gate = new DeviceGate(count);
    try {
      for (int i = 0; i < count; i++) {
        renderers.add(make.apply(gate));
      }
    } catch (RuntimeException | Error e) {
      close();
      throw e;
    }
  }

  /** How many renderers take the bricks in turn: 2, or 1 without overlap. */
  public int size() {
    return renderers.size();
  }

  /**
   * Uploads {@code value} to the other renderer unless it is the brick loaded last (the current
   * renderer keeps it). The other renderer has nothing on the device: its last chunk was cut when
   * the brick after it started.
   */
  public void loadBrick(Brick value) throws IOException, InterruptedException {
    if (current >= 0 && value.index() == loadedBrick) {
      return;
    }
    int next = (current + 1) % renderers.size();
    if (next == current) {
      previous = -1;
    } else {
      if (previous >= 0) {
        flushPrevious(); // the brick loaded last was never submitted: the one before it is cut now
      }
      previous = current;
    }
    current = next;
    loadedBrick = -1;
    renderers.get(current).loadBrick(value);
    loadedBrick = value.index();
  }

  /**
   * Starts rendering the loaded brick for {@code frame} on its renderer ({@link BrickRenderer#submit});
   * a new brick's first submit is followed by the cut of the brick before it, on its renderer.
   */
  public void submit(FrameGeometry g, int frame, BrickInfo b, BrickRenderer.FragmentSink sink)
      throws IOException, InterruptedException {
    if (current < 0) {
      throw new IllegalStateException("brick " + b.index + " is not loaded (none is)");
    }
    if (previous < 0) {
      renderers.get(current).submit(g, frame, b, sink);
      return;
    }
    Held held = new Held(sink);
    renderers.get(current).submit(g, frame, b, held);
    flushPrevious();
    held.release();
  }

  /** Cuts every submitted chunk's fragments, the older renderer's first. */
  public void flush() throws IOException, InterruptedException {
    if (previous >= 0) {
      flushPrevious();
    }
    if (current >= 0) {
      renderers.get(current).flush();
    }
  }

  private void flushPrevious() throws IOException, InterruptedException {
    int p = previous;
    previous = -1;
    renderers.get(p).flush();
  }

  /**
   * A sink that holds what it is handed (fragments copied) until {@link #release}, then hands it
   * and everything after it straight on.
   */
  private static final class Held implements BrickRenderer.FragmentSink {
    private final BrickRenderer.FragmentSink out;
    private List<Object[]> held = new ArrayList<>();

    Held(BrickRenderer.FragmentSink out) {
      this.out = out;
    }

    @Override
    public void fragment(int frame, int tile, int depthRank, Fragment fragment) throws IOException, InterruptedException {
      if (held == null) {
        out.fragment(frame, tile, depthRank, fragment);
      } else {
        held.add(new Object[] {frame, tile, depthRank, fragment.copy()});
      }
    }

    @Override
    public void brickDone(int frame, BrickInfo brick) throws IOException, InterruptedException {
      if (held == null) {
        out.brickDone(frame, brick);
      } else {
        held.add(new Object[] {frame, brick});
      }
    }

    void release() throws IOException, InterruptedException {
      List<Object[]> h = held;
      held = null;
      for (Object[] e : h) {
        if (e.length == 4) {
          out.fragment((Integer) e[0], (Integer) e[1], (Integer) e[2], (Fragment) e[3]);
        } else {
          out.brickDone((Integer) e[0], (BrickInfo) e[1]);
        }
      }
    }
  }

  /** The kernel in use (every renderer's is the same). */
  public String kernelDescription() {
    return renderers.get(0).kernelDescription();
  }

  public long bricksLoaded() {
    return renderers.stream().mapToLong(BrickRenderer::bricksLoaded).sum();
  }

  public long latticeSamples() {
    return renderers.stream().mapToLong(BrickRenderer::latticeSamples).sum();
  }

  public long samplesTaken() {
    return renderers.stream().mapToLong(BrickRenderer::samplesTaken).sum();
  }

  public long fragments() {
    return renderers.stream().mapToLong(BrickRenderer::fragments).sum();
  }

  /**
   * Every renderer's stage times added up; when streaming, the kernel stage is the wall time during
   * which the device cast at least one chunk (without streaming kernels never overlap).
   */
  public StageTimes times() {
    StageTimes t = new StageTimes();
    for (BrickRenderer r : renderers) {
      t.addAll(r.times());
    }
    if (renderers.get(0).streaming()) {
      t.add(StageTimes.Stage.KERNEL, gate.busyNanos() - t.nanos(StageTimes.Stage.KERNEL));
    }
    return t;
  }

  /** Closes every renderer (each after its device thread's chunk in flight); the first failure is thrown. */
  @Override
  public void close() {
    RuntimeException failed = null;
    for (BrickRenderer r : renderers) {
      try {
        r.close();
      } catch (RuntimeException e) {
        if (failed == null) {
          failed = e;
        } else {
          failed.addSuppressed(e);
        }
      }
    }
    renderers.clear();
    if (failed != null) {
      throw failed;
    }
  }
}
