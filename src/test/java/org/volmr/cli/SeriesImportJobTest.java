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
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.SeriesFiles;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * {@code volmr import --job} on Hadoop's local runner: one map task per file gives the very store
 * the import in process gives (every timestep's bricks and cell ranges the same bytes, the same
 * ranges, times and layout); a mismatch or an unreadable file fails the job in one line naming the
 * file, with nothing left at the output.
 */
class SeriesImportJobTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static final int[] DIMS = {20, 16, 12};
  static Path src;

  @BeforeAll
  static void files() throws Exception {
    conf = CliRunner.localConf(tmp);
    src = Files.createDirectories(tmp.resolve("src"));
    for (int t : new int[] {1, 2, 10}) {
      SeriesFiles.nrrd(src.resolve("t" + t + ".nrrd"), DIMS, t == 10 ? 2 : t - 1);
    }
  }

  static org.apache.hadoop.fs.Path hp(Path p) {
    return new org.apache.hadoop.fs.Path(p.toUri());
  }

  @Test
  void theJobWritesTheStoreTheImportInProcessWrites() throws Exception {
    Path inProcess = tmp.resolve("inprocess");
    CliRunner.run(conf, "import", src.resolve("t*.nrrd").toString(), "--brick", "8", "--time", "0,2,4", "--out",
        inProcess.toString()).ok();
    Path byJob = tmp.resolve("byjob");
    CliRunner.Result r = CliRunner.run(conf, "import", "--job", src.resolve("t*.nrrd").toString(), "--brick", "8", "--time",
        "0,2,4", "--out", byJob.toString()).ok();
    assertTrue(r.out.contains("in one job: 3 timesteps of 20x16x12"), r.describe());
    VolumeMeta a = VolumeStore.readMeta(conf, hp(inProcess));
    VolumeMeta b = VolumeStore.readMeta(conf, hp(byJob));
    assertEquals(3, b.timestepCount());
    for (int t = 0; t < 3; t++) {
      assertEquals(a.timesteps.get(t).time, b.timesteps.get(t).time);
      assertArrayEquals(a.timesteps.get(t).valueRange, b.timesteps.get(t).valueRange);
      assertEquals(a.timesteps.get(t).dir, b.timesteps.get(t).dir);
      assertTrue(b.timesteps.get(t).source.endsWith(List.of("t1.nrrd", "t2.nrrd", "t10.nrrd").get(t)),
          b.timesteps.get(t).source);
      String sub = t == 0 ? "" : VolumeMeta.timestepDir(t);
      // bricks.seq differs in its SequenceFile sync marks alone (random per file): its records are compared by their
      // offsets, lengths and CRC32Cs below, and the voxels read back
      assertArrayEquals(Files.readAllBytes(inProcess.resolve(sub).resolve(VolumeMeta.CELLS_FILE)),
          Files.readAllBytes(byJob.resolve(sub).resolve(VolumeMeta.CELLS_FILE)), "timestep " + t + "'s cells.bin");
      VolumeMeta ma = VolumeStore.readTimestep(conf, hp(inProcess), a, t);
      VolumeMeta mb = VolumeStore.readTimestep(conf, hp(byJob), b, t);
      assertArrayEquals(VolumeStore.readVolume(conf, VolumeStore.timestepDir(hp(inProcess), t), ma).data(),
          VolumeStore.readVolume(conf, VolumeStore.timestepDir(hp(byJob), t), mb).data(), "timestep " + t + "'s voxels");
      for (int i = 0; i < ma.bricks.size(); i++) {
        BrickInfo x = ma.bricks.get(i);
        BrickInfo y = mb.bricks.get(i);
        assertEquals(List.of(x.offset, x.length, x.crc32c, x.min, x.max, x.cellsOffset, x.cellsCrc32c),
            List.of(y.offset, y.length, y.crc32c, y.min, y.max, y.cellsOffset, y.cellsCrc32c), "timestep " + t + " brick " + i);
      }
    }
    try (var names = Files.list(byJob)) {
      assertEquals(List.of("bricks.seq", "cells.bin", "timestep-00001", "timestep-00002", "volume.json"),
          names.map(p -> p.getFileName().toString()).filter(n -> !n.startsWith(".")).sorted().toList(),
          "nothing of the job is left");
    }
  }

  @Test
  void aMismatchOrABadFileFailsNamingItWithNothingLeft() throws Exception {
    Path bad = Files.createDirectories(tmp.resolve("bad"));
    SeriesFiles.nrrd(bad.resolve("a1.nrrd"), DIMS, 0);
    SeriesFiles.nrrd(bad.resolve("a2.nrrd"), new int[] {20, 15, 12}, 1);
    CliRunner.Result r = CliRunner.run(conf, "import", "--job", bad.resolve("a*.nrrd").toString(), "--brick", "8", "--out",
        tmp.resolve("o1").toString());
    assertEquals(2, r.exit, r.describe());
    assertNull(org.volmr.testutil.ErrorForm.check(r, "import", java.util.Set.of(2), List.of("a2.nrrd", "dims")));
    assertEquals(1, r.errLines().size(), r.describe());
    assertTrue(r.err.contains("a2.nrrd") && r.err.contains("dims 20,15,12 differ from 20,16,12"), r.describe());
    assertFalse(Files.exists(tmp.resolve("o1")));

    Path cut = bad.resolve("a3.nrrd");
    byte[] whole = Files.readAllBytes(bad.resolve("a1.nrrd"));
    Files.write(cut, java.util.Arrays.copyOf(whole, whole.length - 7));
    r = CliRunner.run(conf, "import", "--job", bad.resolve("a1.nrrd").toString(), cut.toString(), "--brick", "8", "--out",
        tmp.resolve("o2").toString());
    assertEquals(1, r.exit, r.describe());
    assertNull(org.volmr.testutil.ErrorForm.check(r, "import", java.util.Set.of(1), List.of("a3.nrrd", "truncated")));
    assertFalse(Files.exists(tmp.resolve("o2")));
    try (var left = Files.list(tmp)) {
      assertTrue(left.noneMatch(p -> p.getFileName().toString().startsWith(".o")), "no temporary directory left");
    }
  }

  @Test
  void flagsTheJobCannotTakeAreRefused() throws Exception {
    CliRunner.Result r = CliRunner.run(conf, "import", "--job", src.resolve("t*.nrrd").toString(), "--brick", "8",
        "--requantize", "uint8", "--out", tmp.resolve("o3").toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("--requantize with --job needs --range"), r.describe());
    r = CliRunner.run(conf, "import", "--job", src.resolve("none*.nrrd").toString(), "--brick", "8", "--out",
        tmp.resolve("o4").toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("no file matches"), r.describe());
  }
}
