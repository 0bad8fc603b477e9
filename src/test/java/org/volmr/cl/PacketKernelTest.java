package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.local.LocalRenderer;
import org.volmr.render.KernelSpec;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Scenes;

/**
 * Packet kernels (VOLMR_PACKET in raycast.cl: 8 or 16 rays per work-item in vector code) render
 * the same bits as the one-ray-per-work-item kernel: every projection with a packet kernel, nearest
 * and trilinear samples, orthographic and perspective cameras, float and double positions, float
 * and stored 8-bit voxels, footprints whose ray counts are not multiples of the packet; they
 * evaluate the same samples, every one of them, but where MIP and MinIP packets leap cells
 * (empty-space skipping enabled: fewer samples, the same bits). Trilinear DVR, ray-sum and average
 * packets with double positions step in float from a double position every 8 samples (raycast.cl's
 * block positions): within 1e-6 of the value range of the scalar kernel (ray sums: of the sum),
 * not the same bits. The kernel-against-reference tests
 * (KernelVsReferenceTest and the others) run the packet kernels, the default on a CPU device, so
 * this equality carries their bounds over to the scalar kernel GPUs run.
 */
class PacketKernelTest {
  @TempDir
  static Path tmp;

  static org.apache.hadoop.fs.Path blob;
  static org.apache.hadoop.fs.Path bytes;

  @BeforeAll
  static void volumes() throws Exception {
    ClAssume.openClAvailable();
    // a noisy ball in a zero background (empty cells for skipping) with noise around it; odd dims
    org.apache.hadoop.fs.Path[] v = org.volmr.testutil.TestVolumes.importBallInNoise(tmp, 20261217, 2);
    blob = v[0];
    bytes = v[1];
  }

  private static LocalRenderer.Frame render(org.apache.hadoop.fs.Path dir, SceneSpec s, String packet, boolean skip, boolean fp64)
      throws Exception {
    Configuration conf = new Configuration();
    conf.set(ClKeys.PACKET.key(), packet);
    conf.setBoolean(ClKeys.EMPTY_SPACE_SKIPPING.key(), skip);
    conf.setInt(ClKeys.PACKET_SKIP_RENDERS.key(), 1); // MIP and MinIP packets skip here too
    conf.setBoolean(ClKeys.FP64_POSITIONS.key(), fp64);
    return new LocalRenderer(conf, dir).renderFrame(s.build(), 0, 16);
  }

  private static SceneSpec scene(String projection, String interpolation, String camera, String view, double step) {
    SceneSpec s = Scenes.spec(projection, interpolation, camera, view, step, 45, 37);
    if ("dvr".equals(projection)) {
      s.transferFunction = Scenes.normalizedTf(new double[] {0.0, 0, 0, 0, 0}, new double[] {0.1, 0.2, 0.4, 0.9, 0.02},
          new double[] {0.25, 0, 0, 0, 0}, new double[] {0.6, 1.0, 0.6, 0.2, 0.3}, new double[] {0.9, 1, 1, 1, 1});
      s.ertThreshold = 0.97; // some rays stop early, some turn opaque, lanes of one packet at different samples
    }
    return s;
  }

  @Test
  void packetsRenderTheSameBitsAsOneRayPerWorkItem() throws Exception {
    int cases = 0;
    for (String proj : new String[] {"mip", "minip", "average", "sum", "slice", "dvr"}) {
      for (String interp : new String[] {"nearest", "trilinear"}) {
        for (String cam : new String[] {"orthographic", "perspective"}) {
          for (boolean fp64 : new boolean[] {true, false}) {
            String view = cases % 2 == 0 ? "30,20" : "-113,-47";
            SceneSpec s = scene(proj, interp, cam, view, "slice".equals(proj) ? 1 : 0.7);
            if ("slice".equals(proj)) {
              s.slice = 0.4;
            }
            LocalRenderer.Frame one = render(blob, s, "0", false, fp64);
            for (boolean skip : new boolean[] {true, false}) {
              // packets evaluate every sample but where MIP and MinIP skip cells
              for (String packet : new String[] {"8", "16"}) {
                String what = proj + " " + interp + " " + cam + " fp64=" + fp64 + " skip=" + skip + " packet " + packet;
                LocalRenderer.Frame p = render(blob, s, packet, skip, fp64);
                assertSame(proj, one, p, what, skip && ("mip".equals(proj) || "minip".equals(proj)), blockPositions(proj, interp, fp64),
                    1);
              }
            }
            cases++;
          }
        }
      }
    }
    assertEquals(48, cases);
  }

