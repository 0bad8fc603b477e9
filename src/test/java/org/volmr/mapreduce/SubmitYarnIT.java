package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.File;
import java.io.IOException;
import java.io.InputStream;
import java.io.OutputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.attribute.PosixFilePermissions;
import java.util.ArrayList;
import java.util.List;
import java.util.Map;
import java.util.concurrent.TimeUnit;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import java.util.stream.Collectors;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileStatus;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.FileUtil;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.hdfs.MiniDFSCluster;
import org.apache.hadoop.mapreduce.v2.MiniMRYarnCluster;
import org.junit.jupiter.api.AfterAll;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.Timeout;
import org.volmr.image.FrameWriter;
import org.volmr.image.PfmReader;
import org.volmr.render.RenderKeys;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.MiniYarnConf;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;
import org.volmr.testutil.InProcessRender;

/**
 * {@code scripts/submit} end to end against a real cluster: one MiniDFSCluster and one
 * MiniMRYarnCluster (one node manager) for the class, their merged client configuration written
 * into a temporary HADOOP_CONF_DIR, and a {@code hadoop} shim on PATH that runs the two commands
 * the script uses with Hadoop's own classes from this JVM's class path ({@code hadoop jar} through
 * {@code RunJar}, {@code hadoop fs} through {@code FsShell}). The shim leaves target/classes off
 * its class path, so the client loads VolMR from the thin job jar as {@code hadoop jar} would. A
 * local bricked volume is staged with {@code hadoop fs -put}, rendered on YARN into HDFS (uber mode,
 * set through the script's {@code -D}: one container), and the
 * staging copy removed; the frame must equal an in-process render of the same scene. A render
 * into an existing HDFS directory must fail with one error line and still remove the staging copy.
 */
@Timeout(value = 300, unit = TimeUnit.SECONDS)
class SubmitYarnIT {
  static final String NAME = "SubmitYarnIT";
  static final java.nio.file.Path SCRIPT = java.nio.file.Path.of("scripts/submit").toAbsolutePath();
  static final String SYSTEM_PATH = "/usr/local/bin:/usr/bin:/bin";
  /** Absolute, so the test can list it; the script's default is relative to the user's home. */
  static final String STAGING = "/volmr-staging-it";
  static final long SCRIPT_TIMEOUT_S = 180;
  static final Pattern STAGED = Pattern.compile("submit: staging local volume .* as (\\S+) on the cluster");

  static File baseDir;
  static File ownTempDir;
  static String previousTestData;
  static MiniDFSCluster dfs;
  static MiniMRYarnCluster yarn;
  static Configuration clusterConf;
  static FileSystem hdfs;
  static File confDir;
  static File binDir;
  static File jobJar;
  static java.nio.file.Path volumeDir;

  @BeforeAll
  static void startClusterAndImport() throws Exception {
    ClAssume.openClAvailable();
    for (String dir : SYSTEM_PATH.split(":")) {
      Assumptions.assumeFalse(new File(dir, "hadoop").exists(), "a real hadoop in " + dir + " would be found instead of the shim");
    }
    jobJar = findJobJar();
    Assumptions.assumeTrue(jobJar != null, "no target/volmr-*-job.jar: run through `mvn verify` (package runs first) "
        + "or build it with scripts/build");

    String root = System.getProperty("volmr.test.dir");
    ownTempDir = root == null ? Files.createTempDirectory("volmr-it").toFile() : null;
    baseDir = new File(root != null ? new File(root) : ownTempDir, NAME).getAbsoluteFile();
    FileUtil.fullyDelete(baseDir);
    assertTrue(baseDir.mkdirs() || baseDir.isDirectory(), "cannot create " + baseDir);
    previousTestData = System.getProperty("test.build.data");
    System.setProperty("test.build.data", new File(baseDir, "yarn").getPath());

    Configuration c = MiniYarnConf.small(new File(baseDir, "tmp"), 4096, 8);
    c.set(MiniDFSCluster.HDFS_MINIDFS_BASEDIR, new File(baseDir, "dfs").getPath());
    dfs = new MiniDFSCluster.Builder(c).numDataNodes(1).format(true).build();
    dfs.waitActive();
    c.set("fs.defaultFS", dfs.getFileSystem().getUri().toString());
    yarn = new MiniMRYarnCluster(NAME, 1);
    yarn.init(c);
    yarn.start();
    clusterConf = new Configuration(yarn.getConfig());
    hdfs = FileSystem.get(clusterConf);

    // the cluster's client configuration, as a real cluster's /etc/hadoop/conf would hold it
    confDir = new File(baseDir, "hadoop-conf");
    assertTrue(confDir.mkdirs(), "cannot create " + confDir);
    for (String f : new String[] {"core-site.xml", "hdfs-site.xml", "yarn-site.xml", "mapred-site.xml"}) {
      try (OutputStream out = Files.newOutputStream(new File(confDir, f).toPath())) {
        clusterConf.writeXml(out);
      }
    }
    binDir = new File(baseDir, "bin");
    assertTrue(binDir.mkdirs(), "cannot create " + binDir);
    writeShim(new File(binDir, "hadoop"));

    // the volume, generated and imported on the local disk through the CLI
    java.nio.file.Path local = Files.createDirectories(baseDir.toPath().resolve("local"));
    Configuration lc = CliRunner.localConf(local);
    java.nio.file.Path nrrd = local.resolve("ml.nrrd");
    volumeDir = local.resolve("ml-bricks");
    CliRunner.run(lc, "generate", "--shape", "marschner-lobb", "--dims", "32,32,32", "--out", nrrd.toString()).ok();
    CliRunner.run(lc, "import", nrrd.toString(), "--brick", "16", "--out", volumeDir.toString()).ok();
  }

