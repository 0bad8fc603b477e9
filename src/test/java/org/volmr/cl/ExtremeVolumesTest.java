package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.SplittableRandom;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Images;
import org.volmr.testutil.InProcessRender;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;
import org.volmr.store.VolumeStore;
import org.volmr.scene.SceneSpec;

/**
 * Volumes at the extremes of shape and value against the double-precision reference: one voxel
 * thick, a single voxel, extreme aspect ratios, spacing from 1e-9 to 1e9 and up to the ratio 1e4 Spacing allows; values from subnormal
 * floats to near {@code Float.MAX_VALUE}, uint16 at full range. Bounds (measured on PoCL 3.1, CPU):
 * nearest MIP exact; trilinear MIP and average within 1e-5 of the value range; DVR within 1e-5 per
 * channel; no NaN in any raw or finished image. NaN and Inf in a float source are rejected at
 * import, naming the voxel. Every projection is also checked against the reference on one volume
 * scaled to each magnitude from 1e-45 to FLT_MAX ({@link #everyProjectionAgainstReferenceAtEveryMagnitude}).
 */
class ExtremeVolumesTest {
  static final double REL_BOUND = 1e-5;
  static final double DVR_BOUND = 1e-5;

  @TempDir
  static Path tmp;

  private static int dirs;

  @BeforeAll
  static void needOpenCl() {
    ClAssume.openClAvailable();
  }

  private static final class Vol {
    org.apache.hadoop.fs.Path dir;
    VolumeMeta meta;
    Volume volume;
  }

  private static Vol importVolume(ArraySource src, int[] brick) throws Exception {
    return importVolume(src, brick, 1);
  }

  private static Vol importVolume(ArraySource src, int[] brick, int ghost) throws Exception {
    Configuration conf = new Configuration();
    Vol v = new Vol();
    v.dir = new org.apache.hadoop.fs.Path(tmp.resolve("v" + (dirs++)).toUri());
    new BrickImporter(conf).importVolume(src, brick, ghost, v.dir);
    v.meta = VolumeStore.readMeta(conf, v.dir);
    v.volume = VolumeStore.readVolume(conf, v.dir);
    return v;
  }

  private static TransferFunction randomTf(long seed, double maxOpacity) {
    SplittableRandom r = new SplittableRandom(seed);
    TransferFunction tf = new TransferFunction();
    tf.space = "normalized";
    int n = 3 + r.nextInt(3);
    for (int i = 0; i < n; i++) {
      tf.points.add(new TransferFunction.Point(i / (double) (n - 1), r.nextDouble(), r.nextDouble(), r.nextDouble(),
          maxOpacity * r.nextDouble()));
    }
    return tf;
  }

  private static void assertNoNaN(float[] raw, String what) {
    for (int i = 0; i < raw.length; i++) {
      assertFalse(Float.isNaN(raw[i]), what + ": NaN at " + i);
    }
  }

  private static void assertFinite(float[] img, String what) {
    for (int i = 0; i < img.length; i++) {
      assertTrue(Float.isFinite(img[i]), what + ": non-finite " + img[i] + " at " + i);
    }
  }

  /** Step (voxels of the smallest spacing) keeping a ray along {@code view} under about 4000 samples. */
  private static double stepFor(VolumeMeta m, String view) {
    double[] d = org.volmr.scene.ViewSpec.parse(view).direction();
    double len = 0;
    for (int a = 0; a < 3; a++) {
      len += Math.abs(d[a]) * m.dims[a] * m.spacing[a];
    }
    return Math.max(0.5, len / (m.minSpacing() * 4000));
  }

  /** Renders {@code s} both ways; checks no NaN reaches the raw or finished OpenCL image; returns {ref, cl} finished. */
  private static float[][] both(Vol v, Scene s, String what) throws Exception {
    return both(v, s, what, true);
  }

  private static float[][] both(Vol v, Scene s, String what, boolean checkRaw) throws Exception {
    float[] rawCl = InProcessRender.renderRaw(new Configuration(), v.dir, s, 0, 16);
    if (checkRaw) {
      assertNoNaN(rawCl, what + " (raw)");
    }
    float[] cl = InProcessRender.render(new Configuration(), v.dir, s, 0, 16);
    float[] ref = new ReferenceRenderer(v.volume, v.meta, s).render(0);
    assertFinite(cl, what);
    assertFinite(ref, what + " (reference)");
    return new float[][] {ref, cl};
  }

