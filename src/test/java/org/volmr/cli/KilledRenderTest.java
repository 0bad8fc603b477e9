package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.concurrent.TimeUnit;
import java.util.stream.Collectors;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.FrameWriter;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;

/**
 * A render killed in a real child process (the CLI's main class on this test's class path):
 * SIGTERM removes its unfinished output and the local runner's staging and job-cache folders it
 * made, says so in one line and exits 143; after SIGKILL nothing looks complete (no output published, only the hidden temporary
 * directory) and a rerun to the same output works.
 */
class KilledRenderTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path volume;

  @BeforeAll
  static void volume() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("v.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "32,32,32", "--out", nrrd.toString()).ok();
    volume = tmp.resolve("vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", volume.toString()).ok();
  }

  /** A child JVM rendering many frames to {@code out}, with Hadoop's scratch folders under {@code base}. */
  static Process startRender(Path base, Path out) throws Exception {
    List<String> cmd = new ArrayList<>(List.of(Path.of(System.getProperty("java.home"), "bin", "java").toString(), "-Xmx512m",
        "-cp", System.getProperty("java.class.path"), VolmrTool.class.getName(),
        "-D", "hadoop.tmp.dir=" + base.resolve("hadoop-tmp"),
        "-D", "mapreduce.jobtracker.staging.root.dir=" + base.resolve("staging"),
        "-D", "mapreduce.framework.name=local", "-D", "fs.defaultFS=file:///",
        "render", volume.toString(), "--projection", "dvr", "--size", "96x96", "--frames", "2000", "--orbit", "360",
        "--out", out.toString()));
    return new ProcessBuilder(cmd).redirectErrorStream(true).redirectOutput(base.resolve("child.log").toFile()).start();
  }

  /** Waits until the child's job runs: its temporary output and its private local-runner folders exist. */
  static void awaitJob(Process p, Path base, Path out) throws Exception {
    long end = System.nanoTime() + TimeUnit.SECONDS.toNanos(120);
    while (System.nanoTime() < end) {
      assertTrue(p.isAlive(), "the render ended before it could be killed: " + log(base));
      if (!named(out.getParent(), "." + out.getFileName() + ".tmp-").isEmpty()
          && !named(base.resolve("staging"), "volmr-").isEmpty()
          && !named(base.resolve("hadoop-tmp/mapred/local"), "volmr-").isEmpty()
          && Files.exists(only(out.getParent(), "." + out.getFileName() + ".tmp-").resolve("_tiles"))) {
        Thread.sleep(1000); // tasks running and writing
        return;
      }
      Thread.sleep(100);
    }
    throw new AssertionError("the job did not start: " + log(base));
  }

  static String log(Path base) throws Exception {
    Path f = base.resolve("child.log");
    return Files.exists(f) ? Files.readString(f, StandardCharsets.UTF_8) : "";
  }

  static List<String> named(Path dir, String prefix) throws Exception {
    if (!Files.isDirectory(dir)) {
      return List.of();
    }
    try (Stream<Path> s = Files.list(dir)) {
      return s.map(x -> x.getFileName().toString()).filter(n -> n.startsWith(prefix)).sorted().collect(Collectors.toList());
    }
  }

  static Path only(Path dir, String prefix) throws Exception {
    List<String> n = named(dir, prefix);
    return n.isEmpty() ? dir.resolve("none") : dir.resolve(n.get(0));
  }

  @Test
  void sigtermRemovesThePartialOutputAndTheJobsScratchFolders() throws Exception {
    Path base = Files.createDirectory(tmp.resolve("term"));
    Path out = base.resolve("out");
    Process p = startRender(base, out);
    try {
      awaitJob(p, base, out);
      p.destroy(); // SIGTERM
      assertTrue(p.waitFor(60, TimeUnit.SECONDS), "the child exits after SIGTERM");
    } finally {
      p.destroyForcibly();
    }
    assertEquals(143, p.exitValue(), "128 + SIGTERM, as shells expect: " + log(base));
    assertFalse(Files.exists(out), "no output published: " + log(base));
    assertEquals(List.of(), named(base, ".out.tmp-"), "the temporary output is removed: " + log(base));
    assertEquals(List.of(), named(base.resolve("staging"), "volmr-"), "the job's staging folder is removed");
    assertEquals(List.of(), named(base.resolve("hadoop-tmp/mapred/local"), "volmr-"), "the job's local job cache is removed");
    List<String> said = log(base).lines().filter(l -> l.startsWith("volmr")).collect(Collectors.toList());
    assertEquals(List.of("volmr render: stopped by SIGTERM; nothing written to " + out), said, log(base));
    assertFalse(log(base).contains("Exception"), "no exception's name, no error of the killed job: " + log(base));
  }

  @Test
  void afterSigkillNothingLooksCompleteAndARerunWorks() throws Exception {
    Path base = Files.createDirectory(tmp.resolve("kill"));
    Path out = base.resolve("out");
    Process p = startRender(base, out);
    try {
      awaitJob(p, base, out);
      p.destroyForcibly(); // SIGKILL: no hook runs
      assertTrue(p.waitFor(60, TimeUnit.SECONDS));
    } finally {
      p.destroyForcibly();
    }
    assertFalse(Files.exists(out), "nothing published at the output");
    List<String> left = named(base, ".out.tmp-");
    assertEquals(1, left.size(), "only the hidden temporary directory is left: " + left);
    assertFalse(Files.exists(base.resolve(left.get(0)).resolve(FrameWriter.SUCCESS)), "and it is not marked complete");
    CliRunner.run(conf, "render", volume.toString(), "--size", "24x24", "--out", out.toString()).ok();
    assertTrue(Files.exists(out.resolve(FrameWriter.SUCCESS)) && Files.exists(out.resolve(FrameWriter.stem(0) + ".png")),
        "a rerun to the same output completes");
  }
}
