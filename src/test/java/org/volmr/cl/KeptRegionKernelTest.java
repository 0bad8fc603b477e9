package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.Arguments;
import org.junit.jupiter.params.provider.MethodSource;
import org.volmr.render.Compositing;
import org.volmr.render.KeptRegion;
import org.volmr.render.ReferenceRenderer;
import org.volmr.render.RenderPlan;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.TestVolumes;
import org.volmr.testutil.Images;
import org.volmr.testutil.ReferenceBounds;
import org.volmr.testutil.InProcessRender;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;

/**
 * Crop boxes and clip planes ({@link KeptRegion}) through the kernels against the reference, each
 * projection at ModeMatrixTest's bounds: nearest MIP, MinIP and slice exact, trilinear and cubic
 * within 1e-5 of the value range, average 1e-5 of the range, sum 1e-5 of the largest value times
 * 20, DVR (and pre-integrated DVR) 1e-5 in colour units, isosurface shades within 1e-4 where no
 * sample lies within 1e-4 of the range of the iso value. Every case renders with bricks of 7 and of
 * 3 (ghost 3), so every cut meets bricks' faces and ghost layers; the planes of each case include
 * one of each orientation in turn: parallel to each face (both sides), oblique, and through a
 * brick's ghost layer.
 */
class KeptRegionKernelTest {
  static final int[] DIMS = {15, 13, 14};
  static final double[] SP = {1.0, 0.8, 1.3};

  @TempDir
  static Path tmp;

  static Configuration conf;
  static org.apache.hadoop.fs.Path bricks7;
  static org.apache.hadoop.fs.Path bricks3;
  static Volume volume;
  static VolumeMeta meta;

  @BeforeAll
  static void volumes() throws Exception {
    ClAssume.openClAvailable();
    conf = new Configuration();
    byte[] b = TestVolumes.noisyMarschnerLobb(DIMS, 80, 20, 26);
    bricks7 = new org.apache.hadoop.fs.Path(tmp.resolve("b7").toUri());
    bricks3 = new org.apache.hadoop.fs.Path(tmp.resolve("b3").toUri());
    meta = new BrickImporter(conf).importVolume(new ArraySource(DIMS, SP, DType.FLOAT32, b), new int[] {7, 7, 7}, 3, bricks7);
    new BrickImporter(conf).importVolume(new ArraySource(DIMS, SP, DType.FLOAT32, b), new int[] {3, 3, 3}, 3, bricks3);
    volume = VolumeStore.readVolume(conf, bricks7);
  }

  /**
   * The plane sets, one per orientation: each face's normal both ways (the plane between voxel
   * centres), an oblique pair, and planes parallel to faces through the ghost layers of the bricks
   * of 7 (their faces at x = 6.5, y = 5.2, z = 8.45 world units; ghost 3 reaches 3 voxels past).
   */
  static final double[][][] PLANES = {
    {{1, 0, 0, 9.3}}, {{-2, 0, 0, -2 * 3.7}}, {{0, 1, 0, 7.3}}, {{0, -1, 0, -2.9}}, {{0, 0, 4, 4 * 11.1}},
    {{0, 0, -1, -4.2}}, {{1, 1, 1, 19}, {-0.3, 0.8, -0.5, 1.5}}, {{1, 0, 0, 6.5 + 1.7}, {0, 0, -1, -(8.45 - 1.1)}},
    {{0, 1, 0, 5.2 + 0.35}, {0, 0, 1, 8.45 + 2.9}}};

  static java.util.stream.Stream<Arguments> modes() {
    java.util.List<Arguments> out = new java.util.ArrayList<>();
    int k = 0;
    for (String p : new String[] {"mip", "minip", "average", "sum", "dvr", "preint", "iso", "slice"}) {
      for (String alg : new String[] {"raycast", "planecut"}) {
        for (String interp : new String[] {"nearest", "trilinear", "cubic"}) {
          for (String cam : new String[] {"orthographic", "perspective"}) {
            out.add(Arguments.of(p, alg, interp, cam, k++ % PLANES.length));
          }
        }
      }
    }
    return out.stream();
  }