  @AfterAll
  static void stopClusters() throws IOException {
    if (yarn != null) {
      yarn.stop();
      yarn = null;
    }
    if (dfs != null) {
      dfs.shutdown();
      dfs = null;
    }
    if (previousTestData == null) {
      System.clearProperty("test.build.data");
    } else {
      System.setProperty("test.build.data", previousTestData);
    }
    if (ownTempDir != null) {
      FileUtil.fullyDelete(ownTempDir);
    }
  }

  @Test
  void rendersALocalVolumeOnYarnIntoHdfsAndRemovesTheStagingCopy() throws Exception {
    Path out = new Path(hdfs.getUri().toString() + "/renders/mip");
    // uber mode (map and reduce inside the application master's container, which still runs from the
    // shipped job jar) saves two container launches; also passes a generic option through the script
    int appsBefore = yarn.getResourceManager().getRMContext().getRMApps().size();
    Run r = submit("-D", "mapreduce.job.ubertask.enable=true",
        "render", volumeDir.toString(), "--projection", "mip", "--size", "64x64", "--out", out.toString());
    assertEquals(0, r.exit, r.describe());
    assertEquals(appsBefore + 1, yarn.getResourceManager().getRMContext().getRMApps().size(),
        "the render ran as one application on the mini YARN cluster\n" + r.describe());
    assertStagingRemoved(r);

    assertTrue(hdfs.exists(new Path(out, FrameWriter.SUCCESS)), out + "/_SUCCESS exists\n" + r.describe());
    assertTrue(hdfs.exists(new Path(out, FrameWriter.stem(0) + ".png")), out + "/frame-00000.png exists");
    assertFalse(hdfs.exists(new Path(out, RenderJob.TILES_DIR)), out + "/" + RenderJob.TILES_DIR + " is removed");
    Path pfmPath = new Path(out, FrameWriter.stem(0) + ".pfm");
    PfmReader pfm;
    try (InputStream in = hdfs.open(pfmPath)) {
      pfm = PfmReader.read(in, pfmPath.toString());
    }
    assertEquals(64, pfm.width, "width");
    assertEquals(64, pfm.height, "height");
    assertEquals(1, pfm.channels, "MIP is one channel");

    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.width = 64;
    s.height = 64;
    Scene scene = s.build();
    Configuration lc = CliRunner.localConf(baseDir.toPath().resolve("local"));
    float[] want = InProcessRender.render(lc, new Path(volumeDir.toUri()), scene, 0, RenderKeys.tileSize(lc::get));
    assertTrue(Images.spread(want) > 0, "the in-process image has structure");
    assertEquals(0, Images.countDiff(want, pfm.data),
        "YARN frame through scripts/submit differs from the in-process render (max diff " + Images.maxAbsDiff(want, pfm.data) + ")");
  }

  @Test
  void anExistingOutputFailsWithOneLineAndTheStagingCopyIsStillRemoved() throws Exception {
    Path out = new Path(hdfs.getUri().toString() + "/renders/taken");
    assertTrue(hdfs.mkdirs(out), "made " + out);
    Run r = submit("render", volumeDir.toString(), "--out", out.toString());
    assertNotEquals(0, r.exit, r.describe());
    List<String> errors = r.errLines().stream().filter(l -> l.contains("error")).collect(Collectors.toList());
    assertEquals(1, errors.size(), "one error line\n" + r.describe());
    assertTrue(errors.get(0).contains("already exists") && errors.get(0).contains("/renders/taken"),
        "the line names the existing directory: " + errors.get(0));
    assertFalse(r.err.contains("\tat ") || r.err.contains("Exception"), "no stack trace\n" + r.describe());
    assertStagingRemoved(r);
    assertTrue(hdfs.exists(out) && hdfs.listStatus(out).length == 0, "the existing directory is left as it was");
  }

  /** The staging path the script printed no longer exists, and nothing else is left under STAGING. */
  private static void assertStagingRemoved(Run r) throws IOException {
    Matcher m = STAGED.matcher(r.err);
    assertTrue(m.find(), "the script staged the local volume\n" + r.describe());
    Path staged = new Path(m.group(1));
    assertTrue(staged.toString().startsWith(STAGING + "/"), "staged under " + STAGING + ": " + staged);
    assertFalse(hdfs.exists(staged), staged + " was removed from HDFS\n" + r.describe());
    FileStatus[] left = hdfs.exists(new Path(STAGING)) ? hdfs.listStatus(new Path(STAGING)) : new FileStatus[0];
    assertEquals(0, left.length, "nothing left under " + STAGING + ": " + java.util.Arrays.toString(left));
  }

