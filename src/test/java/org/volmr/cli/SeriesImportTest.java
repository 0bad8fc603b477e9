package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.SeriesFiles;
import org.volmr.volume.FourDSource;
import org.volmr.volume.NiftiReader;
import org.volmr.volume.VolumeFiles;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;

/**
 * {@code volmr import} of a series: several files (listed or a glob, natural order), a 4-D NRRD and
 * NIfTI, each timestep's bricks, cell ranges and value range kept; a mismatch refused naming the
 * file and the field with nothing written; a single volume stays a volume without a timestep list.
 */
class SeriesImportTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static final int[] DIMS = {20, 16, 12};
  static Path src;

  @BeforeAll
  static void files() throws Exception {
    conf = CliRunner.localConf(tmp);
    src = Files.createDirectories(tmp.resolve("src"));
    // t1, t2, t10: natural order, not the names' plain order (t1, t10, t2)
    SeriesFiles.nrrd(src.resolve("t1.nrrd"), DIMS, 0);
    SeriesFiles.nrrd(src.resolve("t2.nrrd"), DIMS, 1);
    SeriesFiles.nrrd(src.resolve("t10.nrrd"), DIMS, 2);
  }

  static org.apache.hadoop.fs.Path hp(Path p) {
    return new org.apache.hadoop.fs.Path(p.toUri());
  }

  /** Each timestep's voxels read back from the store equal its source's, with its own range and cell ranges. */
  private static void assertSeries(Path out, int count, String[] sources) throws Exception {
    VolumeMeta top = VolumeStore.readMeta(conf, hp(out));
    assertEquals(count, top.timestepCount());
    for (int t = 0; t < count; t++) {
      VolumeMeta m = VolumeStore.readTimestep(conf, hp(out), top, t);
      float[] got = VolumeStore.readVolume(conf, VolumeStore.timestepDir(hp(out), t), m).data();
      float[] want = new float[got.length];
      for (int i = 0; i < want.length; i++) {
        int x = i % DIMS[0];
        int y = (i / DIMS[0]) % DIMS[1];
        int z = i / (DIMS[0] * DIMS[1]);
        want[i] = SeriesFiles.value(DIMS, t, x, y, z);
      }
      assertArrayEquals(want, got, "timestep " + t + "'s voxels");
      assertEquals(0, m.valueRange[0]);
      assertEquals(10 * (t + 1), m.valueRange[1], 10 * (t + 1) * 0.05, "timestep " + t + "'s own range");
      assertArrayEquals(m.valueRange, top.timesteps.get(t).valueRange);
      assertEquals(VolumeMeta.CELLS_FILE, m.cellsFile);
      assertTrue(Files.isRegularFile(out.resolve(t == 0 ? "" : VolumeMeta.timestepDir(t)).resolve("cells.bin")));
      if (sources != null) {
        assertTrue(top.timesteps.get(t).source.endsWith(sources[t]), top.timesteps.get(t).source + " vs " + sources[t]);
      }
    }
    double[] g = top.seriesRange();
    assertEquals(top.timesteps.get(count - 1).valueRange[1], g[1]);
  }

  @Test
  void filesAndGlobImportInNaturalOrder() throws Exception {
    Path listed = tmp.resolve("listed");
    CliRunner.run(conf, "import", src.resolve("t10.nrrd").toString(), src.resolve("t1.nrrd").toString(),
        src.resolve("t2.nrrd").toString(), "--brick", "8", "--out", listed.toString()).ok();
    assertSeries(listed, 3, new String[] {"t1.nrrd", "t2.nrrd", "t10.nrrd"});
    Path globbed = tmp.resolve("globbed");
    CliRunner.Result r = CliRunner.run(conf, "import", src.resolve("t*.nrrd").toString(), "--brick", "8", "--time",
        "0.5,1,2.5", "--out", globbed.toString()).ok();
    assertTrue(r.out.contains("3 timesteps of 20x16x12"), r.out);
    assertSeries(globbed, 3, new String[] {"t1.nrrd", "t2.nrrd", "t10.nrrd"});
    VolumeMeta top = VolumeStore.readMeta(conf, hp(globbed));
    assertEquals(List.of(0.5, 1.0, 2.5), top.timesteps.stream().map(s -> s.time).toList());
    // timestep 0 is the directory itself: a reader that knows no series renders it as a volume
    assertNull(top.timesteps.get(0).dir);
    assertEquals(VolumeMeta.timestepDir(2), top.timesteps.get(2).dir);
  }

  @Test
  void aSingleVolumeIsASeriesOfOneWithoutATimestepList() throws Exception {
    Path one = tmp.resolve("one");
    CliRunner.run(conf, "import", src.resolve("t2.nrrd").toString(), "--brick", "8", "--out", one.toString()).ok();
    VolumeMeta m = VolumeStore.readMeta(conf, hp(one));
    assertNull(m.timesteps);
    assertEquals(1, m.timestepCount());
    assertFalse(Files.readString(one.resolve("volume.json")).contains("timesteps"));
    assertFalse(Files.exists(one.resolve(VolumeMeta.timestepDir(1))));
  }

  @Test
  void aMismatchNamesTheFileAndFieldAndWritesNothing() throws Exception {
    Path bad = Files.createDirectories(tmp.resolve("bad"));
    SeriesFiles.nrrd(bad.resolve("a1.nrrd"), DIMS, 0);
    SeriesFiles.nrrd(bad.resolve("a2.nrrd"), new int[] {20, 16, 11}, 1);
    Path out = tmp.resolve("badout");
    CliRunner.Result r = CliRunner.run(conf, "import", bad.resolve("a*.nrrd").toString(), "--brick", "8", "--out",
        out.toString());
    assertEquals(2, r.exit, r.describe());
    assertNull(org.volmr.testutil.ErrorForm.check(r, "import", java.util.Set.of(2), List.of("a2.nrrd", "dims")));
    List<String> lines = r.errLines();
    assertEquals(1, lines.size(), r.describe());
    assertTrue(lines.get(0).contains(bad.resolve("a2.nrrd").toString()) && lines.get(0).contains("dims 20,16,11"),
        lines.get(0));
    assertFalse(Files.exists(out));
    try (var left = Files.list(tmp)) {
      assertTrue(left.noneMatch(p -> p.getFileName().toString().startsWith(".badout")), "no temporary directory left");
    }
  }

  @Test
  void timeListMustMatchTheTimesteps() throws Exception {
    CliRunner.Result r = CliRunner.run(conf, "import", src.resolve("t*.nrrd").toString(), "--brick", "8", "--time", "0,1",
        "--out", tmp.resolve("t2").toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("--time lists 2 times"), r.describe());
    r = CliRunner.run(conf, "import", src.resolve("t1.nrrd").toString(), "--brick", "8", "--time", "0", "--out",
        tmp.resolve("t3").toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("--time applies to a series"), r.describe());
  }

  @Test
  void rawFilesAndRequantisationTakeOneRuleForEveryTimestep() throws Exception {
    Path raw = Files.createDirectories(tmp.resolve("raw"));
    for (int t = 0; t < 3; t++) {
      Files.write(raw.resolve("v" + t + ".raw"), SeriesFiles.voxels(DIMS, t));
    }
    Path out = tmp.resolve("rawseries");
    CliRunner.run(conf, "import", raw.resolve("v*.raw").toString(), "--dims", "20,16,12", "--dtype", "float32", "--brick",
        "8", "--out", out.toString()).ok();
    assertSeries(out, 3, new String[] {"v0.raw", "v1.raw", "v2.raw"});
    // one mapping for every timestep, over the whole series' range (0 to timestep 2's peak)
    Path q = tmp.resolve("q8series");
    CliRunner.run(conf, "import", raw.resolve("v*.raw").toString(), "--dims", "20,16,12", "--dtype", "float32",
        "--requantize", "uint8", "--brick", "8", "--out", q.toString()).ok();
    VolumeMeta top = VolumeStore.readMeta(conf, hp(q));
    double peak = VolumeStore.readMeta(conf, hp(out)).seriesRange()[1];
    assertEquals("uint8", top.dtype);
    assertEquals(peak / 255, top.valueScale, 1e-12 * peak);
    for (int t = 0; t < 3; t++) {
      VolumeMeta m = VolumeStore.readTimestep(conf, hp(q), top, t);
      assertEquals(top.valueScale, m.valueScale);
      assertEquals(top.valueOffset, m.valueOffset);
      float[] got = VolumeStore.readVolume(conf, VolumeStore.timestepDir(hp(q), t), m).data();
      for (int i = 0; i < got.length; i++) {
        float want = SeriesFiles.value(DIMS, t, i % DIMS[0], (i / DIMS[0]) % DIMS[1], i / (DIMS[0] * DIMS[1]));
        assertEquals(want, got[i], top.valueScale / 2 * (1 + 1e-5), "timestep " + t + " voxel " + i);
      }
    }
  }

  @Test
  void fourDimensionalNrrdBecomesItsTimesteps() throws Exception {
    Path f = tmp.resolve("four.nrrd");
    SeriesFiles.nrrd4d(f, DIMS, 3);
    Path out = tmp.resolve("four");
    CliRunner.run(conf, "import", f.toString(), "--brick", "8", "--out", out.toString()).ok();
    assertSeries(out, 3, null);
    assertTrue(VolumeStore.readMeta(conf, hp(out)).timesteps.get(2).source.endsWith("four.nrrd, timestep 2"));
  }

  @Test
  void nibabelsFourDimensionalNiftiBecomesItsTimesteps() throws Exception {
    Path f = Path.of(System.getProperty("user.home"), ".cache/volmr/dicom-testdata/nibabel-5.4.2/nibabel/tests/data/"
        + "example4d.nii.gz");
    Assumptions.assumeTrue(Files.isRegularFile(f), "nibabel's example4d.nii.gz is fetched by scripts/setup --test");
    Path out = tmp.resolve("example4d");
    CliRunner.run(conf, "import", f.toString(), "--brick", "32", "--out", out.toString()).ok();
    VolumeMeta top = VolumeStore.readMeta(conf, hp(out));
    // nibabel: shape (128, 96, 24, 2)
    assertArrayEquals(new int[] {128, 96, 24}, top.dims);
    assertEquals(2, top.timestepCount());
    try (FourDSource all = NiftiReader.openTimesteps(f)) {
      for (int t = 0; t < 2; t++) {
        byte[] want;
        try (VolumeSource s = all.next()) {
          want = VolumeFiles.readAll(s);
        }
        VolumeMeta m = VolumeStore.readTimestep(conf, hp(out), top, t);
        float[] got = VolumeStore.readVolume(conf, VolumeStore.timestepDir(hp(out), t), m).data();
        for (int i = 0; i < got.length; i += 997) {
          assertEquals(org.volmr.volume.DType.parse(m.dtype).get(want, i), got[i], 0, "timestep " + t + " voxel " + i);
        }
      }
    }
  }
}
