package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.Arguments;
import org.junit.jupiter.params.provider.MethodSource;
import org.volmr.render.Compositing;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Scene;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.TestVolumes;
import org.volmr.testutil.Images;
import org.volmr.testutil.ReferenceBounds;
import org.volmr.testutil.InProcessRender;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;
import org.volmr.store.VolumeStore;
import org.volmr.scene.SceneSpec;

/**
 * Every projection x sampler x interpolation x camera kind against the reference, each at its
 * stated bound, and bricking invariance down to bricks of 2 voxels with a ghost width of 3 (bricks
 * narrower than their ghosts; 3 is what isosurfaces with cubic sampling need): the OpenCL path with bricks of 7 and of 2 against the reference.
 */
class ModeMatrixTest {
  static final int[] DIMS = {15, 13, 14};

  @TempDir
  static Path tmp;

  static Configuration conf;
  static org.apache.hadoop.fs.Path bricks7;
  static org.apache.hadoop.fs.Path bricks2;
  static Volume volume;
  static VolumeMeta meta;

  @BeforeAll
  static void volumes() throws Exception {
    ClAssume.openClAvailable();
    conf = new Configuration();
    byte[] b = TestVolumes.noisyMarschnerLobb(DIMS, 80, 20, 31);
    double[] sp = {1.0, 0.8, 1.3};
    bricks7 = new org.apache.hadoop.fs.Path(tmp.resolve("b7").toUri());
    bricks2 = new org.apache.hadoop.fs.Path(tmp.resolve("b2").toUri());
    meta = new BrickImporter(conf).importVolume(new ArraySource(DIMS, sp, DType.FLOAT32, b), new int[] {7, 7, 7}, 3, bricks7);
    new BrickImporter(conf).importVolume(new ArraySource(DIMS, sp, DType.FLOAT32, b), new int[] {2, 2, 2}, 3, bricks2);
    volume = VolumeStore.readVolume(conf, bricks7);
  }

  static java.util.stream.Stream<Arguments> modes() {
    java.util.List<Arguments> out = new java.util.ArrayList<>();
    for (String p : new String[] {"mip", "minip", "average", "sum", "dvr", "iso", "slice"}) {
      for (String alg : new String[] {"raycast", "planecut"}) {
        for (String interp : new String[] {"nearest", "trilinear", "cubic"}) {
          for (String cam : new String[] {"orthographic", "perspective"}) {
            out.add(Arguments.of(p, alg, interp, cam));
          }
        }
      }
    }
    return out.stream();
  }

  @ParameterizedTest(name = "{0} {1} {2} {3}")
  @MethodSource("modes")
  void matchesReferenceAtEveryBricking(String projection, String algorithm, String interpolation, String camera) throws Exception {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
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
    ReferenceRenderer ref = new ReferenceRenderer(volume, meta, s.build());
    float[] raw = ref.renderRaw(0);
    float[] expect = Compositing.finish(s.build().projectionMode(), raw, 22 * 20, s.build(), meta);
    String what = projection + " " + algorithm + " " + interpolation + " " + camera;
    assertTrue(Images.spread(expect) > ("dvr".equals(projection) ? 0.01 : "iso".equals(projection) ? 0.1 : 1), what + ": has structure");
    for (org.apache.hadoop.fs.Path dir : new org.apache.hadoop.fs.Path[] {bricks7, bricks2}) {
      float[] got = InProcessRender.render(conf, dir, s.build(), 0, 8);
      String at = what + " bricks " + (dir == bricks7 ? 7 : 2);
      ReferenceBounds.assertWithin(projection, interpolation, expect, got, meta, "iso".equals(projection) ? ref.isoMargins() : null, at);
    }
  }
}
