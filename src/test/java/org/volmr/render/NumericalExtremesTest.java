package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.math.BigDecimal;
import java.math.MathContext;
import java.nio.file.Path;
import java.util.SplittableRandom;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.cl.ClContext;
import org.volmr.scene.Camera;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.InProcessRender;
import org.volmr.store.BrickImporter;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;
import org.volmr.store.VolumeStore;
import org.volmr.cl.ClBrickKernel;
import org.volmr.scene.SceneSpec;

/**
 * Numerical stability at the extremes (DESIGN invariants 3 and 4): opacity correction over step
 * sizes from 1e-4 to 1e2 voxels and opacities from 1e-7 to 1 against the analytic slab opacity;
 * transmittance through thousands of samples and hundreds of bricks; DVR error against the brick
 * count along a ray; rays on brick faces, edges and corners and eyes on them; brick-local
 * coordinates of bricks at 2^24 voxels and beyond.
 *
 * <p>Measured on PoCL 3.1 (CPU, fp64 positions), the bounds these tests state:
 * <ul>
 *   <li>slab opacity vs {@code 1 - (1 - a)^(L / unit)}: within 1e-5 absolute (measured 1.3e-8) for
 *       every step in {1e-4, 1e-2, 1, 10, 100} voxels and opacity in [1e-7, 1]; within 1e-3 relative
 *       for a = 1e-7 (measured 1e-7 relative); exactly 1 for a = 1 (see {@link #SLAB_BOUND}); the
 *       kernel compositing over a float opacity stalled 4.3e-5 short at step 1e-4, a = 0.999;
 *   <li>DVR through 1, 8, 64, 512 bricks along a ray: within 1e-5 of the double reference (measured
 *       6.0e-8, 8.9e-8, 3.0e-7, 7.5e-7: the float compositing of fragments grows with their number);
 *       4x4x4096 in 512 bricks, 8192 samples per ray: within 1e-5 (measured 7.8e-7) (see
 *       {@link #DVR_BOUND});
 *   <li>nearest MIP with rays and samples exactly on brick faces, edges and corners, eyes on a face,
 *       an edge, a corner and inside a brick: exact;
 *   <li>brick-local start positions of a brick at origin 2^24 .. 2^30: within 1.1e-13 voxels of the
 *       exact (BigDecimal) value, measured 3.3e-15, whatever the origin (before BrickRays subtracted
 *       the brick origin first: 1.9e-9 at 2^24, 1.2e-7 at 2^30); the kernel's images of that brick
 *       equal those of the same voxels at origin 0 with the camera shifted equally (axis views
 *       bit for bit; oblique nearest bit for bit, oblique trilinear within 2 float ulps).
 * </ul>
 */
class NumericalExtremesTest {
  /** Slab opacity against the analytic value, absolute. */
  static final double SLAB_BOUND = 1e-5;
  /** DVR against the double reference, per channel, early termination off. */
  static final double DVR_BOUND = 1e-5;

  @TempDir
  static Path tmp;

  private static int dirs;

  private static final class Vol {
    org.apache.hadoop.fs.Path dir;
    VolumeMeta meta;
    Volume volume;
  }

  static Vol importVolume(ArraySource src, int[] brick) throws Exception {
    Configuration conf = new Configuration();
    Vol v = new Vol();
    v.dir = new org.apache.hadoop.fs.Path(tmp.resolve("v" + (dirs++)).toUri());
    new BrickImporter(conf).importVolume(src, brick, 1, v.dir);
    v.meta = VolumeStore.readMeta(conf, v.dir);
    v.volume = VolumeStore.readVolume(conf, v.dir);
    return v;
  }

  static ArraySource constant(int[] dims, double value) {
    int n = dims[0] * dims[1] * dims[2];
    byte[] b = new byte[4 * n];
    for (int i = 0; i < n; i++) {
      DType.FLOAT32.put(b, i, value);
    }
    return new ArraySource(dims, new double[] {1, 1, 1}, DType.FLOAT32, b);
  }