  /**
   * Packets take 8x2 (or 8x1) blocks of pixels tile by tile (raycast.cl's PACKET_TILE of 32): brick
   * footprints of several tiles, with widths and heights that are no multiple of a block or tile,
   * cast every ray once and put each result at its own pixel.
   */
  @Test
  void footprintsOfSeveralPacketTilesRenderTheSameBits() throws Exception {
    for (String proj : new String[] {"mip", "sum", "dvr"}) {
      for (String cam : new String[] {"orthographic", "perspective"}) {
        SceneSpec s = scene(proj, "nearest", cam, "23,-31", 0.7);
        s.width = 157;
        s.height = 93;
        LocalRenderer.Frame one = render(blob, s, "0", false, false);
        assertTrue(one.latticeSamples > 0, proj + " " + cam);
        for (String packet : new String[] {"8", "16"}) {
          String what = proj + " " + cam + " 157x93, packet " + packet;
          assertSame(proj, one, render(blob, s, packet, false, false), what, false, false, 1);
        }
      }
    }
  }

  /**
   * DVR samples one unit distance thick (orthographic, step 1, the transfer function's unit distance
   * 1) take their block's optical depth from the product of their (1 - a) in double, one log per
   * block, where the scalar kernel sums a compensated log1p per sample: within the DVR bounds of
   * {@link #assertSame}, for every packet width, with and without skipping, float and 8-bit voxels.
   */
  @Test
  void unitThickDvrSamplesAgreeWithOneRayPerWorkItem() throws Exception {
    for (org.apache.hadoop.fs.Path dir : new org.apache.hadoop.fs.Path[] {blob, bytes}) {
      for (String interp : new String[] {"nearest", "trilinear"}) {
        for (String view : new String[] {"30,20", "0,0", "-113,-47"}) {
          SceneSpec s = scene("dvr", interp, "orthographic", view, 1);
          s.transferFunction.unitDistance = 1;
          LocalRenderer.Frame one = render(dir, s, "0", false, true);
          assertTrue(one.samplesTaken > 0, view);
          for (boolean skip : new boolean[] {true, false}) {
            for (String packet : new String[] {"8", "16"}) {
              String what = dir.getName() + " dvr " + interp + " view " + view + " step 1 skip=" + skip + " packet " + packet;
              assertSame("dvr", one, render(dir, s, packet, skip, true), what, false, blockPositions("dvr", interp, true),
                  dir == bytes ? 255 : 1);
            }
          }
        }
      }
    }
  }

  @Test
  void storedVoxelsInPacketsRenderTheSameBits() throws Exception {
    for (String proj : new String[] {"mip", "minip", "sum", "dvr"}) {
      for (String interp : new String[] {"nearest", "trilinear"}) {
        SceneSpec s = scene(proj, interp, "perspective", "57,11", 1);
        LocalRenderer.Frame one = render(bytes, s, "0", false, true);
        LocalRenderer.Frame p = render(bytes, s, "auto", true, true);
        assertSame(proj, one, p, proj + " " + interp + ", uint8 voxels", "mip".equals(proj) || "minip".equals(proj),
            blockPositions(proj, interp, true), 255);
        assertTrue(one.samplesTaken > 0, proj + " " + interp);
      }
    }
  }

