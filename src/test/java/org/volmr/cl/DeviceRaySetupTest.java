package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Path;
import java.util.Random;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.local.LocalRenderer;
import org.volmr.render.BrickRays;
import org.volmr.render.BrickRenderer;
import org.volmr.render.FrameGeometry;
import org.volmr.render.RenderKeys;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Scenes;
import org.volmr.testutil.TestMetas;
import org.volmr.testutil.TestVolumes;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * The device's ray set-up (raysetup.cl) gives the per-ray arrays the host's {@link BrickRays}
 * gives, bit for bit: start positions (double, and float where positions are float), sample
 * counts, end weights of integrals and end segments of pre-integration; over random volumes
 * (spacings that are powers of two and that are not, bricks far from the origin), orthographic
 * views, steps, ray casting and plane cutting, near and far clipping, and footprints and parts of
 * them. The neighbouring bricks' ranges then meet as the host's do, and the images are the same.
 */
class DeviceRaySetupTest {
  static ClContext cl;

  @BeforeAll
  static void device() {
    ClAssume.openClAvailable();
    cl = ClContext.shared("", "auto");
    org.junit.jupiter.api.Assumptions.assumeTrue(cl.supportsFp64(), "the device's ray set-up needs cl_khr_fp64");
  }

  @Test
  void deviceArraysAreTheHostsBitForBit() {
    Random rnd = new Random(20261217);
    java.util.Map<ClObjects.Kind, Long> before = ClObjects.snapshot();
    String[] projections = {"mip", "minip", "sum", "average", "dvr", "dvr-pre", "slice"};
    long rays = 0;
    long sampled = 0;
    int withEdges = 0;
    int midpoints = 0;
    int planes = 0;
    for (int k = 0; k < 60; k++) {
      boolean far = k % 5 == 4;
      // far: two million voxels along x in bricks of 100,000 (geometry only), the view on the middle ones
      int[] dims = far ? new int[] {2_000_000 + rnd.nextInt(1000), 40 + rnd.nextInt(30), 30 + rnd.nextInt(30)}
          : new int[] {20 + rnd.nextInt(60), 20 + rnd.nextInt(60), 20 + rnd.nextInt(60)};
      int edge = 8 + rnd.nextInt(25);
      double[] spacing = rnd.nextBoolean() ? new double[] {1, 0.5, 2}
          : new double[] {0.3 + rnd.nextDouble(), 0.3 + rnd.nextDouble(), 0.3 + rnd.nextDouble()};
      VolumeMeta meta = TestMetas.of(dims, new int[] {far ? 100_000 : edge, edge, edge}, spacing);
      String projection = projections[k % projections.length];
      SceneSpec s = new SceneSpec();
      s.projection = projection.startsWith("dvr") ? "dvr" : projection;
      // some cases look along an axis (directions with zero or tiny components: rays parallel to
      // faces and, two million voxels long, face parameters past long's range, which the
      // conversion to a lattice index saturates)
      String[] axes = {"0,0", "90,0", "180,0", "-90,0", "0,89"};
      s.view = k % 10 == 9 ? axes[(k / 10) % 5] : k % 8 == 7 ? axes[(k / 8) % 5]
          : (rnd.nextInt(360) - 180) + "," + (rnd.nextInt(170) - 85);
      s.width = 40 + rnd.nextInt(60);
      s.height = 40 + rnd.nextInt(60);
      s.step = new double[] {1, 0.5, 0.6, 0.37, 2}[rnd.nextInt(5)];
      s.algorithm = !projection.equals("slice") && rnd.nextInt(3) == 0 ? "planecut" : "raycast";
      if (far) {
        // a window of about 100 voxels on the volume's centre, a million voxels from the origin
        s.zoom = dims[0] / 100.0;
      }
      if (k % 10 == 3) {
        // a look-at camera along x with a y component of about -1e-18 or +1e-18: the y faces'
        // parameters pass long's range as lattice indices, which saturate (as Java's (long) does)
        double cy = 0.5;
        s.center = new double[] {dims[0] * spacing[0] / 2, cy, dims[2] * spacing[2] / 2};
        s.eye = new double[] {s.center[0] - 1000, cy + (k % 20 == 3 ? 1e-15 : -1e-15), s.center[2]};
        s.up = new double[] {0, 0, 1};
      }
      if (rnd.nextInt(3) == 0 && !projection.equals("slice")) {
        s.near = rnd.nextDouble() * 20;
      }
      if (projection.equals("dvr-pre")) {
        TransferFunction tf = new TransferFunction();
        tf.integration = TransferFunction.PREINTEGRATED;
        for (double v : new double[] {0, 0.5, 1}) {
          TransferFunction.Point p = new TransferFunction.Point();
          p.value = v;
          p.color = new double[] {v, 0.5, 1 - v};
          p.opacity = 0.1 * v;
          tf.points.add(p);
        }
        s.transferFunction = tf;
      }
      Scene scene = s.build();
      FrameGeometry g = new FrameGeometry(scene, 0, meta);
      planes += g.planeCutting() ? 1 : 0;
      for (boolean fp64 : new boolean[] {true, false}) {
        try (ClBrickKernel kernel = new ClBrickKernel(cl, BrickRenderer.kernelSpec(scene, meta), fp64).deviceRays(true)) {
          assertTrue(kernel.setsUpRays(), "an orthographic " + projection + " kernel sets up its rays on the device");
          for (BrickInfo b : meta.bricks) {
            int[] fp = BrickRays.footprint(g, b);
            if (fp[2] == 0) {
              continue;
            }
            // the whole footprint, or a part of it (a chunk: the rays are the pixels', whatever the rectangle)
            int[] r = rnd.nextInt(4) == 0 ? new int[] {fp[0] + rnd.nextInt(fp[2]), fp[1] + rnd.nextInt(fp[3]), 0, 0} : fp;
            if (r != fp) {
              r[2] = 1 + rnd.nextInt(fp[0] + fp[2] - r[0]);
              r[3] = 1 + rnd.nextInt(fp[1] + fp[3] - r[1]);
            }
            BrickRays host = configured(new BrickRays(), scene, meta).compute(g, b, r[0], r[1], r[2], r[3]);
            BrickRays dev = configured(new BrickRays(), scene, meta).setUpOnDevice(true).compute(g, b, r[0], r[1], r[2], r[3]);
            BrickRays plain = lattice(new BrickRays(), scene, meta).compute(g, b, r[0], r[1], r[2], r[3]);
            assertFalse(host.onDevice());
            assertTrue(dev.onDevice());
            DeviceRaySetup.DeviceRays got = kernel.deviceSetUpForTest(dev);
            double[] pos = got.positions();
            int[] count = got.counts();
            float[] edges = got.edges();
            String what = projection + " case " + k + (fp64 ? " double" : " float") + " positions, view " + (s.eye != null ? "look-at along x" : s.view) + ", step " + s.step
                + ", " + s.algorithm + ", near " + s.near + ", brick " + b.index;
            int n = host.rays();
            assertEquals(n, dev.rays(), what);
            assertEquals(host.samples(), dev.samples(), what + ": the lattice's samples");
            for (int i = 0; i < n; i++) {
              assertEquals(host.counts()[i], count[i], what + " ray " + i + ": count");
              midpoints += host.counts()[i] > 0 && plain.counts()[i] == 0 ? 1 : 0;
              for (int a = 0; a < 3; a++) {
                double want = fp64 ? host.positions()[3 * i + a] : (float) host.positions()[3 * i + a];
                assertEquals(Double.doubleToLongBits(want), Double.doubleToLongBits(pos[3 * i + a]),
                    what + " ray " + i + ": position " + a + " " + want + " against " + pos[3 * i + a]);
              }
              if (host.hasEdgeWeights()) {
                for (int a = 0; a < 2; a++) {
                  float want = (float) host.edges()[2 * i + a];
                  assertEquals(Float.floatToIntBits(want), Float.floatToIntBits(edges[2 * i + a]),
                      what + " ray " + i + ": end " + a + " " + want + " against " + edges[2 * i + a]);
                  withEdges += want != 0 ? 1 : 0;
                }
              }
            }
            rays += n;
            sampled += host.samples();
          }
        }
      }
    }
    // (programs stay in the context's cache)
    for (ClObjects.Kind kind : new ClObjects.Kind[] {ClObjects.Kind.MEM, ClObjects.Kind.KERNEL, ClObjects.Kind.QUEUE}) {
      assertEquals(before.get(kind), ClObjects.live(kind), kind + ": the kernels released all they made, the set-up's included");
    }
    // the cases reached what they are meant to: many rays, samples, end values, plane cutting
    assertTrue(rays > 200_000, rays + " rays compared");
    assertTrue(sampled > 1_000_000, sampled + " samples");
    assertTrue(withEdges > 10_000, withEdges + " non-zero end values");
    assertTrue(planes > 5, planes + " plane-cutting cases");
    assertTrue(midpoints > 20, midpoints + " short chords' midpoint samples");
  }