  static TransferFunction flat(double opacity) {
    TransferFunction tf = new TransferFunction();
    tf.space = "value";
    tf.unitDistance = 1;
    tf.points.add(new TransferFunction.Point(0, 1, 0.5, 0.25, opacity));
    tf.points.add(new TransferFunction.Point(1, 1, 0.5, 0.25, opacity));
    return tf;
  }

  static void assertNoNaN(float[] img, String what) {
    for (int i = 0; i < img.length; i++) {
      assertTrue(Float.isFinite(img[i]), what + ": non-finite value " + img[i] + " at " + i);
    }
  }

  static double maxDiff(float[] a, float[] b) {
    assertEquals(a.length, b.length, "image sizes");
    double m = 0;
    for (int i = 0; i < a.length; i++) {
      m = Math.max(m, Math.abs((double) a[i] - b[i]));
    }
    return m;
  }

  /**
   * A constant volume under a flat transfer function, viewed along +z through its whole depth L:
   * every ray composites to {@code 1 - (1 - a)^(L / unit)} whatever the step (L a multiple of the
   * step, so the lattice takes exactly L / step samples), in the kernel and in the reference.
   */
  @Test
  void slabOpacityMatchesAnalyticForAllStepsAndOpacities() throws Exception {
    ClAssume.openClAvailable();
    double[] steps = {1e-4, 1e-2, 1, 10, 100};
    double[] opacities = {1e-7, 1e-5, 1e-3, 0.1, 0.5, 0.9, 0.999, 0.999999, 1};
    Vol thin = importVolume(constant(new int[] {2, 2, 2}, 0.5), new int[] {2, 2, 2});
    Vol deep = importVolume(constant(new int[] {2, 2, 200}, 0.5), new int[] {2, 2, 64});
    double worst = 0;
    StringBuilder table = new StringBuilder();
    for (double step : steps) {
      // step 1e-4 through 2 voxels and 1e-2 through 200: 20000 samples per ray
      Vol v = step < 1e-3 ? thin : deep;
      double depth = v.meta.dims[2];
      for (double a : opacities) {
        SceneSpec s = new SceneSpec();
        s.projection = "dvr";
        s.interpolation = "nearest";
        s.view = "+z";
        s.step = step;
        s.ertThreshold = 1;
        s.transferFunction = flat(a);
        float[] cl = InProcessRender.renderRaw(new Configuration(), v.dir, s.build(), 0, 16);
        float[] ref = new ReferenceRenderer(v.volume, v.meta, s.build()).renderRaw(0);
        assertNoNaN(cl, "step " + step + " a " + a);
        double analytic = -Math.expm1(depth * Math.log1p(-a));
        double err = 0;
        for (int p = 0; p < 4; p++) {
          double alpha = cl[4 * p + 3];
          if (a == 1) {
            assertEquals(1f, cl[4 * p + 3], 0f, "step " + step + ": opacity 1 gives alpha exactly 1");
            assertEquals(1f, cl[4 * p], 0f, "step " + step + ": opacity 1 gives the colour exactly");
          }
          if (a == 1e-7) {
            assertTrue(alpha > 0, "step " + step + ": opacity 1e-7 leaves alpha > 0");
            assertEquals(analytic, alpha, 1e-3 * analytic, "step " + step + ": opacity 1e-7, relative 1e-3");
          }
          assertEquals(analytic, alpha, SLAB_BOUND, "step " + step + " opacity " + a + ": slab alpha");
          // the reference composites in double and stores float: float rounding of the analytic value
          assertEquals(analytic, ref[4 * p + 3], 2 * Math.ulp((float) analytic), "step " + step + " opacity " + a + ": reference alpha");
          // premultiplied colour: red 1, green 0.5, blue 0.25 times alpha
          assertEquals(alpha, cl[4 * p], SLAB_BOUND, "red = alpha");
          assertEquals(0.5 * alpha, cl[4 * p + 1], SLAB_BOUND, "green = alpha / 2");
          err = Math.max(err, Math.abs(alpha - analytic));
        }
        worst = Math.max(worst, err);
        table.append(String.format(" [step %g a %g: %.2e]", step, a, err));
      }
    }
    System.out.println("slab opacity, largest |alpha - analytic| " + worst + ":" + table);
  }

