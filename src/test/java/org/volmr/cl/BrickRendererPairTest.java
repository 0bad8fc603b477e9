package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.concurrent.atomic.AtomicInteger;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.render.BrickKernel;
import org.volmr.render.BrickRays;
import org.volmr.render.BrickRenderer;
import org.volmr.render.BrickRendererPair;
import org.volmr.render.Fragment;
import org.volmr.render.FrameGeometry;
import org.volmr.render.RenderKeys;
import org.volmr.render.RenderPlan;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.store.BrickReader;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ClAssume;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.CellRanges;
import org.volmr.volume.VolumeMeta;

/**
 * A map task's bricks through two renderers in turn ({@link BrickRendererPair},
 * {@link RenderKeys#OVERLAP_BRICKS}): every fragment and every brick's end reach the sink in the
 * order, and with the bits, one streaming renderer hands them on (one chunk a brick or many, bricks
 * whose chunks cast nothing, several frames a brick as a map task's records come), with the same
 * counts; and a brick's kernel really starts while the brick before it still casts.
 */
class BrickRendererPairTest {
  static final int TILE = 8;

  @TempDir
  static Path tmp;

  static org.apache.hadoop.fs.Path dir;
  static VolumeMeta meta;

  @BeforeAll
  static void volume() throws Exception {
    ClAssume.openClAvailable();
    dir = org.volmr.testutil.TestVolumes.importSmallNoise(tmp, 20261224);
    meta = VolumeStore.readMeta(new Configuration(), dir);
  }

  /** What a render handed its sink, event by event, and its counts. */
  record Result(List<String> events, long lattice, long taken, long fragments, long loaded) {}

  /** Renders every brick for every frame of {@code scene}, brick by brick as a map task's records come. */
  static Result render(Scene scene, BrickKernel.Factory kernels, int maxRays, boolean overlap) throws Exception {
    RenderPlan plan = new RenderPlan(scene, meta, false);
    List<String> events = new ArrayList<>();
    try (BrickRendererPair r = new BrickRendererPair(overlap,
        gate -> new BrickRenderer(kernels, scene, meta, TILE, maxRays, true, scene.frames, gate));
        BrickReader reader = new BrickReader(new Configuration(), dir, meta)) {
      assertEquals(overlap ? 2 : 1, r.size());
      for (BrickInfo b : meta.bricks) {
        r.loadBrick(reader.read(b.index));
        for (int frame = 0; frame < scene.frames; frame++) {
          FrameGeometry g = plan.geometry(frame);
          r.submit(g, frame, b, new BrickRenderer.FragmentSink() {
            @Override
            public void fragment(int f, int tile, int rank, Fragment v) {
              float[] data = Arrays.copyOf(v.data(), v.width() * v.height() * scene.projectionMode().channels());
              events.add("fragment " + f + " " + b.index + " tile " + tile + " rank " + rank + " at " + v.x0() + "," + v.y0()
                  + " " + v.width() + "x" + v.height() + " " + Arrays.toString(data));
            }

            @Override
            public void brickDone(int f, BrickInfo done) {
              events.add("done " + f + " " + done.index + " (submitted for " + b.index + ")");
            }
          });
        }
      }
      r.flush();
      return new Result(events, r.latticeSamples(), r.samplesTaken(), r.fragments(), r.bricksLoaded());
    }
  }

  @Test
  void twoRenderersHandOnWhatOneHandsOnInTheSameOrder() throws Exception {
    ClKernels cl = ClKernels.fromConfig(new Configuration()::get);
    for (String proj : new String[] {"mip", "dvr", "iso", "average"}) {
      SceneSpec spec = StreamingTest.scene(proj);
      spec.frames = 2;
      spec.orbit = 140;
      Scene scene = spec.build();
      for (int maxRays : new int[] {RenderKeys.MAX_RAYS_LIMIT, 64}) {
        String what = proj + ", at most " + maxRays + " rays per launch";
        Result one = render(scene, cl, maxRays, false);
        Result two = render(scene, cl, maxRays, true);
        assertTrue(one.events.stream().filter(e -> e.startsWith("fragment")).count() > 10, what + ": fragments to compare");
        assertEquals(2L * meta.bricks.size(), one.events.stream().filter(e -> e.startsWith("done")).count(), what + ": dones");
        assertEquals(one.events, two.events, what + ": the events, in order");
        assertEquals(List.of(one.lattice, one.taken, one.fragments, one.loaded),
            List.of(two.lattice, two.taken, two.fragments, two.loaded), what + ": lattice, taken, fragments, bricks loaded");
        assertEquals(meta.bricks.size(), two.loaded, what + ": each brick uploaded once");
      }
    }
  }

  @Test
  void aBrickCastsWhileTheBrickBeforeItStillCasts() throws Exception {
    ClKernels cl = ClKernels.fromConfig(new Configuration()::get);
    Scene scene = StreamingTest.scene("dvr").build();
    for (boolean overlap : new boolean[] {false, true}) {
      AtomicInteger casting = new AtomicInteger();
      AtomicInteger most = new AtomicInteger();
      AtomicInteger launches = new AtomicInteger();
      render(scene, spec -> new Lingering(cl.create(spec), casting, most, launches), RenderKeys.MAX_RAYS_LIMIT, overlap);
      assertTrue(launches.get() > 5, "launches " + launches.get());
      assertEquals(overlap ? 2 : 1, most.get(), (overlap ? "two renderers" : "one renderer") + ": most kernels casting at once");
    }
  }

  /** A kernel whose launches linger 15 ms, counting how many of the kernels sharing the counters cast at once. */
  static final class Lingering implements BrickKernel {
    final BrickKernel k;
    final AtomicInteger casting;
    final AtomicInteger most;
    final AtomicInteger launches;

    Lingering(BrickKernel k, AtomicInteger casting, AtomicInteger most, AtomicInteger launches) {
      this.k = k;
      this.casting = casting;
      this.most = most;
      this.launches = launches;
    }

    @Override
    public void load(float[] voxels, int[] dims) {
      k.load(voxels, dims);
    }

    @Override
    public void load(float[] voxels, int[] dims, int brick, CellRanges cells) {
      k.load(voxels, dims, brick, cells);
    }

    @Override
    public void render(BrickRays rays, float[] out, int[] taken) {
      most.accumulateAndGet(casting.incrementAndGet(), Math::max);
      launches.incrementAndGet();
      try {
        k.render(rays, out, taken);
        Thread.sleep(15);
      } catch (InterruptedException e) {
        Thread.currentThread().interrupt();
      } finally {
        casting.decrementAndGet();
      }
    }

    @Override
    public void setIsoValue(double iso) {
      k.setIsoValue(iso);
    }

    @Override
    public void setTransferFunction(double[][] points) {
      k.setTransferFunction(points);
    }

    @Override
    public String describe() {
      return k.describe();
    }

    @Override
    public void close() {
      k.close();
    }
  }
}
