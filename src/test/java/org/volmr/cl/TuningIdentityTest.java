package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.local.LocalRenderer;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Scenes;

/**
 * Whatever the device tuning chooses ({@link DeviceTuning}, {@link Calibration}), the images are the
 * same bytes: every packet width the calibration picks among renders the same images for the
 * projections it picks for (MIP, MinIP, average, sum, slice), every skip block the same images for
 * packets that skip (MIP, MinIP, DVR), every work-group tile it picks among
 * the same images for kernels of one ray per work-item (all projections and samplers), packets that
 * prefetch voxels ahead the same images as packets that do not, MIP and MinIP packets that skip in
 * one pass the same images as those that take a bound pass first, and renders
 * through each tuning the calibration can produce, with the keys left at auto, are the fixed
 * choices' images for every projection, DVR included (where the packet width would change bits:
 * with double positions, DVR packets take the unit-thickness path only where all their lanes are
 * one unit distance thick, so its bits depend on the packet's rays, and auto keeps its width).
 * Equal raw frames make equal PNG and PFM bytes.
 */
class TuningIdentityTest {
  @TempDir
  static Path tmp;

  static org.apache.hadoop.fs.Path blob;
  static org.apache.hadoop.fs.Path bytes;

  @BeforeAll
  static void volumes() throws Exception {
    ClAssume.openClAvailable();
    org.apache.hadoop.fs.Path[] v = org.volmr.testutil.TestVolumes.importBallInNoise(tmp, 20261224, 3);
    blob = v[0];
    bytes = v[1];
  }

  private static Configuration conf(String packet, String tile, boolean skip, boolean fp64) {
    Configuration conf = new Configuration();
    conf.set(ClKeys.PACKET.key(), packet);
    conf.set(ClKeys.WORK_GROUP_TILE.key(), tile);
    conf.set(ClKeys.PACKET_SKIP_BLOCK.key(), "auto");
    conf.setBoolean(ClKeys.EMPTY_SPACE_SKIPPING.key(), skip);
    conf.setInt(ClKeys.PACKET_SKIP_RENDERS.key(), 1); // MIP, MinIP and DVR packets skip here too
    conf.setBoolean(ClKeys.FP64_POSITIONS.key(), fp64);
    return conf;
  }

  private static LocalRenderer.Frame render(org.apache.hadoop.fs.Path dir, SceneSpec s, Configuration conf) throws Exception {
    return new LocalRenderer(conf, dir).renderFrame(s.build(), 0, 16);
  }

  private static SceneSpec scene(String projection, String interpolation, String camera, String view, double step) {
    SceneSpec s = Scenes.spec(projection, interpolation, camera, view, "slice".equals(projection) ? 1 : step, 45, 37);
    if ("dvr".equals(projection)) {
      s.transferFunction = Scenes.normalizedTf(new double[] {0.0, 0, 0, 0, 0}, new double[] {0.1, 0.2, 0.4, 0.9, 0.02},
          new double[] {0.25, 0, 0, 0, 0}, new double[] {0.6, 1.0, 0.6, 0.2, 0.3}, new double[] {0.9, 1, 1, 1, 1});
      s.ertThreshold = 0.97; // some rays stop early, some turn opaque, lanes of one packet at different samples
      s.transferFunction.unitDistance = step; // at step 1 every sample inside a chord is one unit distance thick
    }
    if ("slice".equals(projection)) {
      s.slice = 0.4;
    }
    if ("iso".equals(projection)) {
      s.iso = 0.5;
    }
    return s;
  }

  private static void assertSameImage(LocalRenderer.Frame want, LocalRenderer.Frame got, String what) {
    assertEquals(want.latticeSamples, got.latticeSamples, what + ": lattice samples");
    assertArrayEquals(want.raw, got.raw, what + ": the image changed");
  }

