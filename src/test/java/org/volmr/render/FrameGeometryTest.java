package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.ArrayList;
import java.util.Arrays;
import java.util.Comparator;
import java.util.List;
import java.util.SplittableRandom;
import org.junit.jupiter.api.Test;
import org.volmr.scene.Camera;
import org.volmr.scene.Scene;
import org.volmr.scene.ViewSpec;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * The sampling lattice (DESIGN.md invariant 1 and "Shared faces"): along any ray, the lattice
 * ranges of the bricks' owned boxes are disjoint and together are exactly the whole volume's
 * range, including rays parallel to faces, rays through edges and corners, and samples exactly on
 * faces; all rays of a frame sample the same planes.
 */
class FrameGeometryTest {
  private static final String[] AXIS_VIEWS = {"+x", "-x", "+y", "-y", "+z", "-z"};

  /** Bricks {@code b} wide along {@code axis}, uneven elsewhere. */
  private static VolumeMeta thinBricks(int axis, int b, double[] spacing) {
    int[] dims = {7, 8, 6};
    int[] brick = {3, 5, 4};
    brick[axis] = b;
    return TestMetas.of(dims, brick, spacing);
  }

  private static List<VolumeMeta> grids(SplittableRandom r) {
    List<VolumeMeta> out = new ArrayList<>();
    for (int axis = 0; axis < 3; axis++) {
      for (int b = 1; b <= 3; b++) {
        out.add(thinBricks(axis, b, new double[] {1, 1, 1}));
      }
    }
    for (int i = 0; i < 12; i++) {
      int[] dims = {1 + r.nextInt(15), 1 + r.nextInt(15), 1 + r.nextInt(15)};
      int[] brick = {1 + r.nextInt(6), 1 + r.nextInt(6), 1 + r.nextInt(6)};
      out.add(TestMetas.of(dims, brick, new double[] {0.3 + 2 * r.nextDouble(), 0.3 + 2 * r.nextDouble(), 0.3 + 2 * r.nextDouble()}));
    }
    return out;
  }

  private static Camera camera(ViewSpec v, VolumeMeta m, int px, int py) {
    return Camera.frame(v, Scene.boxLo(m), Scene.boxHi(m), px, py, 1);
  }

  /**
   * Asserts the bricks' ranges partition the volume's range along ray (o, dir); returns the
   * non-empty ranges as (k0, k1, brick) in increasing k.
   */
  static List<long[]> assertPartition(FrameGeometry g, VolumeMeta m, double[] o, String what) {
    long[] whole = new long[2];
    boolean any = g.range(o, Scene.boxLo(m), Scene.boxHi(m), whole);
    List<long[]> parts = new ArrayList<>();
    long[] r = new long[2];
    for (BrickInfo b : m.bricks) {
      if (g.range(o, FrameGeometry.ownedLo(b, m.spacing), FrameGeometry.ownedHi(b, m.spacing), r)) {
        assertTrue(r[1] > r[0], what + ": a range reported non-empty holds a sample");
        parts.add(new long[] {r[0], r[1], b.index});
      }
    }
    parts.sort(Comparator.comparingLong(p -> p[0]));
    if (!any) {
      assertTrue(parts.isEmpty(), what + ": bricks take samples the volume does not have");
      return parts;
    }
    long expect = whole[0];
    for (long[] p : parts) {
      assertEquals(expect, p[0], what + ": brick " + p[2] + " starts where the previous one ended (gap or overlap)");
      expect = p[1];
    }
    assertEquals(whole[1], expect, what + ": the bricks' samples end where the volume's do");
    return parts;
  }

  /** Every sample of each brick's range lies in its box (to {@code tol}); {@code tol = 0} checks half-openness exactly. */
  private static void assertSamplesInsideTheirBricks(FrameGeometry g, VolumeMeta m, double[] o, List<long[]> parts,
      double tol, String what) {
    double[] d = g.camera().dir();
    for (long[] p : parts) {
      BrickInfo b = m.bricks.get((int) p[2]);
      double[] lo = FrameGeometry.ownedLo(b, m.spacing);
      double[] hi = FrameGeometry.ownedHi(b, m.spacing);
      for (long k = p[0]; k < p[1]; k++) {
        double t = g.t(k);
        for (int a = 0; a < 3; a++) {
          double x = o[a] + t * d[a];
          boolean inside = tol == 0 ? x >= lo[a] && x < hi[a] : x >= lo[a] - tol && x <= hi[a] + tol;
          assertTrue(inside, what + ": sample " + k + " of brick " + b.index + " at " + x + " outside [" + lo[a] + ", "
              + hi[a] + ") on axis " + a);
        }
      }
    }
  }