  /** A random transfer function in normalized space with opacities up to {@code maxOpacity}. */
  static TransferFunction randomTf(long seed, double maxOpacity) {
    SplittableRandom r = new SplittableRandom(seed);
    TransferFunction tf = new TransferFunction();
    tf.space = "normalized";
    int n = 3 + r.nextInt(4);
    for (int i = 0; i < n; i++) {
      tf.points.add(new TransferFunction.Point(i / (double) (n - 1), r.nextDouble(), r.nextDouble(), r.nextDouble(),
          maxOpacity * r.nextDouble()));
    }
    return tf;
  }

  static SceneSpec dvr(String view, int w, int h, double step, TransferFunction tf) {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = "trilinear";
    s.view = view;
    s.width = w;
    s.height = h;
    s.step = step;
    s.ertThreshold = 1;
    s.transferFunction = tf;
    return s;
  }

  /**
   * 4x4x4096 voxels in 512 bricks of 8 along z, 8192 samples per ray: transmittance falls from 1
   * through values far below float's normal range (opacity up to 0.5 per voxel) and, with a light
   * transfer function, stays meaningful all the way; DVR stays within the bound, never NaN.
   */
  @Test
  void transmittanceThroughThousandsOfSamplesAndHundredsOfBricks() throws Exception {
    ClAssume.openClAvailable();
    Vol v = importVolume(ArraySource.randomFloat(new int[] {4, 4, 4096}, new double[] {1, 1, 1}, 11, 0, 1),
        new int[] {8, 8, 8});
    assertEquals(512, v.meta.bricks.size(), "bricks along the ray");
    StringBuilder sb = new StringBuilder();
    for (double maxOpacity : new double[] {0.002, 0.05, 0.5}) {
      for (String view : new String[] {"+z", "-z"}) {
        SceneSpec s = dvr(view, 4, 4, 0.5, randomTf(21, maxOpacity));
        float[] cl = InProcessRender.renderRaw(new Configuration(), v.dir, s.build(), 0, 16);
        float[] ref = new ReferenceRenderer(v.volume, v.meta, s.build()).renderRaw(0);
        assertNoNaN(cl, "raw DVR " + view);
        double err = maxDiff(ref, cl);
        sb.append(String.format(" [max opacity %g %s: alpha %.6f, error %.2e]", maxOpacity, view, ref[3], err));
        assertTrue(ref[3] > 0.1, "the ray is not transparent");
        assertTrue(err <= DVR_BOUND, "max opacity " + maxOpacity + " view " + view + ": DVR error " + err + " > " + DVR_BOUND);
      }
    }
    System.out.println("4x4x4096, 512 bricks:" + sb);
  }

  /** DVR through 1, 8, 64 and 512 bricks along each ray, axis and oblique views, against the reference. */
  @Test
  void dvrErrorAgainstBrickCountAlongTheRay() throws Exception {
    ClAssume.openClAvailable();
    int[] dims = {6, 6, 512};
    StringBuilder sb = new StringBuilder();
    for (int bricks : new int[] {1, 8, 64, 512}) {
      Vol v = importVolume(ArraySource.randomFloat(dims, new double[] {1, 1, 1}, 31, 0, 1),
          new int[] {6, 6, 512 / bricks});
      double worst = 0;
      for (String view : new String[] {"+z", "-z", "20,80"}) {
        SceneSpec s = dvr(view, view.startsWith("20") ? 24 : 6, view.startsWith("20") ? 24 : 6, 0.5, randomTf(41, 0.02));
        float[] cl = InProcessRender.renderRaw(new Configuration(), v.dir, s.build(), 0, 16);
        float[] ref = new ReferenceRenderer(v.volume, v.meta, s.build()).renderRaw(0);
        assertNoNaN(cl, bricks + " bricks, " + view);
        double err = maxDiff(ref, cl);
        worst = Math.max(worst, err);
        assertTrue(err <= DVR_BOUND, bricks + " bricks along the ray, view " + view + ": DVR error " + err);
      }
      sb.append(String.format(" [%d bricks: %.2e]", bricks, worst));
    }
    System.out.println("DVR error vs bricks along the ray:" + sb);
  }

