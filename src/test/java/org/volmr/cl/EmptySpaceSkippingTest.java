package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import java.util.Random;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.local.LocalRenderer;
import org.volmr.scene.SceneSpec;
import org.volmr.store.BrickImporter;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Scenes;
import org.volmr.volume.CellRanges;
import org.volmr.volume.DType;

/**
 * Empty-space skipping ({@link CellRanges}, VOLMR_SKIP in raycast.cl) changes no pixel and leaves
 * samples out: MIP, MinIP and DVR render the same bits with it on and off over volumes with empty
 * regions and over noise, for nearest and trilinear sampling, orthographic and perspective
 * cameras, float and double positions, kernels of one ray per work-item (as on GPUs) and of
 * 16-ray packets (the CPU default); and the samples evaluated drop
 * where cells are empty, packets (block by block) as well as one ray per work-item.
 */
class EmptySpaceSkippingTest {
  @TempDir
  static Path tmp;

  static org.apache.hadoop.fs.Path blob;
  static org.apache.hadoop.fs.Path noise;

  @BeforeAll
  static void volumes() throws Exception {
    ClAssume.openClAvailable();
    Random rnd = new Random(20261216);
    // a noisy ball off centre in a zero background, and its negative twin for MinIP, in one volume:
    // values in (-1, 1) inside two balls, 0 elsewhere; dimensions not multiples of the cell
    int[] d = {45, 38, 51};
    float[] v = new float[d[0] * d[1] * d[2]];
    for (int z = 0; z < d[2]; z++) {
      for (int y = 0; y < d[1]; y++) {
        for (int x = 0; x < d[0]; x++) {
          double r1 = Math.hypot(Math.hypot(x - 15, y - 17), z - 20);
          double r2 = Math.hypot(Math.hypot(x - 33, y - 22), z - 35);
          float f = 0;
          if (r1 < 11) {
            f = (float) (0.3 + 0.7 * rnd.nextDouble());
          } else if (r2 < 8) {
            f = (float) (-0.3 - 0.7 * rnd.nextDouble());
          }
          v[x + d[0] * (y + d[1] * z)] = f;
        }
      }
    }
    blob = importFloats(v, d, 20, 1, "blob");
    int[] e = {33, 33, 33};
    float[] w = new float[e[0] * e[1] * e[2]];
    for (int i = 0; i < w.length; i++) {
      w[i] = rnd.nextFloat();
    }
    noise = importFloats(w, e, 16, 1, "noise");
  }

