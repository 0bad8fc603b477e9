package org.volmr.cl;

import java.io.IOException;
import java.util.Arrays;
import java.util.SplittableRandom;
import org.volmr.render.BrickRenderer;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickGrid;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeMeta;

/**
 * The short calibration behind {@link DeviceTuning}: renders of one small synthetic brick (a
 * smooth field with noise, {@link #EDGE}^3 float voxels, trilinear MIP to {@link #IMAGE}^2 pixels)
 * with each alternative of a choice, timed a few times each, the alternative of the smallest median
 * winning. Only choices whose alternatives render the same image bytes are calibrated
 * ({@code TuningIdentityTest}): the packet width where packets are taken, the samples per cell
 * test of packets that skip (on a sparse brick), the 2D work-group tile of kernels that cast
 * one ray per work-item, whether packets prefetch voxels ahead (on a brick of
 * {@link #PREFETCH_EDGE}^3, larger than a core's L2 cache, where the prefetch can pay), and whether MIP
 * packets that skip take a bound pass first (on the prefetch's brick, its cells computed at upload).
 */
final class Calibration {
  /** Edge of the synthetic brick, in voxels. */
  static final int EDGE = 64;
  /** Edge of the square image its renders fill, in pixels. */
  static final int IMAGE = 256;
  /** The packet widths calibrated on CPU devices, the fixed choice ({@link ClKeys#PACKET_CPU}) first. */
  static final int[] PACKETS = {ClKeys.PACKET_CPU, 8};
  /** The work-group tiles calibrated for kernels of one ray per work-item, the fixed choice (1D groups, 0) first. */
  static final int[] TILES = {0, 8, 16};
  /** Edge of the brick the prefetch is calibrated on: 8 MiB of float voxels, as a 128^3 brick of the bench's. */
  static final int PREFETCH_EDGE = 128;
  /** Edge of the image of the prefetch's renders: about one ray per voxel across the brick's diagonal view. */
  static final int PREFETCH_IMAGE = 256;
  /**
   * Views of the prefetch's timed render, a third of an orbit apart: what a prefetch saves depends on
   * how the rays cross the voxels' rows (on the AMD EPYC, 2026-12-24, from 3-5% to 40-75% of a
   * 128^3 MIP frame's kernel, by view), so one view alone could mislead.
   */
  static final int PREFETCH_VIEWS = 3;
  /** The prefetch alternatives, the fixed choice (off) first. */
  static final int[] PREFETCH = {0, 1};
  /** The bound pass of MIP packets that skip: one pass (0, the fixed choice) first, then the bound pass first (1). */
  static final int[] BOUND_PASS = {0, 1};
  /** The samples per packet skip test calibrated where packets are taken, the fixed choice first. */
  static final int[] SKIP_BLOCKS = {RaycastProgram.SKIP_BLOCK, 8};
  /** Timed renders of each alternative at least, and at most. */
  static final int MIN_REPS = 3;
  static final int MAX_REPS = 5;
  /** Seconds of timed renders after which each choice stops at {@link #MIN_REPS}. */
  static final double BUDGET_SECONDS = 0.25;
  /**
   * How much faster than the first (fixed) alternative another must be to be chosen: runs of the
   * same kernel differ by a few percent on a loaded machine, and a choice should not flip on that.
   */
  static final double MARGIN = 0.05;
  /**
   * Seconds after which the choices not yet begun keep their fixed alternative: the timed renders are
   * bounded by {@link #BUDGET_SECONDS}, but the first renders build each alternative's kernel, which
   * takes what the device's compiler takes (seconds each on a loaded 2-core CPU the first time).
   */
  static final double LIMIT_SECONDS = 6;

  /** One timed render of a choice's alternative {@code candidate}, in seconds. */
  @FunctionalInterface
  interface Trial {
    double seconds(int candidate) throws IOException, InterruptedException;
  }