  static SceneSpec mipNearest(String view, int w, int h, double step) {
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.interpolation = "nearest";
    s.view = view;
    s.width = w;
    s.height = h;
    s.step = step;
    return s;
  }

  /**
   * 12^3 voxels in bricks of 3, axis views at half resolution (pixel centres at x = 2 col + 0.5,
   * on voxel faces, every third one a brick face) and step 2 (samples at z = 2k + 0.5, on voxel
   * faces, some on brick faces): rays lie in brick faces and along brick edges, samples fall on
   * brick corners. Nearest MIP equals the reference exactly; DVR within the bound.
   */
  @Test
  void raysOnBrickFacesEdgesAndCorners() throws Exception {
    ClAssume.openClAvailable();
    Vol v = importVolume(ArraySource.randomFloat(new int[] {12, 12, 12}, new double[] {1, 1, 1}, 51, 0, 100),
        new int[] {3, 3, 3});
    for (String view : new String[] {"+x", "-x", "+y", "-y", "+z", "-z"}) {
      for (double step : new double[] {2, 1, 0.5}) {
        SceneSpec s = mipNearest(view, 6, 6, step);
        float[] cl = InProcessRender.render(new Configuration(), v.dir, s.build(), 0, 4);
        float[] ref = new ReferenceRenderer(v.volume, v.meta, s.build()).render(0);
        assertEquals(0, org.volmr.testutil.Images.countDiff(ref, cl), view + " step " + step + ": nearest MIP on brick faces");
        assertTrue(org.volmr.testutil.Images.spread(ref) > 1, "image has structure");
      }
      SceneSpec d = dvr(view, 6, 6, 2, randomTf(61, 0.3));
      d.interpolation = "nearest";
      float[] cl = InProcessRender.renderRaw(new Configuration(), v.dir, d.build(), 0, 4);
      float[] ref = new ReferenceRenderer(v.volume, v.meta, d.build()).renderRaw(0);
      assertNoNaN(cl, "DVR " + view);
      assertTrue(maxDiff(ref, cl) <= DVR_BOUND, view + ": DVR on brick faces " + maxDiff(ref, cl));
    }
  }

  /**
   * Perspective eyes on the lattice of brick faces (12^3 voxels, bricks of 3, faces at 3j - 0.5):
   * at a brick corner looking along +z (the centre ray, odd image size, runs along a brick edge), on
   * a brick face, inside a brick at a voxel centre, on the volume's own face and at its corner.
   * Nearest MIP exact; DVR (depth order with the eye on a face) within the bound.
   */
  @Test
  void perspectiveEyeOnBrickFacesEdgesCornersAndInside() throws Exception {
    ClAssume.openClAvailable();
    Vol v = importVolume(ArraySource.randomFloat(new int[] {12, 12, 12}, new double[] {1, 1, 1}, 71, 0, 100),
        new int[] {3, 3, 3});
    double[][][] eyes = {
      {{2.5, 2.5, 2.5}, {2.5, 2.5, 11}},
      {{2.5, 2.5, 2.5}, {8, 7, 9}},
      {{5.5, 5, 6}, {11, 5, 6}},
      {{5.5, 5, 6}, {5.5, 11, 6}},
      {{4, 4, 4}, {4, 11, 9}},
      {{-0.5, 6, 6}, {11, 6, 6}},
      {{-0.5, -0.5, -0.5}, {11, 11, 11}},
      {{8.5, 8.5, 5.5}, {0, 0, 5.5}},
    };
    for (double[][] e : eyes) {
      String what = "eye " + java.util.Arrays.toString(e[0]) + " centre " + java.util.Arrays.toString(e[1]);
      SceneSpec s = mipNearest("+z", 15, 15, 0.5);
      s.camera = "perspective";
      s.fov = 80;
      s.eye = e[0];
      s.center = e[1];
      float[] cl = InProcessRender.render(new Configuration(), v.dir, s.build(), 0, 8);
      float[] ref = new ReferenceRenderer(v.volume, v.meta, s.build()).render(0);
      assertTrue(org.volmr.testutil.Images.spread(ref) > 1, what + ": image has structure");
      assertEquals(0, org.volmr.testutil.Images.countDiff(ref, cl), what + ": nearest MIP");
      SceneSpec d = dvr("+z", 15, 15, 0.5, randomTf(81, 0.2));
      d.camera = "perspective";
      d.fov = 80;
      d.eye = e[0];
      d.center = e[1];
      float[] clD = InProcessRender.renderRaw(new Configuration(), v.dir, d.build(), 0, 8);
      float[] refD = new ReferenceRenderer(v.volume, v.meta, d.build()).renderRaw(0);
      assertNoNaN(clD, what + " DVR");
      double err = maxDiff(refD, clD);
      assertTrue(err <= DVR_BOUND, what + ": DVR error " + err);
    }
  }