  @Test
  void everyCalibratedPacketWidthRendersTheSameImage() throws Exception {
    int cases = 0;
    for (org.apache.hadoop.fs.Path dir : new org.apache.hadoop.fs.Path[] {blob, bytes}) {
      for (String proj : new String[] {"mip", "minip", "average", "sum", "slice"}) {
        for (String interp : new String[] {"nearest", "trilinear"}) {
          for (boolean fp64 : new boolean[] {true, false}) {
            for (boolean skip : new boolean[] {true, false}) {
              String cam = cases % 2 == 0 ? "orthographic" : "perspective";
              SceneSpec s = scene(proj, interp, cam, cases % 3 == 0 ? "30,20" : "-113,-47", cases % 4 < 2 ? 1 : 0.7);
              LocalRenderer.Frame first = null;
              for (int w : Calibration.PACKETS) {
                LocalRenderer.Frame f = render(dir, s, conf(Integer.toString(w), "0", skip, fp64));
                if (first == null) {
                  first = f;
                  assertTrue(f.samplesTaken > 0, proj);
                } else {
                  assertSameImage(first, f, dir.getName() + " " + proj + " " + interp + " " + cam + " fp64=" + fp64 + " skip="
                      + skip + ", packets of " + w);
                }
              }
              cases++;
            }
          }
        }
      }
    }
    assertEquals(80, cases);
  }

  @Test
  void everyCalibratedSkipBlockRendersTheSameImage() throws Exception {
    int cases = 0;
    for (org.apache.hadoop.fs.Path dir : new org.apache.hadoop.fs.Path[] {blob, bytes}) {
      for (String proj : new String[] {"mip", "minip", "dvr"}) {
        for (String interp : new String[] {"nearest", "trilinear"}) {
          for (String packet : new String[] {"8", "16"}) {
            String cam = cases % 2 == 0 ? "orthographic" : "perspective";
            SceneSpec s = scene(proj, interp, cam, cases % 3 == 0 ? "30,20" : "-113,-47", cases % 4 < 2 ? 1 : 0.7);
            LocalRenderer.Frame first = null;
            for (int b : Calibration.SKIP_BLOCKS) {
              Configuration conf = conf(packet, "0", true, true);
              conf.setInt(ClKeys.PACKET_SKIP_BLOCK.key(), b);
              LocalRenderer.Frame f = render(dir, s, conf);
              if (first == null) {
                first = f;
                assertTrue("minip".equals(proj) || f.samplesTaken < f.latticeSamples, proj + ": the cells leap samples here");
              } else {
                assertSameImage(first, f, dir.getName() + " " + proj + " " + interp + " " + cam + " packets of " + packet
                    + ", skip test per " + b + " samples");
              }
            }
            cases++;
          }
        }
      }
    }
    assertEquals(24, cases);
  }

  @Test
  void prefetchingPacketsRenderTheSameImage() throws Exception {
    org.junit.jupiter.api.Assumptions.assumeTrue(ClContext.shared("", "auto").isCpu(), "only CPU devices prefetch");
    int cases = 0;
    for (org.apache.hadoop.fs.Path dir : new org.apache.hadoop.fs.Path[] {blob, bytes}) {
      for (String proj : new String[] {"mip", "minip", "average", "sum", "slice", "dvr"}) {
        for (String interp : new String[] {"nearest", "trilinear"}) {
          for (boolean fp64 : new boolean[] {true, false}) {
            String cam = cases % 2 == 0 ? "orthographic" : "perspective";
            SceneSpec s = scene(proj, interp, cam, cases % 3 == 0 ? "30,20" : "-113,-47", cases % 4 < 2 ? 1 : 0.7);
            String packet = cases % 3 == 0 ? "8" : "16";
            boolean skip = cases % 5 != 0;
            Configuration off = conf(packet, "0", skip, fp64);
            off.setBoolean(ClKeys.PACKET_PREFETCH.key(), false);
            LocalRenderer.Frame want = render(dir, s, off);
            assertTrue(want.samplesTaken > 0, proj);
            Configuration on = conf(packet, "0", skip, fp64);
            on.setBoolean(ClKeys.PACKET_PREFETCH.key(), true);
            assertSameImage(want, render(dir, s, on), dir.getName() + " " + proj + " " + interp + " " + cam + " fp64=" + fp64
                + " skip=" + skip + ", packets of " + packet + " prefetching");
            cases++;
          }
        }
      }
    }
    assertEquals(48, cases);
    // and the renders asked to prefetch were built so: at least one program per projection, sampler and position type
    long prefetching = ClContext.shared("", "auto").builtOptions().stream().filter(o -> o.contains("VOLMR_PREFETCH")).count();
    assertTrue(prefetching >= 24, prefetching + " prefetching programs built");
  }

