package org.volmr;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;
import java.util.concurrent.TimeUnit;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeEach;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.FakeTools;

/**
 * {@code scripts/submit} against a fake {@code hadoop} executable that records its arguments: the
 * command lines it builds (the job jar, no class name after it since the manifest names it, -D
 * options before the subcommand, the staging put of a local volume and its removal) and its
 * errors without {@code hadoop} on PATH or without HADOOP_CONF_DIR.
 */
class SubmitScriptTest {
  static final Path SCRIPT = Path.of("scripts/submit").toAbsolutePath();
  static final String SYSTEM_PATH = "/usr/local/bin:/usr/bin:/bin";

  @TempDir
  Path tmp;

  Path fakeBin;
  Path log;
  Path jar;
  Path confDir;

  @BeforeEach
  void fakeHadoop() throws IOException {
    for (String dir : SYSTEM_PATH.split(":")) {
      Assumptions.assumeFalse(Files.exists(Path.of(dir, "hadoop")), "a real hadoop in " + dir + " would shadow the missing one");
    }
    fakeBin = Files.createDirectories(tmp.resolve("bin"));
    log = tmp.resolve("hadoop-calls.log");
    FakeTools.executable(fakeBin.resolve("hadoop"), "#!/usr/bin/env bash\n"
        + "printf '%s\\n' \"$@\" >> \"$FAKE_LOG\"\n"
        + "echo '<end>' >> \"$FAKE_LOG\"\n"
        + "case \"$1 $*\" in\n"
        + "  jar*) exit \"${FAKE_JAR_RC:-0}\" ;;\n"
        + "  *' -put '*) exit \"${FAKE_PUT_RC:-0}\" ;;\n"
        + "esac\n"
        + "exit 0\n");
    jar = Files.writeString(tmp.resolve("volmr-9.9-job.jar"), "not really a jar");
    confDir = Files.createDirectories(tmp.resolve("hadoop-conf"));
  }

  /** What one run of the script did. */
  static final class Run {
    int exit;
    String err;
    List<List<String>> calls = new ArrayList<>();
  }

  Run submit(Map<String, String> env, String... args) throws Exception {
    List<String> cmd = new ArrayList<>(List.of("bash", SCRIPT.toString()));
    cmd.addAll(List.of(args));
    ProcessBuilder pb = new ProcessBuilder(cmd).directory(tmp.toFile());
    pb.environment().clear();
    pb.environment().put("HOME", tmp.toString());
    pb.environment().put("PATH", fakeBin + ":" + SYSTEM_PATH);
    pb.environment().put("HADOOP_CONF_DIR", confDir.toString());
    pb.environment().put("VOLMR_JOB_JAR", jar.toString());
    pb.environment().put("FAKE_LOG", log.toString());
    for (Map.Entry<String, String> e : env.entrySet()) {
      if (e.getValue() == null) {
        pb.environment().remove(e.getKey());
      } else {
        pb.environment().put(e.getKey(), e.getValue());
      }
    }
    pb.redirectOutput(ProcessBuilder.Redirect.DISCARD);
    Path errFile = tmp.resolve("stderr.txt");
    pb.redirectError(errFile.toFile());
    Process p = pb.start();
    assertTrue(p.waitFor(60, TimeUnit.SECONDS), "scripts/submit finished");
    Run r = new Run();
    r.exit = p.exitValue();
    r.err = Files.readString(errFile, StandardCharsets.UTF_8);
    if (Files.exists(log)) {
      List<String> call = new ArrayList<>();
      for (String line : Files.readAllLines(log, StandardCharsets.UTF_8)) {
        if (line.equals("<end>")) {
          r.calls.add(call);
          call = new ArrayList<>();
        } else {
          call.add(line);
        }
      }
      Files.delete(log);
    }
    return r;
  }

  Run submit(String... args) throws Exception {
    return submit(Map.of(), args);
  }

  @Test
  void passesGenericOptionsAndTheSubcommandToHadoopJar() throws Exception {
    Run r = submit("-D", "mapreduce.job.reduces=8", "-Dvolmr.cl.device-type=gpu", "render", "hdfs:///vol/ct", "--projection", "dvr",
        "--out", "hdfs:///renders/ct");
    assertEquals(0, r.exit, r.err);
    assertEquals(List.of(List.of("jar", jar.toString(), "-D", "mapreduce.job.reduces=8", "-Dvolmr.cl.device-type=gpu", "render",
        "hdfs:///vol/ct", "--projection", "dvr", "--out", "hdfs:///renders/ct")), r.calls);
  }

  @Test
  void importRunsOnTheClientWithItsLocalFileAsGiven() throws Exception {
    Files.writeString(tmp.resolve("ct.nrrd"), "x");
    Run r = submit("import", "ct.nrrd", "--brick", "128", "--out", "hdfs:///vol/ct");
    assertEquals(0, r.exit, r.err);
    assertEquals(List.of(List.of("jar", jar.toString(), "import", "ct.nrrd", "--brick", "128", "--out", "hdfs:///vol/ct")), r.calls);
  }

