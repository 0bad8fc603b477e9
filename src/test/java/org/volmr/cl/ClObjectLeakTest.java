package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.util.Map;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.volmr.render.BrickRenderer;
import org.volmr.scene.Scene;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.Brick;
import org.volmr.volume.VolumeMeta;

/**
 * No OpenCL object outlives its owner: 10,000 tiny bricks (8^3 voxels, footprints of a few
 * pixels) rendered in one JVM through 100 BrickRenderer / ClBrickKernel create-and-close cycles
 * over four projections; after every cycle the live queues, kernels and memory objects
 * ({@link ClObjects}) are back at their baseline, within a cycle the memory objects stay bounded
 * (buffers are regrown, not added), and the programs stay one per option set. The heap and RSS
 * of the same workload, run longer, are in docs/measurements.md ({@link ClLeakProbe}).
 */
class ClObjectLeakTest {
  static final int BRICKS = 10_000;
  static final int PER_RENDERER = 100;
  /** The kernel's buffer fields: brick, cells, 7 ray buffers, 2 transfer-function tables. */
  static final int MAX_MEM_PER_KERNEL = 11;
  static final String[] PROJECTIONS = {"mip", "dvr", "average", "minip"};

  static ClContext cl;

  @BeforeAll
  static void open() {
    ClAssume.openClAvailable();
    cl = ClContext.shared("", "auto");
  }

  /** A float32 volume of 25x20x20 bricks of 8^3 voxels (10,000 bricks). */
  static VolumeMeta volume() {
    return TestMetas.of(new int[] {200, 160, 160}, new int[] {8, 8, 8}, new double[] {1, 1, 1});
  }

  /** What a cycle may observe after each brick. */
  interface Check {
    void afterBrick(int brick) throws Exception;
  }

  /**
   * Renders {@code bricks} bricks of {@link #volume}, {@link #PER_RENDERER} per renderer, the
   * renderers cycling through {@link #PROJECTIONS}; {@code afterCycle} runs after each renderer is
   * closed. Returns the fragments made.
   */
  static long render(int bricks, Check afterBrick, Runnable afterCycle) throws Exception {
    VolumeMeta meta = volume();
    long fragments = 0;
    int done = 0;
    for (int cycle = 0; done < bricks; cycle++) {
      Scene scene = ClFaultsTest.scene(PROJECTIONS[cycle % PROJECTIONS.length], 40);
      try (BrickRenderer r = new BrickRenderer(new ClKernels(cl, true, true), scene, meta, 16)) {
        for (int k = 0; k < PER_RENDERER && done < bricks; k++, done++) {
          int index = done % meta.bricks.size();
          Brick b = ClFaultsTest.brick(meta, index, cycle);
          r.loadBrick(b);
          r.render(0, meta.bricks.get(index), (f, t, rank, frag) -> { });
          afterBrick.afterBrick(index);
        }
        fragments += r.fragments();
      }
      afterCycle.run();
    }
    return fragments;
  }

  @Test
  void tenThousandBricksLeaveNoOpenClObjectBehind() throws Exception {
    Map<ClObjects.Kind, Long> base = ClObjects.snapshot();
    long[] maxMem = {0};
    int[] cycles = {0};
    long fragments = render(BRICKS, brick -> maxMem[0] = Math.max(maxMem[0], ClObjects.live(ClObjects.Kind.MEM)), () -> {
      cycles[0]++;
      Map<ClObjects.Kind, Long> now = ClObjects.snapshot();
      for (ClObjects.Kind k : new ClObjects.Kind[] {ClObjects.Kind.CONTEXT, ClObjects.Kind.QUEUE, ClObjects.Kind.KERNEL,
          ClObjects.Kind.MEM}) {
        assertEquals(base.get(k), now.get(k), k + " objects live after cycle " + cycles[0]);
      }
      // per projection at most four option sets: float or stored voxels, with or without cell tests
      assertTrue(now.get(ClObjects.Kind.PROGRAM) <= base.get(ClObjects.Kind.PROGRAM) + 4 * PROJECTIONS.length,
          "programs are cached per option set, not made per kernel: " + now + " after cycle " + cycles[0] + ", from " + base);
    });
    assertEquals(BRICKS / PER_RENDERER, cycles[0], "create/close cycles");
    assertTrue(maxMem[0] >= base.get(ClObjects.Kind.MEM) + 3, "buffers were made (brick, rays): " + maxMem[0]);
    assertTrue(maxMem[0] <= base.get(ClObjects.Kind.MEM) + MAX_MEM_PER_KERNEL,
        "memory objects within a kernel are replaced, not added: " + maxMem[0] + " live at most, from " + base);
    assertTrue(fragments > BRICKS / 2, "the bricks were rendered into fragments: " + fragments);
  }

  /** The counters count: a kernel's queue, kernel and buffers are live while it is open. */
  @Test
  void anOpenKernelIsCounted() throws IOException, InterruptedException {
    VolumeMeta meta = volume();
    Map<ClObjects.Kind, Long> base = ClObjects.snapshot();
    try (BrickRenderer r = new BrickRenderer(new ClKernels(cl, true, true), ClFaultsTest.scene("dvr", 40), meta, 16)) {
      assertEquals(base.get(ClObjects.Kind.QUEUE) + 1, ClObjects.live(ClObjects.Kind.QUEUE));
      assertEquals(base.get(ClObjects.Kind.KERNEL) + 1, ClObjects.live(ClObjects.Kind.KERNEL));
      assertEquals(base.get(ClObjects.Kind.MEM) + 2, ClObjects.live(ClObjects.Kind.MEM), "the transfer function's two tables");
      r.loadBrick(ClFaultsTest.brick(meta, 0, 0));
      assertTrue(ClObjects.live(ClObjects.Kind.MEM) >= base.get(ClObjects.Kind.MEM) + 3, "and the brick");
      assertTrue(ClObjects.live(ClObjects.Kind.KERNEL) <= base.get(ClObjects.Kind.KERNEL) + 2, "a kernel per variant in use");
    }
    Map<ClObjects.Kind, Long> after = ClObjects.snapshot();
    // the programs stay cached in the shared context, for the next kernel of the same options: the
    // kernel's own and, for the loaded brick, at most one more (its voxel type, with or without cell tests)
    assertTrue(after.remove(ClObjects.Kind.PROGRAM) <= base.remove(ClObjects.Kind.PROGRAM) + 2, "two programs at most");
    assertEquals(base, after, "queue, kernel and buffers released");
  }
}