  private static double[] rayThrough(double[] point, double[] dir, double back) {
    return new double[] {point[0] - back * dir[0], point[1] - back * dir[1], point[2] - back * dir[2]};
  }

  /** A grid vertex (brick corner) of {@code m}, possibly on the volume's outer faces. */
  private static double[] randomVertex(VolumeMeta m, SplittableRandom r) {
    BrickInfo b = m.bricks.get(r.nextInt(m.bricks.size()));
    double[] v = new double[3];
    for (int a = 0; a < 3; a++) {
      int i = r.nextBoolean() ? b.origin[a] : b.origin[a] + b.size[a];
      v[a] = (i - 0.5) * m.spacing[a];
    }
    return v;
  }

  /**
   * The lattice indices' rounding ({@link FrameGeometry#ceilToLong}, {@link FrameGeometry#floorToLong})
   * is {@code (long) Math.ceil} and {@code (long) Math.floor} for every double: integers and their
   * neighbours an ulp away, both zeros, halves, values about 2^52, 2^53 and 2^63, NaN, the
   * infinities, and random values of every magnitude.
   */
  @Test
  void latticeRoundingIsMathsCeilAndFloorForEveryDouble() {
    List<Double> xs = new ArrayList<>(List.of(0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 0x1p52, -0x1p52, 0x1p53, -0x1p53, 0x1p63,
        -0x1p63, 0x1p64, -0x1p64, Double.MAX_VALUE, -Double.MAX_VALUE, Double.MIN_VALUE, -Double.MIN_VALUE, Double.NaN,
        Double.POSITIVE_INFINITY, Double.NEGATIVE_INFINITY, 4503599627370495.5, -4503599627370495.5));
    for (double k = -40; k <= 40; k += 0.25) {
      xs.add(k);
    }
    SplittableRandom r = new SplittableRandom(52);
    for (int i = 0; i < 200_000; i++) {
      xs.add(Double.longBitsToDouble(r.nextLong()));
      xs.add((r.nextDouble() - 0.5) * Math.scalb(1.0, r.nextInt(-4, 70)));
      xs.add((double) r.nextLong(-(1L << 54), 1L << 54));
    }
    int n = xs.size();
    for (int i = 0; i < n; i++) {
      double x = xs.get(i);
      xs.add(Math.nextUp(x));
      xs.add(Math.nextDown(x));
    }
    for (double x : xs) {
      assertEquals((long) Math.ceil(x), FrameGeometry.ceilToLong(x), "ceil of " + x);
      assertEquals((long) Math.floor(x), FrameGeometry.floorToLong(x), "floor of " + x);
    }
  }

