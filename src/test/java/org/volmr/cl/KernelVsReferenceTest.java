package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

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
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;
import org.volmr.store.VolumeStore;
import org.volmr.scene.SceneSpec;

/**
 * The OpenCL kernels against the double-precision reference on random volumes, random cameras,
 * random brickings and random transfer functions. Bounds: nearest MIP exact; trilinear MIP within
 * 1e-5 of the value range; DVR within 1e-5 (colour units) with early termination off and within
 * 1 - threshold + 1e-5 with it on; the same bounds on jittered lattices.
 */
class KernelVsReferenceTest {
  static final double MIP_BOUND = 1e-5;
  static final double DVR_BOUND = 1e-5;
  static final int CASES = 6;

  @TempDir
  static Path tmp;

  @BeforeAll
  static void needOpenCl() {
    ClAssume.openClAvailable();
  }

  private static final class Case {
    org.apache.hadoop.fs.Path dir;
    Volume volume;
    VolumeMeta meta;
    SceneSpec scene;
    int tile;
  }

  private static Case randomCase(long seed, String projection, String interpolation) throws Exception {
    SplittableRandom r = new SplittableRandom(seed);
    int[] dims = {20 + r.nextInt(24), 20 + r.nextInt(24), 20 + r.nextInt(24)};
    double[] sp = {0.6 + r.nextDouble(), 0.6 + r.nextDouble(), 0.6 + r.nextDouble()};
    Configuration conf = new Configuration();
    Case c = new Case();
    c.dir = new org.apache.hadoop.fs.Path(tmp.resolve("v" + seed + projection + interpolation).toUri());
    int brick = 5 + r.nextInt(20);
    int ghost = "cubic".equals(interpolation) ? 2 : 1;
    new BrickImporter(conf).importVolume(ArraySource.randomFloat(dims, sp, seed, -50, 150), new int[] {brick, brick, brick}, ghost,
        c.dir);
    c.meta = VolumeStore.readMeta(conf, c.dir);
    c.volume = VolumeStore.readVolume(conf, c.dir);
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.interpolation = interpolation;
    s.view = (r.nextDouble() * 360) + "," + (r.nextDouble() * 170 - 85);
    s.width = 24 + r.nextInt(30);
    s.height = 24 + r.nextInt(30);
    s.step = 0.3 + r.nextDouble();
    s.ertThreshold = 1.0;
    if ("dvr".equals(projection)) {
      TransferFunction tf = new TransferFunction();
      tf.space = "normalized";
      int n = 2 + r.nextInt(5);
      double v = 0;
      for (int i = 0; i < n; i++) {
        tf.points.add(new TransferFunction.Point(v, r.nextDouble(), r.nextDouble(), r.nextDouble(), 0.3 * r.nextDouble()));
        v += r.nextDouble() / n;
      }
      tf.unitDistance = 0.5 + r.nextDouble();
      s.transferFunction = tf;
    }
    c.scene = s;
    c.tile = 8 + r.nextInt(40);
    return c;
  }

  @Test
  void nearestMipIsExact() throws Exception {
    assertNearestExact("mip", 100);
  }

  @Test
  void nearestMinipIsExact() throws Exception {
    assertNearestExact("minip", 500);
  }

  /** Nearest sampling picks the same voxels as the reference: the images are equal bit for bit. */
  private static void assertNearestExact(String projection, long seed) throws Exception {
    for (int i = 0; i < CASES; i++) {
      Case c = randomCase(seed + i, projection, "nearest");
      float[] ref = new ReferenceRenderer(c.volume, c.meta, c.scene.build()).render(0);
      float[] cl = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
      assertTrue(Images.spread(ref) > 10, "reference image has structure");
      assertEquals(0, Images.countDiff(ref, cl), "case " + i + " view " + c.scene.view + ": nearest " + projection + " differs");
    }
  }

