package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.Arrays;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.scene.Camera;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.InProcessRender;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.NiftiReader;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeFiles;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;
import org.volmr.scene.SceneSpec;

/**
 * Convergence-order verification (Etiene et al., "Verifying volume rendering using discretization
 * error analysis", TVCG 2014): a quantity with a known limit is rendered at successive refinements
 * and the observed order {@code p = log(e_i / e_(i+1)) / log(ratio)} of the errors is compared with
 * the order the discretisation predicts. A renderer that is subtly wrong (lattice off by half a
 * step, opacity correction with the wrong exponent, swapped interpolation weights) converges at a
 * lower order or not at all, and fails here even where it would pass a loose image comparison.
 *
 * <p>Errors are the mean absolute pixel error over the pixels the quantity is defined on, relative
 * to the mean absolute limit. Limits are computed in double by the test itself, independently of
 * {@link FrameGeometry}: exact integrals of the interpolated field (Gauss-Legendre on the pieces
 * between voxel-centre planes, where trilinear restricted to a line is a cubic and Catmull-Rom a
 * degree-9 polynomial, so 5 nodes are exact), or the analytic Marschner-Lobb function.
 *
 * <p><b>Step refinement, the lattice.</b> A ray samples at {@code t_k = t0 + k dt} with
 * {@code t0} half a step past the depth of the volume's nearest corner, and keeps the samples
 * inside the box: {@code k0 = ceil((tIn - t0) / dt)}, {@code k1 = ceil((tOut - t0) / dt)}. Each
 * sample stands for the segment between the midpoints to its neighbours; the first one's reaches
 * back to {@code tIn}, the last one's forward to {@code tOut} ({@link FrameGeometry#edgeWeights}).
 * The ray sum {@code sum w_k f(t_k)} is then the composite midpoint rule over {@code [tIn, tOut]}
 * with its two end cells cut or stretched to the chord: the weights add up to the chord length
 * exactly (a constant volume's ray sum is its chord at any step), and the end cells, of length up
 * to 1.5 dt sampled at a point within dt of their middle, cost {@code O(dt^2)} each. So
 * <ul>
 *   <li>against the integral over the box {@code [tIn, tOut]} the error is order 2 (the
 *       interpolant is piecewise smooth, and a kink inside a cell still costs only
 *       {@code O(dt^2)}), for oblique views, for a real MRI, and for an axis view whose depth is a
 *       whole number and a half of steps (48 voxels = n + 1/2 steps, n = 48, 96, 192, 384: the
 *       last sample stands for 1.5 steps up to the exit face);</li>
 *   <li>for an axis view with a step dividing the depth (1, 1/2, 1/4, 1/8 voxel here) the box faces
 *       lie on cell boundaries ({@code t0} is half a step past the entry face, all weights are 1),
 *       and the ray sum is exact up to float rounding for all three interpolations: along an
 *       axis-parallel ray nearest is piecewise constant with jumps at half-integers (cell
 *       boundaries), trilinear piecewise linear (the midpoint rule is exact on linear pieces, and
 *       with kinks at voxel centres the sum over all cells telescopes to the trapezoid sum, as the
 *       clamped ends are flat), Catmull-Rom piecewise cubic (the midpoint rule's error per cell is
 *       {@code dt^3 f''(mid) / 24}, summing to {@code dt^2 / 24 (f'(end) - f'(start)) = 0} on the flat
 *       clamped ends).</li>
 * </ul>
 * Unweighted end samples (the lattice before this rule) converge at order 1 to the box integral,
 * and a lattice offset by half a step (t0 at the corner) makes the sum a left-endpoint rule,
 * O(dt) for the axis view: both fail below.
 *
 * <p><b>Step refinement, DVR.</b> With opacity correction {@code alpha = 1 - (1 - a)^(w dt/u)} the
 * composited opacity is exactly {@code 1 - exp(-sum w_k dt sigma(t_k))}, {@code sigma = -ln(1 - a)/u}:
 * the same weighted midpoint rule, so opacity and colour converge at order 2 to the
 * emission-absorption integral over the box. A wrong exponent does not converge at all.
 *
 * <p><b>Resolution refinement.</b> The Marschner-Lobb field sampled at N = 16, 32, 64, 128 voxels
 * per axis (step in voxels fixed, so the world step shrinks with the voxel size h) against the
 * analytic function, over pixels away from the clamped faces (|coordinate| <= 0.85): nearest
 * order 1, trilinear order 2, Catmull-Rom order 3 for slices; ray sums and MIP with Catmull-Rom are
 * asymptotically limited to order 2 by the sampling along the ray (midpoint rule, sampled maxima,
 * the clamped half voxel at the faces a ray crosses), so for Catmull-Rom the assertion is "at
 * least" (3 for slices, 2 otherwise). Marschner-Lobb is badly under-sampled at N = 16 (f_M = 6),
 * so only the asymptotic pair 64 to 128 is asserted; images are 32x32 (slice, oblique) and 40x40
 * (+x views), sizes incommensurate with the voxel grids so pixels fall at varied fractional positions.
 *
 * <p>Tolerances: {@link #ORDER_TOL} = 0.3 on each asserted (resolution, or fitted over the four
 * steps) order, {@link #PAIR_TOL} = 0.6 on each pairwise step order. The error constants vary with
 * the fractional positions of samples relative to the voxel grid (different for each N and step),
 * which moves single-pair orders by up to about 0.5 (oblique, 1.84 / 2.48 / 1.88) and fitted or
 * asymptotic orders by under 0.2; 0.3 still tells order 1 from 2 from 3.
 */
