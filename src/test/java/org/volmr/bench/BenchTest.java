package org.volmr.bench;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.Reader;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.stream.Collectors;
import org.apache.commons.csv.CSVFormat;
import org.apache.commons.csv.CSVParser;
import org.apache.commons.csv.CSVRecord;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;

/**
 * The bench on a tiny case, VolMR's side only (VTK needs the Python environment scripts/bench
 * makes): one CSV row per (case, runner, round) with the documented columns, times that add up,
 * the same samples in both VolMR runners, and a report table per case. Timings are not asserted.
 */
class BenchTest {
  @TempDir
  static Path tmp;

  static Configuration conf;

  @BeforeAll
  static void setUp() {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
  }

  @Test
  void rowsColumnsAndReportForEveryCaseAndRunner() throws Exception {
    Path out = tmp.resolve("out");
    CliRunner.run(conf, "bench", "--volumes", "noise,marschner-lobb", "--sizes", "20", "--frames", "3", "--image", "24",
        "--rounds", "2", "--brick", "8,10", "--runners", "local,job", "--work", tmp.resolve("work").toString(), "--commit",
        "abc1234", "--out", out.toString()).ok();
    List<CSVRecord> rows;
    try (Reader r = Files.newBufferedReader(out.resolve("bench.csv"));
        CSVParser p = CSVFormat.DEFAULT.builder().setHeader().setSkipHeaderRecord(true).build().parse(r)) {
      assertEquals(Bench.COLUMNS, p.getHeaderNames());
      rows = p.getRecords();
    }
    assertEquals(2 * 2 * 2 * 2 * 2, rows.size(), "volumes x modes x runners x rounds x brick edges");
    assertEquals(List.of("10", "8"), rows.stream().map(r -> r.get("brick")).distinct().sorted().toList(), "brick edges");
    for (CSVRecord row : rows) {
      String what = row.get("volume") + " " + row.get("mode") + " " + row.get("runner") + " round " + row.get("round");
      double median = Double.parseDouble(row.get("median_frame_s"));
      assertTrue(median > 0, what + ": a time per frame");
      assertTrue(Long.parseLong(row.get("samples")) > 0, what + ": samples taken");
      assertEquals("20x20x20", row.get("dims"));
      double stages = 0;
      for (String c : List.of("read_s", "convert_s", "upload_s", "ray_setup_s", "kernel_s", "fragment_cut_s", "composite_s")) {
        stages += Double.parseDouble(row.get(c));
      }
      double kernel = Double.parseDouble(row.get("kernel_s"));
      assertTrue(kernel > 0, what + ": kernel time");
      double overlap = Double.parseDouble(row.get("overlap_s"));
      assertTrue(overlap >= 0 && overlap <= kernel, what + ": overlap " + overlap + " s within the kernel's " + kernel + " s");
      if (row.get("runner").equals("local")) {
        // streaming hides kernel time behind the host's stages: the stages less that fit in the frame
        assertTrue(stages - overlap <= median * 1.05 + 1e-3,
            what + ": the stages (" + stages + " s, " + overlap + " s overlapped) fit in the frame (" + median + " s)");
        assertTrue(Double.parseDouble(row.get("first_frame_s")) > 0, what + ": first frame timed apart");
      } else {
        assertTrue(Long.parseLong(row.get("shuffle_bytes")) > 0, what + ": the job shuffled fragments");
        assertTrue(Double.parseDouble(row.get("write_s")) > 0, what + ": the job wrote frames");
      }
    }
    // the same rays and samples whichever VolMR runner; another brick edge groups the rays into
    // other packets, whose leaps over skippable cells may evaluate a few samples more or fewer
    for (String v : List.of("noise-20", "marschner-lobb-20")) {
      for (String m : List.of("mip", "dvr")) {
        List<Long> perEdge = new java.util.ArrayList<>();
        for (String b : List.of("8", "10")) {
          List<String> samples = rows.stream().filter(r -> r.get("volume").equals(v) && r.get("mode").equals(m)
              && r.get("brick").equals(b)).map(r -> r.get("samples")).distinct().collect(Collectors.toList());
          assertEquals(1, samples.size(), v + " " + m + " bricks of " + b + ": samples per runner " + samples);
          perEdge.add(Long.parseLong(samples.get(0)));
        }
        assertEquals(perEdge.get(0), perEdge.get(1), 0.01 * perEdge.get(0), v + " " + m + ": samples per brick edge " + perEdge);
      }
    }
    String md = Files.readString(out.resolve("bench.md"));
    assertTrue(md.contains("commit abc1234"), md);
    // the device's sample limit, and every VolMR row's kernel rate against it
    assertTrue(md.matches("(?s).*\\| float32 \\| [0-9.]+ M \\|.*"), "the float32 sample limit in\n" + md);
    assertTrue(md.matches("(?s).*\\| uint8 \\| [0-9.]+ M \\|.*"), "the uint8 sample limit in\n" + md);
    assertEquals(2 * 2 * 2 * 2, md.split("% of float32 \\|", -1).length - 1, "a kernel rate for each volume, mode, runner and brick edge");
    for (String v : List.of("noise-20", "marschner-lobb-20")) {
      for (String m : List.of("mip", "dvr")) {
        for (String runner : List.of("local", "job")) {
          for (String b : List.of("8", "10")) {
            assertTrue(md.contains("| " + v + " (20x20x20) | " + m + " | " + runner + " b" + b + " |"),
                v + " " + m + " " + runner + " bricks of " + b + " in\n" + md);
            assertTrue(md.contains("| " + v + " | " + m + " | " + runner + " b" + b + " |"), "stage row in\n" + md);
          }
        }
      }
    }
  }

