package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.local.LocalRenderer;
import org.volmr.render.BrickKernel;
import org.volmr.render.BrickRays;
import org.volmr.render.BrickRenderer;
import org.volmr.render.FrameGeometry;
import org.volmr.render.KernelSpec;
import org.volmr.render.RenderKeys;
import org.volmr.render.RenderPlan;
import org.volmr.render.StageTimes;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.store.BrickReader;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Scenes;
import org.volmr.testutil.TestVolumes;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeMeta;

/**
 * A brick's footprint rendered in chunks ({@link RenderKeys#MAX_RAYS_PER_LAUNCH}) gives the image
 * of one launch over the whole footprint bit for bit, and the same fragments, lattice samples and
 * samples taken: every projection (MIP, MinIP, average and sum with their edge weights, DVR,
 * isosurface, slice), orthographic and perspective, empty-space skipping on and off, double and
 * float positions, 1D and 2D work-groups; with a bound below one tile (one tile per launch), one
 * below a tile row of the footprint (runs of tiles) and one above it (bands of tile rows). The
 * launches are checked too: more than one per brick, none over max(N, T^2) rays.
 */
class ChunkedFootprintTest {
  static final int TILE = 8;
  static final int WIDTH = 97;
  static final int HEIGHT = 79;
  /**
   * One tile per launch; runs of tiles within a row (a full tile row of an inner brick's footprint
   * is about 34 x 8 rays); bands of two tile rows (a footprint has about 34 x 34 rays).
   */
  static final int[] BOUNDS = {1, 150, 600};
  static final String[] PROJECTIONS = {"mip", "minip", "average", "sum", "dvr", "iso", "slice"};

  @TempDir
  static Path tmp;

  static org.apache.hadoop.fs.Path dir;

  @BeforeAll
  static void volume() throws Exception {
    ClAssume.openClAvailable();
    // a noisy ball off centre in a zero background (empty cells for skipping), dimensions not
    // multiples of the brick, anisotropic spacing
    dir = new org.apache.hadoop.fs.Path(tmp.resolve("ball").toUri());
    TestVolumes.importNoisyBall(dir, new int[] {37, 30, 34}, new double[] {1, 0.8, 1.3}, new double[] {15, 14, 18}, 13, 20261216, 13);
  }

  static SceneSpec scene(String projection, String camera) {
    SceneSpec s = Scenes.spec(projection, "trilinear", camera, "37,-21", 0.6, WIDTH, HEIGHT);
    if ("dvr".equals(projection)) {
      // the background transparent, so that skipping leaps cells
      s.transferFunction = Scenes.normalizedTf(new double[] {0.0, 0, 0, 0, 0}, new double[] {0.2, 0, 0, 0, 0},
          new double[] {0.6, 1.0, 0.6, 0.2, 0.08}, new double[] {1.0, 1, 1, 1, 0.5});
    }
    if ("iso".equals(projection)) {
      s.iso = 0.45;
    }
    return s;
  }

  static Configuration conf(int maxRays, boolean skip, boolean fp64, int workGroupTile) {
    Configuration conf = new Configuration();
    conf.setInt(RenderKeys.MAX_RAYS_PER_LAUNCH.key(), maxRays);
    conf.setBoolean(ClKeys.EMPTY_SPACE_SKIPPING.key(), skip);
    conf.setBoolean(ClKeys.FP64_POSITIONS.key(), fp64);
    conf.setInt(ClKeys.WORK_GROUP_TILE.key(), workGroupTile);
    conf.setInt(ClKeys.PACKET_SKIP_RENDERS.key(), 1); // packets skip here too (the local path renders once per upload)
    return conf;
  }

  static LocalRenderer.Frame render(Configuration conf, SceneSpec s) throws IOException {
    return new LocalRenderer(conf, dir).renderFrame(s.build(), 0, TILE);
  }

  @Test
  void chunkedFootprintsRenderTheSameBitsAsWholeOnes() throws Exception {
    int cases = 0;
    for (String proj : PROJECTIONS) {
      for (String camera : new String[] {"orthographic", "perspective"}) {
        SceneSpec s = scene(proj, camera);
        // {skip, fp64, work-group tile}
        for (int[] v : new int[][] {{1, 1, 0}, {0, 1, 0}, {1, 0, 4}}) {
          boolean skip = v[0] == 1;
          boolean fp64 = v[1] == 1;
          LocalRenderer.Frame whole = render(conf(RenderKeys.MAX_RAYS_LIMIT, skip, fp64, v[2]), s);
          assertTrue(whole.fragments > 0, proj + " " + camera + ": the ball is in view");
          for (int bound : BOUNDS) {
            String what = proj + " " + camera + " skip=" + skip + " fp64=" + fp64 + " work-group tile " + v[2] + ", at most "
                + bound + " rays per launch";
            LocalRenderer.Frame chunked = render(conf(bound, skip, fp64, v[2]), s);
            assertArrayEquals(whole.raw, chunked.raw, what + ": chunks changed the image");
            assertEquals(whole.fragments, chunked.fragments, what + ": fragments");
            assertEquals(whole.latticeSamples, chunked.latticeSamples, what + ": lattice samples");
            if (skip && v[2] == 0 && ("mip".equals(proj) || "minip".equals(proj) || "dvr".equals(proj))) {
              // packets (the CPU default) leap cells block by block for a packet's rays, and a chunk
              // groups rays into packets differently: the same image, but not the same leaps
              assertTrue(chunked.samplesTaken > 0 && chunked.samplesTaken <= chunked.latticeSamples, what + ": samples taken");
            } else {
              assertEquals(whole.samplesTaken, chunked.samplesTaken, what + ": samples taken");
            }
            cases++;
          }
        }
      }
    }
    assertEquals(PROJECTIONS.length * 2 * 3 * BOUNDS.length, cases);
  }

