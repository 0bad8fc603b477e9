package org.volmr.render;

import java.io.IOException;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;
import java.util.TreeMap;
import org.volmr.scene.Camera;
import org.volmr.scene.Projection;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Map-side compositing of DVR: a sink in front of a map task's output that composites the
 * fragments of the task's own whole rows and slabs of bricks ({@link CompositeOrder}) into one
 * piece per tile before the shuffle, so the shuffle carries a piece where it carried a fragment per
 * brick. The image is the same bit for bit: a group is composited with the reducers' nesting
 * ({@link TileCompositor}), and only where no brick of another task can lie inside it.
 *
 * <p>The groups of a frame follow from which bricks the task holds ({@code owned}) and which the
 * frame renders ({@link RenderPlan#needed}): walking the frame's order, the slabs from the first
 * that hold no other task's brick form one group (level 2), as does each later such slab; in the
 * other slabs, the rows from the slab's first that hold no other task's brick form one group (level
 * 1), as does each later such row; in the other rows, the bricks from the row's first up to another
 * task's brick form one group (level 0); every other brick's fragments pass straight through. A
 * group's fragments are held until every brick of it has rendered the frame
 * ({@link BrickRenderer.FragmentSink#brickDone}), then composited tile by tile and written, keyed
 * by the group's first rank. A volume stored in Morton order is nested by boxes: the same walk runs
 * over its levels of boxes (the largest first), so a task whose split is a whole box writes one
 * piece per tile for it.
 *
 * <p>Memory is bounded: when the fragments held pass {@code budgetBytes}, the groups holding most
 * are given up (their fragments, and their bricks' later ones, pass through as single fragments,
 * which fold in the same way) until half the budget is held. A map task renders all frames of one
 * brick before the next, so a group of {@code k} bricks holds about {@code k - 1} bricks' fragments
 * of every frame until its last brick renders. Orthographic DVR only; a perspective frame's order is
 * flat, and its fragments pass through.
 */
public final class FragmentGroups implements BrickRenderer.FragmentSink {
  private final RenderPlan plan;
  private final VolumeMeta meta;
  private final int tileSize;
  private final boolean[] owned;
  private final long budgetBytes;
  private final BrickRenderer.FragmentSink out;
  private final Map<Integer, FrameState> frames = new HashMap<>();
  /** Frames whose groups are all written: their later fragments pass through. */
  private final java.util.Set<Integer> framesDone = new java.util.HashSet<>();
  private final TileCompositor compositor = new TileCompositor(Projection.DVR);
  private final Fragment piece = new Fragment();
  private long heldBytes;
  private long peakHeldBytes;
  private long piecesWritten;
  private long fragmentsPassed;
  private long groupsShed;
  private long compositeNanos;

  /**
   * Groups the fragments of {@code ownedBricks} (the task's split), holding at most about
   * {@code budgetBytes} of them, and hands pieces and passing fragments to {@code out}.
   */
  public FragmentGroups(RenderPlan plan, VolumeMeta meta, int tileSize, int[] ownedBricks, long budgetBytes,
      BrickRenderer.FragmentSink out) {
    if (budgetBytes <= 0) {
      throw new IllegalArgumentException("map-side compositing needs a memory budget above 0, got " + budgetBytes);
    }
    this.plan = plan;
    this.meta = meta;
    this.tileSize = tileSize;
    this.owned = new boolean[meta.bricks.size()];
    for (int b : ownedBricks) {
      owned[b] = true;
    }
    this.budgetBytes = budgetBytes;
    this.out = out;
  }

  /** One group: a contiguous run of ranks at one level, and what it holds per tile. */
  private static final class Group {
    final int frame;
    final int level;
    final int firstRank;
    int remaining;
    boolean shed;
    long bytes;
    /** tile -> held fragments (copies) with their ranks, in arrival order. */
    final TreeMap<Integer, List<Held>> tiles = new TreeMap<>();

    Group(int frame, int level, int firstRank) {
      this.frame = frame;
      this.level = level;
      this.firstRank = firstRank;
    }
  }

  private record Held(int rank, Fragment fragment) {}

  private static final class FrameState {
    final CompositeOrder order;
    final TileGrid tiles;
    /** rank -> the group holding that brick's fragments (own bricks of some group only). */
    final Map<Integer, Group> groupAt = new HashMap<>();
    int liveGroups;

    FrameState(CompositeOrder order, TileGrid tiles) {
      this.order = order;
      this.tiles = tiles;
    }
  }

  /**
   * A group of a frame: its level, its first rank (the key of its pieces) and the ranks of the
   * task's own bricks in it (two or more) that it composites.
   */
  public record Run(int level, int firstRank, int[] ranks) {}

  /**
   * The groups a task holding {@code owned} (by brick index) composites in {@code frame}, whose
   * order is {@code order}: none for a flat (perspective) order; groups of one own brick are left
   * out (its fragments fold in the same as a piece of it would). The scaling model counts with
   * the same groups.
   */
  public static List<Run> runs(RenderPlan plan, VolumeMeta meta, boolean[] owned, int frame, CompositeOrder order) {
    List<Run> out = new ArrayList<>();
    if (order.levels() == 0) {
      return out;
    }
    int n = order.bricks();
    int[] status = new int[n];
    for (int r = 0; r < n; r++) {
      BrickInfo b = meta.bricks.get(order.brickAt(r));
      status[r] = !plan.needed(b, frame) ? VOID : owned[b.index] ? OWN : FOREIGN;
    }
    List<int[]> groups = new ArrayList<>();
    groupUnits(order, status, 0, n, order.levels() - 1, groups);
    for (int[] gr : groups) {
      int own = 0;
      for (int r = gr[0]; r < gr[1]; r++) {
        own += status[r] == OWN ? 1 : 0;
      }
      if (own < 2) {
        continue;
      }
      int[] ranks = new int[own];
      for (int r = gr[0], i = 0; r < gr[1]; r++) {
        if (status[r] == OWN) {
          ranks[i++] = r;
        }
      }
      out.add(new Run(gr[2], gr[0], ranks));
    }
    return out;
  }

  private static final int VOID = 0;
  private static final int OWN = 1;
  private static final int FOREIGN = 2;

  private FrameState frame(int frame) {
    FrameState st = frames.get(frame);
    if (st != null) {
      return st;
    }
    FrameGeometry g = plan.geometry(frame);
    Camera cam = g.camera();
    CompositeOrder order = DepthOrder.order(meta, cam);
    st = new FrameState(order, new TileGrid(cam.pixelsX(), cam.pixelsY(), tileSize));
    frames.put(frame, st);
    for (Run run : runs(plan, meta, owned, frame, order)) {
      Group group = new Group(frame, run.level(), run.firstRank());
      group.remaining = run.ranks().length;
      for (int r : run.ranks()) {
        st.groupAt.put(r, group);
      }
      st.liveGroups++;
    }
    if (st.liveGroups == 0) {
      frames.remove(frame); // nothing to group: every fragment passes through
      framesDone.add(frame);
    }
    return st;
  }

  /**
   * Appends {start, end, level} runs for the ranks [from, to), walked as units of {@code unit}
   * (1: slabs, 0: rows; boxes of a box order): the units from the first that hold no other task's brick form one group
   * (a prefix, at level {@code unit + 1}), as does each later such unit; a unit holding another
   * task's brick is walked the same way one level down, and a row holding one gives its front up
   * to that brick (level 0).
   */
  private static void groupUnits(CompositeOrder order, int[] status, int from, int to, int unit, List<int[]> groups) {
    boolean front = true;
    int[] prefix = null;
    for (int u0 = from; u0 < to; ) {
      int u1 = end(order, unit, u0);
      if (!has(status, u0, u1, FOREIGN)) {
        if (front && prefix != null) {
          prefix[1] = u1;
        } else {
          int[] g = {u0, u1, unit + 1};
          groups.add(g);
          prefix = front ? g : null;
        }
      } else {
        front = false;
        if (unit > 0) {
          groupUnits(order, status, u0, u1, unit - 1, groups);
        } else {
          int r = u0;
          while (r < u1 && status[r] != FOREIGN) {
            r++;
          }
          groups.add(new int[] {u0, r, 0}); // the row's front, up to another task's brick
        }
      }
      u0 = u1;
    }
  }

  /** The end of the group at {@code level} that starts at {@code start}. */
  private static int end(CompositeOrder order, int level, int start) {
    int id = order.group(level, start);
    int r = start + 1;
    while (r < order.bricks() && order.group(level, r) == id) {
      r++;
    }
    return r;
  }

  private static boolean has(int[] status, int from, int to, int what) {
    for (int r = from; r < to; r++) {
      if (status[r] == what) {
        return true;
      }
    }
    return false;
  }

  @Override
  public void fragment(int frame, int tile, int depthRank, Fragment fragment) throws IOException, InterruptedException {
    Group g = framesDone.contains(frame) ? null : frame(frame).groupAt.get(depthRank);
    if (g == null || g.shed) {
      fragmentsPassed++;
      out.fragment(frame, tile, depthRank, fragment);
      return;
    }
    Fragment copy = fragment.copy();
    long bytes = bytes(copy);
    g.tiles.computeIfAbsent(tile, t -> new ArrayList<>()).add(new Held(depthRank, copy));
    g.bytes += bytes;
    heldBytes += bytes;
    peakHeldBytes = Math.max(peakHeldBytes, heldBytes);
    if (heldBytes > budgetBytes) {
      shed();
    }
  }

  private static long bytes(Fragment f) {
    return 4L * f.floatCount() + 64;
  }

  @Override
  public void brickDone(int frame, BrickInfo brick) throws IOException, InterruptedException {
    if (framesDone.contains(frame)) {
      return;
    }
    FrameState st = frame(frame);
    Group g = st.groupAt.get(st.order.rank(brick.index));
    if (g == null) {
      return;
    }
    if (--g.remaining == 0) {
      if (!g.shed) {
        write(st, g);
      }
      if (--st.liveGroups == 0) {
        frames.remove(frame); // the frame is written: its order and groups go
        framesDone.add(frame);
      }
    }
  }

  /** Composites a finished group tile by tile and hands each piece on. */
  private void write(FrameState st, Group g) throws IOException, InterruptedException {
    long t0 = System.nanoTime();
    long sinkNanos = 0;
    for (Map.Entry<Integer, List<Held>> e : g.tiles.entrySet()) {
      int tile = e.getKey();
      List<Held> held = e.getValue();
      held.sort((a, b) -> Integer.compare(a.rank, b.rank));
      int[] rect = st.tiles.rect(tile);
      compositor.begin(rect[0], rect[1], rect[2], rect[3], st.order);
      for (Held h : held) {
        compositor.add(h.fragment, h.rank);
      }
      if (compositor.finishPiece(g.level, piece)) {
        piecesWritten++;
        long s0 = System.nanoTime();
        out.fragment(g.frame, tile, g.firstRank, piece);
        sinkNanos += System.nanoTime() - s0;
      }
    }
    release(g);
    compositeNanos += System.nanoTime() - t0 - sinkNanos;
  }

  private void release(Group g) {
    heldBytes -= g.bytes;
    g.bytes = 0;
    g.tiles.clear();
  }

  /** Gives up the groups holding most until half the budget is held; their fragments pass through. */
  private void shed() throws IOException, InterruptedException {
    while (heldBytes > budgetBytes / 2) {
      Group worst = null;
      for (FrameState st : frames.values()) {
        for (Group g : st.groupAt.values()) {
          if (!g.shed && (worst == null || g.bytes > worst.bytes)) {
            worst = g;
          }
        }
      }
      if (worst == null || worst.bytes == 0) {
        return;
      }
      worst.shed = true;
      groupsShed++;
      for (Map.Entry<Integer, List<Held>> e : worst.tiles.entrySet()) {
        for (Held h : e.getValue()) {
          fragmentsPassed++;
          out.fragment(worst.frame, e.getKey(), h.rank, h.fragment);
        }
      }
      release(worst);
    }
  }

  /**
   * After the task's last brick: every group has been written. Throws when a group still waits
   * for a brick (a record the task did not render), which would otherwise lose its fragments.
   */
  public void finish() {
    for (Map.Entry<Integer, FrameState> e : frames.entrySet()) {
      for (Map.Entry<Integer, Group> g : e.getValue().groupAt.entrySet()) {
        if (g.getValue().remaining > 0) {
          throw new IllegalStateException("frame " + e.getKey() + ": brick " + e.getValue().order.brickAt(g.getKey())
              + " of this task's bricks was never rendered, so its group of fragments was never written");
        }
      }
    }
  }

  /** Pieces written (each stands for the fragments of several bricks on one tile). */
  public long piecesWritten() {
    return piecesWritten;
  }

  /** Fragments handed on as they came (outside every group, or of a group given up). */
  public long fragmentsPassed() {
    return fragmentsPassed;
  }

  /** Groups given up to stay within the memory budget. */
  public long groupsShed() {
    return groupsShed;
  }

  /** The most fragment bytes held at once (estimated: floats plus a fixed overhead per fragment). */
  public long peakHeldBytes() {
    return peakHeldBytes;
  }

  /** Time spent compositing groups, the sink's own time excluded. */
  public long compositeNanos() {
    return compositeNanos;
  }
}