  // ---- huge coordinates: the host path of a brick far from the origin ----

  private static BrickInfo brickAt(long origin, int[] size, int ghost) {
    BrickInfo b = new BrickInfo();
    b.index = 7;
    b.grid = new int[] {(int) (origin / size[0]), 0, 0};
    b.origin = new int[] {(int) origin, 16, 32};
    b.size = size.clone();
    b.storedOrigin = new int[] {b.origin[0] - ghost, b.origin[1] - ghost, b.origin[2] - ghost};
    b.storedSize = new int[] {size[0] + 2 * ghost, size[1] + 2 * ghost, size[2] + 2 * ghost};
    return b;
  }

  /** A camera looking obliquely at world point {@code at}, from close by. */
  private static Camera cameraAt(double[] at, boolean perspective) {
    double[] dir = {0.48, 0.6, 0.64};
    double n = Math.sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    for (int a = 0; a < 3; a++) {
      dir[a] /= n;
    }
    double[] up0 = {0, 0, 1};
    double[] right = {dir[1] * up0[2] - dir[2] * up0[1], dir[2] * up0[0] - dir[0] * up0[2], dir[0] * up0[1] - dir[1] * up0[0]};
    double rn = Math.sqrt(right[0] * right[0] + right[1] * right[1] + right[2] * right[2]);
    for (int a = 0; a < 3; a++) {
      right[a] /= rn;
    }
    double[] up = {right[1] * dir[2] - right[2] * dir[1], right[2] * dir[0] - right[0] * dir[2], right[0] * dir[1] - right[1] * dir[0]};
    Camera.Kind kind = perspective ? Camera.Kind.PERSPECTIVE : Camera.Kind.ORTHOGRAPHIC;
    double w = perspective ? 0.6 : 22;
    return new Camera(kind, dir, right, up, at, w, w, 23, 23, 30);
  }

  private static double[] worldCentre(BrickInfo b, double[] sp) {
    return new double[] {
      (b.origin[0] + 0.5 * b.size[0] - 0.5) * sp[0], (b.origin[1] + 0.5 * b.size[1] - 0.5) * sp[1],
      (b.origin[2] + 0.5 * b.size[2] - 0.5) * sp[2]
    };
  }