  /** The job jar that `mvn package` built, or null. */
  private static File findJobJar() {
    File[] jars = new File("target").getAbsoluteFile().listFiles((d, n) -> n.startsWith("volmr-") && n.endsWith("-job.jar"));
    return jars == null || jars.length == 0 ? null : jars[0];
  }

  /**
   * A {@code hadoop} launcher with the two commands scripts/submit uses, on this JVM's class path
   * less target/classes (so VolMR comes from the job jar) and with HADOOP_CONF_DIR first.
   */
  private static void writeShim(File shim) throws IOException {
    String classes = new File("target/classes").getAbsolutePath();
    String cp = java.util.Arrays.stream(System.getProperty("java.class.path").split(File.pathSeparator))
        .filter(e -> !new File(e).getAbsolutePath().equals(classes))
        .collect(Collectors.joining(File.pathSeparator));
    String java = new File(System.getProperty("java.home"), "bin/java").getAbsolutePath();
    String tmp = new File(baseDir, "client-tmp").getAbsolutePath();
    assertTrue(new File(tmp).mkdirs(), "cannot create " + tmp);
    String script = "#!/usr/bin/env bash\n"
        + "# test shim for `hadoop jar` and `hadoop fs` (SubmitYarnIT)\n"
        + "set -euo pipefail\n"
        + "CP=" + quote(cp) + "\n"
        + "JAVA=" + quote(java) + "\n"
        + "OPTS=(-Xmx512m -XX:TieredStopAtLevel=1 -Xshare:auto " + quote("-Djava.io.tmpdir=" + tmp) + ")\n"
        + "cmd=\"${1:-}\"; shift || true\n"
        + "case \"$cmd\" in\n"
        + "  jar) exec \"$JAVA\" \"${OPTS[@]}\" -cp \"$HADOOP_CONF_DIR:$CP\" org.apache.hadoop.util.RunJar \"$@\" ;;\n"
        + "  fs) exec \"$JAVA\" \"${OPTS[@]}\" -cp \"$HADOOP_CONF_DIR:$CP\" org.apache.hadoop.fs.FsShell \"$@\" ;;\n"
        + "  *) echo \"hadoop shim: unsupported command '$cmd'\" >&2; exit 64 ;;\n"
        + "esac\n";
    Files.writeString(shim.toPath(), script, StandardCharsets.UTF_8);
    Files.setPosixFilePermissions(shim.toPath(), PosixFilePermissions.fromString("rwxr-xr-x"));
  }

  private static String quote(String s) {
    return "'" + s.replace("'", "'\\''") + "'";
  }

  /** What one run of scripts/submit printed and returned. */
  static final class Run {
    final int exit;
    final String out;
    final String err;
    final String command;

    Run(int exit, String out, String err, String command) {
      this.exit = exit;
      this.out = out;
      this.err = err;
      this.command = command;
    }

    List<String> errLines() {
      return err.lines().filter(l -> !l.isBlank()).collect(Collectors.toList());
    }

    String describe() {
      return "scripts/submit " + command + "\n  exit " + exit + "\n  stdout: " + out.strip() + "\n  stderr: " + err.strip();
    }
  }

  private static Run submit(String... args) throws Exception {
    List<String> cmd = new ArrayList<>();
    cmd.add(SCRIPT.toString());
    cmd.addAll(List.of(args));
    ProcessBuilder pb = new ProcessBuilder(cmd);
    Map<String, String> env = pb.environment();
    env.put("PATH", binDir.getAbsolutePath() + File.pathSeparator + SYSTEM_PATH);
    env.put("HADOOP_CONF_DIR", confDir.getAbsolutePath());
    env.put("VOLMR_JOB_JAR", jobJar.getAbsolutePath());
    env.put("VOLMR_STAGING_DIR", STAGING);
    env.put("JAVA_HOME", System.getProperty("java.home"));
    env.remove("VOLMR_KEEP_STAGING");
    File outFile = new File(baseDir, "submit-" + System.nanoTime() + ".out");
    File errFile = new File(baseDir, "submit-" + System.nanoTime() + ".err");
    pb.redirectOutput(outFile);
    pb.redirectError(errFile);
    Process p = pb.start();
    if (!p.waitFor(SCRIPT_TIMEOUT_S, TimeUnit.SECONDS)) {
      p.descendants().forEach(ProcessHandle::destroyForcibly);
      p.destroyForcibly();
      throw new AssertionError("scripts/submit did not finish in " + SCRIPT_TIMEOUT_S + " s: "
          + Files.readString(errFile.toPath()));
    }
    return new Run(p.exitValue(), Files.readString(outFile.toPath()), Files.readString(errFile.toPath()), String.join(" ", args));
  }
}
