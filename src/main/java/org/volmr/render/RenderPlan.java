package org.volmr.render;

import java.util.ArrayList;
import java.util.List;
import java.util.Set;
import java.util.TreeSet;
import org.volmr.scene.Scene;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * The plan of a render: each frame's lattice and which (brick, frame) pairs it renders. The one
 * place the culling decision ({@link BrickCulling}, switched by {@link RenderKeys#CULL}) is
 * applied, shared by the job (input splits and record reader) and the local renderer, so both
 * read exactly the same bricks.
 */
public final class RenderPlan {
  private final Scene scene;
  private final VolumeMeta meta;
  private final boolean cull;
  private final FrameGeometry[] frames;
  /** The region the scene keeps, or null; and per brick whether it may meet it (null: not yet judged). */
  private final KeptRegion region;
  private Boolean[] meetsRegion;
  /** The frames {@code meta}'s bricks serve, ascending: every frame, or a series' frames of one timestep. */
  private final int[] served;

  public RenderPlan(Scene scene, VolumeMeta meta, boolean cull) {
    this(scene, meta, cull, null);
  }

  /**
   * The plan of the frames {@code served} (ascending; null for every frame) over {@code meta}'s bricks:
   * a series renders each timestep's bricks in its own frames only.
   */
  public RenderPlan(Scene scene, VolumeMeta meta, boolean cull, int[] served) {
    this.scene = scene;
    this.meta = meta;
    this.cull = cull;
    this.frames = new FrameGeometry[scene.frames];
    this.region = KeptRegion.of(scene, meta);
    this.served = served == null ? java.util.stream.IntStream.range(0, scene.frames).toArray() : served.clone();
  }

  /** The scene's frames. */
  public int frames() {
    return frames.length;
  }

  /** The frames this plan's bricks serve, ascending (every frame unless made for some). */
  public int[] servedFrames() {
    return served.clone();
  }

  /** The lattice of frame {@code frame}, made on first use. */
  public FrameGeometry geometry(int frame) {
    FrameGeometry g = frames[frame];
    if (g == null) {
      g = new FrameGeometry(scene, frame, meta);
      frames[frame] = g;
    }
    return g;
  }

  /** Whether frame {@code frame} renders brick {@code b}. */
  public boolean needed(BrickInfo b, int frame) {
    return !cull || (!outsideKeptRegion(b) && BrickCulling.needed(scene, meta, b, geometry(frame), frame));
  }

  /**
   * Whether brick {@code b} lies wholly outside the region the scene keeps (crop box, clip planes;
   * {@link KeptRegion#mayMeet}): with culling on, no frame then renders it (its rays would take no
   * sample). Judged once per brick.
   */
  public boolean outsideKeptRegion(BrickInfo b) {
    if (region == null) {
      return false;
    }
    if (meetsRegion == null) {
      meetsRegion = new Boolean[meta.bricks.size()];
    }
    Boolean m = meetsRegion[b.index];
    if (m == null) {
      m = region.mayMeet(FrameGeometry.ownedLo(b, meta.spacing), FrameGeometry.ownedHi(b, meta.spacing));
      meetsRegion[b.index] = m;
    }
    return !m;
  }

  /** The bricks {@link #outsideKeptRegion}, with culling on (else none is left out). */
  public int bricksOutsideKeptRegion() {
    int n = 0;
    for (BrickInfo b : meta.bricks) {
      if (cull && outsideKeptRegion(b)) {
        n++;
      }
    }
    return n;
  }

  /** Whether some frame this plan serves renders brick {@code b}. */
  public boolean neededInAnyFrame(BrickInfo b) {
    for (int f : served) {
      if (needed(b, f)) {
        return true;
      }
    }
    return false;
  }

  /** The bricks some frame renders, by index. */
  public Set<Integer> neededBricks() {
    Set<Integer> out = new TreeSet<>();
    for (BrickInfo b : meta.bricks) {
      if (neededInAnyFrame(b)) {
        out.add(b.index);
      }
    }
    return out;
  }

  /** The bricks frame {@code frame} renders, in index order. */
  public List<BrickInfo> bricks(int frame) {
    List<BrickInfo> out = new ArrayList<>();
    for (BrickInfo b : meta.bricks) {
      if (needed(b, frame)) {
        out.add(b);
      }
    }
    return out;
  }
}