  /**
   * A choice made: the winner, each alternative's median seconds (in the order given; null where
   * not measured) and the seconds of the untimed first renders.
   */
  record Choice(int winner, int[] candidates, double[] medians, double firstSeconds) {
    @Override
    public String toString() {
      if (medians == null) {
        return String.format(java.util.Locale.ROOT, "not measured: the calibration's %.0f s were spent", LIMIT_SECONDS);
      }
      StringBuilder s = new StringBuilder();
      for (int i = 0; i < candidates.length; i++) {
        s.append(i == 0 ? "" : " ").append(candidates[i]).append(':')
            .append(String.format(java.util.Locale.ROOT, "%.2fms", medians[i] * 1e3));
      }
      return s.append(String.format(java.util.Locale.ROOT, " (first renders %.0fms)", firstSeconds * 1e3)).toString();
    }
  }

  private Calibration() {}

  /**
   * Times each of {@code candidates} through {@code trial}: one untimed render each first (its
   * kernel's build and first launch), then rounds of one render each, in turn, until {@link #MAX_REPS}
   * rounds or, after {@link #MIN_REPS}, {@code budgetSeconds} of timed renders; the candidate of the
   * smallest median wins (the earlier one on a tie), unless the first candidate's median is within
   * {@link #MARGIN} of it.
   */
  static Choice choose(int[] candidates, Trial trial, double budgetSeconds) throws IOException, InterruptedException {
    long f0 = System.nanoTime();
    for (int c : candidates) {
      trial.seconds(c);
    }
    double first = (System.nanoTime() - f0) / 1e9;
    double[][] times = new double[candidates.length][MAX_REPS];
    double spent = 0;
    int reps = 0;
    while (reps < MAX_REPS && (reps < MIN_REPS || spent < budgetSeconds)) {
      for (int i = 0; i < candidates.length; i++) {
        double t = trial.seconds(candidates[i]);
        times[i][reps] = t;
        spent += t;
      }
      reps++;
    }
    double[] medians = new double[candidates.length];
    int best = 0;
    for (int i = 0; i < candidates.length; i++) {
      double[] r = Arrays.copyOf(times[i], reps);
      Arrays.sort(r);
      medians[i] = reps % 2 == 1 ? r[reps / 2] : (r[reps / 2 - 1] + r[reps / 2]) / 2;
      if (medians[i] < medians[best]) {
        best = i;
      }
    }
    if (medians[0] <= medians[best] * (1 + MARGIN)) {
      best = 0;
    }
    return new Choice(candidates[best], candidates.clone(), medians, first);
  }