  private static SceneSpec scene(String projection, String interpolation, String view, Vol v, boolean oblique) {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.interpolation = interpolation;
    s.view = view;
    s.step = stepFor(v.meta, view);
    s.ertThreshold = 1;
    if (oblique) {
      s.width = 40;
      s.height = 40;
    }
    if ("dvr".equals(projection)) {
      s.transferFunction = randomTf(view.hashCode(), 0.3);
    }
    return s;
  }

  /**
   * 1xNxN, Nx1xN, NxNx1, 1x1x1, 2x2x500 and an anisotropic volume with spacing (1e-2, 1, 1e2), the most anisotropic import accepts, and as
   * anisotropic at import's bounds (1e-9, 1e9):
   * nearest MIP exact, trilinear MIP within 1e-5 of the range, DVR within 1e-5, axis and oblique
   * views, orthographic and (oblique) perspective.
   */
  @Test
  void thinTinyLongAndAnisotropicVolumes() throws Exception {
    Object[][] cases = {
      {new int[] {1, 16, 16}, new double[] {1, 1, 1}, new int[] {5, 5, 5}},
      {new int[] {16, 1, 16}, new double[] {1, 1, 1}, new int[] {5, 5, 5}},
      {new int[] {16, 16, 1}, new double[] {1, 1, 1}, new int[] {5, 5, 5}},
      {new int[] {1, 1, 1}, new double[] {1, 1, 1}, new int[] {1, 1, 1}},
      {new int[] {2, 2, 500}, new double[] {1, 1, 1}, new int[] {2, 2, 37}},
      {new int[] {8, 6, 4}, new double[] {1e-2, 1, 1e2}, new int[] {3, 3, 3}},
      {new int[] {1, 12, 12}, new double[] {1e-2, 1, 1e2}, new int[] {1, 5, 5}},
      // the smallest and largest spacings import accepts
      {new int[] {8, 6, 4}, new double[] {1e-9, 1e-9, 1e-5}, new int[] {3, 3, 3}},
      {new int[] {8, 6, 4}, new double[] {1e9, 1e5, 1e9}, new int[] {3, 3, 3}},
    };
    String[] views = {"+x", "+y", "-z", "30,40", "200,-35", "45,35.26438968"};
    int seed = 0;
    double worstT = 0;
    double worstD = 0;
    for (Object[] c : cases) {
      int[] dims = (int[]) c[0];
      double[] sp = (double[]) c[1];
      Vol v = importVolume(ArraySource.randomFloat(dims, sp, 1000 + seed++, 0, 100), (int[]) c[2]);
      double range = Math.max(1e-30, v.meta.valueRange[1] - v.meta.valueRange[0]);
      for (String view : views) {
        boolean oblique = view.contains(",");
        for (boolean persp : "30,40".equals(view) ? new boolean[] {false, true} : new boolean[] {false}) {
          String what = java.util.Arrays.toString(dims) + " spacing " + java.util.Arrays.toString(sp) + " view " + view
              + (persp ? " perspective" : "");
          SceneSpec mip = scene("mip", "nearest", view, v, oblique);
          SceneSpec tri = scene("mip", "trilinear", view, v, oblique);
          SceneSpec dvr = scene("dvr", "trilinear", view, v, oblique);
          for (SceneSpec s : new SceneSpec[] {mip, tri, dvr}) {
            if (persp) {
              s.camera = "perspective";
              s.fov = 40;
            }
          }
          float[][] m = both(v, mip.build(), what + " nearest MIP");
          if (!oblique) {
            // axis views at native size: every pixel's ray crosses the volume
            assertTrue(m[0].length == 0 || Images.spread(m[0]) > 0 || dims[0] * dims[1] * dims[2] == 1
                || m[0].length == 1, what + ": image has structure");
          }
          assertEquals(0, Images.countDiff(m[0], m[1]), what + ": nearest MIP differs");
          float[][] t = both(v, tri.build(), what + " trilinear MIP");
          double errT = Images.maxAbsDiff(t[0], t[1]);
          assertTrue(errT <= REL_BOUND * range, what + ": trilinear MIP error " + errT);
          float[][] d = both(v, dvr.build(), what + " DVR");
          double errD = Images.maxAbsDiff(d[0], d[1]);
          assertTrue(errD <= DVR_BOUND, what + ": DVR error " + errD);
          worstT = Math.max(worstT, errT / range);
          worstD = Math.max(worstD, errD);
        }
      }
    }
    System.out.println("thin/tiny/long/anisotropic: trilinear MIP error up to " + worstT + " of the range, DVR up to " + worstD);
  }

