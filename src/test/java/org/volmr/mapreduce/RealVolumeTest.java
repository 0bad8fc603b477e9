package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.FrameWriter;
import org.volmr.image.PfmReader;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Scene;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;
import org.volmr.store.BrickImporter;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;
import org.volmr.volume.VolumeSources;
import org.volmr.store.VolumeStore;
import org.volmr.scene.SceneSpec;

/**
 * A real MRI volume through the job: Debian's mricron-data template {@code ch2better.nii.gz}
 * (301x370x316 uint8, a brain), bricked by 64 (5x6x5 bricks, uneven at every far face). Nearest
 * MIP along +z equals the reference (and each voxel column's maximum) exactly; DVR with trilinear
 * sampling and no early termination at a rotated 160x160 view lies within 1e-5 of the reference.
 * Skipped where the package is not installed. The whole volume is held once, as floats (140 MB).
 */
class RealVolumeTest {
  static final Path CH2 = Paths.get("/usr/share/mricron/templates/ch2better.nii.gz");
  static final int[] DIMS = {301, 370, 316};
  static final double DVR_BOUND = 1e-5;

  @TempDir
  static Path tmp;

  static Configuration conf;
  static org.apache.hadoop.fs.Path dir;
  static VolumeMeta meta;
  static Volume volume;

  @BeforeAll
  static void importTemplate() throws Exception {
    Assumptions.assumeTrue(Files.isReadable(CH2), CH2 + " not installed (Debian package mricron-data)");
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    dir = new org.apache.hadoop.fs.Path(tmp.resolve("ch2").toUri());
    try (VolumeSource src = VolumeSources.open(CH2, null, null, null)) {
      meta = new BrickImporter(conf).importVolume(src, new int[] {64, 64, 64}, 1, dir);
    }
    assertArrayEquals(DIMS, meta.dims, "ch2better dims");
    assertEquals(5 * 6 * 5, meta.bricks.size());
    volume = VolumeStore.readVolume(conf, dir);
  }

  @Test
  void nearestMipAlongZIsExact() throws Exception {
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.interpolation = "nearest";
    s.view = "+z";
    PfmReader img = render(s.build(), "mip");
    assertEquals(DIMS[0], img.width);
    assertEquals(DIMS[1], img.height);
    float[] ref = new ReferenceRenderer(volume, meta, s.build()).render(0);
    assertTrue(Images.spread(img.data) > 50, "MIP of a brain is not blank: spread " + Images.spread(img.data));
    assertEquals(0, Images.countDiff(ref, img.data), "nearest MIP differs from the reference");
    // +z: right = +x, up = -y, so pixel (c, r) is the column at x = c, y = r
    float[] v = volume.data();
    int plane = DIMS[0] * DIMS[1];
    for (int p = 0; p < plane; p++) {
      float m = Float.NEGATIVE_INFINITY;
      for (int z = 0; z < DIMS[2]; z++) {
        m = Math.max(m, v[p + plane * z]);
      }
      if (m != img.data[p]) {
        throw new AssertionError("pixel (" + p % DIMS[0] + ", " + p / DIMS[0] + ") is " + img.data[p]
            + ", its voxel column's maximum is " + m);
      }
    }
  }

  @Test
  void trilinearDvrAtRotatedViewWithinBound() throws Exception {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = "trilinear";
    s.view = "35,25";
    s.width = 160;
    s.height = 160;
    s.ertThreshold = 1.0;
    PfmReader img = render(s.build(), "dvr");
    float[] ref = new ReferenceRenderer(volume, meta, s.build()).render(0);
    assertTrue(Images.spread(ref) > 0.1, "reference image has structure");
    double err = Images.maxAbsDiff(ref, img.data);
    assertTrue(err <= DVR_BOUND, "DVR error " + err + " > " + DVR_BOUND);
  }

  private static PfmReader render(Scene s, String name) throws Exception {
    Path out = tmp.resolve(name);
    RenderJob.run(conf, dir, s, new org.apache.hadoop.fs.Path(out.toUri()), 2);
    assertTrue(Files.exists(out.resolve(FrameWriter.SUCCESS)), "_SUCCESS written");
    return CliRunner.readPfm(out.resolve(FrameWriter.stem(0) + ".pfm"));
  }
}