class ConvergenceTest {
  static final double ORDER_TOL = 0.3;
  /** Tolerance on each single pairwise order of a step refinement (its fitted order gets {@link #ORDER_TOL}). */
  static final double PAIR_TOL = 0.6;
  static final double[] STEPS = {1, 0.5, 0.25, 0.125};
  static final int[] RES = {16, 32, 64, 128};
  /** Voxel sizes of {@link #RES} in normalised units. */
  static final double[] H = {2.0 / 16, 2.0 / 32, 2.0 / 64, 2.0 / 128};
  static final int STEP_N = 48;
  static final Path CH2 = Paths.get("/usr/share/mricron/templates/ch2better.nii.gz");

  @TempDir
  static Path tmp;

  static final Configuration CONF = new Configuration();
  static org.apache.hadoop.fs.Path stepDir;
  static VolumeMeta stepMeta;
  static Volume stepVolume;

  @BeforeAll
  static void importStepVolume() throws Exception {
    ClAssume.openClAvailable();
    stepDir = path("ml48");
    float[] v = marschnerLobb(STEP_N);
    stepMeta = importFloats(v, new int[] {STEP_N, STEP_N, STEP_N}, 20, 2, stepDir);
    stepVolume = new Volume(new int[] {STEP_N, STEP_N, STEP_N}, new double[] {1, 1, 1}, v);
  }

  // ---------------------------------------------------------------- (a) step refinement

  @Test
  void raySumAxisViewIsExactWhenTheStepDividesTheDepth() throws Exception {
    for (String interp : new String[] {"nearest", "trilinear", "cubic"}) {
      Errors e = stepRefinementSum(stepDir, stepMeta, stepVolume, "+z", interp, 0, STEPS);
      for (int i = 0; i < STEPS.length; i++) {
        assertTrue(e.full[i] < 2e-6, interp + ", dt = " + STEPS[i] + ": axis-view ray sum is exact, " + e);
      }
    }
  }

  @Test
  void raySumAxisViewWithAPartialLastStepConvergesAtOrderTwo() throws Exception {
    // 48 voxels = (n + 1/2) steps: no mismatch at the entry face, the last sample stands for 1.5
    // steps up to the exit face; unweighted, the sum would stop dt / 2 short of it (error
    // -dt/2 f(exit), order 1); the view along x crosses the radial oscillation of Marschner-Lobb,
    // so f(exit) varies over the image
    double[] steps = {48 / 48.5, 48 / 96.5, 48 / 192.5, 48 / 384.5};
    Errors e = stepRefinementSum(stepDir, stepMeta, stepVolume, "+x", "trilinear", 0, steps);
    // asserted over the three finer steps: at step 48/48.5 the error (1.2e-3) is far above the
    // asymptotic regime (3.5e-6 at the next step, then order 2.00 and 1.99), which would fit an
    // order near 4
    double[] fine = Arrays.copyOfRange(e.full, 1, steps.length);
    assertOrders(fine, Arrays.copyOfRange(steps, 1, steps.length), 2,
        "axis-view ray sum, depth (n + 1/2) steps, vs exact integral over the box");
    for (int i = 0; i < steps.length; i++) {
      assertTrue(e.full[i] < 0.2 * e.cells[i], "weighting the partial last step removes most of the error: " + e);
    }
  }

  @Test
  void raySumObliqueViewConvergesAtOrderTwoToTheBoxIntegral() throws Exception {
    Errors e = stepRefinementSum(stepDir, stepMeta, stepVolume, "30,20", "trilinear", 64, STEPS);
    assertOrders(e.full, STEPS, 2, "oblique ray sum vs exact integral over [tIn, tOut]");
  }

