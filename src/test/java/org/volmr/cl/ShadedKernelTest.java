package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import java.util.SplittableRandom;
import java.util.function.IntFunction;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.ShadingParams;
import org.volmr.scene.TransferFunction;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Images;
import org.volmr.testutil.InProcessRender;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;

/**
 * Shaded DVR and gradient opacity, the one-ray and the packet kernels against the double-precision reference
 * (org.volmr.scene.Shading's rule): random smooth volumes, random views, anisotropic spacing, random
 * lights (grazing ones included) and coefficients, nearest, trilinear and cubic samples, random
 * brickings. Stated bound: {@link #BOUND} (colour and opacity units), early termination off. And a
 * constant volume (no gradient anywhere), a ramp whose world gradient the spacing sets, and a
 * volume and its negation (both sides of every surface) checked against what the rule says.
 */
class ShadedKernelTest {
  /** Largest difference from the reference, colour and opacity units. */
  static final double BOUND = 2e-5;

  @TempDir
  static Path tmp;

  @BeforeAll
  static void needOpenCl() {
    ClAssume.openClAvailable();
  }

  private record Case(org.apache.hadoop.fs.Path dir, Volume volume, VolumeMeta meta, SceneSpec scene, int tile) {}

  /** A float32 volume of value {@code f(i)} at voxel index i (x fastest), imported with {@code ghost}. */
  private static Case volume(String name, int[] dims, double[] sp, IntFunction<Double> f, int brick, int ghost)
      throws Exception {
    int n = dims[0] * dims[1] * dims[2];
    byte[] b = new byte[4 * n];
    for (int i = 0; i < n; i++) {
      DType.FLOAT32.put(b, i, f.apply(i));
    }
    Configuration conf = new Configuration();
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve(name).toUri());
    new BrickImporter(conf).importVolume(new ArraySource(dims, sp, DType.FLOAT32, b), new int[] {brick, brick, brick}, ghost,
        dir);
    return new Case(dir, VolumeStore.readVolume(conf, dir), VolumeStore.readMeta(conf, dir), null, 0);
  }

  /** A smooth random field: a sum of a few random waves over the voxel index, values about -2..2. */
  private static IntFunction<Double> waves(int[] dims, SplittableRandom r) {
    double[][] k = new double[3][4];
    for (double[] w : k) {
      for (int a = 0; a < 4; a++) {
        w[a] = a < 3 ? (r.nextDouble() - 0.5) * 1.2 : r.nextDouble() * 6.3;
      }
    }
    return i -> {
      int x = i % dims[0];
      int y = (i / dims[0]) % dims[1];
      int z = i / (dims[0] * dims[1]);
      double v = 0;
      for (double[] w : k) {
        v += Math.sin(w[0] * x + w[1] * y + w[2] * z + w[3]);
      }
      return v;
    };
  }

  private static Case randomCase(long seed, String interpolation, boolean shade, boolean gradientOpacity) throws Exception {
    SplittableRandom r = new SplittableRandom(seed);
    int[] dims = {18 + r.nextInt(16), 18 + r.nextInt(16), 18 + r.nextInt(16)};
    double[] sp = {0.5 + r.nextDouble() * 1.5, 0.5 + r.nextDouble() * 1.5, 0.5 + r.nextDouble() * 1.5};
    int ghost = "cubic".equals(interpolation) ? 3 : 2;
    Case v = volume("w" + seed + interpolation + shade + gradientOpacity, dims, sp, waves(dims, r), 5 + r.nextInt(12), ghost);
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = interpolation;
    s.view = (r.nextDouble() * 360) + "," + (r.nextDouble() * 170 - 85);
    s.width = 24 + r.nextInt(24);
    s.height = 24 + r.nextInt(24);
    s.step = 0.3 + r.nextDouble();
    s.ertThreshold = 1.0;
    TransferFunction tf = new TransferFunction();
    tf.space = "normalized";
    int n = 2 + r.nextInt(4);
    double x = 0.2 * r.nextDouble();
    for (int i = 0; i < n; i++) {
      tf.points.add(new TransferFunction.Point(x, r.nextDouble(), r.nextDouble(), r.nextDouble(), 0.4 * r.nextDouble()));
      x += (1 - x) * r.nextDouble();
    }
    tf.unitDistance = 0.5 + r.nextDouble();
    if (gradientOpacity) {
      tf.gradientOpacity = new java.util.ArrayList<>();
      double g = 0;
      for (int i = 0; i < 3; i++) {
        tf.gradientOpacity.add(new TransferFunction.GradientPoint(g, r.nextDouble()));
        g += 0.3 * r.nextDouble() + 0.01;
      }
    }
    s.transferFunction = tf;
    if (shade) {
      s.shade = true;
      s.shading = new ShadingParams();
      s.shading.ambient = r.nextDouble() * 0.3;
      s.shading.diffuse = 0.3 + r.nextDouble() * 0.7;
      s.shading.specular = r.nextDouble() * 0.6;
      s.shading.specularPower = 1 + r.nextDouble() * 60;
      // one case in three grazing: the light across the view, at the view's side
      s.light = seed % 3 == 0 ? new double[] {r.nextBoolean() ? 90 : -90, 0}
          : new double[] {r.nextDouble() * 180 - 90, r.nextDouble() * 180 - 90};
    }
    return new Case(v.dir, v.volume, v.meta, s, 8 + r.nextInt(40));
  }

  /** The case's kernel image against the reference, one ray per work-item and in packets of 8 and 16 (cubic: no packets). */
  private static double check(Case c, String what) throws Exception {
    float[] ref = new ReferenceRenderer(c.volume, c.meta, c.scene.build()).renderRaw(0);
    assertTrue(Images.spread(ref) > 0.05, what + ": the reference image has structure");
    double worst = 0;
    for (String packet : new String[] {"0", "8", "16"}) {
      Configuration conf = new Configuration();
      conf.set(ClKeys.PACKET.key(), packet);
      float[] cl = InProcessRender.renderRaw(conf, c.dir, c.scene.build(), 0, c.tile);
      double err = Images.maxAbsDiff(ref, cl);
      assertTrue(err <= BOUND, what + ", packet " + packet + ": error " + err + " > " + BOUND + " (view " + c.scene.view + ")");
      worst = Math.max(worst, err);
    }
    return worst;
  }

  @Test
  void shadedDvrMatchesTheReference() throws Exception {
    double worst = 0;
    for (String interp : new String[] {"nearest", "trilinear", "cubic"}) {
      for (int i = 0; i < 4; i++) {
        worst = Math.max(worst, check(randomCase(100 + i + 10 * interp.length(), interp, true, false), interp + " case " + i));
      }
    }
    System.out.println("shaded DVR: largest error " + worst);
  }

  @Test
  void gradientOpacityMatchesTheReference() throws Exception {
    double worst = 0;
    for (String interp : new String[] {"nearest", "trilinear", "cubic"}) {
      for (int i = 0; i < 3; i++) {
        boolean shade = i == 2;
        worst = Math.max(worst, check(randomCase(300 + i + 10 * interp.length(), interp, shade, true),
            interp + " case " + i + (shade ? " shaded" : "")));
      }
    }
    System.out.println("gradient opacity: largest error " + worst);
  }

  /** No gradient anywhere: every sample is ambient + diffuse times its colour, the kernel as the reference. */
  @Test
  void aConstantVolumeIsAmbientPlusDiffuse() throws Exception {
    int[] dims = {14, 12, 10};
    Case v = volume("constant", dims, new double[] {1, 1.5, 0.7}, i -> 0.25, 5, 2);
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.view = "30,20";
    s.ertThreshold = 1.0;
    s.transferFunction = new TransferFunction();
    s.transferFunction.points.add(new TransferFunction.Point(0, 0.8, 0.4, 0.2, 0.05));
    SceneSpec flat = s.copy();
    s.shade = true;
    s.shading = new ShadingParams();
    s.shading.ambient = 0.2;
    s.shading.diffuse = 0.5;
    s.shading.specular = 0.9;
    s.light = new double[] {70, 10};
    float[] ref = new ReferenceRenderer(v.volume, v.meta, s.build()).renderRaw(0);
    float[] cl = InProcessRender.renderRaw(new Configuration(), v.dir, s.build(), 0, 16);
    float[] unlit = new ReferenceRenderer(v.volume, v.meta, flat.build()).renderRaw(0);
    assertTrue(Images.maxAbsDiff(ref, cl) <= BOUND, "kernel vs reference " + Images.maxAbsDiff(ref, cl));
    int covered = 0;
    for (int p = 0; p < unlit.length; p += 4) {
      for (int c = 0; c < 3; c++) {
        assertEquals(0.7 * unlit[p + c], ref[p + c], 1e-6, "pixel " + p / 4 + " channel " + c + ": (0.2 + 0.5) x unlit");
      }
      assertEquals(unlit[p + 3], ref[p + 3], 0, "opacity unchanged");
      covered += unlit[p + 3] > 0 ? 1 : 0;
    }
    assertTrue(covered > 50, "the volume covers pixels");
  }

  /**
   * A ramp of one value per voxel along x: its world gradient is 1 / spacing x. A gradient opacity
   * of 0 below 0.75 and 1 from 0.8 keeps it with spacing 1 and hides it with spacing 2.
   */
  @Test
  void gradientOpacityIsInWorldUnits() throws Exception {
    int[] dims = {16, 12, 10};
    for (double sx : new double[] {1, 2}) {
      Case v = volume("ramp" + sx, dims, new double[] {sx, 1, 1}, i -> (double) (i % dims[0]), 6, 2);
      SceneSpec s = new SceneSpec();
      s.projection = "dvr";
      s.view = "+z";
      s.ertThreshold = 1.0;
      s.transferFunction = new TransferFunction();
      s.transferFunction.points.add(new TransferFunction.Point(0, 1, 1, 1, 0.2));
      s.transferFunction.gradientOpacity = java.util.List.of(new TransferFunction.GradientPoint(0.75, 0),
          new TransferFunction.GradientPoint(0.8, 1));
      float[] ref = new ReferenceRenderer(v.volume, v.meta, s.build()).renderRaw(0);
      float[] cl = InProcessRender.renderRaw(new Configuration(), v.dir, s.build(), 0, 16);
      assertTrue(Images.maxAbsDiff(ref, cl) <= BOUND, "spacing " + sx + ": kernel vs reference " + Images.maxAbsDiff(ref, cl));
      // the opacity of the middle pixel (raw images are premultiplied RGBA)
      int w = 16;
      int centre = (6 * w + 8) * 4 + 3;
      if (sx == 1) {
        assertTrue(cl[centre] > 0.5, "spacing 1: gradient 1 per world unit, opaque, got " + cl[centre]);
      } else {
        assertEquals(0, cl[centre], 0, "spacing 2: gradient 0.5 per world unit, hidden");
      }
    }
  }

  /** A volume and its negation (every gradient reversed) look alike lit: both sides of a surface are lit. */
  @Test
  void bothSidesOfASurfaceAreLit() throws Exception {
    int[] dims = {20, 18, 16};
    IntFunction<Double> f = waves(dims, new SplittableRandom(7));
    Case pos = volume("pos", dims, new double[] {1, 1, 1}, f, 7, 2);
    Case neg = volume("neg", dims, new double[] {1, 1, 1}, i -> 3 - f.apply(i), 7, 2);
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.view = "20,35";
    s.ertThreshold = 1.0;
    s.shade = true;
    s.light = new double[] {40, 25};
    s.transferFunction = new TransferFunction();
    s.transferFunction.points.add(new TransferFunction.Point(0.5, 0.9, 0.6, 0.3, 0.3));
    SceneSpec m = s.copy();
    // the negated volume's values: v' = 3 - v, so the same colour at the same place
    m.transferFunction.points.set(0, new TransferFunction.Point(2.5, 0.9, 0.6, 0.3, 0.3));
    float[] a = InProcessRender.render(new Configuration(), pos.dir, s.build(), 0, 16);
    float[] b = InProcessRender.render(new Configuration(), neg.dir, m.build(), 0, 16);
    float[] ra = new ReferenceRenderer(pos.volume, pos.meta, s.build()).render(0);
    assertTrue(Images.spread(ra) > 0.05, "the image has structure");
    assertTrue(Images.maxAbsDiff(ra, a) <= BOUND, "kernel vs reference " + Images.maxAbsDiff(ra, a));
    assertTrue(Images.maxAbsDiff(a, b) <= BOUND, "a volume and its negation: " + Images.maxAbsDiff(a, b));
    System.out.println("both sides: kernel vs reference " + Images.maxAbsDiff(ra, a) + ", volume vs negation "
        + Images.maxAbsDiff(a, b));
  }

  /** A smooth ball of radius {@code radius} voxels at the centre of a cube of {@code n} voxels: about 1 inside, 0 outside. */
  private static Case ball(String name, int n, double radius) throws Exception {
    return volume(name, new int[] {n, n, n}, new double[] {1, 1, 1}, i -> {
      double c = (n - 1) / 2.0;
      double x = i % n - c;
      double y = (i / n) % n - c;
      double z = i / (n * n) - c;
      return 1 / (1 + Math.exp((Math.sqrt(x * x + y * y + z * z) - radius) / 1.5));
    }, 11, 2);
  }

  /** An opaque white surface at the ball's half value, lit diffusely (no specular), seen along +z. */
  private static SceneSpec litBall(double[] light) {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.view = "+z";
    s.ertThreshold = 1.0;
    s.shade = true;
    s.shading = new ShadingParams();
    s.shading.ambient = 0.1;
    s.shading.diffuse = 0.9;
    s.shading.specular = 0.0;
    s.light = light;
    s.transferFunction = new TransferFunction();
    s.transferFunction.points.add(new TransferFunction.Point(0.45, 1, 1, 1, 0));
    s.transferFunction.points.add(new TransferFunction.Point(0.5, 1, 1, 1, 1));
    return s;
  }

  /**
   * The headlight lights a ball's centre brightest, its silhouette dimly; a light turned to the
   * view's right (azimuth 60) or up (elevation 60) moves the brightest pixel of the middle row
   * right, or of the middle column up, by about sin 60 of the radius.
   */
  @Test
  void aBallIsLitWhereItFacesTheLight() throws Exception {
    int n = 41;
    double radius = 14;
    Case v = ball("ball", n, radius);
    int c = n / 2;
    float[] head = InProcessRender.render(new Configuration(), v.dir, litBall(null).build(), 0, 16);
    float[] ref = new ReferenceRenderer(v.volume, v.meta, litBall(null).build()).render(0);
    assertTrue(Images.maxAbsDiff(ref, head) <= BOUND, "kernel vs reference " + Images.maxAbsDiff(ref, head));
    double centre = head[3 * (c * n + c)];
    double rim = head[3 * (c * n + c + 12)];
    assertTrue(centre > 0.95, "the centre faces the headlight: " + centre);
    assertTrue(rim < 0.7 && rim > 0.1, "near the silhouette the surface turns away: " + rim);
    float[] right = InProcessRender.render(new Configuration(), v.dir, litBall(new double[] {60, 0}).build(), 0, 16);
    int best = brightest(right, n, c, true);
    assertTrue(Math.abs(best - (c + radius * Math.sin(Math.toRadians(60)))) <= 2.5, "light to the right: brightest column " + best);
    float[] up = InProcessRender.render(new Configuration(), v.dir, litBall(new double[] {0, 60}).build(), 0, 16);
    int top = brightest(up, n, c, false);
    assertTrue(Math.abs(top - (c - radius * Math.sin(Math.toRadians(60)))) <= 2.5, "light from above: brightest row " + top);
  }

  /** The brightest pixel's column along the middle row ({@code alongRow}) or its row along the middle column. */
  private static int brightest(float[] img, int n, int c, boolean alongRow) {
    int best = -1;
    double max = -1;
    for (int k = 0; k < n; k++) {
      double v = img[3 * (alongRow ? c * n + k : k * n + c)];
      if (v > max) {
        max = v;
        best = k;
      }
    }
    return best;
  }

  /** The light turns with the camera: each frame of an orbit lit as the reference lights it, bricks resident across frames. */
  @Test
  void eachFrameOfAnOrbitHasItsOwnLight() throws Exception {
    Case v = ball("orbit-ball", 29, 10);
    SceneSpec s = litBall(new double[] {60, 20});
    s.view = "10,15";
    s.frames = 3;
    s.orbit = 180;
    s.ertThreshold = 1.0;
    s.shading.specular = 0.4;
    org.volmr.scene.Scene scene = s.build();
    ReferenceRenderer ref = new ReferenceRenderer(v.volume, v.meta, scene);
    try (org.volmr.local.LocalRenderer.Sequence seq = new org.volmr.local.LocalRenderer(new Configuration(), v.dir)
        .sequence(scene, 16)) {
      for (int f = 0; f < 3; f++) {
        float[] want = ref.renderRaw(f);
        float[] got = seq.render(f).raw;
        assertTrue(Images.maxAbsDiff(want, got) <= BOUND, "frame " + f + ": " + Images.maxAbsDiff(want, got));
      }
    }
  }
}