  @Test
  void skippingInOnePassRendersTheSameImageAsAfterABoundPass() throws Exception {
    int cases = 0;
    int otherSamples = 0; // MIP cases whose two ways took different samples: the option changed the kernel
    for (org.apache.hadoop.fs.Path dir : new org.apache.hadoop.fs.Path[] {blob, bytes}) {
      for (String proj : new String[] {"mip", "minip"}) {
        for (String interp : new String[] {"nearest", "trilinear"}) {
          for (boolean fp64 : new boolean[] {true, false}) {
            String cam = cases % 2 == 0 ? "orthographic" : "perspective";
            SceneSpec s = scene(proj, interp, cam, cases % 3 == 0 ? "30,20" : "-113,-47", cases % 4 < 2 ? 1 : 0.7);
            String packet = cases % 3 == 0 ? "8" : "16";
            Configuration two = conf(packet, "0", true, fp64);
            two.setBoolean(ClKeys.PACKET_SKIP_BOUND_PASS.key(), true);
            LocalRenderer.Frame want = render(dir, s, two);
            Configuration one = conf(packet, "0", true, fp64);
            one.setBoolean(ClKeys.PACKET_SKIP_BOUND_PASS.key(), false);
            LocalRenderer.Frame got = render(dir, s, one);
            String what = dir.getName() + " " + proj + " " + interp + " " + cam + " fp64=" + fp64 + ", packets of " + packet;
            assertSameImage(want, got, what + " in one pass");
            if ("mip".equals(proj)) {
              // both leave samples out (the ball's cells, below the noise's maximum), by other bounds
              assertTrue(want.samplesTaken < want.latticeSamples, what + ": the bound pass leaps samples");
              assertTrue(got.samplesTaken < got.latticeSamples, what + ": one pass leaps samples");
              otherSamples += got.samplesTaken != want.samplesTaken ? 1 : 0;
            }
            cases++;
          }
        }
      }
    }
    assertEquals(16, cases);
    assertTrue(otherSamples > 0, "one pass took the same samples as the bound pass in every MIP case");
    // the one-pass renders were built so, and only MIP and MinIP packets that skip are
    java.util.SortedSet<String> built = ClContext.shared("", "auto").builtOptions();
    assertTrue(built.stream().anyMatch(o -> o.contains("VOLMR_SKIP_ONE_PASS")), "no one-pass program built");
    for (String o : built) {
      if (o.contains("VOLMR_SKIP_ONE_PASS")) {
        assertTrue((o.contains("VOLMR_MIP") || o.contains("VOLMR_MINIP")) && o.contains("VOLMR_SKIP ") && o.contains("VOLMR_PACKET="), o);
      }
    }
  }

