package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.scene.Projection;
import org.volmr.scene.SceneSpec;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.VolumeMeta;

/**
 * Import once, render anything: the default import stores enough ghost voxels for every
 * projection at its default settings (isosurfaces included) and for cubic sampling; only cubic
 * isosurfaces ask for more, with the message that names the ghost width.
 */
class ImportDefaultsTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path nrrd;
  /** Imported with no --ghost. */
  static Path defaultVol;

  @BeforeAll
  static void volumes() throws Exception {
    conf = CliRunner.localConf(tmp);
    nrrd = tmp.resolve("sphere.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "20,18,16", "--out", nrrd.toString()).ok();
    defaultVol = tmp.resolve("default-vol");
    CliRunner.Result r = CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", defaultVol.toString()).ok();
    assertTrue(r.out.contains("(ghost 2)"), r.describe());
  }

  /** Raster order unless asked: the default store's volume.json has no brickOrder; --brick-order morton records it. */
  @Test
  void bricksAreInRasterOrderUnlessMortonIsAsked() throws Exception {
    assertEquals(null, VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(defaultVol.toUri())).brickOrder);
    Path morton = tmp.resolve("morton-vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--brick-order", "morton", "--out", morton.toString()).ok();
    VolumeMeta m = VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(morton.toUri()));
    assertEquals(org.volmr.volume.BrickOrder.MORTON, m.brickOrder);
    // a 3x3x2 grid: brick 3, (0,1,0), comes before brick 2, (2,0,0), which opens the next 2x2x2 box
    assertTrue(m.bricks.get(3).offset < m.bricks.get(2).offset, "brick 3 is stored before brick 2");
  }

  @Test
  void defaultGhostServesEveryProjectionAtItsDefaults() throws Exception {
    VolumeMeta meta = VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(defaultVol.toUri()));
    assertEquals(BrickImporter.DEFAULT_GHOST, meta.ghost);
    for (Projection p : Projection.values()) {
      SceneSpec s = new SceneSpec();
      s.projection = p.id();
      s.build().requireServable(meta); // throws naming --ghost when the default falls short
      s.interpolation = "cubic";
      if (p != Projection.ISO) {
        s.build().requireServable(meta);
      }
    }
  }

  @Test
  void cubicIsosurfacesStillAskForThreeGhostVoxels() throws Exception {
    Path out = tmp.resolve("cubic-iso");
    CliRunner.Result r = CliRunner.run(conf, "render", defaultVol.toString(), "--projection", "iso", "--interpolation", "cubic",
        "--out", out.toString());
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    assertTrue(r.errLines().get(0).contains("import it again with --ghost 3"), r.describe());
    assertFalse(Files.exists(out), "no output directory");
  }

  @Test
  void anExplicitGhostOfOneStillRefusesIsosurfacesNamingTheFix() throws Exception {
    Path thin = tmp.resolve("ghost1-vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--ghost", "1", "--out", thin.toString()).ok();
    Path out = tmp.resolve("iso-on-ghost1");
    CliRunner.Result r = CliRunner.run(conf, "render", thin.toString(), "--projection", "iso", "--out", out.toString());
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    assertTrue(r.errLines().get(0).contains("needs bricks with 2 ghost voxels, this volume has 1: import it again with --ghost 2"),
        r.describe());
    assertFalse(Files.exists(out), "no output directory");
  }

  @Test
  void isosurfaceRendersOnTheDefaultImport() throws Exception {
    // the whole job (which checks the scene against the volume before it starts): needs OpenCL
    ClAssume.openClAvailable();
    Path out = tmp.resolve("iso-job");
    CliRunner.run(conf, "render", defaultVol.toString(), "--projection", "iso", "--size", "32x32", "--out", out.toString()).ok();
    assertTrue(Files.exists(out.resolve("_SUCCESS")));
  }
}