  @Test
  void constantVolumeRaySumIsTheChordLengthAtAnyStep() throws Exception {
    int n = 20;
    float c = 3.0f;
    float[] v = new float[n * n * n];
    Arrays.fill(v, c);
    org.apache.hadoop.fs.Path dir = path("const20");
    VolumeMeta meta = importFloats(v, new int[] {n, n, n}, 8, 1, dir);
    int checked = 0;
    int grazing = 0;
    for (String view : new String[] {"30,20", "+x", "-17,61"}) {
      for (String camera : new String[] {"orthographic", "perspective"}) {
        for (double step : new double[] {2.3, 1, 0.7, 0.37}) {
          SceneSpec s = scene("sum", "trilinear", view, 24);
          s.camera = camera;
          s.step = step;
          Scene sc = s.build();
          float[] img = InProcessRender.render(CONF, dir, sc, 0, 8);
          FrameGeometry g = new FrameGeometry(sc, 0, meta);
          Camera cam = g.camera();
          double[] o = new double[3];
          double[] d = new double[3];
          double[] chord = new double[2];
          long[] range = new long[2];
          for (int row = 0; row < cam.pixelsY(); row++) {
            for (int col = 0; col < cam.pixelsX(); col++) {
              cam.rayOrigin(col, row, o);
              cam.rayDirection(col, row, d);
              double[] in = boxInterval(o, d, Scene.boxLo(meta), Scene.boxHi(meta));
              double got = img[row * cam.pixelsX() + col];
              if (in == null) {
                assertTrue(got == 0, view + " " + camera + " step " + step + ": a ray missing the volume sums to 0, got " + got);
                continue;
              }
              // a chord shorter than a step, holding no lattice sample, takes its midpoint weighted by its length
              grazing += g.range(o, d, Scene.boxLo(meta), Scene.boxHi(meta), range) ? 0 : 1;
              double len = in[1] - in[0];
              double want = c * len;
              assertTrue(Math.abs(got - want) <= 2e-6 * want + 1e-6, view + " " + camera + " step " + step + " pixel " + col + ","
                  + row + ": ray sum " + got + ", chord " + len + " x " + c + " = " + want);
              checked++;
            }
          }
        }
      }
    }
    assertTrue(checked > 3000, "rays checked: " + checked);
    assertTrue(grazing > 20, "grazing rays (a chord but no lattice sample) among them: " + grazing + " of " + checked);
    System.out.println("[ConvergenceTest] constant volume: " + checked + " rays, " + grazing + " of them grazing, each its chord");
  }

  /**
   * Cut edges: a crop box with fractional faces and clip planes of three orientations cut the
   * constant volume; at step 1 (and at 0.37, 2.3) every pixel's ray sum equals the value times its
   * chord through the region kept, computed here independently (slabs, then half-spaces), orthographic
   * and perspective, grazing rays along the cuts included.
   */
  @Test
  void constantVolumeRaySumIsTheKeptChordAtEveryPixel() throws Exception {
    int n = 20;
    float c = 3.0f;
    float[] v = new float[n * n * n];
    Arrays.fill(v, c);
    org.apache.hadoop.fs.Path dir = path("const20cut");
    VolumeMeta meta = importFloats(v, new int[] {n, n, n}, 8, 1, dir);
    double[][] crop = {{1.3, 17.6}, {0, 19}, {2, 15.25}};
    double[][] planes = {{1, 1, 1, 38.5}, {0, -1, 0, -3.2}, {-0.6, 0.2, -0.9, -6}};
    double[] lo = new double[3];
    double[] hi = new double[3];
    for (int a = 0; a < 3; a++) {
      lo[a] = Math.max(-0.5, crop[a][0] - 0.5);
      hi[a] = Math.min(n - 0.5, crop[a][1] + 0.5);
    }
    int checked = 0;
    int grazing = 0;
    for (String view : new String[] {"30,20", "+x", "-17,61", "135,-40"}) {
      for (String camera : new String[] {"orthographic", "perspective"}) {
        for (double step : new double[] {1, 2.3, 0.37}) {
          SceneSpec s = scene("sum", "trilinear", view, 32);
          s.camera = camera;
          s.step = step;
          s.crop = crop;
          s.clipPlanes = planes;
          Scene sc = s.build();
          float[] img = InProcessRender.render(CONF, dir, sc, 0, 8);
          FrameGeometry g = new FrameGeometry(sc, 0, meta);
          Camera cam = g.camera();
          double[] o = new double[3];
          double[] d = new double[3];
          for (int row = 0; row < cam.pixelsY(); row++) {
            for (int col = 0; col < cam.pixelsX(); col++) {
              cam.rayOrigin(col, row, o);
              cam.rayDirection(col, row, d);
              double[] in = keptInterval(o, d, lo, hi, planes);
              double got = img[row * cam.pixelsX() + col];
              String at = view + " " + camera + " step " + step + " pixel " + col + "," + row;
              if (in == null) {
                assertTrue(got == 0, at + ": a ray missing the region sums to 0, got " + got);
                continue;
              }
              double len = in[1] - in[0];
              double want = c * len;
              double dt = sc.worldStep(meta);
              grazing += len < dt ? 1 : 0;
              assertTrue(Math.abs(got - want) <= 2e-6 * c * n + 1e-6, at + ": ray sum " + got + ", chord " + len + " x " + c + " = " + want);
              checked++;
            }
          }
        }
      }
    }
    assertTrue(checked > 5000, "rays checked: " + checked);
    assertTrue(grazing > 50, "rays with a chord shorter than a step: " + grazing + " of " + checked);
    System.out.println("[ConvergenceTest] constant volume cut by a crop box and 3 planes: " + checked + " rays, " + grazing
        + " shorter than a step, each its chord");
  }

  /** The part of ray o + t d in box [lo, hi] and the half-spaces n . p <= d: [tIn, tOut], or null when empty. */
  static double[] keptInterval(double[] o, double[] d, double[] lo, double[] hi, double[][] planes) {
    double[] in = boxInterval(o, d, lo, hi);
    if (in == null) {
      return null;
    }
    double a = in[0];
    double b = in[1];
    for (double[] p : planes) {
      double nd = p[0] * d[0] + p[1] * d[1] + p[2] * d[2];
      double no = p[0] * o[0] + p[1] * o[1] + p[2] * o[2];
      if (nd == 0) {
        if (no > p[3]) {
          return null;
        }
        continue;
      }
      double t = (p[3] - no) / nd;
      if (nd > 0) {
        b = Math.min(b, t);
      } else {
        a = Math.max(a, t);
      }
    }
    return b > a ? new double[] {a, b} : null;
  }