  @Test
  void everyCalibratedTileRendersTheSameImageWithOneRayPerWorkItem() throws Exception {
    int cases = 0;
    for (String proj : new String[] {"mip", "minip", "average", "sum", "slice", "dvr", "iso"}) {
      for (String interp : new String[] {"nearest", "trilinear", "cubic"}) {
        org.apache.hadoop.fs.Path dir = cases % 2 == 0 ? blob : bytes;
        String cam = cases % 3 == 0 ? "perspective" : "orthographic";
        SceneSpec s = scene(proj, interp, cam, cases % 2 == 0 ? "30,20" : "-113,-47", 1);
        LocalRenderer.Frame first = null;
        for (int t : Calibration.TILES) {
          LocalRenderer.Frame f = render(dir, s, conf("0", Integer.toString(t), true, true));
          if (first == null) {
            first = f;
          } else {
            assertSameImage(first, f, dir.getName() + " " + proj + " " + interp + " " + cam + ", work-group tile " + t);
          }
        }
        cases++;
      }
    }
    assertEquals(21, cases);
    // the image sampler (the device's 3D images and filtering), where the device has images
    if (ClContext.shared("", "auto").supportsImages()) {
      for (String proj : new String[] {"mip", "dvr", "iso"}) {
        SceneSpec s = scene(proj, "trilinear", "perspective", "30,20", 1);
        s.sampler = "image";
        LocalRenderer.Frame first = render(blob, s, conf("0", "0", true, true));
        for (int t : Calibration.TILES) {
          assertSameImage(first, render(blob, s, conf("0", Integer.toString(t), true, true)), proj + " image sampler, work-group tile " + t);
        }
      }
    }
  }

  /** Every tuning the calibration can produce, handed to the kernels as a job's client hands it, with the keys at auto. */
  @Test
  void everyTuningRendersTheFixedChoicesImages() throws Exception {
    ClContext cl = ClContext.shared("", "auto");
    String id = DeviceTuning.identity(cl);
    List<String> tunings = new ArrayList<>();
    // every width with every tile, the skip blocks alternating so that each meets each width
    int n = 0;
    for (int w : cl.isCpu() ? Calibration.PACKETS : new int[] {0}) {
      for (int t : Calibration.TILES) {
        // and the prefetch on and off, each width meeting both, and the bound pass on and off, each block meeting both
        boolean prefetch = (n / Calibration.SKIP_BLOCKS.length) % 2 == 1;
        boolean boundPass = (n / 3) % 2 == 0;
        int b = Calibration.SKIP_BLOCKS[n++ % Calibration.SKIP_BLOCKS.length];
        tunings.add(new DeviceTuning(w, t, b, prefetch, boundPass, DeviceTuning.Source.CACHED, cl.deviceName(), "2026-12-24", 0,
            "", "", "", "", "").encode(id));
      }
    }
    int cases = 0;
    for (String proj : new String[] {"mip", "minip", "average", "sum", "slice", "dvr", "iso"}) {
      for (String interp : new String[] {"nearest", "trilinear", "cubic"}) {
        org.apache.hadoop.fs.Path dir = cases % 2 == 0 ? blob : bytes;
        // orthographic at step 1 for DVR: unit-thick samples, where the packet width would change bits
        String cam = "dvr".equals(proj) || cases % 3 != 0 ? "orthographic" : "perspective";
        SceneSpec s = scene(proj, interp, cam, cases % 2 == 0 ? "30,20" : "-113,-47", 1);
        Configuration fixed = conf("auto", "auto", true, true);
        fixed.set(ClKeys.PACKET_SKIP_BLOCK.key(), "auto");
        fixed.setBoolean(ClKeys.TUNING.key(), false);
        LocalRenderer.Frame want = render(dir, s, fixed);
        assertTrue(want.samplesTaken > 0, proj + " " + interp);
        for (String t : tunings) {
          Configuration tuned = conf("auto", "auto", true, true);
          tuned.set(ClKeys.TUNING_CHOSEN.key(), t);
          assertSameImage(want, render(dir, s, tuned), dir.getName() + " " + proj + " " + interp + " " + cam + " with "
              + DeviceTuning.decode(t, id));
        }
        cases++;
      }
    }
    assertEquals(21, cases);
  }
}