  /** Rays configured as BrickRenderer configures them: end weights or segments, and short chords' midpoints. */
  private static BrickRays configured(BrickRays r, Scene scene, VolumeMeta meta) {
    return lattice(r, scene, meta).shortChords(Scene.boxLo(meta), Scene.boxHi(meta));
  }

  /** As {@link #configured}, without short chords' midpoints: the lattice's samples alone. */
  private static BrickRays lattice(BrickRays r, Scene scene, VolumeMeta meta) {
    if (scene.preIntegrated()) {
      r.segmentEdges(Scene.boxLo(meta), Scene.boxHi(meta));
    } else if (scene.projectionMode().integrates()) {
      r.weightEdges(Scene.boxLo(meta), Scene.boxHi(meta));
    }
    return r;
  }

  /**
   * Whole renders (the render core's streaming, chunked footprints, packets or one ray per work-item, skipping) with the
   * rays set up on the device and on the host: the same image bits, fragments and samples, in
   * every orthographic projection the device sets up, ray casting and plane cutting.
   */
  @Test
  void rendersWithDeviceRaysAreTheHostsBitForBit(@TempDir Path tmp) throws IOException {
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("ball").toUri());
    TestVolumes.importNoisyBall(dir, new int[] {29, 33, 26}, new double[] {0.9, 1, 1.25}, new double[] {13, 17, 12}, 12, 17, 11);
    int cases = 0;
    for (String proj : new String[] {"mip", "minip", "average", "sum", "dvr", "dvr-pre", "slice"}) {
      for (String algorithm : proj.equals("slice") ? new String[] {"raycast"} : new String[] {"raycast", "planecut"}) {
        // {rays per launch, packet}: one launch or chunks, the CPU's packets (auto) or one ray per
        // work-item (what GPUs run)
        for (String[] v : new String[][] {{"" + RenderKeys.MAX_RAYS_LIMIT, "auto"}, {"150", "auto"}, {"150", "0"}}) {
          int maxRays = Integer.parseInt(v[0]);
          SceneSpec s = Scenes.spec(proj.startsWith("dvr") ? "dvr" : proj, "trilinear", "orthographic", "31,-17", 0.7, 61, 53);
          s.algorithm = algorithm;
          if (proj.startsWith("dvr")) {
            s.transferFunction = Scenes.normalizedTf(new double[] {0.0, 0, 0, 0, 0}, new double[] {0.2, 0, 0, 0, 0},
                new double[] {0.6, 1.0, 0.6, 0.2, 0.08}, new double[] {1.0, 1, 1, 1, 0.5});
            if (proj.equals("dvr-pre")) {
              s.transferFunction.integration = TransferFunction.PREINTEGRATED;
            }
          }
          Scene scene = s.build();
          LocalRenderer.Frame[] f = new LocalRenderer.Frame[2];
          for (int k = 0; k < 2; k++) {
            Configuration conf = new Configuration();
            conf.set(ClKeys.DEVICE_RAYS.key(), k == 0 ? "false" : "true");
            conf.setInt(RenderKeys.MAX_RAYS_PER_LAUNCH.key(), maxRays);
            conf.setInt(ClKeys.PACKET_SKIP_RENDERS.key(), 1);
            conf.set(ClKeys.PACKET.key(), v[1]);
            f[k] = new LocalRenderer(conf, dir).renderFrame(scene, 0, 8);
          }
          String what = proj + " " + algorithm + ", at most " + maxRays + " rays per launch, packet " + v[1];
          assertTrue(f[0].fragments > 0 && f[0].latticeSamples > 1000, what + ": the ball is in view");
          assertArrayEquals(f[0].raw, f[1].raw, what + ": the image");
          assertEquals(f[0].fragments, f[1].fragments, what + ": fragments");
          assertEquals(f[0].latticeSamples, f[1].latticeSamples, what + ": lattice samples");
          assertEquals(f[0].samplesTaken, f[1].samplesTaken, what + ": samples taken");
          cases++;
        }
      }
    }
    assertEquals(39, cases);
  }

  @Test
  void badSettingsAreRefused() {
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> ClKeys.deviceRays(k -> ClKeys.DEVICE_RAYS.key().equals(k) ? "yes" : null));
    assertEquals("volmr.cl.device-rays must be auto, true or false, got 'yes'", e.getMessage());
    assertEquals(null, ClKeys.deviceRays(k -> null), "auto by default");
    assertEquals(Boolean.TRUE, ClKeys.deviceRays(k -> ClKeys.DEVICE_RAYS.key().equals(k) ? " True" : null));
    try (ClBrickKernel k = new ClBrickKernel(cl, BrickRenderer.kernelSpec(new SceneSpec().build(),
        TestMetas.of(new int[] {8, 8, 8}, new int[] {8, 8, 8}, new double[] {1, 1, 1})), true)) {
      assertEquals(!cl.isCpu(), k.setsUpRays(), "auto: on the device for GPUs and accelerators, on the host for CPU devices");
    }
  }

  @Test
  void perspectiveAndIsosurfaceRaysStayOnTheHostAndHostArraysAreRefusedForDeviceRays() {
    VolumeMeta meta = TestMetas.of(new int[] {30, 30, 30}, new int[] {16, 16, 16}, new double[] {1, 1, 1});
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.camera = "perspective";
    s.width = 32;
    s.height = 32;
    Scene persp = s.build();
    FrameGeometry g = new FrameGeometry(persp, 0, meta);
    BrickRays r = new BrickRays().setUpOnDevice(true).compute(g, meta.bricks.get(0));
    assertFalse(r.onDevice(), "per-ray steps: the host sets perspective rays up");
    try (ClBrickKernel k = new ClBrickKernel(cl, BrickRenderer.kernelSpec(persp, meta), true).deviceRays(true)) {
      assertFalse(k.setsUpRays());
    }
    s.camera = "orthographic";
    s.projection = "iso";
    s.iso = 0.5;
    Scene iso = s.build();
    BrickRays ri = new BrickRays().trackPrevious(Scene.boxLo(meta), Scene.boxHi(meta)).setUpOnDevice(true)
        .compute(new FrameGeometry(iso, 0, meta), meta.bricks.get(0));
    assertFalse(ri.onDevice(), "isosurface depths: the host sets those rays up");
    s.projection = "mip";
    Scene mip = s.build();
    BrickRays d = new BrickRays().setUpOnDevice(true).compute(new FrameGeometry(mip, 0, meta), meta.bricks.get(0));
    assertTrue(d.onDevice());
    assertThrows(IllegalStateException.class, d::positions);
    assertThrows(IllegalStateException.class, d::counts);
    assertThrows(IllegalStateException.class, d::samples, "no counts given back yet");
    try (ClBrickKernel k = new ClBrickKernel(cl, BrickRenderer.kernelSpec(mip, meta), true).deviceRays(false)) {
      assertFalse(k.setsUpRays());
      int[] sd = meta.bricks.get(0).storedSize;
      k.load(new float[sd[0] * sd[1] * sd[2]], sd);
      IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
          () -> k.render(d, new float[d.rays()], new int[d.rays()]));
      assertTrue(e.getMessage().startsWith("rays left to the device's set-up, which this kernel does not do"), e.getMessage());
    }
  }
}