  /**
   * BrickRays for a brick whose origin is at 2^24, 2^28 and 2^30 voxels, camera near it: the
   * brick-local start positions are small and equal the exact value (BigDecimal arithmetic on the
   * same double inputs) to 8 ulp of 64 (1.1e-13 voxels), independent of the origin; they equal
   * those of the same brick at the origin seen by the camera shifted equally up to the rounding of
   * the ray origins' own global coordinates (2 ulp of 2^e), with the same sample counts.
   */
  @Test
  void farBrickLocalPositionsAreSmallAndExact() {
    double[][] spacings = {{1, 1, 1}, {0.5, 2, 1.25}};
    MathContext mc = MathContext.DECIMAL128;
    for (double[] sp : spacings) {
      for (int e : new int[] {24, 28, 30}) {
        for (boolean persp : new boolean[] {false, true}) {
          int[] size = {16, 16, 16};
          BrickInfo far = brickAt(1L << e, size, 1);
          BrickInfo near = brickAt(0, size, 1);
          near.origin[1] = far.origin[1];
          near.origin[2] = far.origin[2];
          near.storedOrigin = new int[] {-1, far.storedOrigin[1], far.storedOrigin[2]};
          double shift = (double) (1L << e) * sp[0];
          double[] cFar = worldCentre(far, sp);
          double[] cNear = worldCentre(near, sp);
          assertEquals(shift, cFar[0] - cNear[0], 0, "the shift is exact");
          Camera camFar = cameraAt(cFar, persp);
          Camera camNear = cameraAt(cNear, persp);
          double dt = 0.5 * Math.min(sp[0], Math.min(sp[1], sp[2]));
          FrameGeometry gFar = new FrameGeometry(camFar, sp, dt, 0.5 * dt);
          FrameGeometry gNear = new FrameGeometry(camNear, sp, dt, 0.5 * dt);
          BrickRays rFar = new BrickRays().compute(gFar, far);
          BrickRays rNear = new BrickRays().compute(gNear, near);
          String what = "origin 2^" + e + " spacing " + java.util.Arrays.toString(sp) + (persp ? " perspective" : " orthographic");
          assertEquals(rNear.rays(), rFar.rays(), what + ": footprint");
          assertTrue(rFar.samples() > 1000, what + ": the brick is in view (" + rFar.samples() + " samples)");
          double[] lo = FrameGeometry.ownedLo(far, sp);
          double[] hi = FrameGeometry.ownedHi(far, sp);
          double[] o = new double[3];
          double[] d = new double[3];
          long[] range = new long[2];
          double worst = 0;
          // independent of the origin: a few ulp of the brick-local coordinate (a float global
          // position would be off by whole voxels at 2^24, a double one by ulp(2^e) = 2^(e-52))
          double bound = 8 * Math.ulp(64.0);
          int checked = 0;
          for (int i = 0; i < rFar.rays(); i++) {
            assertEquals(rNear.counts()[i], rFar.counts()[i], what + " ray " + i + ": sample count");
            if (rFar.counts()[i] == 0) {
              continue;
            }
            int col = rFar.x0() + i % rFar.width();
            int row = rFar.y0() + i / rFar.width();
            camFar.rayOrigin(col, row, o);
            camFar.rayDirection(col, row, d);
            assertTrue(gFar.range(o, d, lo, hi, range), what + ": range");
            double t = gFar.t(d, range[0]);
            for (int a = 0; a < 3; a++) {
              BigDecimal exact = new BigDecimal(o[a]).add(new BigDecimal(t).multiply(new BigDecimal(d[a])))
                  .divide(new BigDecimal(sp[a]), mc).subtract(new BigDecimal(far.storedOrigin[a]));
              double p = rFar.positions()[3 * i + a];
              assertTrue(Math.abs(p) <= far.storedSize[a] + 1, what + ": brick-local position " + p + " is small");
              double err = Math.abs(exact.subtract(new BigDecimal(p)).doubleValue());
              worst = Math.max(worst, err);
              assertTrue(err <= bound, what + " ray " + i + " axis " + a + ": |pos - exact| " + err + " > " + bound);
              double dn = Math.abs(p - rNear.positions()[3 * i + a]);
              // the ray origins themselves are global doubles: they differ by their own rounding
              assertTrue(dn <= 2 * Math.ulp(shift / sp[a] + 64), what + " ray " + i + " axis " + a + ": far and near positions differ by " + dn);
            }
            checked++;
          }
          assertTrue(checked > 100, what + ": rays checked " + checked);
          System.out.println(what + ": largest |pos - exact| " + worst + " voxels (bound " + bound + ")");
        }
      }
    }
  }