  /**
   * DVR over the whole image: every pixel whose ray meets the volume, the grazing rays along the
   * silhouette included (before short chords took their midpoint, their chords rendered empty and
   * pulled the image's order to 1.5-1.6).
   */
  @Test
  void dvrOpacityAndColourConvergeAtOrderTwo() throws Exception {
    SceneSpec s = scene("dvr", "trilinear", "30,20", 40);
    double[][] orders = dvrOrders(s, Scene.boxLo(stepMeta), Scene.boxHi(stepMeta), new double[0][], "dvr 30,20");
    assertOrders(orders[0], STEPS, 2, "DVR opacity vs emission-absorption integral over the box, every pixel");
    assertOrders(orders[1], STEPS, 2, "DVR colour vs emission-absorption integral over the box, every pixel");
    assertTrue(fittedOrder(orders[0], STEPS) >= 1.8 && fittedOrder(orders[1], STEPS) >= 1.8, "order at least 1.8 over the image");
  }

  /** DVR cut by a crop box and two oblique clip planes: every pixel, the cut edges' short chords included. */
  @Test
  void dvrConvergesAtOrderTwoAcrossCutEdges() throws Exception {
    SceneSpec s = scene("dvr", "trilinear", "30,20", 40);
    s.crop = new double[][] {{3.3, 41.6}, {0, 47}, {5, 40.2}};
    s.clipPlanes = new double[][] {{1, 1, 1, 100}, {0.3, -1, 0.2, 4}};
    double[] lo = new double[3];
    double[] hi = new double[3];
    for (int a = 0; a < 3; a++) {
      lo[a] = Math.max(-0.5, s.crop[a][0] - 0.5);
      hi[a] = Math.min(STEP_N - 0.5, s.crop[a][1] + 0.5);
    }
    double[][] orders = dvrOrders(s, lo, hi, s.clipPlanes, "dvr 30,20 cut");
    assertOrders(orders[0], STEPS, 2, "cut DVR opacity vs emission-absorption integral over the region kept, every pixel");
    assertOrders(orders[1], STEPS, 2, "cut DVR colour vs emission-absorption integral over the region kept, every pixel");
    assertTrue(fittedOrder(orders[0], STEPS) >= 1.8 && fittedOrder(orders[1], STEPS) >= 1.8, "order at least 1.8 over the image");
  }

  /**
   * Relative L1 errors of DVR opacity ([0]) and colour ([1]) per step of {@link #STEPS} against the
   * emission-absorption integral over each ray's chord through box [lo, hi] and {@code planes},
   * over every pixel with a chord.
   */
  private static double[][] dvrOrders(SceneSpec s, double[] lo, double[] hi, double[][] planes, String what) throws Exception {
    TransferFunction tf = new TransferFunction();
    tf.space = "normalized";
    tf.points.add(new TransferFunction.Point(0.0, 0.1, 0.2, 0.9, 0.0));
    tf.points.add(new TransferFunction.Point(0.5, 0.9, 0.6, 0.1, 0.03));
    tf.points.add(new TransferFunction.Point(1.0, 1.0, 1.0, 1.0, 0.12));
    tf.unitDistance = 1.0;
    s.transferFunction = tf;
    s.ertThreshold = 1.0;
    double[] opacity = new double[STEPS.length];
    double[] colour = new double[STEPS.length];
    int rays = 0;
    int grazing = 0;
    for (int i = 0; i < STEPS.length; i++) {
      s.step = STEPS[i];
      float[] raw = InProcessRender.renderRaw(CONF, stepDir, s.build(), 0, 16);
      double[][] pts = s.build().transferPoints(stepMeta, 0);
      Camera cam = s.build().camera(0, stepMeta);
      ReferenceRenderer field = new ReferenceRenderer(stepVolume, stepMeta, s.build());
      double dt = s.build().worldStep(stepMeta);
      double ea = 0, sa = 0, ec = 0, sc = 0;
      double[] o = new double[3];
      double[] d = new double[3];
      rays = 0;
      grazing = 0;
      for (int row = 0; row < cam.pixelsY(); row++) {
        for (int col = 0; col < cam.pixelsX(); col++) {
          cam.rayOrigin(col, row, o);
          cam.rayDirection(col, row, d);
          double[] in = keptInterval(o, d, lo, hi, planes);
          if (in == null) {
            continue;
          }
          rays++;
          grazing += in[1] - in[0] < dt ? 1 : 0;
          double[] lim = emissionAbsorption(field, pts, tf.unitDistance, o, d, in[0], in[1]);
          int p = row * cam.pixelsX() + col;
          ea += Math.abs(raw[4 * p + 3] - lim[3]);
          sa += Math.abs(lim[3]);
          for (int c = 0; c < 3; c++) {
            ec += Math.abs(raw[4 * p + c] - lim[c]);
            sc += Math.abs(lim[c]);
          }
        }
      }
      opacity[i] = ea / sa;
      colour[i] = ec / sc;
    }
    System.out.println("[ConvergenceTest] " + what + " step " + Arrays.toString(STEPS) + " (" + rays + " rays, " + grazing
        + " shorter than the last step): opacity errors " + Arrays.toString(opacity) + " orders "
        + Arrays.toString(orders(opacity, STEPS)) + " fitted " + fittedOrder(opacity, STEPS) + "; colour errors "
        + Arrays.toString(colour) + " orders " + Arrays.toString(orders(colour, STEPS)) + " fitted " + fittedOrder(colour, STEPS));
    return new double[][] {opacity, colour};
  }