  private static ArraySource floats(int[] dims, float[] values) {
    byte[] b = new byte[4 * values.length];
    for (int i = 0; i < values.length; i++) {
      DType.FLOAT32.put(b, i, values[i]);
    }
    return new ArraySource(dims, new double[] {1, 1, 1}, DType.FLOAT32, b);
  }

  private static float[] valuesOf(String kind, int n, long seed) {
    SplittableRandom r = new SplittableRandom(seed);
    float[] v = new float[n];
    for (int i = 0; i < n; i++) {
      switch (kind) {
        case "subnormal":
          v[i] = Float.intBitsToFloat(1 + r.nextInt((1 << 23) - 1));
          break;
        case "huge":
          v[i] = (float) ((2 * r.nextDouble() - 1) * 1e38);
          break;
        case "near-max":
          v[i] = (float) ((2 * r.nextDouble() - 1) * Float.MAX_VALUE);
          break;
        default:
          // log-uniform magnitudes from subnormal to 1e38, both signs
          v[i] = (float) ((r.nextBoolean() ? 1 : -1) * Math.pow(10, -45 + 83 * r.nextDouble()));
          break;
      }
    }
    return v;
  }

  /**
   * Float volumes whose values are all subnormal, span +-1e38, span +-Float.MAX_VALUE, or mix
   * magnitudes from subnormal to 1e38; and uint16 over its whole range. Nearest MIP and MinIP equal
   * the reference exactly; trilinear MIP and average within 1e-5 of the value range; DVR within
   * 1e-5; no NaN anywhere.
   */
  @Test
  void valueRangesFromSubnormalToHuge() throws Exception {
    int[] dims = {9, 8, 7};
    int n = dims[0] * dims[1] * dims[2];
    String[] kinds = {"subnormal", "huge", "near-max", "mixed", "uint16"};
    StringBuilder sb = new StringBuilder();
    for (String kind : kinds) {
      ArraySource src;
      if ("uint16".equals(kind)) {
        src = ArraySource.randomInt(dims, DType.UINT16, 7);
        DType.UINT16.put(src.bytes(), 0, 0);
        DType.UINT16.put(src.bytes(), n - 1, 65535);
      } else {
        src = floats(dims, valuesOf(kind, n, kind.hashCode()));
      }
      Vol v = importVolume(src, new int[] {4, 4, 4});
      double range = v.meta.valueRange[1] - v.meta.valueRange[0];
      assertTrue(range > 0 && Double.isFinite(range), kind + ": value range " + range);
      for (String view : new String[] {"+z", "-x", "30,40"}) {
        boolean oblique = view.contains(",");
        String what = kind + " view " + view;
        for (String p : new String[] {"mip", "minip"}) {
          float[][] m = both(v, scene(p, "nearest", view, v, oblique).build(), what + " nearest " + p);
          assertTrue(Images.spread(m[0]) > 0, what + ": image has structure");
          assertEquals(0, Images.countDiff(m[0], m[1]), what + ": nearest " + p + " differs");
        }
        for (String p : new String[] {"mip", "average"}) {
          // average sums samples scaled by a power of two (Compositing.sumScale), so even values
          // near FLT_MAX average without overflow
          float[][] t = both(v, scene(p, "trilinear", view, v, oblique).build(), what + " trilinear " + p, true);
          double err = Images.maxAbsDiff(t[0], t[1]);
          assertTrue(err <= REL_BOUND * range, what + ": trilinear " + p + " error " + err + " > " + REL_BOUND * range);
          sb.append(String.format(" [%s %s %s: %.2e of range]", kind, view, p, err / range));
        }
        float[][] d = both(v, scene("dvr", "trilinear", view, v, oblique).build(), what + " DVR");
        assertTrue(Images.spread(d[0]) > 0, what + ": DVR image has structure");
        double err = Images.maxAbsDiff(d[0], d[1]);
        assertTrue(err <= DVR_BOUND, what + ": DVR error " + err);
        sb.append(String.format(" [%s %s dvr: %.2e]", kind, view, err));
      }
    }
    System.out.println("value ranges:" + sb);
  }