  /** {@code --ert} sets VolMR's DVR termination (the report says which), so rays stop sooner at a lower threshold. */
  @Test
  void ertSetsVolmrsEarlyTerminationAndTheReportSaysSo() throws Exception {
    long[] samples = new long[2];
    String[] erts = {null, "0.2"};
    for (int k = 0; k < 2; k++) {
      Path out = tmp.resolve("ert" + k);
      List<String> args = new java.util.ArrayList<>(List.of("bench", "--volumes", "noise", "--sizes", "20", "--frames", "2",
          "--image", "24", "--rounds", "1", "--brick", "10", "--modes", "dvr", "--runners", "local", "--work",
          tmp.resolve("work").toString(), "--out", out.toString()));
      if (erts[k] != null) {
        args.addAll(List.of("--ert", erts[k]));
      }
      CliRunner.run(conf, args.toArray(new String[0])).ok();
      String md = Files.readString(out.resolve("bench.md"));
      assertTrue(md.contains("early ray termination at " + (erts[k] == null ? "the default 0.999" : "0.2")), md);
      try (Reader r = Files.newBufferedReader(out.resolve("bench.csv"));
          CSVParser p = CSVFormat.DEFAULT.builder().setHeader().setSkipHeaderRecord(true).build().parse(r)) {
        samples[k] = Long.parseLong(p.getRecords().get(0).get("samples"));
      }
    }
    assertTrue(samples[1] < samples[0], "rays stop sooner at 0.2: " + samples[1] + " against " + samples[0] + " samples");
  }

  @Test
  void badOptionsExit2NamingTheOption() throws Exception {
    for (String[] bad : new String[][] {{"--modes", "iso"}, {"--runners", "paraview"}, {"--frames", "1"}, {"--image", "0"}, {"--brick", "64,0"},
        {"--ert", "0"}, {"--ert", "1.5"}}) {
      CliRunner.Result r = CliRunner.run(conf, "bench", bad[0], bad[1], "--out", tmp.resolve("bad").toString());
      assertEquals(2, r.exit, r.describe());
      assertTrue(r.err.contains(bad[0]), r.describe());
      assertTrue(!Files.exists(tmp.resolve("bad")), "nothing written");
    }
  }
}