  /**
   * The same bits, but for DVR: packets sum each block of samples plainly and add the blocks with
   * compensation (the scalar kernel compensates every sample), and their vector exp, log1p and expm1
   * may round differently from the scalar ones in the last place, so DVR is within 2e-6 per channel
   * (the kernel-against-reference bound is 1e-5), 5e-8 on average, and evaluates the same samples
   * but where a last-place difference moves an early termination by a block.
   */
  /** Whether raycast.cl steps this packet kernel's positions in float within blocks (VOLMR_BLOCK_POS). */
  private static boolean blockPositions(String proj, String interp, boolean fp64) {
    return fp64 && "trilinear".equals(interp) && ("dvr".equals(proj) || "sum".equals(proj) || "average".equals(proj));
  }

  private static void assertSame(String proj, LocalRenderer.Frame one, LocalRenderer.Frame p, String what, boolean leaps,
      boolean blockPositions, double range) {
    assertEquals(one.latticeSamples, p.latticeSamples, what);
    if (!"dvr".equals(proj)) {
      if (blockPositions) {
        assertEquals(one.raw.length, p.raw.length, what);
        for (int i = 0; i < one.raw.length; i++) {
          double tol = 1e-6 * Math.max(range, Math.abs(one.raw[i]));
          assertEquals(one.raw[i], p.raw[i], tol, what + ": pixel value " + i);
        }
      } else {
        assertArrayEquals(one.raw, p.raw, what + ": the packet kernel changed the image");
      }
      if (leaps) {
        assertTrue(p.samplesTaken <= one.samplesTaken, what + ": samples evaluated " + p.samplesTaken + " of " + one.samplesTaken);
      } else {
        assertEquals(one.samplesTaken, p.samplesTaken, what + ": samples evaluated");
      }
      return;
    }
    assertEquals(one.raw.length, p.raw.length, what);
    double worst = 0;
    double sum = 0;
    int differ = 0;
    for (int i = 0; i < one.raw.length; i++) {
      worst = Math.max(worst, Math.abs(one.raw[i] - p.raw[i]));
      sum += Math.abs(one.raw[i] - p.raw[i]);
      differ += one.raw[i] != p.raw[i] ? 1 : 0;
    }
    assertTrue(worst <= 2e-6, what + ": the packet kernel's DVR differs by " + worst);
    // rounding, not a different sum: on average the channels agree to a few units of float's last place
    double mean = sum / one.raw.length;
    assertTrue(mean <= 5e-8, what + ": the packet kernel's DVR differs by " + mean + " on average (" + differ + " of "
        + one.raw.length + " channels differ at all, by at most " + worst + ")");
    assertEquals(one.samplesTaken, p.samplesTaken, 1e-3 * one.samplesTaken, what + ": samples evaluated");
  }

  @Test
  void packetsOnlyWhereAPacketKernelExists() {
    KernelSpec mip = spec(Projection.MIP, Interpolation.TRILINEAR, false);
    assertEquals(16, RaycastProgram.packetWidth(ClKeys.PACKET_AUTO, true, mip, 0), "auto on a CPU");
    assertEquals(0, RaycastProgram.packetWidth(ClKeys.PACKET_AUTO, false, mip, 0), "auto on a GPU");
    assertEquals(8, RaycastProgram.packetWidth(8, false, mip, 0), "asked for");
    assertEquals(0, RaycastProgram.packetWidth(16, true, mip, 8), "2D work-groups have no packet kernel");
    assertEquals(0, RaycastProgram.packetWidth(16, true, spec(Projection.ISO, Interpolation.TRILINEAR, false), 0), "isosurface");
    assertEquals(0, RaycastProgram.packetWidth(16, true, spec(Projection.MIP, Interpolation.CUBIC, false), 0), "cubic");
    assertEquals(0, RaycastProgram.packetWidth(16, true, spec(Projection.MIP, Interpolation.TRILINEAR, true), 0), "image sampler");
    Configuration conf = new Configuration();
    conf.set(ClKeys.PACKET.key(), "12");
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> ClKeys.packet(conf::get));
    assertTrue(e.getMessage().contains(ClKeys.PACKET.key()) && e.getMessage().contains("12"), e.getMessage());
  }

  private static KernelSpec spec(Projection p, Interpolation i, boolean image) {
    return new KernelSpec(p, i, null, 1, 1, 1, false, 0, new double[] {1, 1, 1}, image, 1, false, 1);
  }
}