  /**
   * The kernel sampling a brick at origin 2^24 (its voxels alone uploaded) against the same voxels
   * as a brick at the origin with the camera shifted equally. With an axis view, dyadic pixel
   * positions and a dyadic step every ray origin and sample position is exactly representable at
   * both places: nearest and trilinear MIP, orthographic and perspective, are bit for bit equal.
   * With an oblique view the ray origins themselves carry the rounding of their global coordinates
   * (2^-29 at 2^24, up to 1.9e-9 voxels): nearest MIP stays equal, trilinear differs by at most 2
   * float ulps of the value (measured: 8 rays by 1 ulp, 6.1e-5 at values up to 1000).
   */
  @Test
  void farBrickSamplesLikeTheSameBrickAtTheOrigin() {
    ClAssume.openClAvailable();
    ClContext cl = ClContext.shared("", "auto");
    double[] sp = {1, 1, 1};
    int[] size = {16, 16, 16};
    BrickInfo far = brickAt(1L << 24, size, 1);
    BrickInfo near = brickAt(0, size, 1);
    near.storedOrigin = new int[] {-1, far.storedOrigin[1], far.storedOrigin[2]};
    int n = far.storedSize[0] * far.storedSize[1] * far.storedSize[2];
    float[] voxels = new float[n];
    SplittableRandom r = new SplittableRandom(91);
    for (int i = 0; i < n; i++) {
      voxels[i] = (float) (1000 * r.nextDouble());
    }
    for (boolean axis : new boolean[] {true, false}) {
      for (Interpolation interp : new Interpolation[] {Interpolation.NEAREST, Interpolation.TRILINEAR}) {
        for (boolean persp : new boolean[] {false, true}) {
          double dt = axis ? 0.375 : 0.37;
          float[][] img = new float[2][];
          BrickRays[] rays = new BrickRays[2];
          for (int which = 0; which < 2; which++) {
            BrickInfo b = which == 0 ? far : near;
            Camera cam = axis ? axisCameraAt(worldCentre(b, sp), persp) : cameraAt(worldCentre(b, sp), persp);
            rays[which] = new BrickRays().compute(new FrameGeometry(cam, sp, dt, 0.5 * dt), b);
            try (ClBrickKernel k = new ClBrickKernel(cl, new KernelSpec(Projection.MIP, interp, null, 0, 1, dt,
                persp, 0, sp, false, 1.0, false, 1), true)) {
              k.load(voxels, b.storedSize);
              img[which] = new float[rays[which].rays()];
              k.render(rays[which], img[which], new int[rays[which].rays()]);
            }
          }
          String what = (axis ? "axis view " : "oblique view ") + interp + (persp ? " perspective" : " orthographic");
          assertTrue(rays[0].samples() > 1000, what + ": the brick is in view");
          assertEquals(rays[1].samples(), rays[0].samples(), what + ": sample counts");
          int differ = 0;
          double worst = 0;
          for (int i = 0; i < img[0].length; i++) {
            if (rays[0].counts()[i] == 0) {
              continue;
            }
            assertTrue(Float.isFinite(img[0][i]), what + ": finite");
            if (Float.compare(img[0][i], img[1][i]) != 0) {
              differ++;
              worst = Math.max(worst, Math.abs(img[0][i] - img[1][i]));
              assertTrue(Math.abs(img[0][i] - img[1][i]) <= 2 * Math.ulp(img[1][i]), what + " ray " + i + ": " + img[0][i]
                  + " vs " + img[1][i]);
            }
          }
          if (axis || interp == Interpolation.NEAREST) {
            assertEquals(0, differ, what + ": far brick and origin brick images differ in " + differ + " rays (largest " + worst
                + ")");
          }
          System.out.println(what + ": " + differ + " rays differ, largest " + worst);
        }
      }
    }
  }

  /** A camera looking along +x at {@code at}, pixels 0.5 voxels apart (orthographic) or dyadic tangents. */
  private static Camera axisCameraAt(double[] at, boolean perspective) {
    Camera.Kind kind = perspective ? Camera.Kind.PERSPECTIVE : Camera.Kind.ORTHOGRAPHIC;
    double w = perspective ? 0.5 : 11.5;
    return new Camera(kind, new double[] {1, 0, 0}, new double[] {0, -1, 0}, new double[] {0, 0, 1}, at, w, w, 23, 23, 30);
  }
}