  @Test
  void trilinearMipWithinBound() throws Exception {
    for (int i = 0; i < CASES; i++) {
      Case c = randomCase(200 + i, "mip", "trilinear");
      float[] ref = new ReferenceRenderer(c.volume, c.meta, c.scene.build()).render(0);
      float[] cl = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
      double range = c.meta.valueRange[1] - c.meta.valueRange[0];
      double err = Images.maxAbsDiff(ref, cl);
      assertTrue(Images.spread(ref) > 10, "reference image has structure");
      assertTrue(err <= MIP_BOUND * range, "case " + i + ": trilinear MIP error " + err + " > " + MIP_BOUND * range);
    }
  }

  @Test
  void trilinearMinipAverageAndSumWithinBound() throws Exception {
    for (int i = 0; i < CASES; i++) {
      for (String p : new String[] {"minip", "average", "sum"}) {
        Case c = randomCase(600 + i, p, "trilinear");
        float[] ref = new ReferenceRenderer(c.volume, c.meta, c.scene.build()).render(0);
        float[] cl = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
        double range = c.meta.valueRange[1] - c.meta.valueRange[0];
        // a ray sum is a value times a length: bound relative to the largest |value| times the longest ray
        double scale = "sum".equals(p) ? maxAbs(c.meta) * diagonal(c.meta) : range;
        double err = Images.maxAbsDiff(ref, cl);
        assertTrue(Images.spread(ref) > 1e-3 * scale, p + " reference image has structure");
        assertTrue(err <= MIP_BOUND * scale, "case " + i + " " + p + ": error " + err + " > " + MIP_BOUND * scale);
      }
    }
  }

  @Test
  void slicesMatchReferenceOrthographicAndPerspective() throws Exception {
    for (int i = 0; i < 4; i++) {
      for (String interp : new String[] {"nearest", "trilinear"}) {
        Case c = randomCase(1200 + i + ("nearest".equals(interp) ? 0 : 50), "slice", interp);
        c.scene.slice = (i - 1.5) * 2.0;
        if (i >= 2) {
          perspective(c, 1300 + i, i == 3);
        }
        float[] ref = new ReferenceRenderer(c.volume, c.meta, c.scene.build()).render(0);
        float[] cl = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
        assertTrue(Images.spread(ref) > 10, "reference slice has structure");
        double range = c.meta.valueRange[1] - c.meta.valueRange[0];
        if ("nearest".equals(interp)) {
          assertEquals(0, Images.countDiff(ref, cl), "case " + i + ": nearest slice differs");
        } else {
          double err = Images.maxAbsDiff(ref, cl);
          assertTrue(err <= MIP_BOUND * range, "case " + i + ": trilinear slice error " + err);
        }
      }
    }
  }