  /**
   * A constant 3e38 volume in one brick: unscaled, the ray sum and the average's sum would overflow
   * float. The sums are scaled by a power of two (Compositing.sumScale), so the raw sums stay
   * finite; the average comes out as the value itself and the ray sum, 4.8e39 in truth, saturates at
   * FLT_MAX in the finished image.
   */
  @Test
  void overflowingSumsStayInfiniteNeverNaN() throws Exception {
    int[] dims = {4, 4, 16};
    float[] values = new float[dims[0] * dims[1] * dims[2]];
    java.util.Arrays.fill(values, 3e38f);
    Vol v = importVolume(floats(dims, values), new int[] {4, 4, 16});
    for (String p : new String[] {"average", "sum"}) {
      SceneSpec s = scene(p, "trilinear", "+z", v, false);
      float[] raw = InProcessRender.renderRaw(new Configuration(), v.dir, s.build(), 0, 16);
      int ch = "average".equals(p) ? 2 : 1;
      for (int i = 0; i < raw.length / ch; i++) {
        assertTrue(Float.isFinite(raw[ch * i]) && raw[ch * i] > 0, p + " pixel " + i + ": the scaled sum stays finite: " + raw[ch * i]);
      }
      float[] fin = InProcessRender.render(new Configuration(), v.dir, s.build(), 0, 16);
      assertFinite(fin, p + " finished");
      for (float f : fin) {
        if ("average".equals(p)) {
          assertEquals(3e38, f, 3e38 * 1e-6, "the average of a constant is the constant");
        } else {
          assertEquals(Float.MAX_VALUE, f, 0f, "a ray sum beyond float's range saturates");
        }
      }
    }
  }

  /** NaN, +Inf and -Inf in a float source fail the import with a message naming the voxel, leaving no output. */
  @Test
  void nonFiniteVoxelsAreRejectedAtImport() throws Exception {
    int[] dims = {5, 4, 3};
    Object[][] cases = {
      {new int[] {3, 1, 2}, Float.NaN, "NaN"},
      {new int[] {0, 0, 0}, Float.POSITIVE_INFINITY, "Infinity"},
      {new int[] {4, 3, 2}, Float.NEGATIVE_INFINITY, "-Infinity"},
      {new int[] {2, 0, 1}, Float.intBitsToFloat(0x7fc12345), "NaN"},
    };
    for (Object[] c : cases) {
      int[] at = (int[]) c[0];
      float[] values = new float[dims[0] * dims[1] * dims[2]];
      for (int i = 0; i < values.length; i++) {
        values[i] = i * 0.5f;
      }
      values[at[0] + dims[0] * (at[1] + dims[1] * at[2])] = (Float) c[1];
      Path out = tmp.resolve("bad" + (dirs++));
      VolumeFormatException e = assertThrows(VolumeFormatException.class,
          () -> new BrickImporter(new Configuration()).importVolume(floats(dims, values), new int[] {2, 2, 2}, 1,
              new org.apache.hadoop.fs.Path(out.toUri())));
      String voxel = "voxel (" + at[0] + "," + at[1] + "," + at[2] + ")";
      assertTrue(e.getMessage().contains(voxel), "message names " + voxel + ": " + e.getMessage());
      assertTrue(e.getMessage().contains((String) c[2]), "message names the value " + c[2] + ": " + e.getMessage());
      assertFalse(Files.exists(out), "a failed import leaves no output directory");
    }
  }

  /** The magnitudes every projection is checked at: subnormal, the smallest normal, around 2^64 (whose squares pass FLT_MAX), near FLT_MAX. */
  static final double[] MAGNITUDES = {1e-45, 1e-38, 1e19, 1e21, 3e38, Float.MAX_VALUE};

  /** {@code m (1 - 2 r / R)}: a sphere's radial ramp from m at the centre to -m at the corners, gradient 2 m / R a voxel. */
  private static ArraySource sphere(int[] dims, double m) {
    double r0 = 0;
    for (int a = 0; a < 3; a++) {
      r0 += Math.pow((dims[a] - 1) / 2.0, 2);
    }
    r0 = Math.sqrt(r0);
    float[] v = new float[dims[0] * dims[1] * dims[2]];
    for (int z = 0, i = 0; z < dims[2]; z++) {
      for (int y = 0; y < dims[1]; y++) {
        for (int x = 0; x < dims[0]; x++, i++) {
          double r = Math.sqrt(Math.pow(x - (dims[0] - 1) / 2.0, 2) + Math.pow(y - (dims[1] - 1) / 2.0, 2)
              + Math.pow(z - (dims[2] - 1) / 2.0, 2));
          v[i] = (float) (m * (1 - 2 * r / r0));
        }
      }
    }
    return floats(dims, v);
  }