  // ---------------------------------------------------------------- (b) resolution refinement

  @Test
  void resolutionRefinementAgainstTheAnalyticField() throws Exception {
    String[] interps = {"nearest", "trilinear", "cubic"};
    String[] projs = {"slice", "sum", "mip"};
    double[][][] err = new double[projs.length][interps.length][RES.length];
    for (int r = 0; r < RES.length; r++) {
      int n = RES[r];
      org.apache.hadoop.fs.Path dir = path("res" + n);
      float[] v = marschnerLobb(n);
      VolumeMeta meta = importFloats(v, new int[] {n, n, n}, 64, 2, dir);
      for (int j = 0; j < projs.length; j++) {
        for (int i = 0; i < interps.length; i++) {
          SceneSpec s = scene(projs[j], interps[i], "slice".equals(projs[j]) ? "30,20" : "+x", "slice".equals(projs[j]) ? 32 : 40);
          float[] img = InProcessRender.render(CONF, dir, s.build(), 0, 16);
          err[j][i][r] = analyticError(projs[j], s.build(), meta, img, n);
        }
      }
    }
    StringBuilder report = new StringBuilder();
    for (int j = 0; j < projs.length; j++) {
      for (int i = 0; i < interps.length; i++) {
        report.append(projs[j]).append(' ').append(interps[i]).append(": errors ").append(Arrays.toString(err[j][i]))
            .append(" orders ").append(Arrays.toString(orders(err[j][i], H))).append('\n');
      }
    }
    System.out.println("[ConvergenceTest] resolution refinement\n" + report);
    double[][] expected = {{1, 2, 3}, {1, 2, 2}, {1, 2, 2}};
    for (int j = 0; j < projs.length; j++) {
      for (int i = 0; i < interps.length; i++) {
        double[] p = orders(err[j][i], H);
        String what = projs[j] + " " + interps[i] + " vs analytic Marschner-Lobb\n" + report;
        double last = p[p.length - 1];
        // Catmull-Rom: at least its predicted order (observed above it while the interpolation error,
        // third order, still dominates the sampling along the ray)
        boolean ok = i == 2 ? last >= expected[j][i] - ORDER_TOL : Math.abs(last - expected[j][i]) <= ORDER_TOL;
        assertTrue(ok,
            what + ": order 64->128 " + last + ", expected " + (i == 2 ? "at least " + (expected[j][i] - ORDER_TOL) : expected[j][i] + " +- " + ORDER_TOL));
      }
    }
  }

  // ---------------------------------------------------------------- (c) a real volume

  @Test
  void realVolumeRaySumStepRefinement() throws Exception {
    Assumptions.assumeTrue(Files.isReadable(CH2), CH2 + " not installed (Debian package mricron-data)");
    int c = 96;
    byte[] all;
    int[] dims;
    try (VolumeSource src = NiftiReader.open(CH2)) {
      dims = src.dims();
      Assumptions.assumeTrue(src.dtype() == DType.UINT8, "ch2better is uint8");
      all = VolumeFiles.readAll(src);
    }
    int[] off = {(dims[0] - c) / 2, (dims[1] - c) / 2, (dims[2] - c) / 2};
    float[] crop = new float[c * c * c];
    for (int z = 0; z < c; z++) {
      for (int y = 0; y < c; y++) {
        for (int x = 0; x < c; x++) {
          long src = (off[0] + x) + (long) dims[0] * ((off[1] + y) + (long) dims[1] * (off[2] + z));
          crop[x + c * (y + c * z)] = all[(int) src] & 0xff;
        }
      }
    }
    org.apache.hadoop.fs.Path dir = path("ch2crop");
    int[] cd = {c, c, c};
    VolumeMeta meta = importFloats(crop, cd, 48, 1, dir);
    Volume vol = new Volume(cd, new double[] {1, 1, 1}, crop);
    assertTrue(meta.valueRange[1] - meta.valueRange[0] > 50, "the crop holds brain, not background");
    Errors e = stepRefinementSum(dir, meta, vol, "30,20", "trilinear", 64, STEPS);
    assertOrders(e.full, STEPS, 2, "ch2better crop, oblique ray sum vs exact integral over [tIn, tOut]");
  }

  // ---------------------------------------------------------------- helpers

  /**
   * Relative L1 errors per step against the integral over the box interval ({@code full}), and,
   * for comparison, the error the unweighted lattice cells alone would make against it
   * ({@code cells}: the exact integral over {@code [t0 + (k0 - 1/2) dt, t0 + (k1 - 1/2) dt]}, what
   * an unweighted sum converges to).
   */
  static final class Errors {
    final double[] full;
    final double[] cells;