  /** What one launch was asked: its rectangle of rays. */
  record Launch(int brick, int x0, int y0, int width, int height) {
    int rays() {
      return width * height;
    }
  }

  /** A kernel that records each launch and passes everything on. */
  static final class Recording implements BrickKernel {
    final BrickKernel k;
    final List<Launch> launches;
    int brick = -1;

    Recording(BrickKernel k, List<Launch> launches) {
      this.k = k;
      this.launches = launches;
    }

    @Override
    public void load(float[] voxels, int[] dims) {
      k.load(voxels, dims);
    }

    @Override
    public void load(float[] voxels, int[] dims, int b) {
      brick = b;
      k.load(voxels, dims, b);
    }

    @Override
    public boolean acceptsStored(DType type) {
      return k.acceptsStored(type);
    }

    @Override
    public void loadStored(byte[] data, DType type, int[] dims, int b) {
      brick = b;
      k.loadStored(data, type, dims, b);
    }

    @Override
    public void render(BrickRays rays, float[] out, int[] taken) {
      launches.add(new Launch(brick, rays.x0(), rays.y0(), rays.width(), rays.height()));
      k.render(rays, out, taken);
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

  /** One fragment as the sink saw it. */
  record Emitted(int tile, int rank, int x0, int y0, int width, int height, float[] data) {}

  /** Every brick of the plan rendered for frame 0 with at most {@code maxRays} rays per launch. */
  static List<Emitted> renderBricks(Scene scene, int maxRays, List<Launch> launches, StageTimes times) throws Exception {
    Configuration conf = new Configuration();
    VolumeMeta meta = VolumeStore.readMeta(conf, dir);
    RenderPlan plan = new RenderPlan(scene, meta, true);
    ClKernels cl = ClKernels.fromConfig(conf::get);
    BrickKernel.Factory recording = (KernelSpec spec) -> new Recording(cl.create(spec), launches);
    List<Emitted> out = new ArrayList<>();
    FrameGeometry g = plan.geometry(0);
    try (BrickRenderer r = new BrickRenderer(recording, scene, meta, TILE, maxRays);
        BrickReader reader = new BrickReader(conf, dir, meta)) {
      for (BrickInfo b : plan.bricks(0)) {
        r.loadBrick(reader.read(b.index));
        r.render(g, 0, b, (f, tile, rank, v) -> out.add(new Emitted(tile, rank, v.x0(), v.y0(), v.width(), v.height(),
            java.util.Arrays.copyOf(v.data(), v.width() * v.height() * scene.projectionMode().channels()))));
      }
      times.addAll(r.times());
    }
    return out;
  }

  @Test
  void launchesStayWithinTheBoundAndTheFragmentsAreTheSame() throws Exception {
    for (String proj : new String[] {"dvr", "average", "iso"}) {
      for (String camera : new String[] {"orthographic", "perspective"}) {
        Scene scene = scene(proj, camera).build();
        List<Launch> one = new ArrayList<>();
        List<Emitted> whole = renderBricks(scene, RenderKeys.MAX_RAYS_LIMIT, one, new StageTimes());
        int bricks = (int) one.stream().mapToInt(Launch::brick).distinct().count();
        assertEquals(bricks, one.size(), proj + " " + camera + ": one launch per brick without a bound");
        int wholeRays = one.stream().mapToInt(Launch::rays).sum();
        for (int bound : BOUNDS) {
          String what = proj + " " + camera + ", at most " + bound + " rays per launch";
          List<Launch> launches = new ArrayList<>();
          StageTimes times = new StageTimes();
          List<Emitted> chunked = renderBricks(scene, bound, launches, times);
          assertEquals(whole.size(), chunked.size(), what + ": fragments");
          for (int i = 0; i < whole.size(); i++) {
            Emitted a = whole.get(i);
            Emitted b = chunked.get(i);
            String f = what + ", fragment " + i + " (tile " + a.tile() + ")";
            assertEquals(List.of(a.tile(), a.rank(), a.x0(), a.y0(), a.width(), a.height()),
                List.of(b.tile(), b.rank(), b.x0(), b.y0(), b.width(), b.height()), f);
            assertArrayEquals(a.data(), b.data(), f);
          }
          assertTrue(launches.size() > bricks, what + ": " + launches.size() + " launches for " + bricks + " bricks");
          int maxLaunch = launches.stream().mapToInt(Launch::rays).max().getAsInt();
          assertTrue(maxLaunch <= Math.max(bound, TILE * TILE), what + ": a launch of " + maxLaunch + " rays");
          assertTrue(launches.stream().mapToInt(Launch::rays).sum() <= wholeRays, what + ": launches cover no more than the footprints");
          for (Launch l : launches) {
            assertTrue(l.x0() % TILE == 0 || one.stream().anyMatch(o -> o.brick() == l.brick() && o.x0() == l.x0()),
                what + ": " + l + " is tile-aligned");
          }
          if (bound == 600) {
            assertTrue(launches.stream().anyMatch(l -> l.height() > TILE), what + ": bands of more than one tile row");
          }
          if (bound == 150) {
            assertTrue(launches.stream().anyMatch(l -> l.width() > TILE && l.height() <= TILE),
                what + ": runs of several tiles within a row");
          }
          assertTrue(times.nanos(StageTimes.Stage.KERNEL) > 0 && times.nanos(StageTimes.Stage.RAY_SETUP) > 0, what);
        }
      }
    }
  }

  /**
   * A fragment is its tile's part of the brick's footprint cropped to the pixels that carry
   * something: inside its tile, and its first and last rows and columns each hold a pixel that is
   * not empty (an empty pixel changes no compositing operator's result, so the crop keeps the image,
   * which the other tests here and the regression manifest check). The ball in its empty
   * background gives footprints with empty margins, so some fragments are cropped.
   */
  @Test
  void fragmentsAreCroppedToThePixelsThatCarrySomething() throws Exception {
    for (String proj : PROJECTIONS) {
      for (String camera : new String[] {"orthographic", "perspective"}) {
        Scene scene = scene(proj, camera).build();
        org.volmr.scene.Projection p = scene.projectionMode();
        List<Emitted> frags = renderBricks(scene, RenderKeys.MAX_RAYS_LIMIT, new ArrayList<>(), new StageTimes());
        org.volmr.render.TileGrid grid = new org.volmr.render.TileGrid(WIDTH, HEIGHT, TILE);
        assertTrue(!frags.isEmpty(), proj + " " + camera + ": the ball is in view");
        int cropped = 0;
        for (Emitted e : frags) {
          String what = proj + " " + camera + ": fragment " + e.width() + "x" + e.height() + " at (" + e.x0() + ", " + e.y0()
              + ") of tile " + e.tile();
          int[] r = grid.rect(e.tile());
          assertTrue(e.width() > 0 && e.height() > 0 && e.x0() >= r[0] && e.y0() >= r[1] && e.x0() + e.width() <= r[0] + r[2]
              && e.y0() + e.height() <= r[1] + r[3], what + ": inside its tile " + java.util.Arrays.toString(r));
          boolean[] rows = new boolean[e.height()];
          boolean[] cols = new boolean[e.width()];
          for (int y = 0; y < e.height(); y++) {
            for (int x = 0; x < e.width(); x++) {
              if (!org.volmr.render.Compositing.isEmpty(p, e.data(), y * e.width() + x)) {
                rows[y] = true;
                cols[x] = true;
              }
            }
          }
          assertTrue(rows[0] && rows[e.height() - 1], what + ": an empty first or last row");
          assertTrue(cols[0] && cols[e.width() - 1], what + ": an empty first or last column");
          if (e.width() * e.height() < r[2] * r[3]) {
            cropped++;
          }
        }
        assertTrue(cropped > 0, proj + " " + camera + ": some fragment is smaller than its tile");
      }
    }
  }

  @Test
  void aBadBoundIsRefusedNamingTheKey() throws Exception {
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> new LocalRenderer(conf(0, true, true, 0), dir));
    assertEquals("volmr.render.max-rays-per-launch must lie in 1..268435456, got 0", e.getMessage());
    VolumeMeta meta = VolumeStore.readMeta(new Configuration(), dir);
    ClKernels cl = ClKernels.fromConfig(k -> null);
    e = assertThrows(IllegalArgumentException.class,
        () -> new BrickRenderer(cl, scene("mip", "orthographic").build(), meta, TILE, RenderKeys.MAX_RAYS_LIMIT + 1));
    assertTrue(e.getMessage().startsWith("volmr.render.max-rays-per-launch must lie in 1..268435456"), e.getMessage());
  }
}
