package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayInputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.InProcessRender;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeMeta;

/**
 * A transfer function's unit distance in world units ({@code scalarOpacityUnitDistance}, VTK's and
 * Slicer's) against the one in voxels ({@code unitDistance}): the same slab of world thickness is
 * as opaque at spacing 0.5 as at spacing 2 with the first, in the kernel and in the reference, and
 * as opaque per voxel with the second; the file refuses both at once.
 */
class OpacityUnitDistanceTest {
  @TempDir
  static Path tmp;

  private static int dirs;

  /** A 4x4xN constant volume of spacing s on every axis, imported in bricks of 8. */
  private static org.apache.hadoop.fs.Path constant(int depth, double s) throws Exception {
    int n = 4 * 4 * depth;
    byte[] b = new byte[4 * n];
    for (int i = 0; i < n; i++) {
      DType.FLOAT32.put(b, i, 0.5);
    }
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("v" + (dirs++)).toUri());
    new BrickImporter(new Configuration()).importVolume(new ArraySource(new int[] {4, 4, depth}, new double[] {s, s, s},
        DType.FLOAT32, b), new int[] {8, 8, 8}, 1, dir);
    return dir;
  }

  private static TransferFunction flat(double opacity) {
    TransferFunction tf = new TransferFunction();
    tf.points.add(new TransferFunction.Point(0, 1, 0.5, 0.25, opacity));
    tf.points.add(new TransferFunction.Point(1, 1, 0.5, 0.25, opacity));
    return tf;
  }

  /** The alpha of the centre pixel seen along +z, kernel and reference: {kernel, reference}. */
  private static double[] alpha(org.apache.hadoop.fs.Path dir, TransferFunction tf, double step) throws Exception {
    Configuration conf = new Configuration();
    VolumeMeta meta = VolumeStore.readMeta(conf, dir);
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = "nearest";
    s.view = "+z";
    s.width = 4;
    s.height = 4;
    s.step = step;
    s.ertThreshold = 1;
    s.transferFunction = tf;
    Scene scene = s.build();
    float[] cl = InProcessRender.renderRaw(conf, dir, scene, 0, 16);
    float[] ref = new ReferenceRenderer(VolumeStore.readVolume(conf, dir), meta, scene).renderRaw(0);
    int p = 4 * 2 + 2;
    return new double[] {cl[4 * p + 3], ref[4 * p + 3]};
  }

  @Test
  void worldUnitDistanceGivesTheSameOpacityPerMillimetreAtEverySpacing() throws Exception {
    ClAssume.openClAvailable();
    double a = 0.1;
    // 20 mm deep both: 40 voxels of 0.5 mm and 10 voxels of 2 mm
    org.apache.hadoop.fs.Path fine = constant(40, 0.5);
    org.apache.hadoop.fs.Path coarse = constant(10, 2);
    TransferFunction mm = flat(a);
    mm.scalarOpacityUnitDistance = 1.0;
    double perMm = -Math.expm1(20 * Math.log1p(-a));
    for (double step : new double[] {1, 0.5}) {
      for (org.apache.hadoop.fs.Path dir : new org.apache.hadoop.fs.Path[] {fine, coarse}) {
        double[] got = alpha(dir, mm, step);
        assertEquals(perMm, got[0], 1e-5, "kernel, 20 mm at opacity 0.1 per mm, step " + step + ", " + dir);
        assertEquals(perMm, got[1], 1e-6, "reference, 20 mm at opacity 0.1 per mm, step " + step + ", " + dir);
      }
    }
    // a unit distance of 2 mm: half the extinction per mm
    mm.scalarOpacityUnitDistance = 2.0;
    assertEquals(-Math.expm1(10 * Math.log1p(-a)), alpha(fine, mm, 1)[1], 1e-6, "20 mm at 0.1 per 2 mm");
    // in voxels the two differ: 40 voxels against 10
    TransferFunction voxels = flat(a);
    assertEquals(-Math.expm1(40 * Math.log1p(-a)), alpha(fine, voxels, 1)[1], 1e-6, "40 voxels at 0.1 per voxel");
    assertEquals(-Math.expm1(10 * Math.log1p(-a)), alpha(coarse, voxels, 1)[1], 1e-6, "10 voxels at 0.1 per voxel");
  }

  @Test
  void theRatioIsTheStepInUnitDistances() {
    TransferFunction tf = flat(0.5);
    assertEquals(1, tf.opacityRatio(1, 0.25), 0, "unitDistance 1 voxel, step 1 voxel: the spacing plays no part");
    tf.unitDistance = 2;
    assertEquals(0.5, tf.opacityRatio(1, 0.25), 0, "unitDistance 2 voxels, step 1 voxel");
    tf.unitDistance = 1;
    tf.scalarOpacityUnitDistance = 0.5;
    assertEquals(0.5, tf.opacityRatio(1, 0.25), 0, "step 1 voxel of 0.25 mm, unit 0.5 mm");
    assertEquals(4, tf.opacityRatio(2, 1), 0, "step 2 voxels of 1 mm, unit 0.5 mm");
  }

  private static TransferFunction read(String json) throws Exception {
    return TransferFunction.read(new ByteArrayInputStream(json.getBytes(StandardCharsets.UTF_8)), "tf.json");
  }

  @Test
  void aFileGivesOneUnitDistanceAndTheSceneKeepsIt() throws Exception {
    String p = "\"points\": [{\"value\": 0, \"color\": [1, 1, 1], \"opacity\": 0.5}]";
    TransferFunction tf = read("{\"scalarOpacityUnitDistance\": 0.75, " + p + "}");
    assertEquals(0.75, tf.scalarOpacityUnitDistance);
    IllegalArgumentException both = assertThrows(IllegalArgumentException.class,
        () -> read("{\"unitDistance\": 1, \"scalarOpacityUnitDistance\": 0.75, " + p + "}"));
    assertTrue(both.getMessage().startsWith("tf.json: ") && both.getMessage().contains("give one"), both.getMessage());
    for (String bad : new String[] {"0", "-1", "\"1\"", "1e400"}) {
      IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
          () -> read("{\"scalarOpacityUnitDistance\": " + bad + ", " + p + "}"), bad);
      assertTrue(e.getMessage().startsWith("tf.json: ") && e.getMessage().contains("scalarOpacityUnitDistance"),
          e.getMessage());
    }
    TransferFunction voxels = read("{\"unitDistance\": 3, " + p + "}");
    voxels.scalarOpacityUnitDistance = 2.0;
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> voxels.validate("scene.json"));
    assertTrue(e.getMessage().contains("unitDistance 3.0 and scalarOpacityUnitDistance 2.0"), e.getMessage());

    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.transferFunction = tf;
    Scene back = Scene.fromJson(s.build().toJson());
    assertEquals(0.75, back.transferFunction().scalarOpacityUnitDistance, "through the scene's JSON");
    assertEquals(0.75, tf.copy().scalarOpacityUnitDistance, "copied");
    s.transferFunction = read("{" + p + "}");
    assertNull(s.transferFunction.scalarOpacityUnitDistance);
    assertFalse(s.build().toJson().contains("scalarOpacityUnitDistance"), "left out of the JSON when not given");
  }
}