    Errors(int n) {
      full = new double[n];
      cells = new double[n];
    }

    @Override
    public String toString() {
      return "errors over [tIn, tOut] " + Arrays.toString(full) + "; the unweighted cells' own " + Arrays.toString(cells);
    }
  }

  private static Errors stepRefinementSum(org.apache.hadoop.fs.Path dir, VolumeMeta meta, Volume vol, String view, String interp,
      int size, double[] steps) throws Exception {
    Errors e = new Errors(steps.length);
    for (int i = 0; i < steps.length; i++) {
      SceneSpec s = scene("sum", interp, view, size);
      s.step = steps[i];
      float[] img = InProcessRender.render(CONF, dir, s.build(), 0, 16);
      Camera cam = s.build().camera(0, meta);
      ReferenceRenderer field = new ReferenceRenderer(vol, meta, s.build());
      Interpolation mode = s.build().interpolationMode();
      double dt = s.build().worldStep(meta);
      double t0 = minDepth(cam, meta) + 0.5 * dt;
      double ef = 0, ei = 0, sf = 0, si = 0;
      double[] o = new double[3];
      double[] d = new double[3];
      for (int row = 0; row < cam.pixelsY(); row++) {
        for (int col = 0; col < cam.pixelsX(); col++) {
          cam.rayOrigin(col, row, o);
          cam.rayDirection(col, row, d);
          double[] in = boxInterval(o, d, Scene.boxLo(meta), Scene.boxHi(meta));
          if (in == null) {
            continue;
          }
          long k0 = (long) Math.ceil((in[0] - t0) / dt);
          long k1 = (long) Math.ceil((in[1] - t0) / dt);
          double v = img[row * cam.pixelsX() + col];
          double full = exactIntegral(field, mode, o, d, meta.spacing, in[0], in[1]);
          double cells = k1 > k0 ? exactIntegral(field, mode, o, d, meta.spacing, t0 + (k0 - 0.5) * dt, t0 + (k1 - 0.5) * dt) : 0;
          ef += Math.abs(v - full);
          sf += Math.abs(full);
          ei += Math.abs(cells - full);
          si += Math.abs(full);
        }
      }
      e.full[i] = ef / sf;
      e.cells[i] = ei / si;
    }
    System.out.println("[ConvergenceTest] ray sum " + view + " " + interp + " steps " + Arrays.toString(steps) + ": " + e
        + "; orders over the box " + Arrays.toString(orders(e.full, steps)) + " fitted " + fittedOrder(e.full, steps)
        + "; the unweighted cells' " + Arrays.toString(orders(e.cells, steps)) + " fitted " + fittedOrder(e.cells, steps));
    return e;
  }

  /** Observed orders between consecutive refinements by {@code ratio}. */
  static double[] orders(double[] e, double ratio) {
    double[] p = new double[e.length - 1];
    for (int i = 0; i + 1 < e.length; i++) {
      p[i] = Math.log(e[i] / e[i + 1]) / Math.log(ratio);
    }
    return p;
  }

  /** Observed orders between consecutive refinements from {@code h[i]} to {@code h[i + 1]}. */
  static double[] orders(double[] e, double[] h) {
    double[] p = new double[e.length - 1];
    for (int i = 0; i + 1 < e.length; i++) {
      p[i] = Math.log(e[i] / e[i + 1]) / Math.log(h[i] / h[i + 1]);
    }
    return p;
  }

  /** Least-squares slope of log(e) against log(h): the order fitted over all refinements. */
  static double fittedOrder(double[] e, double[] h) {
    double mx = 0, my = 0;
    for (int i = 0; i < e.length; i++) {
      mx += Math.log(h[i]) / e.length;
      my += Math.log(e[i]) / e.length;
    }
    double sxy = 0, sxx = 0;
    for (int i = 0; i < e.length; i++) {
      sxy += (Math.log(h[i]) - mx) * (Math.log(e[i]) - my);
      sxx += (Math.log(h[i]) - mx) * (Math.log(h[i]) - mx);
    }
    return sxy / sxx;
  }

  /**
   * Asserts the order fitted over all step refinements is within {@link #ORDER_TOL} of
   * {@code expected} and every pairwise order within {@link #PAIR_TOL}.
   */
  private static void assertOrders(double[] e, double[] h, double expected, String what) {
    double[] p = orders(e, h);
    double fit = fittedOrder(e, h);
    String detail = " (steps " + Arrays.toString(h) + ", errors " + Arrays.toString(e) + ", pairwise orders " + Arrays.toString(p)
        + ", fitted " + fit + ")";
    assertTrue(Math.abs(fit - expected) <= ORDER_TOL, what + ": fitted order " + fit + ", expected " + expected + " +- " + ORDER_TOL
        + detail);
    for (int i = 0; i < p.length; i++) {
      assertTrue(Math.abs(p[i] - expected) <= PAIR_TOL, what + ": order " + p[i] + " from step " + h[i] + " to " + h[i + 1]
          + ", expected " + expected + " +- " + PAIR_TOL + detail);
    }
  }

  private static SceneSpec scene(String projection, String interpolation, String view, int size) {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.interpolation = interpolation;
    s.view = view;
    if (size > 0) {
      s.width = size;
      s.height = size;
    }
    return s;
  }