  @Test
  void aLocalVolumeIsStagedPutRenderedAndRemoved() throws Exception {
    Path vol = Files.createDirectories(tmp.resolve("brain-bricks"));
    Files.writeString(vol.resolve("volume.json"), "{}");
    Run r = submit(Map.of("VOLMR_STAGING_DIR", "/user/x/stage"), "-D", "dfs.replication=2", "render", "./brain-bricks", "--out",
        "hdfs:///user/x/out");
    assertEquals(0, r.exit, r.err);
    assertEquals(4, r.calls.size(), r.calls.toString());
    assertEquals(List.of("fs", "-D", "dfs.replication=2", "-mkdir", "-p", "/user/x/stage"), r.calls.get(0));
    List<String> put = r.calls.get(1);
    assertEquals(List.of("fs", "-D", "dfs.replication=2", "-put", "./brain-bricks"), put.subList(0, 5));
    assertEquals(6, put.size(), put.toString());
    String staged = put.get(5);
    assertTrue(staged.matches("/user/x/stage/brain-bricks-\\d{8}-\\d{6}-\\d+"), staged);
    assertEquals(List.of("jar", jar.toString(), "-D", "dfs.replication=2", "render", staged, "--out", "hdfs:///user/x/out"),
        r.calls.get(2));
    assertEquals(List.of("fs", "-D", "dfs.replication=2", "-rm", "-r", "-f", "-skipTrash", staged), r.calls.get(3));
    assertTrue(r.err.contains("staging local volume ./brain-bricks as " + staged), r.err);
  }

  @Test
  void aFailedJobStillRemovesTheStagedVolumeAndReturnsTheJobsStatus() throws Exception {
    Path vol = Files.createDirectories(tmp.resolve("v"));
    Files.writeString(vol.resolve("volume.json"), "{}");
    Run r = submit(Map.of("FAKE_JAR_RC", "3"), "render", "v", "--out", "out");
    assertEquals(3, r.exit, r.err);
    assertEquals(4, r.calls.size(), r.calls.toString());
    assertTrue(r.calls.get(1).get(3).startsWith("volmr-staging/v-"), r.calls.toString());
    assertEquals("-rm", r.calls.get(3).get(1));
    // kept on request
    r = submit(Map.of("VOLMR_KEEP_STAGING", "1"), "render", "v", "--out", "out");
    assertEquals(0, r.exit, r.err);
    assertEquals(3, r.calls.size(), r.calls.toString());
    assertTrue(r.err.contains("kept the staged volume volmr-staging/v-"), r.err);
  }

  @Test
  void aFailedPutStopsBeforeTheJob() throws Exception {
    Path vol = Files.createDirectories(tmp.resolve("v"));
    Files.writeString(vol.resolve("volume.json"), "{}");
    Run r = submit(Map.of("FAKE_PUT_RC", "1"), "render", "v", "--out", "out");
    assertEquals(1, r.exit, r.err);
    assertTrue(r.calls.stream().noneMatch(c -> c.get(0).equals("jar")), r.calls.toString());
    assertTrue(r.err.strip().endsWith("copying v to " + r.calls.get(1).get(3) + " failed"), r.err);
  }

  @Test
  void aSchemeQualifiedOrRemotePathIsNotStaged() throws Exception {
    Path vol = Files.createDirectories(tmp.resolve("v"));
    Files.writeString(vol.resolve("volume.json"), "{}");
    Run r = submit("render", "file://" + vol, "--out", "out");
    assertEquals(1, r.calls.size(), r.calls.toString());
    assertEquals(List.of("jar", jar.toString(), "render", "file://" + vol, "--out", "out"), r.calls.get(0));
    r = submit("render", "/vol/on-hdfs", "--out", "out");
    assertEquals(List.of(List.of("jar", jar.toString(), "render", "/vol/on-hdfs", "--out", "out")), r.calls);
  }

  @Test
  void withoutHadoopOnPathItSaysSoAndRunsNothing() throws Exception {
    Map<String, String> env = new HashMap<>();
    env.put("PATH", SYSTEM_PATH);
    Run r = submit(env, "render", "hdfs:///vol", "--out", "out");
    assertEquals(1, r.exit);
    assertEquals(1, r.err.strip().lines().count(), r.err);
    assertTrue(r.err.startsWith("submit: 'hadoop' is not on PATH"), r.err);
    assertTrue(r.calls.isEmpty());
  }

  @Test
  void withoutHadoopConfDirItSaysSoAndRunsNothing() throws Exception {
    Map<String, String> env = new HashMap<>();
    env.put("HADOOP_CONF_DIR", null);
    Run r = submit(env, "render", "hdfs:///vol", "--out", "out");
    assertEquals(1, r.exit);
    assertEquals(1, r.err.strip().lines().count(), r.err);
    assertTrue(r.err.startsWith("submit: HADOOP_CONF_DIR is not set"), r.err);
    env.put("HADOOP_CONF_DIR", tmp.resolve("nowhere").toString());
    r = submit(env, "render", "hdfs:///vol", "--out", "out");
    assertTrue(r.err.contains("is not a directory"), r.err);
    assertTrue(r.calls.isEmpty());
  }

  @Test
  void badCommandLinesExitTwo() throws Exception {
    Run r = submit("-D", "novalue", "render");
    assertEquals(2, r.exit);
    assertTrue(r.err.startsWith("submit: -D needs key=value, got 'novalue'"), r.err);
    r = submit("-D", "a=b");
    assertEquals(2, r.exit);
    assertTrue(r.err.startsWith("submit: no subcommand given"), r.err);
    r = submit("--frames", "3", "render");
    assertEquals(2, r.exit);
    assertTrue(r.err.startsWith("submit: unknown option '--frames' before the subcommand"), r.err);
    assertFalse(Files.exists(log), "hadoop was not called");
  }
}
