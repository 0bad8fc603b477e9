package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotEquals;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.HashSet;
import java.util.Set;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.scene.Camera;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.InProcessRender;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * The jittered lattice ({@link FrameGeometry#jittered}, {@link FrameGeometry#ray}): each ray's
 * offset is a documented integer hash of (column, row, frame, seed) in [0, 1), its own lattice
 * keeps the end weights exact (a constant volume's ray sum is the chord, kernels and reference),
 * unjittered scenes keep the frame's one lattice, and jittered rays are set up on the host.
 */
class JitterLatticeTest {
  private static final VolumeMeta META = TestMetas.of(new int[] {13, 11, 9}, new int[] {5, 4, 3}, new double[] {0.8, 1.1, 1.3});

  /** The hash's values pinned, as an independent implementation of its documented steps gives them. */
  @Test
  void offsetsAreTheDocumentedHash() {
    assertEquals(1167743916529920L * 0x1p-53, FrameGeometry.jitterOffset(0, 0, 0, 0), 0);
    assertEquals(1488610488974510L * 0x1p-53, FrameGeometry.jitterOffset(1, 0, 0, 0), 0);
    assertEquals(7667852325583471L * 0x1p-53, FrameGeometry.jitterOffset(0, 1, 0, 0), 0);
    assertEquals(7379942997291785L * 0x1p-53, FrameGeometry.jitterOffset(0, 0, 1, 0), 0);
    assertEquals(7969478176095689L * 0x1p-53, FrameGeometry.jitterOffset(0, 0, 0, 1), 0);
    assertEquals(430254864341908L * 0x1p-53, FrameGeometry.jitterOffset(255, 17, 3, Integer.MAX_VALUE), 0);
  }

  @Test
  void offsetsLieInTheUnitIntervalReproduciblyAndDifferBetweenPixelsFramesAndSeeds() {
    Set<Double> seen = new HashSet<>();
    double sum = 0;
    int n = 0;
    for (int row = 0; row < 200; row++) {
      for (int col = 0; col < 200; col++) {
        double j = FrameGeometry.jitterOffset(col, row, 0, 0);
        assertTrue(j >= 0 && j < 1, "offset " + j + " at " + col + "," + row);
        assertEquals(j, FrameGeometry.jitterOffset(col, row, 0, 0), 0, "reproducible");
        seen.add(j);
        sum += j;
        n++;
      }
    }
    assertEquals(n, seen.size(), "every pixel its own offset");
    assertEquals(0.5, sum / n, 0.01, "offsets spread over [0, 1)");
    Set<Double> frames = new HashSet<>();
    Set<Double> seeds = new HashSet<>();
    for (int k = 0; k < 1000; k++) {
      frames.add(FrameGeometry.jitterOffset(7, 5, k, 0));
      seeds.add(FrameGeometry.jitterOffset(7, 5, 0, k));
    }
    assertEquals(1000, frames.size(), "frames give different offsets");
    assertEquals(1000, seeds.size(), "seeds give different offsets");
    // swapping column and row, or pixel and frame, changes the offset
    assertNotEquals(FrameGeometry.jitterOffset(3, 4, 0, 0), FrameGeometry.jitterOffset(4, 3, 0, 0));
    assertNotEquals(FrameGeometry.jitterOffset(3, 0, 0, 0), FrameGeometry.jitterOffset(0, 0, 3, 0));
  }

  private static Scene scene(String projection, boolean jitter, int seed, String camera, String algorithm) {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.view = "31,17";
    s.width = 40;
    s.height = 30;
    s.step = 0.7;
    s.jitter = jitter;
    s.jitterSeed = seed;
    s.camera = camera;
    s.algorithm = algorithm;
    if ("perspective".equals(camera)) {
      s.fov = 50;
    }
    return s.build();
  }

  @Test
  void eachRayTakesTheFramesLatticeMovedOnByItsOffset() {
    Scene sc = scene("sum", true, 12345, "orthographic", "raycast");
    FrameGeometry frame = new FrameGeometry(sc, 3, META);
    FrameGeometry plain = new FrameGeometry(scene("sum", false, 0, "orthographic", "raycast"), 3, META);
    assertTrue(frame.isJittered());
    assertEquals(3, frame.jitterFrame());
    assertEquals(12345, frame.jitterSeed());
    assertEquals(plain.t0(), frame.t0(), 0, "the frame's base is the unjittered one");
    double[] d = frame.camera().dir();
    for (int row = 0; row < 30; row++) {
      for (int col = 0; col < 40; col++) {
        FrameGeometry ray = frame.ray(col, row);
        double j = FrameGeometry.jitterOffset(col, row, 3, 12345);
        assertEquals(frame.t0() + j * frame.dt(), ray.t0(), 0, "index 0 moved on by j steps");
        assertEquals(ray.t0() + 5 * frame.dt(), ray.t(d, 5), 0);
        assertFalse(ray.isJittered(), "a ray's lattice is its own");
      }
    }
    assertSame(plain, plain.ray(4, 5), "an unjittered frame keeps one lattice for all rays");
    // slices have one plane: the scene's jitter does not reach their lattice
    FrameGeometry slice = new FrameGeometry(scene("slice", true, 0, "orthographic", "raycast"), 0, META);
    assertFalse(slice.isJittered());
    assertSame(slice, slice.ray(1, 1));
  }

  /**
   * On every jittered ray, orthographic and perspective, ray casting and plane cutting, the first
   * sample lies within one step past the entry, the last within one step before the exit, and the
   * weights (1 per sample plus the two end weights) times the step add up to the chord.
   */
  @Test
  void jitteredEndWeightsAddUpToTheChord() {
    double[] lo = Scene.boxLo(META);
    double[] hi = Scene.boxHi(META);
    int checked = 0;
    for (String camera : new String[] {"orthographic", "perspective"}) {
      for (String alg : new String[] {"raycast", "planecut"}) {
        for (int frame = 0; frame < 3; frame++) {
          FrameGeometry g = new FrameGeometry(scene("sum", true, frame * 7, camera, alg), frame, META);
          Camera cam = g.camera();
          double[] o = new double[3];
          double[] d = new double[3];
          long[] range = new long[2];
          double[] chord = new double[2];
          double[] w = new double[2];
          for (int row = 0; row < cam.pixelsY(); row++) {
            for (int col = 0; col < cam.pixelsX(); col++) {
              cam.rayOrigin(col, row, o);
              cam.rayDirection(col, row, d);
              FrameGeometry ray = g.ray(col, row);
              if ((ray.rangeAndChord(o, d, lo, hi, range, chord) & 3) != 3) {
                continue;
              }
              double st = ray.step(d);
              double first = ray.t(d, range[0]);
              double last = ray.t(d, range[1] - 1);
              String at = camera + " " + alg + " frame " + frame + " pixel " + col + "," + row;
              assertTrue(first >= chord[0] - 1e-12 && first - st < chord[0] + 1e-12, at + ": first sample within a step of the entry");
              assertTrue(last <= chord[1] + 1e-12 && last + st > chord[1] - 1e-12, at + ": last sample within a step of the exit");
              ray.edgeWeights(d, range, chord, w);
              double len = chord[1] - chord[0];
              double weighted = ((range[1] - range[0]) + w[0] + w[1]) * st;
              assertEquals(len, weighted, 1e-12 * (1 + len), at + ": weights add up to the chord");
              checked++;
            }
          }
        }
      }
    }
    assertTrue(checked > 2000, "rays checked: " + checked);
  }

  /** The jitter of the lattice really moves the samples: rays sample where the unjittered lattice does not. */
  @Test
  void jitterMovesTheSamples() {
    FrameGeometry g = new FrameGeometry(scene("mip", true, 0, "orthographic", "raycast"), 0, META);
    FrameGeometry plain = new FrameGeometry(scene("mip", false, 0, "orthographic", "raycast"), 0, META);
    int moved = 0;
    for (int col = 0; col < 40; col++) {
      double frac = (g.ray(col, 0).t0() - plain.t0()) / plain.dt();
      if (frac > 0.01 && frac < 0.99) {
        moved++;
      }
    }
    assertTrue(moved > 30, "rays moved by a fraction of a step: " + moved + " of 40");
  }

  /** Jittered rays are set up on the host (the device's ray set-up knows one lattice per frame). */
  @Test
  void jitteredRaysAreSetUpOnTheHost() {
    BrickInfo b = META.bricks.get(META.bricks.size() / 2);
    FrameGeometry plain = new FrameGeometry(scene("mip", false, 0, "orthographic", "raycast"), 0, META);
    FrameGeometry jit = new FrameGeometry(scene("mip", true, 0, "orthographic", "raycast"), 0, META);
    BrickRays rays = new BrickRays().setUpOnDevice(true);
    assertTrue(rays.compute(plain, b).onDevice(), "unjittered orthographic rays go to the device");
    assertFalse(rays.compute(jit, b).onDevice(), "jittered rays stay on the host");
    // and the host's start positions are those of each ray's own lattice
    BrickRays host = new BrickRays().compute(jit, b);
    BrickRays hostPlain = new BrickRays().compute(plain, b);
    int differ = 0;
    for (int i = 0; i < host.rays(); i++) {
      if (host.counts()[i] > 0 && hostPlain.counts()[i] > 0 && host.positions()[3 * i] != hostPlain.positions()[3 * i]) {
        differ++;
      }
    }
    assertTrue(differ > host.rays() / 4, "jittered start positions differ from the plain lattice's: " + differ + " of " + host.rays());
  }

  /**
   * A constant volume's jittered ray sum is its chord times the value at every ray with a sample,
   * through the kernels (bricks of 8, so rays cross several) and the reference alike, orthographic
   * and perspective, at steps that do and do not divide the chord: the end weights stay exact.
   */
  @Test
  void constantVolumeJitteredRaySumIsTheChord(@TempDir java.nio.file.Path tmp) throws Exception {
    ClAssume.openClAvailable();
    int n = 20;
    float c = 3.0f;
    byte[] b = new byte[4 * n * n * n];
    for (int i = 0; i < n * n * n; i++) {
      DType.FLOAT32.put(b, i, c);
    }
    Configuration conf = new Configuration();
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("const").toUri());
    VolumeMeta meta = new BrickImporter(conf).importVolume(new ArraySource(new int[] {n, n, n}, new double[] {1, 1, 1},
        DType.FLOAT32, b), new int[] {8, 8, 8}, 1, dir);
    Volume volume = VolumeStore.readVolume(conf, dir);
    int checked = 0;
    for (String camera : new String[] {"orthographic", "perspective"}) {
      for (double step : new double[] {2.3, 1, 0.37}) {
        SceneSpec s = new SceneSpec();
        s.projection = "sum";
        s.view = "30,20";
        s.camera = camera;
        s.width = 24;
        s.height = 24;
        s.step = step;
        s.jitter = true;
        s.jitterSeed = 41;
        Scene sc = s.build();
        float[] kernel = InProcessRender.render(conf, dir, sc, 0, 8);
        float[] ref = new ReferenceRenderer(volume, meta, sc).render(0);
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
            int p = row * cam.pixelsX() + col;
            if ((g.ray(col, row).rangeAndChord(o, d, Scene.boxLo(meta), Scene.boxHi(meta), range, chord) & 3) != 3) {
              continue;
            }
            double want = c * (chord[1] - chord[0]);
            String at = camera + " step " + step + " pixel " + col + "," + row;
            assertEquals(want, kernel[p], 2e-6 * want + 1e-6, at + ": kernel's ray sum against the chord");
            assertEquals(want, ref[p], 2e-6 * want + 1e-6, at + ": reference's ray sum against the chord");
            checked++;
          }
        }
      }
    }
    assertTrue(checked > 1500, "rays checked: " + checked);
  }
}