  /** Depth of the volume's nearest box corner (the lattice origin is half a step past it). */
  private static double minDepth(Camera cam, VolumeMeta meta) {
    double[] lo = Scene.boxLo(meta);
    double[] hi = Scene.boxHi(meta);
    double m = Double.POSITIVE_INFINITY;
    for (int c = 0; c < 8; c++) {
      double[] p = {(c & 1) == 0 ? lo[0] : hi[0], (c & 2) == 0 ? lo[1] : hi[1], (c & 4) == 0 ? lo[2] : hi[2]};
      m = Math.min(m, cam.depth(p));
    }
    return Math.max(0, m);
  }

  /** Ray parameters where the ray enters and leaves the box, or null when it misses (slab method, double). */
  static double[] boxInterval(double[] o, double[] d, double[] lo, double[] hi) {
    double a = Double.NEGATIVE_INFINITY;
    double b = Double.POSITIVE_INFINITY;
    for (int k = 0; k < 3; k++) {
      if (d[k] == 0) {
        if (o[k] < lo[k] || o[k] >= hi[k]) {
          return null;
        }
        continue;
      }
      double t1 = (lo[k] - o[k]) / d[k];
      double t2 = (hi[k] - o[k]) / d[k];
      a = Math.max(a, Math.min(t1, t2));
      b = Math.min(b, Math.max(t1, t2));
    }
    return b > a ? new double[] {a, b} : null;
  }