  /**
   * The calibrated choices for {@code cl}'s device: the packet width and skip block (CPU devices),
   * the work-group tile, the prefetch and the bound pass (CPU devices), in that order; a choice not begun within
   * {@link #LIMIT_SECONDS} keeps its fixed alternative (the first), and its record says so.
   */
  static DeviceTuning run(ClContext cl) throws IOException, InterruptedException {
    long t0 = System.nanoTime();
    Synthetic dense = new Synthetic(false);
    Choice packet = null;
    Choice block = null;
    if (cl.isCpu()) {
      packet = within(t0, PACKETS, () -> {
        try (Renderers r = new Renderers(dense, w -> new ClKernels(cl, true, false, 0, 0, true, w))) {
          return choose(PACKETS, r::time, BUDGET_SECONDS);
        }
      });
      // skipping pays where cells are empty: a sparse brick, its cell ranges computed at upload; packets of the
      // fixed width, whose kernels do not depend on the width chosen above
      block = within(t0, SKIP_BLOCKS, () -> {
        try (Renderers r = new Renderers(new Synthetic(true),
            b -> new ClKernels(cl, true, true, 0, 0, true, PACKETS[0], 1).skipBlock(b))) {
          return choose(SKIP_BLOCKS, r::time, BUDGET_SECONDS);
        }
      });
    }
    Choice tile = within(t0, TILES, () -> {
      try (Renderers r = new Renderers(dense, e -> new ClKernels(cl, true, false, 0, e, true, 0))) {
        return choose(TILES, r::time, BUDGET_SECONDS);
      }
    });
    Choice prefetch = null;
    Choice bound = null;
    if (cl.isCpu()) {
      // the prefetch's brick, made where a choice that renders it is measured
      java.util.function.Supplier<Synthetic> large = new java.util.function.Supplier<>() {
        private Synthetic s;

        @Override
        public Synthetic get() {
          if (s == null) {
            s = new Synthetic(false, PREFETCH_EDGE, PREFETCH_IMAGE, PREFETCH_VIEWS);
          }
          return s;
        }
      };
      // a brick larger than a core's L2 cache, as the bench's 128^3 (the 64^3 one above fits it); MIP packets of the fixed width
      prefetch = within(t0, PREFETCH, () -> {
        try (Renderers r = new Renderers(large.get(),
            f -> new ClKernels(cl, true, false, 0, 0, true, PACKETS[0]).prefetch(f == 1))) {
          return choose(PREFETCH, r::time, BUDGET_SECONDS);
        }
      });
      // where the running maximum finds blocks to leap soon enough without a bound first: the smooth field with noise,
      // its cells computed at upload (the skip test of the fixed block), on the prefetch's 128^3 brick from its 3 views
      // (the bound pass's samples, 8 apart, each fetch lines of their own, which a 64^3 brick keeps in L2); MIP packets
      // of the fixed width, without prefetch
      bound = within(t0, BOUND_PASS, () -> {
        try (Renderers r = new Renderers(large.get(), p -> new ClKernels(cl, true, true, 0, 0, true, PACKETS[0], 1).boundPass(p == 1))) {
          return choose(BOUND_PASS, r::time, BUDGET_SECONDS);
        }
      });
    }
    long millis = (System.nanoTime() - t0) / 1_000_000;
    return new DeviceTuning(packet == null ? 0 : packet.winner(), tile.winner(),
        block == null ? RaycastProgram.SKIP_BLOCK : block.winner(), prefetch != null && prefetch.winner() == 1,
        bound != null && bound.winner() == 1, DeviceTuning.Source.CALIBRATED, cl.deviceName(),
        java.time.LocalDate.now(java.time.ZoneOffset.UTC).toString(), millis, packet == null ? "" : packet.toString(),
        tile.toString(), block == null ? "" : block.toString(), prefetch == null ? "" : prefetch.toString(),
        bound == null ? "" : bound.toString());
  }

  /** One choice's measurement. */
  @FunctionalInterface
  interface Measure {
    Choice run() throws IOException, InterruptedException;
  }

  /** {@code m}'s choice, or the fixed alternative of {@code candidates} unmeasured where {@link #LIMIT_SECONDS} have passed since {@code t0}. */
  static Choice within(long t0, int[] candidates, Measure m) throws IOException, InterruptedException {
    if ((System.nanoTime() - t0) / 1e9 > LIMIT_SECONDS) {
      return new Choice(candidates[0], candidates.clone(), null, 0);
    }
    return m.run();
  }

  /** One renderer of the synthetic brick per alternative, made (and the brick uploaded) at its first render. */
  private static final class Renderers implements AutoCloseable {
    private final Synthetic s;
    private final java.util.function.IntFunction<ClKernels> kernels;
    private final java.util.Map<Integer, BrickRenderer> made = new java.util.LinkedHashMap<>();

    Renderers(Synthetic s, java.util.function.IntFunction<ClKernels> kernels) {
      this.s = s;
      this.kernels = kernels;
    }