  /** A +z slice at native size through the centre of an odd-depth volume is its middle z-plane, voxel for voxel. */
  @Test
  void axisSliceIsTheMiddlePlane() throws Exception {
    int[] dims = {19, 14, 23};
    Configuration conf = new Configuration();
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("slice-axis").toUri());
    new BrickImporter(conf).importVolume(ArraySource.randomFloat(dims, new double[] {1, 1, 1}, 77, 0, 1000), new int[] {6, 6, 6}, 1, dir);
    Volume v = VolumeStore.readVolume(conf, dir);
    for (int dz : new int[] {0, 3, -5}) {
      SceneSpec s = new SceneSpec();
      s.projection = "slice";
      s.interpolation = "trilinear";
      s.view = "+z";
      s.slice = dz;
      float[] img = InProcessRender.render(conf, dir, s.build(), 0, 8);
      for (int y = 0; y < dims[1]; y++) {
        for (int x = 0; x < dims[0]; x++) {
          assertEquals(v.get(x, y, 11 + dz), img[y * dims[0] + x], 0f, "slice offset " + dz + " at (" + x + "," + y + ")");
        }
      }
    }
  }

  /**
   * Isosurfaces against the reference on the Marschner-Lobb signal (many curved crossings), random
   * views, orthographic and perspective, ray casting and plane cutting, the last two cases on
   * jittered lattices (the search for the crossing). Stated bound: outside
   * ambiguous rays (a sample within 1e-4 of the value range of the iso value, where float and double
   * may see different crossings) hit and miss agree, depth is within 1e-4 of a step and shading
   * within 1e-4.
   */
  @Test
  void isosurfaceMatchesReference() throws Exception {
    int checked = 0;
    for (int i = 0; i < 8; i++) {
      SplittableRandom r = new SplittableRandom(1400 + i);
      int[] dims = {24 + r.nextInt(16), 24 + r.nextInt(16), 24 + r.nextInt(16)};
      Configuration conf = new Configuration();
      org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("iso" + i).toUri());
      int brick = 6 + r.nextInt(14);
      new BrickImporter(conf).importVolume(org.volmr.volume.VolumeGenerator.source(
          org.volmr.volume.VolumeGenerator.Shape.MARSCHNER_LOBB, dims, org.volmr.volume.DType.FLOAT32, 1),
          new int[] {brick, brick, brick}, 2, dir);
      VolumeMeta meta = VolumeStore.readMeta(conf, dir);
      SceneSpec s = new SceneSpec();
      s.projection = "iso";
      s.iso = 0.3 + 0.4 * r.nextDouble();
      s.interpolation = i % 3 == 2 ? "nearest" : "trilinear";
      s.view = (r.nextDouble() * 360) + "," + (r.nextDouble() * 170 - 85);
      s.width = 40;
      s.height = 36;
      s.step = 0.3 + 0.7 * r.nextDouble();
      s.algorithm = i % 2 == 0 ? "raycast" : "planecut";
      s.jitter = i >= 6;
      s.jitterSeed = i;
      if (i >= 3 && i != 6) {
        Case c = new Case();
        c.meta = meta;
        c.scene = s;
        perspective(c, 1500 + i, i == 5);
      }
      ReferenceRenderer ref = new ReferenceRenderer(VolumeStore.readVolume(conf, dir), meta, s.build());
      float[] rawRef = ref.renderRaw(0);
      float[] margins = ref.isoMargins();
      float[] shadeRef = org.volmr.render.Compositing.finish(s.build().projectionMode(), rawRef, 40 * 36, s.build(), meta);
      float[] depthRef = org.volmr.render.Compositing.depth(rawRef, 40 * 36);
      float[] shadeCl = InProcessRender.render(conf, dir, s.build(), 0, 16);
      float[] depthCl = InProcessRender.depth(conf, dir, s.build(), 0, 16);
      double range = meta.valueRange[1] - meta.valueRange[0];
      double dt = s.build().worldStep(meta);
      int hits = 0;
      for (int p = 0; p < shadeRef.length; p++) {
        if (margins[p] < 1e-4 * range) {
          continue;
        }
        checked++;
        boolean hitRef = Float.isFinite(rawRef[2 * p]);
        assertEquals(hitRef, depthCl[p] != 0, "case " + i + " pixel " + p + ": hit/miss differs");
        if (hitRef) {
          hits++;
          assertEquals(depthRef[p], depthCl[p], 1e-4 * dt, "case " + i + " pixel " + p + ": depth");
          assertEquals(shadeRef[p], shadeCl[p], 1e-4, "case " + i + " pixel " + p + ": shade");
        }
      }
      assertTrue(hits > 50, "case " + i + ": the surface covers the image (" + hits + " hits)");
    }
    assertTrue(checked > 8 * 40 * 36 * 0.9, "most pixels are unambiguous: " + checked);
  }

  private static double maxAbs(VolumeMeta m) {
    return Math.max(Math.abs(m.valueRange[0]), Math.abs(m.valueRange[1]));
  }

  private static double diagonal(VolumeMeta m) {
    double d = 0;
    for (int a = 0; a < 3; a++) {
      d += Math.pow(m.dims[a] * m.spacing[a], 2);
    }
    return Math.sqrt(d);
  }

  /** A perspective look-at camera, eye outside the volume or (inside = true) within a brick. */
  private static void perspective(Case c, long seed, boolean inside) {
    SplittableRandom r = new SplittableRandom(seed);
    double[] ext = new double[3];
    double[] ctr = new double[3];
    for (int a = 0; a < 3; a++) {
      ext[a] = c.meta.dims[a] * c.meta.spacing[a];
      ctr[a] = (c.meta.dims[a] - 1) * 0.5 * c.meta.spacing[a];
    }
    double[] eye = new double[3];
    double[] target = new double[3];
    for (int a = 0; a < 3; a++) {
      eye[a] = inside ? ctr[a] + (r.nextDouble() - 0.5) * 0.6 * ext[a] : ctr[a] + (r.nextBoolean() ? 1 : -1) * (0.8 + r.nextDouble()) * ext[a];
      target[a] = ctr[a] + (r.nextDouble() - 0.5) * 0.4 * ext[a];
    }
    c.scene.camera = "perspective";
    c.scene.fov = 25 + 60 * r.nextDouble();
    c.scene.eye = eye;
    c.scene.center = target;
  }

  @Test
  void perspectiveMatchesReferenceEyeOutsideAndInside() throws Exception {
    for (int i = 0; i < 4; i++) {
      for (String alg : new String[] {"raycast", "planecut"}) {
        boolean inside = i % 2 == 1;
        long salt = "planecut".equals(alg) ? 50 : 0;
        Case mip = randomCase(700 + i + salt, "mip", "nearest");
        perspective(mip, 800 + i, inside);
        mip.scene.algorithm = alg;
        float[] ref = new ReferenceRenderer(mip.volume, mip.meta, mip.scene.build()).render(0);
        float[] cl = InProcessRender.render(new Configuration(), mip.dir, mip.scene.build(), 0, mip.tile);
        assertTrue(Images.spread(ref) > 10, "reference image has structure");
        assertEquals(0, Images.countDiff(ref, cl), alg + " case " + i + " inside=" + inside + ": perspective nearest MIP differs");

        Case dvr = randomCase(900 + i + salt, "dvr", "trilinear");
        perspective(dvr, 1000 + i, inside);
        dvr.scene.algorithm = alg;
        float[] refD = new ReferenceRenderer(dvr.volume, dvr.meta, dvr.scene.build()).render(0);
        float[] clD = InProcessRender.render(new Configuration(), dvr.dir, dvr.scene.build(), 0, dvr.tile);
        double err = Images.maxAbsDiff(refD, clD);
        assertTrue(Images.spread(refD) > 0.02, "reference image has structure");
        assertTrue(err <= DVR_BOUND, alg + " case " + i + " inside=" + inside + ": perspective DVR error " + err);
      }
    }
  }

  @Test
  void planeCuttingEqualsRayCastingForOrthographicViews() throws Exception {
    for (int i = 0; i < 3; i++) {
      for (String p : new String[] {"mip", "dvr", "sum"}) {
        Case c = randomCase(1100 + i, p, "trilinear");
        float[] ray = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
        c.scene.algorithm = "planecut";
        float[] planes = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
        assertTrue(Images.spread(ray) > 0, "image has structure");
        assertEquals(0, Images.countDiff(ray, planes), p + " case " + i + ": plane cutting differs from ray casting");
      }
    }
  }

  @Test
  void cubicWithinBound() throws Exception {
    for (int i = 0; i < 4; i++) {
      for (String p : new String[] {"mip", "dvr", "sum"}) {
        Case c = randomCase(1600 + i, p, "cubic");
        if (i >= 2) {
          perspective(c, 1700 + i, i == 3);
        }
        float[] ref = new ReferenceRenderer(c.volume, c.meta, c.scene.build()).render(0);
        float[] cl = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
        double range = c.meta.valueRange[1] - c.meta.valueRange[0];
        double scale = "dvr".equals(p) ? 1 : "sum".equals(p) ? maxAbs(c.meta) * diagonal(c.meta) : range;
        double err = Images.maxAbsDiff(ref, cl);
        assertTrue(Images.spread(ref) > 1e-3 * scale, p + " reference image has structure");
        assertTrue(err <= 1e-5 * scale, "case " + i + " " + p + ": cubic error " + err + " > " + 1e-5 * scale);
      }
    }
  }

  /**
   * Voxels read through an OpenCL 3D image and the device's sampler. Stated bound: trilinear within
   * 4e-3 of the value range (GPUs interpolate with 8-bit fixed-point weights; PoCL in float comes far
   * closer); nearest equal except where a sample lies within float rounding of a voxel boundary (the
   * sampler takes float coordinates), at most 0.5 % of pixels.
   */
  @Test
  void imageSamplerWithinItsBound() throws Exception {
    ClContext cl = ClContext.shared("", "auto");
    org.junit.jupiter.api.Assumptions.assumeTrue(cl.supportsImages(), "device " + cl + " has no image support");
    for (int i = 0; i < 4; i++) {
      for (String interp : new String[] {"trilinear", "nearest"}) {
        Case c = randomCase(1800 + i + ("nearest".equals(interp) ? 50 : 0), i % 2 == 0 ? "mip" : "dvr", interp);
        c.scene.sampler = "image";
        float[] ref = new ReferenceRenderer(c.volume, c.meta, c.scene.build()).render(0);
        float[] img = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
        double scale = "dvr".equals(c.scene.projection) ? 1 : c.meta.valueRange[1] - c.meta.valueRange[0];
        if ("trilinear".equals(interp)) {
          double err = Images.maxAbsDiff(ref, img);
          assertTrue(err <= 4e-3 * scale, "case " + i + ": image sampler error " + err + " > " + 4e-3 * scale);
        } else {
          int off = 0;
          for (int p = 0; p < ref.length; p++) {
            if (Math.abs(ref[p] - img[p]) > 1e-5 * scale) {
              off++;
            }
          }
          assertTrue(off <= ref.length / 200, "case " + i + ": " + off + " of " + ref.length + " values differ");
        }
      }
    }
  }

  @Test
  void dvrWithinBound() throws Exception {
    for (int i = 0; i < CASES; i++) {
      Case c = randomCase(300 + i, "dvr", i % 2 == 0 ? "trilinear" : "nearest");
      float[] ref = new ReferenceRenderer(c.volume, c.meta, c.scene.build()).render(0);
      float[] cl = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
      double err = Images.maxAbsDiff(ref, cl);
      assertTrue(Images.spread(ref) > 0.05, "reference image has structure");
      assertTrue(err <= DVR_BOUND, "case " + i + ": DVR error " + err + " > " + DVR_BOUND);
    }
  }

  @Test
  void dvrWithEarlyTerminationWithinItsBound() throws Exception {
    for (int i = 0; i < 3; i++) {
      Case c = randomCase(400 + i, "dvr", "trilinear");
      c.scene.ertThreshold = 0.95;
      for (TransferFunction.Point p : c.scene.transferFunction.points) {
        p.opacity = Math.min(1, p.opacity * 3);
      }
      float[] ref = new ReferenceRenderer(c.volume, c.meta, c.scene.build()).render(0);
      float[] cl = InProcessRender.render(new Configuration(), c.dir, c.scene.build(), 0, c.tile);
      double err = Images.maxAbsDiff(ref, cl);
      double bound = (1 - c.scene.ertThreshold) + DVR_BOUND;
      assertTrue(err <= bound, "case " + i + ": DVR with ERT error " + err + " > " + bound);
    }
  }

  /**
   * The bench's sparse vessels (96^3, bricks of 48, cell ranges stored), where packets leap runs of
   * empty cells and blocks: nearest MIP and MinIP (of the negated vessels) exact, trilinear MIP and
   * DVR (with early termination off and on) within their bounds, in packets of 8 and 16 rays and
   * one ray per work-item, three views.
   */
  @Test
  void sparseVesselsWithLeapsMatchReference() throws Exception {
    int[] d = {96, 96, 96};
    byte[] b = new byte[4 * d[0] * d[1] * d[2]];
    try (org.volmr.volume.VolumeSource src = org.volmr.volume.VolumeGenerator.source(
        org.volmr.volume.VolumeGenerator.Shape.VESSELS, d, org.volmr.volume.DType.FLOAT32, 3)) {
      src.readSlices(d[2], b, 0);
    }
    byte[] neg = new byte[b.length];
    for (int i = 0; i < b.length / 4; i++) {
      org.volmr.volume.DType.FLOAT32.put(neg, i, -org.volmr.volume.DType.FLOAT32.get(b, i));
    }
    Configuration conf = new Configuration();
    org.apache.hadoop.fs.Path[] dirs = new org.apache.hadoop.fs.Path[2];
    for (int k = 0; k < 2; k++) {
      dirs[k] = new org.apache.hadoop.fs.Path(tmp.resolve(k == 0 ? "vessels" : "vessels-negated").toUri());
      new BrickImporter(conf).importVolume(new ArraySource(d, new double[] {1, 1, 1}, org.volmr.volume.DType.FLOAT32,
          k == 0 ? b : neg), new int[] {48, 48, 48}, 1, dirs[k]);
    }
    int cases = 0;
    for (String mode : new String[] {"mip-nearest", "minip-nearest", "mip", "dvr", "dvr-ert"}) {
      org.apache.hadoop.fs.Path dir = mode.startsWith("minip") ? dirs[1] : dirs[0];
      VolumeMeta meta = VolumeStore.readMeta(conf, dir);
      Volume volume = VolumeStore.readVolume(conf, dir);
      for (String view : new String[] {"30,25", "-113,-47", "+x"}) {
        for (String packet : new String[] {"0", "8", "16"}) {
          SceneSpec s = new SceneSpec();
          s.projection = mode.startsWith("dvr") ? "dvr" : mode.substring(0, mode.indexOf('-') < 0 ? mode.length() : mode.indexOf('-'));
          s.interpolation = mode.endsWith("nearest") ? "nearest" : "trilinear";
          s.view = view;
          s.width = 64;
          s.height = 64;
          s.step = 1;
          s.ertThreshold = "dvr-ert".equals(mode) ? 0.95 : 1.0;
          if (s.projection.equals("dvr")) {
            TransferFunction tf = new TransferFunction();
            tf.space = "normalized";
            tf.points.add(new TransferFunction.Point(0.0, 0, 0, 0, 0));
            tf.points.add(new TransferFunction.Point(0.3, 0, 0, 0, 0));
            tf.points.add(new TransferFunction.Point(0.6, 0.8, 0.5, 0.3, 0.2));
            tf.points.add(new TransferFunction.Point(1.0, 1, 1, 1, 0.9));
            s.transferFunction = tf;
          }
          Configuration c = new Configuration();
          c.set(ClKeys.PACKET.key(), packet);
          String what = mode + " view " + view + " packet " + packet;
          float[] ref = new ReferenceRenderer(volume, meta, s.build()).render(0);
          float[] cl = InProcessRender.render(c, dir, s.build(), 0, 32);
          double err = Images.maxAbsDiff(ref, cl);
          if (mode.endsWith("nearest")) {
            assertEquals(0, Images.countDiff(ref, cl), what + ": nearest differs");
          } else if ("mip".equals(mode)) {
            double range = meta.valueRange[1] - meta.valueRange[0];
            assertTrue(err <= MIP_BOUND * range, what + ": error " + err + " > " + MIP_BOUND * range);
          } else {
            double bound = (1 - s.ertThreshold) + DVR_BOUND;
            assertTrue(Images.spread(ref) > 0.05, what + ": reference image has structure");
            assertTrue(err <= bound, what + ": error " + err + " > " + bound);
          }
          cases++;
        }
      }
    }
    assertEquals(45, cases);
  }

  /**
   * Jittered lattices ({@code jitter}: each ray its own offset, FrameGeometry.ray) through the
   * kernels against the reference on the same lattices, orthographic and perspective, ray casting
   * and plane cutting: nearest MIP exact, trilinear sums within the sums' bound, DVR within
   * {@link #DVR_BOUND}. Each jittered reference differs from the unjittered one by far more than
   * the bound, so kernels that left a ray on the frame's lattice would fail.
   */
  @Test
  void jitteredLatticesMatchReference() throws Exception {
    for (int i = 0; i < 4; i++) {
      boolean persp = i % 2 == 1;
      String alg = i >= 2 ? "planecut" : "raycast";
      String what = (persp ? "perspective" : "orthographic") + " " + alg + " case " + i;

      Case mip = randomCase(1100 + i, "mip", "nearest");
      jitter(mip, persp, alg, 1200 + i);
      float[] ref = new ReferenceRenderer(mip.volume, mip.meta, mip.scene.build()).render(0);
      float[] cl = InProcessRender.render(new Configuration(), mip.dir, mip.scene.build(), 0, mip.tile);
      mip.scene.jitter = false;
      float[] plain = new ReferenceRenderer(mip.volume, mip.meta, mip.scene.build()).render(0);
      assertTrue(Images.spread(ref) > 10, what + ": reference image has structure");
      assertTrue(Images.countDiff(ref, plain) > 5, what + ": jitter changes the nearest MIP ("
          + Images.countDiff(ref, plain) + " pixels)");
      assertEquals(0, Images.countDiff(ref, cl), what + ": jittered nearest MIP differs");

      Case sum = randomCase(1300 + i, "sum", "trilinear");
      jitter(sum, persp, alg, 1400 + i);
      ref = new ReferenceRenderer(sum.volume, sum.meta, sum.scene.build()).render(0);
      cl = InProcessRender.render(new Configuration(), sum.dir, sum.scene.build(), 0, sum.tile);
      sum.scene.jitter = false;
      plain = new ReferenceRenderer(sum.volume, sum.meta, sum.scene.build()).render(0);
      double scale = maxAbs(sum.meta) * diagonal(sum.meta);
      double err = Images.maxAbsDiff(ref, cl);
      assertTrue(Images.maxAbsDiff(ref, plain) > 10 * MIP_BOUND * scale, what + ": jitter changes the sum by only "
          + Images.maxAbsDiff(ref, plain));
      assertTrue(err <= MIP_BOUND * scale, what + ": jittered sum error " + err + " > " + MIP_BOUND * scale);

      Case dvr = randomCase(1500 + i, "dvr", "trilinear");
      jitter(dvr, persp, alg, 1600 + i);
      ref = new ReferenceRenderer(dvr.volume, dvr.meta, dvr.scene.build()).render(0);
      cl = InProcessRender.render(new Configuration(), dvr.dir, dvr.scene.build(), 0, dvr.tile);
      dvr.scene.jitter = false;
      plain = new ReferenceRenderer(dvr.volume, dvr.meta, dvr.scene.build()).render(0);
      err = Images.maxAbsDiff(ref, cl);
      assertTrue(Images.spread(ref) > 0.02, what + ": reference image has structure");
      assertTrue(Images.maxAbsDiff(ref, plain) > 10 * DVR_BOUND, what + ": jitter changes DVR by only "
          + Images.maxAbsDiff(ref, plain));
      assertTrue(err <= DVR_BOUND, what + ": jittered DVR error " + err + " > " + DVR_BOUND);
    }
  }

  /** Turns on the jitter of case {@code c} (seed drawn from {@code seed}), with a perspective camera outside the volume or not. */
  private static void jitter(Case c, boolean persp, String algorithm, long seed) {
    if (persp) {
      perspective(c, seed, false);
    }
    c.scene.algorithm = algorithm;
    c.scene.jitter = true;
    c.scene.jitterSeed = new SplittableRandom(seed).nextInt(Integer.MAX_VALUE);
  }
}