  private static org.apache.hadoop.fs.Path importFloats(float[] v, int[] dims, int brick, int ghost, String name) throws Exception {
    byte[] b = new byte[4 * v.length];
    for (int i = 0; i < v.length; i++) {
      DType.FLOAT32.put(b, i, v[i]);
    }
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve(name).toUri());
    new BrickImporter(new Configuration()).importVolume(new ArraySource(dims, new double[] {1, 1, 1}, DType.FLOAT32, b),
        new int[] {brick, brick, brick}, ghost, dir);
    return dir;
  }

  private static LocalRenderer.Frame render(org.apache.hadoop.fs.Path dir, SceneSpec s, boolean skip, boolean fp64,
      String packet) throws Exception {
    return render(dir, s, skip, fp64, packet, true);
  }

  private static LocalRenderer.Frame render(org.apache.hadoop.fs.Path dir, SceneSpec s, boolean skip, boolean fp64,
      String packet, boolean leaps) throws Exception {
    return render(dir, s, skip, fp64, packet, leaps, null);
  }

  /** As above; {@code boundPass} sets {@link ClKeys#PACKET_SKIP_BOUND_PASS} (null: the fixed choice, one pass). */
  private static LocalRenderer.Frame render(org.apache.hadoop.fs.Path dir, SceneSpec s, boolean skip, boolean fp64,
      String packet, boolean leaps, Boolean boundPass) throws Exception {
    Configuration conf = new Configuration();
    if (boundPass != null) {
      conf.setBoolean(ClKeys.PACKET_SKIP_BOUND_PASS.key(), boundPass);
    }
    conf.setBoolean(ClKeys.PACKET_LEAPS.key(), leaps);
    conf.setBoolean(ClKeys.EMPTY_SPACE_SKIPPING.key(), skip);
    conf.setBoolean(ClKeys.FP64_POSITIONS.key(), fp64);
    conf.set(ClKeys.PACKET.key(), packet);
    conf.setInt(ClKeys.PACKET_SKIP_RENDERS.key(), 1); // packets skip here too (the local path renders once per upload)
    return new LocalRenderer(conf, dir).renderFrame(s.build(), 0, 16);
  }

  private static SceneSpec scene(String projection, String interpolation, String camera, String view, double step) {
    SceneSpec s = Scenes.spec(projection, interpolation, camera, view, step, 48, 40);
    if ("dvr".equals(projection)) {
      // transparent up to 0.25 of the range (0 maps to 0.5 of the range [-1, 1]): background and
      // the negative ball are empty space; ERT off so every sample counts
      s.transferFunction = Scenes.normalizedTf(new double[] {0.0, 0, 0, 0, 0}, new double[] {0.62, 0, 0, 0, 0},
          new double[] {0.8, 1.0, 0.6, 0.2, 0.05}, new double[] {1.0, 1, 1, 1, 0.4});
      s.ertThreshold = 1.0;
    }
    return s;
  }

  @Test
  void sameBitsWithAndWithoutSkippingAndFewerSamplesWhereCellsAreEmpty() throws Exception {
    int cases = 0;
    for (String proj : new String[] {"mip", "minip", "dvr"}) {
      for (String interp : new String[] {"nearest", "trilinear"}) {
        for (String cam : new String[] {"orthographic", "perspective"}) {
          for (boolean fp64 : new boolean[] {true, false}) {
            for (String view : new String[] {"30,20", "+y", "-113,-47"}) {
              for (String packet : new String[] {"0", "16"}) {
                SceneSpec s = scene(proj, interp, cam, view, 0.5);
                String what = proj + " " + interp + " " + cam + " fp64=" + fp64 + " view " + view + " packet " + packet;
                LocalRenderer.Frame on = render(blob, s, true, fp64, packet);
                LocalRenderer.Frame off = render(blob, s, false, fp64, packet);
                assertArrayEquals(off.raw, on.raw, what + ": skipping changed the image");
                assertEquals(off.latticeSamples, on.latticeSamples, what);
                assertEquals(off.latticeSamples, off.samplesTaken, what + ": without skipping (and ERT off) every sample is evaluated");
                // DVR packets leap a block of 8 samples only when the cells around all running lanes
                // are transparent: coarser than one ray's cell by cell
                double most = "dvr".equals(proj) && "16".equals(packet) ? 0.9 : 0.8;
                assertTrue(on.samplesTaken < most * off.samplesTaken,
                    what + ": samples evaluated with skipping " + on.samplesTaken + " of " + off.samplesTaken);
                cases++;
              }
            }
          }
        }
      }
    }
    assertEquals(144, cases);
  }

  @Test
  void noiseRendersTheSameBits() throws Exception {
    for (String proj : new String[] {"mip", "minip", "dvr"}) {
      for (double step : new double[] {0.37, 1, 2}) {
        for (String packet : new String[] {"0", "16"}) {
          String what = proj + " step " + step + " packet " + packet;
          SceneSpec s = scene(proj, "trilinear", "orthographic", "41,-33", step);
          LocalRenderer.Frame on = render(noise, s, true, false, packet);
          LocalRenderer.Frame off = render(noise, s, false, false, packet);
          assertArrayEquals(off.raw, on.raw, what + ": skipping changed the image of noise");
          assertTrue(on.samplesTaken <= off.samplesTaken, what);
          if (!"dvr".equals(proj)) {
            // every cell of noise reaches the brick's extremes: not worth testing cells, all samples evaluated
            assertEquals(on.latticeSamples, on.samplesTaken, what + ": noise leaves no cell to leap");
          }
        }
      }
    }
  }

  /**
   * The sparse volume of the bench (vessels, about 1 % of the voxels non-zero, imported with its cell
   * ranges as the render path reads it): MIP, plain DVR with and without early termination and shaded
   * DVR render the same bytes with leaping on and off in packets of 8 and 16 rays, double and float
   * positions, several views, and the packets leave out at least 0.3 of the samples. DVR opaque enough to end rays
   * inside the vessels checks that a leap to the end of a block of early termination ends that block
   * as its last sample would.
   */
  @Test
  void sparseVesselsRenderTheSameBytesWithLeapingAndPacketsLeaveSamplesOut() throws Exception {
    org.apache.hadoop.fs.Path vessels = new org.apache.hadoop.fs.Path(tmp.resolve("vessels").toUri());
    try (org.volmr.volume.VolumeSource src = org.volmr.volume.VolumeGenerator.source(
        org.volmr.volume.VolumeGenerator.Shape.VESSELS, new int[] {128, 128, 128}, DType.UINT8, 1)) {
      new BrickImporter(new Configuration()).importVolume(src, new int[] {64, 64, 64}, 2, vessels);
    }
    int cases = 0;
    for (String mode : new String[] {"mip", "dvr", "dvr-opaque", "dvr-shaded"}) {
      for (String packet : new String[] {"8", "16"}) {
        for (boolean fp64 : new boolean[] {true, false}) {
          for (String view : new String[] {"30,25", "-113,-47", "+x"}) {
            SceneSpec s = Scenes.spec(mode.startsWith("dvr") ? "dvr" : "mip", "trilinear", "orthographic", view, 1, 128, 128);
            if (s.projection.equals("dvr")) {
              // transparent on the background and the vessels' faint rims; "opaque" ends rays in the bright ones
              double top = "dvr-opaque".equals(mode) ? 1.0 : 0.1;
              s.transferFunction = Scenes.normalizedTf(new double[] {0.0, 0, 0, 0, 0}, new double[] {0.3, 0, 0, 0, 0},
                  new double[] {0.6, 0.8, 0.5, 0.3, top / 5}, new double[] {1.0, 1, 1, 1, top});
              s.ertThreshold = "dvr".equals(mode) ? 1.0 : "dvr-opaque".equals(mode) ? 0.3 : 0.999;
              s.shade = "dvr-shaded".equals(mode);
            }
            String what = mode + " packet " + packet + " fp64=" + fp64 + " view " + view;
            LocalRenderer.Frame on = render(vessels, s, true, fp64, packet);
            LocalRenderer.Frame off = render(vessels, s, false, fp64, packet);
            assertArrayEquals(off.raw, on.raw, what + ": leaping changed the image");
            if ("dvr-opaque".equals(mode)) {
              assertTrue(off.samplesTaken < 0.99 * off.latticeSamples, what + ": rays end early in the vessels "
                  + off.samplesTaken + " of " + off.latticeSamples);
            }
            // about 1 % of the voxels but 27 % of the cells of 8^3 hold vessels at 128^3: 0.4-0.62 of the samples
            assertTrue(on.samplesTaken < 0.7 * off.samplesTaken,
                what + ": samples evaluated with leaping " + on.samplesTaken + " of " + off.samplesTaken);
            cases++;
          }
        }
      }
    }
    assertEquals(48, cases);
  }

  /**
   * Packets' leaps by the cells' distances (volmr.cl.packet-skip.leaps.enabled) on the bench's sparse
   * vessels at 128^3, bricks of 64 and 32: MIP, MinIP (of the negated vessels, whose background is
   * the maximum), DVR with early termination off, at the default and opaque enough to end rays in
   * the vessels, render the same bytes with the leaps on and off, in packets of 8 and 16 rays, double
   * and float positions, three views; and the leaps leave out samples block tests take (MIP and
   * MinIP: pass 1's samples in empty space, in every case; DVR: a few in all, where a block's box of
   * cells is wider than the lanes' own cells).
   */
  @Test
  void leapsByCellDistancesKeepTheBytesAndLeaveSamplesOut() throws Exception {
    int[] d = {128, 128, 128};
    float[] v = new float[d[0] * d[1] * d[2]];
    try (org.volmr.volume.VolumeSource src = org.volmr.volume.VolumeGenerator.source(
        org.volmr.volume.VolumeGenerator.Shape.VESSELS, d, DType.FLOAT32, 1)) {
      byte[] b = new byte[4 * v.length];
      src.readSlices(d[2], b, 0);
      java.nio.ByteBuffer.wrap(b).order(java.nio.ByteOrder.LITTLE_ENDIAN).asFloatBuffer().get(v);
    }
    float[] neg = new float[v.length];
    for (int i = 0; i < v.length; i++) {
      neg[i] = -v[i];
    }
    int cases = 0;
    long dvrOn = 0;
    long dvrOff = 0;
    java.util.Map<String, long[]> onePass = new java.util.TreeMap<>();
    for (int brick : new int[] {64, 32}) {
      org.apache.hadoop.fs.Path vessels = importFloats(v, d, brick, 1, "vessels-f" + brick);
      org.apache.hadoop.fs.Path negated = importFloats(neg, d, brick, 1, "vessels-neg" + brick);
      // MIP and MinIP after a bound pass (every 8th sample first) and in one pass, the fixed choice
      for (String mode : new String[] {"mip", "minip", "mip-1", "minip-1", "dvr", "dvr-ert", "dvr-opaque"}) {
        for (String packet : new String[] {"8", "16"}) {
          for (boolean fp64 : new boolean[] {true, false}) {
            for (String view : new String[] {"30,25", "-113,-47", "+x"}) {
              boolean one = mode.endsWith("-1");
              SceneSpec s = Scenes.spec(mode.startsWith("dvr") ? "dvr" : mode.replace("-1", ""), "trilinear", "orthographic", view,
                  1, 96, 96);
              if (s.projection.equals("dvr")) {
                double top = "dvr-opaque".equals(mode) ? 1.0 : 0.1;
                s.transferFunction = Scenes.normalizedTf(new double[] {0.0, 0, 0, 0, 0}, new double[] {0.3, 0, 0, 0, 0},
                    new double[] {0.6, 0.8, 0.5, 0.3, top / 5}, new double[] {1.0, 1, 1, 1, top});
                s.ertThreshold = "dvr".equals(mode) ? 1.0 : "dvr-opaque".equals(mode) ? 0.3 : 0.999;
              }
              org.apache.hadoop.fs.Path dir = mode.startsWith("minip") ? negated : vessels;
              String what = mode + " bricks of " + brick + " packet " + packet + " fp64=" + fp64 + " view " + view;
              Boolean bound = mode.startsWith("dvr") ? null : !one;
              LocalRenderer.Frame on = render(dir, s, true, fp64, packet, true, bound);
              LocalRenderer.Frame off = render(dir, s, true, fp64, packet, false, bound);
              assertArrayEquals(off.raw, on.raw, what + ": the leaps changed the image");
              assertEquals(off.latticeSamples, on.latticeSamples, what);
              String took = what + ": samples taken with the leaps " + on.samplesTaken + ", without " + off.samplesTaken;
              if (mode.startsWith("dvr")) {
                assertTrue(on.samplesTaken <= off.samplesTaken, took);
                dvrOn += on.samplesTaken;
                dvrOff += off.samplesTaken;
              } else if (one) {
                // in one pass a lane's bound reaches the cells' level only once its ray has met a sample at it, and the
                // block tests may have leapt what the leaps by distance would: never more samples, fewer over all views
                assertTrue(on.samplesTaken <= off.samplesTaken, took);
                long[] t = onePass.computeIfAbsent(mode, k -> new long[2]);
                t[0] += on.samplesTaken;
                t[1] += off.samplesTaken;
              } else {
                assertTrue(on.samplesTaken < off.samplesTaken, took);
              }
              cases++;
            }
          }
        }
      }
    }
    assertEquals(168, cases);
    assertTrue(dvrOn < dvrOff, "DVR's samples taken with the leaps " + dvrOn + ", without " + dvrOff);
    assertEquals(2, onePass.size());
    onePass.forEach((mode, t) -> assertTrue(t[0] < t[1], mode + ": samples taken with the leaps " + t[0] + ", without " + t[1]));
  }

  /**
   * Slabs across x, bright in voxels 1..5 of every 16 and 0 elsewhere, so that every other cell of
   * 8^3 (apron included) is transparent: near-axial rays at about 2 voxels a step take lit samples
   * in the first half of a block of early termination, leap its second half, and reach the next
   * slab in the next block. The leap must end that block as its last sample would (partial sums
   * added, early termination tested): the same bytes with leaping on and off.
   */
  @Test
  void aLeapToTheEndOfAnEarlyTerminationBlockEndsIt() throws Exception {
    int[] d = {64, 24, 24};
    float[] v = new float[d[0] * d[1] * d[2]];
    for (int i = 0; i < v.length; i++) {
      // the cells lie on the brick's voxels, the ghost one included: in the first brick of 32, cell c
      // holds voxels 8c - 1 to 8c + 6 and its range those from 8c - 2 to 8c + 8, for odd c all 0 (the
      // second brick's the same, 16 voxels on)
      int x = (i % d[0]) % 16;
      v[i] = x >= 1 && x <= 5 ? 1f : 0f;
    }
    org.apache.hadoop.fs.Path slabs = importFloats(v, d, 32, 1, "slabs");
    int cases = 0;
    for (String packet : new String[] {"8", "16"}) {
      for (double step : new double[] {1.9, 2, 2.1}) {
        for (String view : new String[] {"+x", "-x", "3,2", "-4,-3", "177,4"}) {
          SceneSpec s = Scenes.spec("dvr", "trilinear", "orthographic", view, step, 32, 32);
          s.transferFunction = Scenes.normalizedTf(new double[] {0.0, 0, 0, 0, 0}, new double[] {0.3, 0, 0, 0, 0},
              new double[] {1.0, 1, 0.5, 0.2, 0.5});
          s.ertThreshold = 0.5;
          String what = "packet " + packet + " step " + step + " view " + view;
          LocalRenderer.Frame on = render(slabs, s, true, false, packet);
          LocalRenderer.Frame off = render(slabs, s, false, false, packet);
          assertArrayEquals(off.raw, on.raw, what + ": leaping changed the image");
          assertTrue(on.samplesTaken <= off.samplesTaken, what);
          if (view.endsWith("x")) {
            assertTrue(on.samplesTaken < off.samplesTaken, what + ": axial rays leap the gaps");
          }
          cases++;
        }
      }
    }
    assertEquals(30, cases);
  }

  @Test
  void cellRangesBoundEveryVoxelASampleInTheCellCanRead() {
    Random rnd = new Random(7);
    for (int trial = 0; trial < 20; trial++) {
      int[] d = {1 + rnd.nextInt(30), 1 + rnd.nextInt(30), 1 + rnd.nextInt(30)};
      float[] v = new float[d[0] * d[1] * d[2]];
      for (int i = 0; i < v.length; i++) {
        v[i] = (float) rnd.nextGaussian();
      }
      CellRanges c = new CellRanges().compute(v, d);
      int[] g = c.grid();
      assertArrayEquals(CellRanges.gridOf(d), g);
      for (int cz = 0; cz < g[2]; cz++) {
        for (int cy = 0; cy < g[1]; cy++) {
          for (int cx = 0; cx < g[0]; cx++) {
            float lo = Float.POSITIVE_INFINITY;
            float hi = Float.NEGATIVE_INFINITY;
            int n = CellRanges.CELL;
            for (int z = Math.max(0, cz * n - 1); z <= Math.min(d[2] - 1, (cz + 1) * n + 1); z++) {
              for (int y = Math.max(0, cy * n - 1); y <= Math.min(d[1] - 1, (cy + 1) * n + 1); y++) {
                for (int x = Math.max(0, cx * n - 1); x <= Math.min(d[0] - 1, (cx + 1) * n + 1); x++) {
                  float f = v[x + d[0] * (y + d[1] * z)];
                  lo = Math.min(lo, f);
                  hi = Math.max(hi, f);
                }
              }
            }
            int k = cx + g[0] * (cy + g[1] * cz);
            assertEquals(lo, c.min()[k], "min of cell " + cx + "," + cy + "," + cz + " of " + d[0] + "x" + d[1] + "x" + d[2]);
            assertEquals(hi, c.max()[k], "max of cell " + cx + "," + cy + "," + cz);
          }
        }
      }
    }
  }

  @Test
  void transparentOnlyWhereEveryPointTheKernelCouldUseHasZeroOpacity() {
    double[][] tf = {{0, 0, 0, 0, 0}, {10, 0, 0, 0, 0}, {20, 1, 1, 1, 0.5}, {30, 1, 1, 1, 0}, {40, 1, 1, 1, 0}, {50, 1, 1, 1, 0}};
    assertTrue(CellRanges.transparent(tf, -5, 3), "below the ramp");
    assertFalse(CellRanges.transparent(tf, 12, 13), "on the ramp");
    assertTrue(CellRanges.transparent(tf, 5, 10), "up to the foot of the ramp");
    assertFalse(CellRanges.transparent(tf, 5, 10.001), "just onto the ramp");
    assertTrue(CellRanges.transparent(tf, 30, 60), "from the end of the falling ramp on");
    assertFalse(CellRanges.transparent(tf, 29.99, 31), "just before the end of the falling ramp");
    assertFalse(CellRanges.transparent(tf, 25, 45), "across the falling ramp");
    assertFalse(CellRanges.transparent(new double[][] {{0, 1, 1, 1, 0.1}}, -100, 100), "one opaque point holds everywhere");
  }
}