    /** Seconds one render of the brick (each of its views) takes with alternative {@code c}: its rays' set-up and cast. */
    double time(int c) throws IOException, InterruptedException {
      BrickRenderer r = made.get(c);
      if (r == null) {
        r = new BrickRenderer(kernels.apply(c), s.scene, s.meta, s.image, s.image * s.image, false);
        made.put(c, r);
        r.loadBrick(s.brick);
      }
      BrickRenderer.FragmentSink none = (frame, tile, rank, f) -> {};
      long t0 = System.nanoTime();
      for (int f = 0; f < s.scene.frames; f++) {
        r.render(f, s.meta.bricks.get(0), none);
      }
      r.flush();
      return (System.nanoTime() - t0) / 1e9;
    }

    @Override
    public void close() {
      for (BrickRenderer r : made.values()) {
        r.close();
      }
      made.clear();
    }
  }

  /**
   * The synthetic brick, its one-brick volume and the scene rendered: the same for every alternative;
   * sparse, the field only inside three tubes (about 3% of the voxels) and 0 elsewhere.
   */
  private static final class Synthetic {
    final VolumeMeta meta = new VolumeMeta();
    final Brick brick;
    final Scene scene;
    final int image;

    Synthetic(boolean sparse) {
      this(sparse, EDGE, IMAGE, 1);
    }

    /** A brick of {@code edge}^3 voxels rendered to {@code image}^2 pixels from {@code views} views of an orbit. */
    Synthetic(boolean sparse, int edge, int image, int views) {
      this.image = image;
      int[] dims = {edge, edge, edge};
      BrickGrid g = new BrickGrid(dims, dims, 1);
      meta.source = "calibration";
      meta.dims = dims.clone();
      meta.spacing = new double[] {1, 1, 1};
      meta.dtype = "float32";
      meta.valueRange = new double[] {0, 1};
      meta.brickSize = g.brickSize();
      meta.ghost = g.ghost();
      BrickInfo b = new BrickInfo();
      b.index = 0;
      b.grid = g.gridCoords(0);
      b.origin = g.origin(0);
      b.size = g.size(0);
      b.storedOrigin = g.storedOrigin(0);
      b.storedSize = g.storedSize(0);
      meta.bricks.add(b);
      int[] sd = b.storedSize;
      byte[] data = new byte[4 * sd[0] * sd[1] * sd[2]];
      SplittableRandom rnd = new SplittableRandom(20261224);
      // the field's factors per axis, computed once (the same values as per voxel)
      double[] sx = new double[sd[0]];
      double[] cy = new double[sd[1]];
      double[] sz = new double[sd[2]];
      for (int x = 0; x < sd[0]; x++) {
        sx[x] = Math.sin(x * 0.3);
      }
      for (int y = 0; y < sd[1]; y++) {
        cy[y] = Math.cos(y * 0.2);
      }
      for (int z = 0; z < sd[2]; z++) {
        sz[z] = Math.sin(z * 0.25);
      }
      int i = 0;
      for (int z = 0; z < sd[2]; z++) {
        for (int y = 0; y < sd[1]; y++) {
          for (int x = 0; x < sd[0]; x++) {
            double smooth = 0.5 + 0.25 * sx[x] * cy[y] * sz[z];
            double v = 0.8 * smooth + 0.2 * rnd.nextDouble();
            boolean tube = Math.hypot(y - 20, z - 40) < 4 || Math.hypot(x - 44, z - 24) < 3 || Math.hypot(x - 16, y - 48) < 3;
            DType.FLOAT32.put(data, i++, !sparse || tube ? v : 0);
          }
        }
      }
      brick = new Brick(0, DType.FLOAT32, sd, data);
      SceneSpec spec = new SceneSpec();
      spec.projection = "mip";
      spec.interpolation = "trilinear";
      spec.camera = "orthographic";
      spec.view = "30,20";
      spec.step = 1;
      spec.width = image;
      spec.height = image;
      if (views > 1) {
        spec.frames = views;
        spec.orbit = 360;
      }
      scene = spec.build();
    }
  }
}