  private static SceneSpec scene(String projection, String algorithm, String interpolation, String camera, int planes) {
    SceneSpec s = new SceneSpec();
    s.projection = "preint".equals(projection) ? "dvr" : projection;
    s.algorithm = algorithm;
    s.interpolation = interpolation;
    s.camera = camera;
    s.view = "37,-23";
    s.fov = 50;
    s.width = 22;
    s.height = 20;
    s.step = 0.6;
    s.ertThreshold = 1;
    s.iso = 50.0;
    s.slice = 1.5;
    s.crop = new double[][] {{0.6, 12.25}, {1, 11.5}, {-3, 12.7}};
    s.clipPlanes = PLANES[planes];
    if ("preint".equals(projection)) {
      TransferFunction tf = TransferFunction.defaultRamp();
      tf.integration = TransferFunction.PREINTEGRATED;
      s.transferFunction = tf;
    }
    return s;
  }

  @ParameterizedTest(name = "{0} {1} {2} {3} planes {4}")
  @MethodSource("modes")
  void matchesReferenceAtEveryBricking(String projection, String algorithm, String interpolation, String camera, int planes)
      throws Exception {
    SceneSpec s = scene(projection, algorithm, interpolation, camera, planes);
    Scene sc = s.build();
    ReferenceRenderer ref = new ReferenceRenderer(volume, meta, sc);
    if ("preint".equals(projection)) {
      // the kernels' table, as PreIntegratedKernelTest compares them (its exact segments differ by the table's resolution)
      ref.withPreIntegrationTable();
    }
    float[] raw = ref.renderRaw(0);
    float[] expect = Compositing.finish(sc.projectionMode(), raw, 22 * 20, sc, meta);
    String what = projection + " " + algorithm + " " + interpolation + " " + camera + " planes " + planes;
    // the cut changed the image: the same scene without crop and planes differs
    SceneSpec whole = scene(projection, algorithm, interpolation, camera, planes);
    whole.crop = null;
    whole.clipPlanes = null;
    float[] uncut = Compositing.finish(sc.projectionMode(), new ReferenceRenderer(volume, meta, whole.build()).renderRaw(0), 22 * 20,
        whole.build(), meta);
    assertTrue(Images.countDiff(expect, uncut) > 0, what + ": the crop and planes change the reference image");
    for (org.apache.hadoop.fs.Path dir : new org.apache.hadoop.fs.Path[] {bricks7, bricks3}) {
      float[] got = InProcessRender.render(conf, dir, sc, 0, 8);
      String at = what + " bricks " + (dir == bricks7 ? 7 : 3);
      ReferenceBounds.assertWithin(projection, interpolation, expect, got, meta, "iso".equals(projection) ? ref.isoMargins() : null, at);
    }
  }