  /**
   * Every projection against the reference on a sphere's radial ramp scaled to each of
   * {@link #MAGNITUDES}, in bricks, axis and oblique views, nearest and trilinear. Nearest MIP,
   * MinIP and slice exact; trilinear ones and averages within 1e-5 of the value range; ray sums within
   * 1e-5 of (largest |value| x diagonal), equal where both saturate at FLT_MAX; DVR within 1e-5 per
   * channel under a two-point ramp over the whole range (a span beyond FLT_MAX), post-classified and
   * pre-integrated (refused, naming the span, where the range lies outside what its float table
   * coordinates hold: 1e-45, 1e-38, 3e38, FLT_MAX), and the default transfer function; isosurfaces hit and miss alike, depth within 1e-4 of a step and shading within
   * 1e-4 of the reference (every pixel with nearest sampling; with trilinear, those whose samples
   * never come within float rounding of the iso value). Float holds subnormal values to 2^-149
   * absolute only, so every bound above also allows 4 of those units per sample (times the diagonal
   * for sums), and trilinear isosurfaces and DVR are only checked for finite images at 1e-45, where
   * the voxels are -1, 0 and 1 of those units, so that a trilinear sample's rounding is half the value
   * range (nearest ones are compared there as everywhere).
   */
  @Test
  void everyProjectionAgainstReferenceAtEveryMagnitude() throws Exception {
    int[] dims = {14, 13, 12};
    double diag = Math.sqrt(14 * 14 + 13 * 13 + 12 * 12);
    double sub = 4 * Float.MIN_VALUE;
    StringBuilder sb = new StringBuilder();
    java.util.List<String> failures = new java.util.ArrayList<>();
    for (double m : MAGNITUDES) {
      Vol v = importVolume(sphere(dims, m), new int[] {6, 6, 6}, 3);
      double range = v.meta.valueRange[1] - v.meta.valueRange[0];
      double maxAbs = Math.max(-v.meta.valueRange[0], v.meta.valueRange[1]);
      assertTrue(range > 0, m + ": value range " + range);
      for (String view : new String[] {"+z", "30,40"}) {
        boolean oblique = view.contains(",");
        for (String interp : new String[] {"nearest", "trilinear", "cubic"}) {
          String at = "magnitude " + m + " view " + view + " " + interp;
          for (String p : new String[] {"mip", "minip", "slice", "average", "sum"}) {
            SceneSpec s = scene(p, interp, view, v, oblique);
            float[][] r = bothOrFailure(v, s.build(), at + " " + p, failures);
            if (r == null) {
              continue;
            }
            double err = Images.maxAbsDiff(r[0], r[1]);
            // a cubic sample sums 64 taps, each rounded at subnormal magnitudes
            double subs = "cubic".equals(interp) ? 16 * sub : sub;
            double bound = "sum".equals(p) ? REL_BOUND * maxAbs * diag + subs * diag : REL_BOUND * range + subs;
            if ("nearest".equals(interp) && !"average".equals(p) && !"sum".equals(p)) {
              bound = 0;
            }
            assertTrue(Images.spread(r[0]) > 0, at + " " + p + ": image has structure");
            check(failures, err <= bound, at + " " + p + ": error " + err + " > " + bound);
            sb.append(String.format(" [%.0e %s %s %s: %.1e]", m, view, interp, p, err / (bound > 0 ? bound : 1)));
          }
          TransferFunction ramp = new TransferFunction();
          ramp.space = "normalized";
          ramp.points.add(new TransferFunction.Point(0, 0, 0.2, 1, 0));
          ramp.points.add(new TransferFunction.Point(1, 1, 0.8, 0, 0.4));
          TransferFunction preRamp = ramp.copy();
          preRamp.integration = TransferFunction.PREINTEGRATED;
          // cubic too: its samples overshoot the volume's range at the sphere's centre, past the table's ends
          TransferFunction[] tfs = {ramp, TransferFunction.defaultRamp(), preRamp};
          for (TransferFunction tf : tfs) {
            SceneSpec s = scene("dvr", interp, view, v, oblique);
            s.transferFunction = tf;
            if (tf == preRamp && !(range >= Scene.PRE_SPAN_MIN && range <= Scene.PRE_SPAN_MAX)) {
              // pre-integration's float table coordinates would overflow: refused before rendering
              IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
                  () -> InProcessRender.render(new Configuration(), v.dir, s.build(), 0, 16), at);
              assertTrue(e.getMessage().contains("span") && e.getMessage().contains("preintegrate"), e.getMessage());
              continue;
            }
            float[][] d = bothOrFailure(v, s.build(), at + " dvr", failures);
            if (d == null) {
              continue;
            }
            assertTrue(Images.spread(d[0]) > 0, at + " dvr: image has structure");
            double err = Images.maxAbsDiff(d[0], d[1]);
            // trilinear samples of voxels of -1, 0 and 1 times 2^-149 round to that grid, half the value range
            check(failures, err <= DVR_BOUND || (m < 1e-40 && !"nearest".equals(interp)), at + " dvr (" + tf.points.size() + " points, " + tf.integrationMode() + "): error " + err);
          }
          boolean shade = !(!"nearest".equals(interp) && m < 1e-40);
          sb.append(String.format(" [%.0e %s %s iso: %d hits]", m, view, interp,
              isoAgainstReference(v, interp, view, m, "cubic".equals(interp) ? 16 * sub : sub, shade, at, failures)));
        }
      }
    }
    System.out.println("magnitudes, error / bound:" + sb);
    assertTrue(failures.isEmpty(), failures.size() + " failures:\n" + String.join("\n", failures));
  }

  private static float[][] bothOrFailure(Vol v, Scene s, String what, java.util.List<String> failures) throws Exception {
    try {
      return both(v, s, what);
    } catch (AssertionError e) {
      failures.add(e.getMessage());
      return null;
    }
  }

  private static void check(java.util.List<String> failures, boolean ok, String what) {
    if (!ok) {
      failures.add(what);
    }
  }

  /** Isosurface at 0.3 m (a float) against the reference: hit and miss, depth, shading (when asked) on unambiguous pixels; returns the hits. */
  private static int isoAgainstReference(Vol v, String interp, String view, double m, double sub, boolean shade, String at,
      java.util.List<String> failures)
      throws Exception {
    SceneSpec s = scene("iso", interp, view, v, view.contains(","));
    s.iso = (double) Math.max(Float.MIN_VALUE, (float) (0.3 * m));
    Scene scene = s.build();
    ReferenceRenderer ref = new ReferenceRenderer(v.volume, v.meta, scene);
    float[] rawRef = ref.renderRaw(0);
    float[] margins = ref.isoMargins();
    int[] size = scene.imageSize(v.meta);
    int pixels = size[0] * size[1];
    float[] shadeRef = org.volmr.render.Compositing.finish(scene.projectionMode(), rawRef, pixels, scene, v.meta);
    float[] depthRef = org.volmr.render.Compositing.depth(rawRef, pixels);
    float[] shadeCl = InProcessRender.render(new Configuration(), v.dir, scene, 0, 16);
    float[] depthCl = InProcessRender.depth(new Configuration(), v.dir, scene, 0, 16);
    double range = v.meta.valueRange[1] - v.meta.valueRange[0];
    double dt = scene.worldStep(v.meta);
    boolean nearest = "nearest".equals(interp);
    int hits = 0;
    int lit = 0;
    for (int p = 0; p < pixels; p++) {
      // nearest samples are the voxels themselves in both, so every pixel counts; trilinear ones may
      // differ by float rounding, so a ray whose samples come that close to the iso value is ambiguous
      if (!nearest && margins[p] < 1e-4 * range + sub) {
        continue;
      }
      boolean hitRef = Float.isFinite(rawRef[2 * p]);
      if (hitRef != (depthCl[p] != 0)) {
        failures.add(at + " iso pixel " + p + ": hit/miss differs");
        continue;
      }
      if (hitRef) {
        hits++;
        check(failures, Math.abs(depthRef[p] - depthCl[p]) <= 1e-4 * dt, at + " iso pixel " + p + ": depth " + depthCl[p]
            + ", reference " + depthRef[p]);
        if (shade) {
          check(failures, Math.abs(shadeRef[p] - shadeCl[p]) <= 1e-4, at + " iso pixel " + p + ": shade " + shadeCl[p]
              + ", reference " + shadeRef[p]);
          lit += shadeCl[p] > org.volmr.render.LightModel.AMBIENT + 0.1 ? 1 : 0;
        }
      }
    }
    // at 1e-45 the surface is small (voxels of -1, 0 and 1 times 2^-149) and every trilinear ray ambiguous
    check(failures, hits > (m < 1e-40 ? 0 : pixels / 20) || (!nearest && m < 1e-40), at + " iso: the surface covers the image (" + hits + " hits)");
    if (shade) {
      check(failures, lit > hits / 4, at + " iso: hits are lit, not all ambient (" + lit + " of " + hits + ")");
    }
    return hits;
  }
}
