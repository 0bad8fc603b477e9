package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;

/**
 * Progress on stderr when it is not a terminal (as under a test): plain lines with counts that
 * grow, at most one per {@code volmr.cli.progress-interval-ms}, a summary at the end, and nothing
 * at all with {@code --quiet}. The interval is made short here so a small job prints several lines.
 */
class ProgressReportingTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path nrrd;
  static Path vol;

  private static final Pattern RENDER_LINE =
      Pattern.compile("render: frame (\\d+)/6 \\((\\d+)%\\), bricks read (\\d+)/(\\d+)(, writing frames \\d+/6)?"
          + "(, ETA \\d+ (s|min \\d+ s))?");
  private static final Pattern IMPORT_LINE = Pattern.compile("import: brick (\\d+)/(\\d+) \\((\\d+)%\\)(, ETA .*)?");
  private static final Pattern TRADEOFF_LINE = Pattern.compile("tradeoff: setting (\\d+)/(\\d+) \\((\\d+)%\\), .+");

  @BeforeAll
  static void volume() throws Exception {
    conf = CliRunner.localConf(tmp);
    nrrd = tmp.resolve("ml.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "32,32,32", "--dtype", "uint8", "--out",
        nrrd.toString()).ok();
    vol = tmp.resolve("vol");
    CliRunner.run(conf, "-D", "volmr.cli.progress-interval-ms=0", "import", nrrd.toString(), "--brick", "8", "--out",
        vol.toString()).ok();
  }

  private static List<Matcher> matching(CliRunner.Result r, Pattern p) {
    List<Matcher> out = new ArrayList<>();
    for (String line : r.errLines()) {
      Matcher m = p.matcher(line);
      if (m.matches()) {
        out.add(m);
      }
    }
    return out;
  }

  @Test
  void importPrintsOneLinePerBrickAtIntervalZeroThenASummary() throws Exception {
    CliRunner.Result r = CliRunner.run(conf, "-D", "volmr.cli.progress-interval-ms=0", "import", nrrd.toString(), "--brick", "16",
        "--out", tmp.resolve("vol16").toString()).ok();
    List<Matcher> lines = matching(r, IMPORT_LINE);
    assertEquals(8, lines.size(), "one line per brick of 8: " + r.describe());
    for (int i = 0; i < lines.size(); i++) {
      assertEquals(i + 1, Integer.parseInt(lines.get(i).group(1)), "brick count " + r.describe());
      assertEquals("8", lines.get(i).group(2), r.describe());
      assertEquals((i + 1) * 100 / 8, Integer.parseInt(lines.get(i).group(3)), "percent " + r.describe());
    }
    String last = r.errLines().get(r.errLines().size() - 1);
    assertTrue(last.matches("import: 8 bricks in [0-9.]+ s, 32\\.0 KiB of voxels, [0-9.]+ KiB stored with ghost voxels"), last);
    assertEquals(lines.size() + 1, r.errLines().size(), "nothing else on stderr: " + r.describe());
  }

  @Test
  void renderLinesGrowAndTheSummaryNamesFramesBricksSamplesAndStages() throws Exception {
    ClAssume.openClAvailable();
    // the local runner's tasks report every 20 ms here, so a small job's counters move between lines
    CliRunner.Result r = CliRunner.run(conf, "-D", "volmr.cli.progress-interval-ms=30", "-D",
        "mapreduce.task.progress-report.interval=20", "render", vol.toString(), "--projection", "dvr", "--view", "30,25",
        "--size", "32x32", "--frames", "6", "--orbit", "360", "--out", tmp.resolve("orbit").toString()).ok();
    List<Matcher> lines = matching(r, RENDER_LINE);
    assertTrue(lines.size() >= 2, "several progress lines: " + r.describe());
    int[] prev = {-1, -1, -1};
    for (Matcher m : lines) {
      int[] now = {Integer.parseInt(m.group(1)), Integer.parseInt(m.group(2)), Integer.parseInt(m.group(3))};
      for (int i = 0; i < 3; i++) {
        assertTrue(now[i] >= prev[i], "frames, percent and bricks never go back: " + r.describe());
      }
      assertTrue(now[1] < 100 && now[0] <= 6 && now[2] <= Integer.parseInt(m.group(4)), m.group());
      prev = now;
    }
    Matcher first = lines.get(0);
    Matcher last = lines.get(lines.size() - 1);
    assertTrue(Integer.parseInt(last.group(2)) > Integer.parseInt(first.group(2)), "the percentage grows: " + r.describe());
    assertTrue(Integer.parseInt(last.group(1)) >= 1, "frames are counted: " + r.describe());

    List<String> err = r.errLines();
    String summary = err.get(err.size() - 3);
    String stages = err.get(err.size() - 2);
    String tuning = err.get(err.size() - 1);
    Matcher bricks = Pattern.compile("(\\d+) bricks read").matcher(r.out);
    assertTrue(bricks.find(), r.describe());
    assertTrue(summary.startsWith("render: 6 frame(s) in "), summary);
    assertTrue(summary.contains("bricks: " + bricks.group(1) + " read, " + (64 - Integer.parseInt(bricks.group(1))) + " culled of 64"),
        summary);
    assertTrue(summary.matches(".*samples: [1-9]\\d* lattice, [1-9]\\d* evaluated \\(\\d+%\\); shuffled [0-9.]+ [KM]iB.*"), summary);
    assertTrue(stages.matches("render: time per stage \\(summed over tasks\\): read [0-9.]+ s, convert .*, kernel [0-9.]+ s, "
        + ".*composite [0-9.]+ s, write frames [0-9.]+ s \\(by the (client|reducers)\\)"), stages);
    // the tests' JVM turns calibration off (pom.xml): the fixed choices, said so
    assertTrue(tuning.matches("render: tuning: packet (0|16), work-group tile 0 \\(1D\\) where one ray per work-item, skip "
        + "test per 4 samples, MIP in one pass, prefetch off \\(fixed: volmr.cl.tuning.enabled is false\\)"), tuning);
    assertEquals(lines.size() + 3, err.size(), "nothing else on stderr: " + r.describe());
  }

  @Test
  void theSummaryCountsTheBricksOutsideTheCropBoxAndClipPlanes() throws Exception {
    ClAssume.openClAvailable();
    // 64 bricks of 8: the crop keeps z <= 13.5 (2 of 4 brick layers), the plane x + y <= 30 leaves
    // out the 6 columns of bricks whose lowest corner has x + y = 8 (i + j) - 1 > 30 in each
    CliRunner.Result r = CliRunner.run(conf, "render", vol.toString(), "--projection", "mip", "--view", "30,25", "--size",
        "24x24", "--crop", "0:31,0:31,0:13", "--clip", "1,1,0,30", "--out", tmp.resolve("cut").toString()).ok();
    List<String> err = r.errLines();
    String summary = err.get(err.size() - 3);
    assertTrue(summary.contains("bricks: 20 read, 44 culled (44 outside the crop box and clip planes) of 64"), summary);
    CliRunner.Result whole = CliRunner.run(conf, "render", vol.toString(), "--projection", "mip", "--view", "30,25", "--size",
        "24x24", "--out", tmp.resolve("uncut").toString()).ok();
    String plain = whole.errLines().get(whole.errLines().size() - 3);
    assertTrue(plain.contains("bricks: 64 read, 0 culled of 64"), "no crop, no planes: the line as before: " + plain);
  }

  @Test
  void tradeoffCountsSettings() throws Exception {
    ClAssume.openClAvailable();
    CliRunner.Result r = CliRunner.run(conf, "-D", "volmr.cli.progress-interval-ms=0", "tradeoff", vol.toString(), "--projection",
        "mip", "--size", "16x16", "--repeats", "1", "--out", tmp.resolve("tradeoff").toString()).ok();
    List<Matcher> lines = matching(r, TRADEOFF_LINE);
    assertTrue(lines.size() >= 3, r.describe());
    int n = Integer.parseInt(lines.get(0).group(2));
    assertEquals(n, lines.size(), "one line per setting: " + r.describe());
    for (int i = 0; i < n; i++) {
      assertEquals(i + 1, Integer.parseInt(lines.get(i).group(1)), r.describe());
    }
    String last = r.errLines().get(r.errLines().size() - 1);
    assertTrue(last.startsWith("tradeoff: " + n + " settings x 1 timed renders"), last);
  }

  @Test
  void quietPrintsNothingOnStderrAndKeepsTheResultLine() throws Exception {
    ClAssume.openClAvailable();
    Path qvol = tmp.resolve("quiet-vol");
    CliRunner.Result imp = CliRunner.run(conf, "-D", "volmr.cli.progress-interval-ms=0", "import", nrrd.toString(), "--brick", "8",
        "--quiet", "--out", qvol.toString()).ok();
    assertEquals("", imp.err, imp.describe());
    assertTrue(imp.out.startsWith("imported "), imp.describe());
    Path out = tmp.resolve("quiet-render");
    CliRunner.Result r = CliRunner.run(conf, "-D", "volmr.cli.progress-interval-ms=0", "render", qvol.toString(), "--projection",
        "mip", "--size", "32x32", "--frames", "3", "--orbit", "90", "-q", "--out", out.toString()).ok();
    assertEquals("", r.err, r.describe());
    assertTrue(r.out.startsWith("rendered 3 frame(s)"), r.describe());
    assertTrue(Files.exists(out.resolve("_SUCCESS")), "the render itself happened");
    CliRunner.Result t = CliRunner.run(conf, "-D", "volmr.cli.progress-interval-ms=0", "tradeoff", qvol.toString(), "--projection",
        "mip", "--size", "16x16", "--repeats", "1", "--quiet", "--out", tmp.resolve("quiet-tradeoff").toString()).ok();
    assertEquals("", t.err, t.describe());
  }

  @Test
  void aBadIntervalIsABadParameter() throws Exception {
    Path out = tmp.resolve("bad-interval");
    CliRunner.Result r = CliRunner.run(conf, "-D", "volmr.cli.progress-interval-ms=soon", "import", nrrd.toString(), "--brick", "8",
        "--out", out.toString());
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    assertTrue(r.errLines().get(0).contains("volmr.cli.progress-interval-ms must be an integer"), r.describe());
    assertFalse(Files.exists(out), "no output");
  }

  /** The seconds of the last ETA in {@code lines}, -1 when none. */
  static long lastEta(String lines) {
    Matcher m = Pattern.compile("ETA (\\d+) s$|ETA (\\d+) min (\\d+) s$").matcher("");
    long eta = -1;
    for (String l : lines.split("\n")) {
      if (m.reset(l).find()) {
        eta = m.group(1) != null ? Long.parseLong(m.group(1)) : 60 * Long.parseLong(m.group(2)) + Long.parseLong(m.group(3));
      }
    }
    return eta;
  }

  /**
   * A render of many small frames, where the reducers' phase is slow after a fast map phase (30,000 8x8 frames: the
   * mappers 30 s, the reducers 120 s): halfway through the reduce the ETA is about the minute left, where the rate since
   * the start (the ETA before phases were told apart) said 6 s, and "ETA 1 s" near the end of the map phase's share.
   */
  @Test
  void theEtaTimesTheReducePhaseByItsOwnRate() {
    Configuration c = new Configuration(false);
    c.set("volmr.cli.progress-interval-ms", "1000");
    long[] now = {0};
    java.io.ByteArrayOutputStream bytes = new java.io.ByteArrayOutputStream();
    java.io.PrintStream err = new java.io.PrintStream(bytes, true, java.nio.charset.StandardCharsets.UTF_8);
    int frames = 30_000;
    Progress p = new Progress(c, false, "render", "frame", frames, 0, () -> now[0], err);
    for (int t = 1; t <= 150; t++) {
      now[0] = t * 1_000_000_000L;
      double map = Math.min(1, t / 30.0);
      double reduce = t <= 30 ? 0 : (t - 30) / 120.0;
      p.phase(map >= 1 ? 1 : 0);
      p.update(frames * Math.min(0.999, RenderCommand.MAP_SHARE * map + RenderCommand.REDUCE_SHARE * reduce), null);
      if (t == 30) {
        String out = bytes.toString(java.nio.charset.StandardCharsets.UTF_8).strip();
        String line = out.substring(out.lastIndexOf('\n') + 1);
        assertFalse(line.contains("ETA"), "the reduce phase's first line has no rate of its own yet: " + line);
      }
      if (t == 29) {
        long eta = lastEta(bytes.toString(java.nio.charset.StandardCharsets.UTF_8));
        assertTrue(eta >= 1 && eta <= 10, "in the map phase the rest is timed at its rate: " + eta);
      }
      if (t == 90) {
        long eta = lastEta(bytes.toString(java.nio.charset.StandardCharsets.UTF_8));
        assertTrue(eta >= 50 && eta <= 100, "halfway through the reduce phase, about its minute left (and the frames' "
            + "share at its rate): ETA " + eta + " s\n" + bytes);
      }
    }
    long eta = lastEta(bytes.toString(java.nio.charset.StandardCharsets.UTF_8));
    assertTrue(eta >= 0 && eta <= 35, "near the end, little left: " + eta);
    p.close();
  }
}
