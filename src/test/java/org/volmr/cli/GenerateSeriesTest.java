package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.List;
import java.util.stream.Collectors;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.DType;
import org.volmr.volume.NrrdReader;
import org.volmr.volume.VolumeFiles;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeSource;

class GenerateSeriesTest {
  @TempDir
  Path dir;

  private static byte[] read(Path f) throws Exception {
    try (VolumeSource src = NrrdReader.open(f)) {
      return VolumeFiles.readAll(src);
    }
  }

  @Test
  void writesOneFileATimestepAtEvenlySpacedTimes() throws Exception {
    Configuration conf = CliRunner.localConf(dir);
    Path out = dir.resolve("series");
    CliRunner.run(conf, "generate", "--shape", "plume", "--dims", "12,10,8", "--dtype", "float32", "--timesteps", "3",
        "--encoding", "raw", "--out", out.toString()).ok();
    List<String> names;
    try (Stream<Path> s = Files.list(out)) {
      names = s.map(p -> p.getFileName().toString()).sorted().collect(Collectors.toList());
    }
    assertEquals(List.of("plume-000.nrrd", "plume-001.nrrd", "plume-002.nrrd"), names);
    try (Stream<Path> s = Files.list(dir)) {
      assertEquals(0, s.filter(p -> p.getFileName().toString().startsWith(".series.tmp")).count(), "no temporary folder left");
    }
    for (int i = 0; i < 3; i++) {
      Path expected = dir.resolve("expected-" + i + ".nrrd");
      VolumeGenerator.writeNrrd(VolumeGenerator.Shape.PLUME, new int[] {12, 10, 8}, DType.FLOAT32, 1, i / 2.0, false, expected);
      assertTrue(Arrays.equals(read(expected), read(out.resolve(names.get(i)))), "timestep " + i + " is the plume at t = " + i / 2.0);
    }
    assertFalse(Arrays.equals(read(out.resolve(names.get(0))), read(out.resolve(names.get(1)))));
  }

  @Test
  void refusesTimeForShapesThatDoNotMoveAndAnExistingDirectory() throws Exception {
    Configuration conf = CliRunner.localConf(dir);
    CliRunner.Result r = CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "8,8,8", "--timesteps", "2",
        "--out", dir.resolve("s").toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("--time and --timesteps are for --shape plume"), r.describe());
    r = CliRunner.run(conf, "generate", "--shape", "plume", "--dims", "8,8,8", "--time", "1.5",
        "--out", dir.resolve("p.nrrd").toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("--time must lie in [0, 1], got 1.5"), r.describe());
    Files.createDirectory(dir.resolve("taken"));
    r = CliRunner.run(conf, "generate", "--shape", "plume", "--dims", "8,8,8", "--timesteps", "2",
        "--out", dir.resolve("taken").toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("already exists"), r.describe());
    try (Stream<Path> s = Files.list(dir.resolve("taken"))) {
      assertEquals(0, s.count(), "nothing written into the existing directory");
    }
  }
}