  /**
   * MIP along an axis with nearest sampling at a step of one voxel samples every voxel centre of a column once:
   * the image is the largest value over the column's voxels whose centres the crop box and the
   * planes keep, bit for bit, for views along +z and -x (planes parallel to the view, across it and
   * oblique), and a pixel whose column keeps no voxel stays empty (an empty MIP pixel is the volume's minimum).
   */
  @Test
  void nearestMipAlongAnAxisIsTheColumnMaximumOfTheKeptVoxels() throws Exception {
    for (String view : new String[] {"+z", "-x"}) {
      SceneSpec s = new SceneSpec();
      s.projection = "mip";
      s.interpolation = "nearest";
      s.view = view;
      // one voxel of the axis viewed along (the step counts voxels of the smallest spacing, 0.8)
      s.step = ("+z".equals(view) ? SP[2] : SP[0]) / 0.8;
      s.crop = new double[][] {{1.6, 12.2}, {2, 10.5}, {0.4, 11.7}};
      s.clipPlanes = new double[][] {{0.8, 0.8 * 0.9, 0, 0.8 * 13.7}, {0, 0, 1, 9.9 * 1.3}, {0, -1, 0, -1.7 * 0.8},
        {0, 0, -1, -2.5 * 1.3}};
      Scene sc = s.build();
      KeptRegion region = KeptRegion.of(sc, meta);
      double[] lo = region.lo();
      double[] hi = region.hi();
      float[] got = InProcessRender.render(conf, bricks3, sc, 0, 8);
      float[] ref = new ReferenceRenderer(volume, meta, sc).render(0);
      boolean alongZ = "+z".equals(view);
      int w = alongZ ? DIMS[0] : DIMS[1];
      int h = alongZ ? DIMS[1] : DIMS[2];
      assertEquals(w * h, got.length, view + ": native size");
      int kept = 0;
      for (int row = 0; row < h; row++) {
        for (int col = 0; col < w; col++) {
          // +z: column (x, y) at pixel (x, y); -x: columns grow along +y, rows downwards along -z
          double max = Double.NEGATIVE_INFINITY;
          for (int k = 0; k < (alongZ ? DIMS[2] : DIMS[0]); k++) {
            int x = alongZ ? col : k;
            int y = alongZ ? row : col;
            int z = alongZ ? k : DIMS[2] - 1 - row;
            double[] c = {x * SP[0], y * SP[1], z * SP[2]};
            boolean in = true;
            for (int a = 0; a < 3; a++) {
              in &= c[a] >= lo[a] && c[a] < hi[a];
            }
            for (double[] p : s.clipPlanes) {
              in &= p[0] * c[0] + p[1] * c[1] + p[2] * c[2] <= p[3];
            }
            if (in) {
              max = Math.max(max, volume.get(x, y, z));
            }
          }
          int pix = row * w + col;
          if (max == Double.NEGATIVE_INFINITY) {
            assertEquals((float) meta.valueRange[0], got[pix], 0, view + " pixel " + col + "," + row
                + ": no voxel kept, empty (the volume's minimum)");
            assertEquals((float) meta.valueRange[0], ref[pix], 0, view + " pixel " + col + "," + row + ": the reference's");
            continue;
          }
          kept++;
          assertEquals((float) max, ref[pix], 0, view + " pixel " + col + "," + row + ": the reference's");
          assertEquals((float) max, got[pix], 0, view + " pixel " + col + "," + row + ": the kept column's maximum");
        }
      }
      assertTrue(kept > w * h / 5 && kept < w * h, view + ": some columns kept, some not: " + kept + " of " + w * h);
    }
  }

  /**
   * Bricks wholly outside the kept region are culled before they are read, and the image is the
   * same bit for bit as with culling off (every brick read and rendered, taking no sample).
   */
  @Test
  void bricksOutsideTheKeptRegionAreCulledAndTheImageIsTheSame() throws Exception {
    SceneSpec s = scene("mip", "raycast", "nearest", "orthographic", 6);
    s.crop = new double[][] {{0, 14}, {0, 12}, {0, 5.2}};
    s.clipPlanes = new double[][] {{1, 1, 0, 8}};
    Scene sc = s.build();
    RenderPlan culled = new RenderPlan(sc, meta, true);
    RenderPlan all = new RenderPlan(sc, meta, false);
    int outside = culled.bricksOutsideKeptRegion();
    assertEquals(meta.bricks.size() - outside, culled.neededBricks().size(), "only the region's bricks are needed");
    assertTrue(outside >= 4, "bricks of 7 beyond z = 5.2 * 1.3 and x + y > 8 are outside: " + outside + " of " + meta.bricks.size());
    assertEquals(meta.bricks.size(), all.neededBricks().size(), "culling off reads every brick");
    Configuration off = new Configuration(conf);
    off.setBoolean(org.volmr.render.RenderKeys.CULL.key(), false);
    float[] a = InProcessRender.render(conf, bricks7, sc, 0, 8);
    float[] b = InProcessRender.render(off, bricks7, sc, 0, 8);
    assertEquals(0, Images.countDiff(a, b), "culled and unculled images");
    assertTrue(Images.spread(a) > 1, "the image has structure");
  }
}