  /**
   * A chord shorter than a step that holds no lattice sample takes one at its midpoint, and exactly
   * one brick owns that point ({@link FrameGeometry#owns}): rays grazing the volume's edges and
   * corners (through brick corners on its outer faces, nudged by up to a hundredth of a voxel), random
   * views, ray casting and plane cutting, steps up to 2 voxels.
   */
  @Test
  void everyShortChordsMidpointIsOwnedByExactlyOneBrick() {
    SplittableRandom r = new SplittableRandom(26);
    int shortChords = 0;
    for (VolumeMeta m : grids(r)) {
      for (int v = 0; v < 6; v++) {
        Camera cam = camera(ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 170 - 85), m, 16, 16);
        double dt = (0.3 + 1.7 * r.nextDouble()) * m.minSpacing();
        FrameGeometry g0 = new FrameGeometry(cam, m, dt);
        FrameGeometry g = new FrameGeometry(cam, m.spacing, dt, g0.t0(), v % 2 == 1, 0, Double.POSITIVE_INFINITY, false);
        double[] d = cam.dir();
        long[] whole = new long[2];
        double[] chord = new double[2];
        for (int i = 0; i < 400; i++) {
          double[] p = randomVertex(m, r);
          for (int a = 0; a < 3; a++) {
            p[a] += (r.nextDouble() - 0.5) * 0.02 * m.spacing[a];
          }
          double[] o = rayThrough(p, d, cam.distance() + 2);
          int hit = g.rangeAndChord(o, d, Scene.boxLo(m), Scene.boxHi(m), whole, chord);
          if (!g.shortChord(hit)) {
            continue;
          }
          shortChords++;
          double tm = FrameGeometry.midpoint(chord);
          int owners = 0;
          for (BrickInfo b : m.bricks) {
            owners += g.owns(o, d, FrameGeometry.ownedLo(b, m.spacing), FrameGeometry.ownedHi(b, m.spacing), tm) ? 1 : 0;
          }
          assertEquals(1, owners, "a short chord's midpoint has one brick, chord " + Arrays.toString(chord));
          double[] w = new double[2];
          g.shortChordWeights(d, chord, w);
          assertEquals((chord[1] - chord[0]) / g.step(d), 1 + w[0] + w[1], 1e-12, "its weight is the chord in steps");
          assertTrue(1 + w[0] + w[1] < 1 && 1 + w[0] + w[1] > 0, "a short chord is shorter than a step");
        }
      }
    }
    assertTrue(shortChords > 200, shortChords + " short chords checked");
  }

  @Test
  void bricksSplitEveryRayExactlyForRandomViews() {
    SplittableRandom r = new SplittableRandom(1);
    int rays = 0;
    for (VolumeMeta m : grids(r)) {
      for (int v = 0; v < 20; v++) {
        ViewSpec view = ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 180 - 90);
        Camera cam = camera(view, m, 9 + r.nextInt(30), 9 + r.nextInt(30));
        double dt = (0.1 + 1.4 * r.nextDouble()) * m.minSpacing();
        FrameGeometry g = new FrameGeometry(cam, m, dt);
        double[] o = new double[3];
        for (int i = 0; i < 30; i++) {
          cam.rayOrigin(r.nextInt(cam.pixelsX()), r.nextInt(cam.pixelsY()), o);
          String what = "view " + view + " dt " + dt + " dims " + java.util.Arrays.toString(m.dims) + " pixel ray";
          List<long[]> parts = assertPartition(g, m, o, what);
          assertSamplesInsideTheirBricks(g, m, o, parts, 1e-9, what);
          rays++;
        }
        for (int i = 0; i < 15; i++) {
          // through a brick corner (edges and corners of up to eight bricks meet there)
          double[] ov = rayThrough(randomVertex(m, r), cam.dir(), cam.distance() + 3);
          assertPartition(g, m, ov, "view " + view + " corner ray");
          rays++;
        }
      }
    }
    assertTrue(rays > 10_000);
  }

  @Test
  void rayParallelToFacesAndLyingOnThem() {
    SplittableRandom r = new SplittableRandom(2);
    for (VolumeMeta m : grids(r)) {
      for (int v = 0; v < 16; v++) {
        // one direction component exactly 0: el = 0 (dz = 0), or az a multiple of 90 (dx or dy = 0)
        ViewSpec view;
        int flat;
        switch (v % 3) {
          case 0:
            view = ViewSpec.of(r.nextDouble() * 360, 0);
            flat = 2;
            break;
          case 1:
            view = ViewSpec.of(90 * (2 * r.nextInt(2)), r.nextDouble() * 170 - 85); // az 0 or 180: dy = 0
            flat = 1;
            break;
          default:
            view = ViewSpec.of(90 + 180 * r.nextInt(2), r.nextDouble() * 170 - 85); // az 90 or 270: dx = 0
            flat = 0;
            break;
        }
        Camera cam = camera(view, m, 16, 16);
        assertEquals(0.0, cam.dir()[flat], view + " has an exactly zero component");
        FrameGeometry g = new FrameGeometry(cam, m, (0.2 + r.nextDouble()) * m.minSpacing());
        for (int i = 0; i < 40; i++) {
          double[] p = randomVertex(m, r);
          double[] o = rayThrough(p, cam.dir(), cam.distance() + 2);
          if (i % 2 == 1) {
            // along the face plane but through its interior, not an edge
            int other = (flat + 1) % 3;
            o[other] += (r.nextDouble() - 0.5) * m.spacing[other] * m.dims[other];
          }
          assertEquals(p[flat], o[flat], "the ray lies in a face plane");
          assertPartition(g, m, o, "view " + view + " ray in a face plane");
        }
      }
    }
  }

  @Test
  void axisViewsWithSamplesExactlyOnFaces() {
    // spacings and steps are powers of two, so every position below is exact
    double[][] spacings = {{1, 1, 1}, {1, 0.5, 2}, {0.25, 4, 1}};
    int checked = 0;
    for (double[] sp : spacings) {
      for (int axis = 0; axis < 3; axis++) {
        for (int b = 1; b <= 3; b++) {
          VolumeMeta m = thinBricks(axis, b, sp);
          for (String vs : AXIS_VIEWS) {
            ViewSpec view = ViewSpec.parse(vs);
            int[] px = Camera.defaultSize(view, m.dims);
            Camera cam = camera(view, m, px[0], px[1]);
            double[] d = cam.dir();
            int along = d[0] != 0 ? 0 : d[1] != 0 ? 1 : 2;
            double length = m.dims[along] * sp[along];
            for (double dt : new double[] {0.5, 1}) {
              // the first lattice sample sits exactly on the near face, so samples hit faces
              FrameGeometry g0 = new FrameGeometry(cam, m, dt);
              FrameGeometry g = new FrameGeometry(cam, m.spacing, dt, g0.t0() - 0.5 * dt);
              List<double[]> origins = new ArrayList<>();
              double[] o = new double[3];
              for (int row = 0; row < px[1]; row++) {
                for (int col = 0; col < px[0]; col++) {
                  cam.rayOrigin(col, row, o);
                  origins.add(o.clone());
                }
              }
              // rays exactly on face planes and along edges, the volume's outer faces included
              int a1 = (along + 1) % 3;
              int a2 = (along + 2) % 3;
              for (int i = 0; i <= m.dims[a1]; i++) {
                for (int j = 0; j <= m.dims[a2]; j++) {
                  double[] e = o.clone();
                  e[a1] = (i - 0.5) * sp[a1];
                  e[a2] = (j - 0.5) * sp[a2];
                  origins.add(e);
                  double[] f = e.clone();
                  f[a2] = j * sp[a2]; // on a face of a1 only
                  origins.add(f);
                }
              }
              for (double[] ray : origins) {
                String what = vs + " dt " + dt + " bricks " + b + " along " + axis + " spacing "
                    + java.util.Arrays.toString(sp) + " ray " + java.util.Arrays.toString(ray);
                List<long[]> parts = assertPartition(g, m, ray, what);
                assertSamplesInsideTheirBricks(g, m, ray, parts, 0, what);
                boolean inside = true;
                for (int a : new int[] {a1, a2}) {
                  inside &= ray[a] >= -0.5 * sp[a] && ray[a] < (m.dims[a] - 0.5) * sp[a];
                }
                long total = parts.stream().mapToLong(p -> p[1] - p[0]).sum();
                // samples at near face + k * dt inside the half-open extent: the near face itself
                // is inside for a rising coordinate (lo) and outside for a falling one (hi)
                long expected = (long) (d[along] > 0 ? Math.ceil(length / dt) : Math.floor(length / dt));
                assertEquals(inside ? expected : 0, total,
                    what + ": a ray inside the volume takes the lattice samples of its half-open length");
                checked++;
              }
            }
          }
        }
      }
    }
    assertTrue(checked > 10_000);
  }

  @Test
  void allRaysOfAFrameSampleTheSamePlanes() {
    SplittableRandom r = new SplittableRandom(4);
    for (int c = 0; c < 40; c++) {
      int[] dims = {1 + r.nextInt(40), 1 + r.nextInt(40), 1 + r.nextInt(40)};
      double[] sp = {0.5 + r.nextDouble(), 0.5 + r.nextDouble(), 0.5 + r.nextDouble()};
      VolumeMeta m = TestMetas.of(dims, new int[] {7, 7, 7}, sp);
      ViewSpec view = c < 6 ? ViewSpec.parse(AXIS_VIEWS[c]) : ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 180 - 90);
      Camera cam = camera(view, m, 5 + r.nextInt(40), 5 + r.nextInt(40));
      double dt = (0.2 + r.nextDouble()) * m.minSpacing();
      FrameGeometry g = new FrameGeometry(cam, m, dt);

      // t0 is half a step past the volume's nearest corner, whatever the brick
      double[] lo = Scene.boxLo(m);
      double[] hi = Scene.boxHi(m);
      double near = Double.POSITIVE_INFINITY;
      for (int k = 0; k < 8; k++) {
        near = Math.min(near, cam.depth(new double[] {(k & 1) == 0 ? lo[0] : hi[0], (k & 2) == 0 ? lo[1] : hi[1],
            (k & 4) == 0 ? lo[2] : hi[2]}));
      }
      assertEquals(near + 0.5 * dt, g.t0(), 1e-12 * (1 + Math.abs(near)), view.toString());

      double[] o = new double[3];
      double[] d = cam.dir();
      for (int i = 0; i < 30; i++) {
        cam.rayOrigin(r.nextInt(cam.pixelsX()), r.nextInt(cam.pixelsY()), o);
        assertEquals(0, cam.depth(o), 1e-9, "ray origins lie on one plane perpendicular to the view");
        long k = r.nextInt(200) - 50;
        double[] p = {o[0] + g.t(k) * d[0], o[1] + g.t(k) * d[1], o[2] + g.t(k) * d[2]};
        assertEquals(g.t0() + k * dt, cam.depth(p), 1e-9 * (1 + Math.abs(g.t(k))), "sample " + k + " lies on plane k");
      }
    }
  }

  @Test
  void emptyAndMissingRays() {
    VolumeMeta m = thinBricks(0, 2, new double[] {1, 1, 1});
    Camera cam = camera(ViewSpec.parse("+z"), m, 7, 8);
    FrameGeometry g = new FrameGeometry(cam, m, 0.5);
    long[] out = new long[2];
    // parallel to z, beside the volume
    assertFalse(g.range(new double[] {-0.6, 3, -20}, Scene.boxLo(m), Scene.boxHi(m), out), "ray beside the box");
    // on the volume's high x face: outside the half-open box
    assertFalse(g.range(new double[] {6.5, 3, -20}, Scene.boxLo(m), Scene.boxHi(m), out), "ray on the high face");
    // on the low x face: inside
    assertTrue(g.range(new double[] {-0.5, 3, -20}, Scene.boxLo(m), Scene.boxHi(m), out), "ray on the low face");
    assertEquals(12, out[1] - out[0], "6 voxels deep at step 0.5");
    // an oblique ray that misses the box entirely
    Camera ob = camera(ViewSpec.of(30, 40), m, 8, 8);
    FrameGeometry go = new FrameGeometry(ob, m, 0.5);
    double[] far = {100, 100, 100};
    assertTrue(assertPartition(go, m, far, "missing ray").isEmpty());
    assertFalse(go.range(far, Scene.boxLo(m), Scene.boxHi(m), out));
  }

  /**
   * The one-pass range and chord (BrickRays' end weights) give exactly what range and chord give,
   * for orthographic and perspective rays, plane cutting, near clipping, rays parallel to faces,
   * lying on them, and missing the box.
   */
  @Test
  void rangeAndChordInOnePassEqualsTheTwoCalls() {
    SplittableRandom r = new SplittableRandom(2026_12_16L);
    int rays = 0;
    for (VolumeMeta m : grids(r)) {
      double[] lo = Scene.boxLo(m);
      double[] hi = Scene.boxHi(m);
      for (int v = 0; v < 6; v++) {
        ViewSpec view = v < AXIS_VIEWS.length && r.nextBoolean() ? ViewSpec.parse(AXIS_VIEWS[v])
            : ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 180 - 90);
        Camera cam = r.nextBoolean() ? camera(view, m, 9, 7) : Camera.perspective(view, 40, lo, hi, 9, 7, 1);
        double dt = new double[] {1, 0.5, 0.7, 2}[r.nextInt(4)];
        FrameGeometry g = new FrameGeometry(cam, m, dt, r.nextBoolean(), r.nextBoolean() ? 0 : 2 * r.nextDouble(),
            Double.POSITIVE_INFINITY);
        double[] o = new double[3];
        double[] d = new double[3];
        long[] range = new long[2];
        long[] range2 = new long[2];
        double[] chord = new double[2];
        double[] chord2 = new double[2];
        for (int row = 0; row < 7; row++) {
          for (int col = 0; col < 9; col++) {
            cam.rayOrigin(col, row, o);
            cam.rayDirection(col, row, d);
            if (r.nextInt(5) == 0) {
              o[r.nextInt(3)] = lo[0]; // on (or beside) a face
            }
            int hit = g.rangeAndChord(o, d, lo, hi, range2, chord2);
            boolean inRange = g.range(o, d, lo, hi, range);
            boolean inChord = g.chord(o, d, lo, hi, chord);
            String what = "ray (" + col + ", " + row + ") of view " + view;
            assertEquals(inRange, (hit & 1) != 0, what);
            assertEquals(inChord, (hit & 2) != 0, what);
            if (inRange) {
              assertEquals(range[0], range2[0], what);
              assertEquals(range[1], range2[1], what);
            }
            if (inChord) {
              assertEquals(Double.doubleToRawLongBits(chord[0]), Double.doubleToRawLongBits(chord2[0]), what);
              assertEquals(Double.doubleToRawLongBits(chord[1]), Double.doubleToRawLongBits(chord2[1]), what);
            }
            rays++;
          }
        }
      }
    }
    assertTrue(rays > 5000, rays + " rays");
  }

  /**
   * One cut set up for a box and a direction and used for many origins (BrickRays' orthographic
   * rays) gives exactly what a cut set up per ray gives (range, chord and their flags, with either
   * array left out): nothing of one origin stays for the next. For brick and volume boxes, axis views
   * (rays parallel to faces, on them), plane cutting, near and far clipping and single planes, and
   * directions running away from the view.
   */
  @Test
  void boxCutForOneDirectionEqualsTheCutOfEachRay() {
    SplittableRandom r = new SplittableRandom(2026_12_17L);
    int rays = 0;
    for (VolumeMeta m : grids(r)) {
      for (int v = 0; v < 6; v++) {
        ViewSpec view = v < AXIS_VIEWS.length && r.nextBoolean() ? ViewSpec.parse(AXIS_VIEWS[v])
            : ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 180 - 90);
        Camera cam = camera(view, m, 9, 7);
        double dt = new double[] {1, 0.5, 0.7, 2}[r.nextInt(4)];
        FrameGeometry g0 = new FrameGeometry(cam, m, dt);
        double near = r.nextBoolean() ? 0 : g0.t0() + 3 * r.nextDouble();
        double far = r.nextBoolean() ? Double.POSITIVE_INFINITY : near + 0.5 + 6 * r.nextDouble();
        FrameGeometry g = new FrameGeometry(cam, m.spacing, dt, g0.t0(), r.nextBoolean(), near, far, r.nextInt(4) == 0);
        double[] d = cam.dir();
        if (r.nextInt(8) == 0) {
          d = new double[] {-d[0], -d[1], -d[2]}; // away from the view: no samples
        }
        BrickInfo b = m.bricks.get(r.nextInt(m.bricks.size()));
        double[][] box = r.nextBoolean() ? new double[][] {Scene.boxLo(m), Scene.boxHi(m)}
            : new double[][] {FrameGeometry.ownedLo(b, m.spacing), FrameGeometry.ownedHi(b, m.spacing)};
        FrameGeometry.BoxCut cut = g.boxCut(d, box[0], box[1]);
        double[] o = new double[3];
        for (int row = 0; row < 7; row++) {
          for (int col = 0; col < 9; col++) {
            cam.rayOrigin(col, row, o);
            if (r.nextInt(4) == 0) {
              int a = r.nextInt(3);
              o[a] = box[r.nextInt(2)][a]; // on a face's plane
            }
            String what = "ray (" + col + ", " + row + ") of view " + view + " through " + Arrays.toString(box[0]) + " .. "
                + Arrays.toString(box[1]);
            long[] range = {-7, -7};
            long[] range2 = {-7, -7};
            double[] chord = {-7, -7};
            double[] chord2 = {-7, -7};
            assertEquals(g.rangeAndChord(o, d, box[0], box[1], range2, chord2), cut.cut(o, range, chord), what);
            assertArrayEquals(range2, range, what);
            assertArrayEquals(new long[] {Double.doubleToRawLongBits(chord2[0]), Double.doubleToRawLongBits(chord2[1])},
                new long[] {Double.doubleToRawLongBits(chord[0]), Double.doubleToRawLongBits(chord[1])}, what);
            long[] rangeOnly = {-7, -7};
            assertEquals(g.range(o, d, box[0], box[1], range2), (cut.cut(o, rangeOnly, null) & 1) != 0, what);
            assertArrayEquals(range2, rangeOnly, what);
            double[] chordOnly = {-7, -7};
            assertEquals(g.chord(o, d, box[0], box[1], chord2), (cut.cut(o, null, chordOnly) & 2) != 0, what);
            assertArrayEquals(chord2, chordOnly, what);
            rays++;
          }
        }
      }
    }
    assertTrue(rays > 5000, rays + " rays");
  }

  /** Division by a power of two is replaced by a multiplication only where the two give the same bits. */
  @Test
  void exactInversesAreThoseOfPowersOfTwo() {
    assertEquals(1.0, FrameGeometry.exactInverse(1.0));
    assertEquals(4.0, FrameGeometry.exactInverse(0.25));
    assertEquals(0.125, FrameGeometry.exactInverse(8.0));
    for (double v : new double[] {0.7, 3, 1.0000000000000002, 0, -2, Double.NaN, Double.POSITIVE_INFINITY, Double.MIN_VALUE,
        Double.MAX_VALUE}) {
      assertTrue(Double.isNaN(FrameGeometry.exactInverse(v)), "no exact inverse for " + v);
    }
    SplittableRandom r = new SplittableRandom(5);
    for (int i = 0; i < 100_000; i++) {
      double v = Math.scalb(1.0, r.nextInt(-60, 60));
      double x = i % 10 == 0 ? Double.MIN_VALUE * r.nextInt(1, 1 << 20) : (r.nextDouble() - 0.5) * Math.scalb(1.0, r.nextInt(-80, 80));
      assertEquals(Double.doubleToRawLongBits(x / v), Double.doubleToRawLongBits(x * FrameGeometry.exactInverse(v)), x + " / " + v);
    }
  }

  /** A brick outside the picture has the empty footprint (0, 0, 0, 0), and preparing its rays gives none. */
  @Test
  void aBrickOffScreenHasAnEmptyFootprint() {
    VolumeMeta m = TestMetas.of(new int[] {40, 40, 40}, new int[] {8, 8, 8}, new double[] {1, 1, 1});
    // zoomed in 4x on the centre: the corner bricks fall outside the picture
    Camera cam = Camera.frame(ViewSpec.parse("+z"), Scene.boxLo(m), Scene.boxHi(m), 30, 20, 4);
    FrameGeometry g = new FrameGeometry(cam, m, 1);
    int empty = 0;
    for (BrickInfo b : m.bricks) {
      int[] fp = BrickRays.footprint(g, b);
      assertTrue(fp[0] >= 0 && fp[1] >= 0 && fp[0] + fp[2] <= 30 && fp[1] + fp[3] <= 20, "inside the image: " + java.util.Arrays.toString(fp));
      if (fp[2] == 0 || fp[3] == 0) {
        assertEquals(java.util.List.of(0, 0, 0, 0), java.util.Arrays.stream(fp).boxed().toList());
        assertEquals(0, new BrickRays().compute(g, b).rays());
        empty++;
      }
    }
    assertTrue(empty > 0, "some bricks are off-screen");
  }

  /**
   * Perspective rays from the eye (outside the volume, inside it) aimed exactly at brick corners,
   * edge midpoints and face centres, for ray casting and plane cutting: the bricks' ranges tile the
   * volume's range along every ray, no gap, no overlap.
   */
  @Test
  void perspectiveRaysThroughCornersEdgesAndFacesPartitionExactly() {
    SplittableRandom r = new SplittableRandom(77);
    int rays = 0;
    for (VolumeMeta m : grids(r)) {
      double[] lo = Scene.boxLo(m);
      double[] hi = Scene.boxHi(m);
      for (int e = 0; e < 4; e++) {
        double[] eye = new double[3];
        for (int a = 0; a < 3; a++) {
          double ext = hi[a] - lo[a];
          eye[a] = e % 2 == 0 ? lo[a] - (0.5 + r.nextDouble()) * ext : lo[a] + r.nextDouble() * ext;
        }
        double[] target = {0.5 * (lo[0] + hi[0]) + 0.01, 0.5 * (lo[1] + hi[1]) + 0.02, 0.5 * (lo[2] + hi[2]) + 0.03};
        Camera cam = Camera.lookAt(Camera.Kind.PERSPECTIVE, eye, target, new double[] {0.1, 0.2, 1}, 60, lo, hi, 8, 8, 1);
        FrameGeometry g = new FrameGeometry(cam, m, 0.3 * m.minSpacing(), e >= 2, 0, Double.POSITIVE_INFINITY);
        for (int i = 0; i < 30; i++) {
          BrickInfo b = m.bricks.get(r.nextInt(m.bricks.size()));
          double[] bl = FrameGeometry.ownedLo(b, m.spacing);
          double[] bh = FrameGeometry.ownedHi(b, m.spacing);
          double[] p = new double[3];
          int kind = i % 3; // 0 corner, 1 edge midpoint, 2 face centre
          for (int a = 0; a < 3; a++) {
            boolean mid = kind == 1 ? a == 0 : kind == 2 && a != 2;
            p[a] = mid ? 0.5 * (bl[a] + bh[a]) : (r.nextBoolean() ? bl[a] : bh[a]);
          }
          double[] d = {p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]};
          double n = Math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
          for (int a = 0; a < 3; a++) {
            d[a] /= n;
          }
          double cos = d[0] * cam.dir()[0] + d[1] * cam.dir()[1] + d[2] * cam.dir()[2];
          if (cos <= 0) {
            continue; // behind the eye: no samples at all
          }
          long[] whole = new long[2];
          boolean any = g.range(eye, d, lo, hi, whole);
          List<long[]> parts = new ArrayList<>();
          long[] rg = new long[2];
          for (BrickInfo q : m.bricks) {
            if (g.range(eye, d, FrameGeometry.ownedLo(q, m.spacing), FrameGeometry.ownedHi(q, m.spacing), rg)) {
              parts.add(new long[] {rg[0], rg[1], q.index});
            }
          }
          parts.sort(Comparator.comparingLong(x -> x[0]));
          String what = "eye " + java.util.Arrays.toString(eye) + " towards " + java.util.Arrays.toString(p) + (e >= 2 ? " planecut" : "");
          if (!any) {
            assertTrue(parts.isEmpty(), what + ": bricks take samples the volume does not have");
            continue;
          }
          long expect = whole[0];
          for (long[] q : parts) {
            assertEquals(expect, q[0], what + ": brick " + q[2] + " starts where the previous one ended");
            expect = q[1];
          }
          assertEquals(whole[1], expect, what + ": the bricks' samples end where the volume's do");
          assertTrue(whole[0] >= (long) Math.ceil(-g.t0() / g.dt()), what + ": no sample behind the eye");
          rays++;
        }
      }
    }
    assertTrue(rays > 1000, "rays checked: " + rays);
  }

  /**
   * A ray all but parallel to a face (a direction component of 1e-18 either way) inside the face's
   * slab: the face parameters pass long's range as lattice indices and saturate, and the ray keeps
   * the samples of the ray exactly parallel to it (they used to wrap to an empty range where the
   * component was negative).
   */
  @Test
  void raysAllButParallelToAFaceKeepTheirSamples() {
    VolumeMeta m = TestMetas.of(new int[] {20, 10, 12}, new int[] {8, 8, 8}, new double[] {1, 1, 1});
    double[] lo = Scene.boxLo(m);
    double[] hi = Scene.boxHi(m);
    FrameGeometry g = new FrameGeometry(Camera.lookAt(Camera.Kind.ORTHOGRAPHIC, new double[] {-1000, 4.5, 5.5},
        new double[] {10, 4.5, 5.5}, new double[] {0, 0, 1}, 30, lo, hi, 8, 8, 1), m, 1.0);
    long[] straight = new long[2];
    double[] o = {-1000, 4.5, 5.5};
    assertTrue(g.range(o, new double[] {1, 0, 0}, lo, hi, straight));
    assertEquals(20, straight[1] - straight[0], "the parallel ray: a sample per voxel along x");
    for (double tilt : new double[] {1e-18, -1e-18, 1e-30, -1e-30, 1e-300, -1e-300}) {
      long[] r = new long[2];
      assertTrue(g.range(o, new double[] {1, tilt, 0}, lo, hi, r), "tilt " + tilt + ": the ray samples the volume");
      assertArrayEquals(straight, r, "tilt " + tilt + ": the samples of the parallel ray");
      long n = 0;
      for (BrickInfo b : m.bricks) {
        long[] q = new long[2];
        if (g.range(o, new double[] {1, tilt, 0}, FrameGeometry.ownedLo(b, m.spacing), FrameGeometry.ownedHi(b, m.spacing), q)) {
          n += q[1] - q[0];
        }
      }
      assertEquals(20, n, "tilt " + tilt + ": the bricks' samples add up to the volume's");
    }
  }
}
