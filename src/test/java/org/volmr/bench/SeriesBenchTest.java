package org.volmr.bench;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.Reader;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import org.apache.commons.csv.CSVFormat;
import org.apache.commons.csv.CSVParser;
import org.apache.commons.csv.CSVRecord;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.DType;
import org.volmr.volume.NrrdReader;
import org.volmr.volume.VolumeFiles;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeSource;

class SeriesBenchTest {
  @TempDir
  Path dir;

  @Test
  void oneJobSeparateJobsAndVtkOnTheSameFilesWithTheirRatios() throws Exception {
    ClAssume.openClAvailable();
    Configuration conf = CliRunner.localConf(dir);
    Path volmrLog = dir.resolve("volmr.log");
    Path volmr = dir.resolve("fake_volmr.sh");
    // a render writes one PNG a frame into --out: three with --timesteps all, one without
    Files.writeString(volmr, """
        #!/bin/bash
        set -eu
        echo "$*" >> 'LOG'
        out=; n=1; cmd=$1
        while [ $# -gt 0 ]; do
          case $1 in --out) out=$2; shift;; --timesteps) n=3; shift;; esac
          shift
        done
        if [ "$cmd" = render ]; then
          mkdir -p "$out"; for ((i = 0; i < n; i++)); do : > "$out/frame-$i.png"; done; sleep 0.2
        else
          mkdir -p "$out"
        fi
        """.replace("LOG", volmrLog.toString()));
    assertTrue(volmr.toFile().setExecutable(true));
    Path vtkLog = dir.resolve("vtk.log");
    Path vtk = dir.resolve("fake_vtk.sh");
    Files.writeString(vtk, "set -eu\necho \"$*\" >> '" + vtkLog + "'\nsleep 0.1\n");
    Path work = dir.resolve("work");
    Path out = dir.resolve("out");
    CliRunner.run(conf, "bench", "--series", "3", "--series-edge", "12", "--image", "24", "--rounds", "2", "--brick", "8",
        "--vtk-python", "/bin/bash", "--vtk-script", vtk.toString(), "--volmr-script", volmr.toString(), "--no-limit",
        "--work", work.toString(), "--out", out.toString()).ok();

    // the files are the plume at t = 0, 0.5, 1, raw float32
    Path series = work.resolve("plume-12-t3");
    List<Path> files = List.of(series.resolve("plume-000.nrrd"), series.resolve("plume-001.nrrd"), series.resolve("plume-002.nrrd"));
    for (int i = 0; i < 3; i++) {
      byte[] expect = new byte[12 * 12 * 12 * 4];
      try (VolumeSource g = VolumeGenerator.source(VolumeGenerator.Shape.PLUME, new int[] {12, 12, 12}, DType.FLOAT32, 1, i / 2.0)) {
        g.readSlices(12, expect, 0);
      }
      try (VolumeSource r = NrrdReader.open(files.get(i))) {
        assertArrayEquals(expect, VolumeFiles.readAll(r), "timestep " + i);
      }
    }
    List<String> calls = Files.readAllLines(volmrLog);
    String seriesImport = "import " + series.resolve("*.nrrd") + " --brick 8 --quiet --out " + work.resolve("series-store");
    assertEquals(1 + 2, calls.stream().filter(seriesImport::equals).count(), "a warm-up and two rounds: " + calls);
    assertEquals(3, calls.stream().filter(c -> c.startsWith("render " + work.resolve("series-store") + " --timesteps all --scene ")).count());
    for (Path f : files) {
      assertEquals(2, calls.stream().filter(c -> c.startsWith("import " + f + " --brick 8")).count(), f + " imported alone each round");
    }
    assertEquals(2 * 3, calls.stream().filter(c -> c.startsWith("render " + work.resolve("separate-store") + " --scene ")).count());
    List<String> vtkCalls = Files.readAllLines(vtkLog);
    assertEquals(2, vtkCalls.size());
    assertTrue(vtkCalls.get(0).contains("--series " + work.resolve("series-files.txt") + " --dims 12,12,12 --mode dvr --size 24"),
        vtkCalls.get(0));
    assertEquals(files.stream().map(Path::toString).toList(), Files.readAllLines(work.resolve("series-files.txt")));
    org.volmr.scene.SceneSpec spec = new com.fasterxml.jackson.databind.ObjectMapper().readValue(
        work.resolve("series-scene.json").toFile(), org.volmr.scene.SceneSpec.class);
    assertEquals("dvr", spec.projection);
    assertEquals(24, spec.width);

    List<CSVRecord> rows;
    try (Reader r = Files.newBufferedReader(out.resolve("bench.csv"));
        CSVParser p = CSVFormat.DEFAULT.builder().setHeader().setSkipHeaderRecord(true).build().parse(r)) {
      rows = p.getRecords();
    }
    assertEquals(2, rows.size());
    double[] job = rows.stream().mapToDouble(r -> Double.parseDouble(r.get("job_import_s")) + Double.parseDouble(r.get("job_render_s"))).toArray();
    double[] sep = rows.stream().mapToDouble(r -> Double.parseDouble(r.get("separate_import_s"))
        + Double.parseDouble(r.get("separate_render_s"))).toArray();
    double[] vt = rows.stream().mapToDouble(r -> Double.parseDouble(r.get("vtk_s"))).toArray();
    for (int r = 0; r < 2; r++) {
      assertTrue(job[r] >= 0.2 && sep[r] >= 3 * 0.2 && vt[r] >= 0.1, "each way's sleeps are in its time: " + rows.get(r));
    }
    double mj = BenchReport.median(job);
    double ms = BenchReport.median(sep);
    double mv = BenchReport.median(vt);
    String md = Files.readString(out.resolve("bench.md"));
    assertTrue(md.lines().findFirst().orElseThrow().matches("# Bench: a time series, VolMR beside VTK on .*, [0-9]+ cores"), md);
    String jobRow = "| VolMR, one job | " + BenchReport.fmt(BenchReport.median(rows.stream().mapToDouble(r -> Double.parseDouble(r.get("job_import_s"))).toArray()))
        + " | " + BenchReport.fmt(BenchReport.median(rows.stream().mapToDouble(r -> Double.parseDouble(r.get("job_render_s"))).toArray()))
        + " | " + BenchReport.fmt(mj) + " | " + BenchReport.fmt(mj / 3) + " | " + BenchReport.fmt(ms / mj) + " | " + BenchReport.fmt(mj / mv) + " |";
    assertTrue(md.contains(jobRow), jobRow + " in\n" + md);
    assertTrue(md.contains("| VTK, one process |  |  | " + BenchReport.fmt(mv) + " | "), md);
    assertTrue(md.contains("one job at least 10x the throughput of separate jobs (" + BenchReport.fmt(ms / mj) + ": "), md);
  }
}