  private static final double[] GAUSS_X = {0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640, 0.9061798459386640};
  private static final double[] GAUSS_W = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891,
    0.2369268850561891};

  /**
   * Integral of the interpolated field along o + t d over [a, b], exact up to rounding: the pieces
   * between the planes where the interpolant's formula changes (integer voxel coordinates for
   * trilinear and cubic, half-integers for nearest) carry a polynomial of degree at most 9 in t,
   * which 5-point Gauss-Legendre integrates exactly.
   */
  static double exactIntegral(ReferenceRenderer field, Interpolation mode, double[] o, double[] d, double[] sp, double a, double b) {
    double shift = mode == Interpolation.NEAREST ? 0.5 : 0;
    double[] cuts = new double[2048];
    int n = 0;
    cuts[n++] = a;
    cuts[n++] = b;
    for (int k = 0; k < 3; k++) {
      if (d[k] == 0) {
        continue;
      }
      double qa = (o[k] + a * d[k]) / sp[k];
      double qb = (o[k] + b * d[k]) / sp[k];
      double lo = Math.min(qa, qb);
      double hi = Math.max(qa, qb);
      for (double j = Math.ceil(lo - shift) + shift; j < hi; j++) {
        if (n == cuts.length) {
          cuts = Arrays.copyOf(cuts, 2 * n);
        }
        cuts[n++] = (j * sp[k] - o[k]) / d[k];
      }
    }
    Arrays.sort(cuts, 0, n);
    double sum = 0;
    for (int i = 0; i + 1 < n; i++) {
      double l = Math.max(a, cuts[i]);
      double r = Math.min(b, cuts[i + 1]);
      if (!(r > l)) {
        continue;
      }
      double mid = 0.5 * (l + r);
      double half = 0.5 * (r - l);
      double acc = 0;
      for (int g = 0; g < GAUSS_X.length; g++) {
        double t = mid + half * GAUSS_X[g];
        acc += GAUSS_W[g] * field.sample(mode, (o[0] + t * d[0]) / sp[0], (o[1] + t * d[1]) / sp[1], (o[2] + t * d[2]) / sp[2]);
      }
      sum += half * acc;
    }
    return sum;
  }

  /**
   * Emission-absorption integral of the interpolated field (trilinear, unit spacing) along
   * o + t d over [a, b]: premultiplied RGB and opacity, by the exact-exponential midpoint rule on
   * substeps of at most 1/64 voxel (order 2 in the substep, so at the finest render step of 1/8
   * voxel the limit's own error is below 1/64 of the render's).
   */
  private static double[] emissionAbsorption(ReferenceRenderer field, double[][] pts, double unit, double[] o, double[] d, double a,
      double b) {
    double[] out = new double[4];
    if (!(b > a)) {
      return out;
    }
    int m = (int) Math.ceil((b - a) * 64);
    double h = (b - a) / m;
    double[] rgba = new double[4];
    double trans = 1;
    for (int i = 0; i < m; i++) {
      double t = a + (i + 0.5) * h;
      double v = field.sample(Interpolation.TRILINEAR, o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]);
      TransferFunction.evaluate(pts, v, rgba);
      double alpha = rgba[3] <= 0 ? 0 : rgba[3] >= 1 ? 1 : -Math.expm1(h / unit * Math.log1p(-rgba[3]));
      for (int c = 0; c < 3; c++) {
        out[c] += trans * rgba[c] * alpha;
      }
      trans *= 1 - alpha;
    }
    out[3] = 1 - trans;
    return out;
  }

  /** Relative L1 error of an image against the analytic Marschner-Lobb quantity, over interior pixels. */
  private static double analyticError(String proj, Scene s, VolumeMeta meta, float[] img, int n) {
    Camera cam = s.camera(0, meta);
    double[] o = new double[3];
    double[] d = new double[3];
    double err = 0;
    double ref = 0;
    int used = 0;
    for (int row = 0; row < cam.pixelsY(); row++) {
      for (int col = 0; col < cam.pixelsX(); col++) {
        cam.rayOrigin(col, row, o);
        cam.rayDirection(col, row, d);
        // normalised coordinates: x = (2 p + 1) / n - 1, so a world length L is 2 L / n
        double[] on = new double[3];
        double[] dn = new double[3];
        for (int k = 0; k < 3; k++) {
          on[k] = (2 * o[k] + 1) / n - 1;
          dn[k] = 2 * d[k] / n;
        }
        double exact;
        if ("slice".equals(proj)) {
          double t = cam.distance();
          double[] p = {on[0] + t * dn[0], on[1] + t * dn[1], on[2] + t * dn[2]};
          if (Math.abs(p[0]) > 0.85 || Math.abs(p[1]) > 0.85 || Math.abs(p[2]) > 0.85) {
            continue;
          }
          exact = VolumeGenerator.marschnerLobb(p[0], p[1], p[2]);
        } else {
          // +x view: rays at fixed (y, z); keep those away from the clamped faces across the ray
          if (Math.abs(on[1]) > 0.85 || Math.abs(on[2]) > 0.85) {
            continue;
          }
          double[] in = boxInterval(on, dn, new double[] {-1, -1, -1}, new double[] {1, 1, 1});
          exact = "sum".equals(proj) ? analyticIntegral(on, dn, in[0], in[1]) : analyticMax(on, dn, in[0], in[1]);
        }
        err += Math.abs(img[row * cam.pixelsX() + col] - exact);
        ref += Math.abs(exact);
        used++;
      }
    }
    assertTrue(used > 100, proj + ": enough interior pixels (" + used + ")");
    return err / ref;
  }

  /** Integral of Marschner-Lobb along on + t dn, t in [a, b] (world length): 400 Gauss panels, error far below 1e-10. */
  private static double analyticIntegral(double[] on, double[] dn, double a, double b) {
    int panels = 400;
    double h = (b - a) / panels;
    double sum = 0;
    for (int i = 0; i < panels; i++) {
      double mid = a + (i + 0.5) * h;
      for (int g = 0; g < GAUSS_X.length; g++) {
        double t = mid + 0.5 * h * GAUSS_X[g];
        sum += 0.5 * h * GAUSS_W[g] * VolumeGenerator.marschnerLobb(on[0] + t * dn[0], on[1] + t * dn[1], on[2] + t * dn[2]);
      }
    }
    return sum;
  }

  /** Maximum of Marschner-Lobb along on + t dn, t in [a, b]: dense sampling, then golden-section refinement. */
  private static double analyticMax(double[] on, double[] dn, double a, double b) {
    int m = 4000;
    double h = (b - a) / m;
    double best = Double.NEGATIVE_INFINITY;
    double bestT = a;
    for (int i = 0; i <= m; i++) {
      double t = a + i * h;
      double v = VolumeGenerator.marschnerLobb(on[0] + t * dn[0], on[1] + t * dn[1], on[2] + t * dn[2]);
      if (v > best) {
        best = v;
        bestT = t;
      }
    }
    double lo = Math.max(a, bestT - h);
    double hi = Math.min(b, bestT + h);
    double g = (Math.sqrt(5) - 1) / 2;
    for (int it = 0; it < 60; it++) {
      double x1 = hi - g * (hi - lo);
      double x2 = lo + g * (hi - lo);
      double f1 = VolumeGenerator.marschnerLobb(on[0] + x1 * dn[0], on[1] + x1 * dn[1], on[2] + x1 * dn[2]);
      double f2 = VolumeGenerator.marschnerLobb(on[0] + x2 * dn[0], on[1] + x2 * dn[1], on[2] + x2 * dn[2]);
      if (f1 > f2) {
        hi = x2;
      } else {
        lo = x1;
      }
      best = Math.max(best, Math.max(f1, f2));
    }
    return best;
  }

  private static float[] marschnerLobb(int n) {
    float[] v = new float[n * n * n];
    for (int z = 0; z < n; z++) {
      for (int y = 0; y < n; y++) {
        for (int x = 0; x < n; x++) {
          v[x + n * (y + n * z)] = (float) VolumeGenerator.marschnerLobb(VolumeGenerator.coordinate(x, n), VolumeGenerator.coordinate(y, n),
              VolumeGenerator.coordinate(z, n));
        }
      }
    }
    return v;
  }

  private static VolumeMeta importFloats(float[] v, int[] dims, int brick, int ghost, org.apache.hadoop.fs.Path dir) throws Exception {
    byte[] b = new byte[4 * v.length];
    for (int i = 0; i < v.length; i++) {
      DType.FLOAT32.put(b, i, v[i]);
    }
    return new BrickImporter(CONF).importVolume(new ArraySource(dims, new double[] {1, 1, 1}, DType.FLOAT32, b),
        new int[] {brick, brick, brick}, ghost, dir);
  }

  private static org.apache.hadoop.fs.Path path(String name) {
    return new org.apache.hadoop.fs.Path(tmp.resolve(name).toUri());
  }
}
