package org.volmr;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.attribute.FileTime;
import org.volmr.testutil.FakeTools;
import java.util.List;
import java.util.Map;
import java.util.concurrent.TimeUnit;
import java.util.stream.Collectors;
import java.util.stream.Stream;
import org.junit.jupiter.api.BeforeEach;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * {@code scripts/volmr}'s class-data-sharing archive, against a fake {@code java} that records its
 * options, writes the class list when asked to list the classes it loads and the archive when asked to
 * dump one: the first {@code render} lists its classes and a second JVM archives them beside the jar (only
 * when the render succeeds, and no temporary file is left), later commands map it, a newer jar makes the
 * next render write it again, and {@code VOLMR_CDS=0} leaves it out.
 */
class VolmrScriptTest {
  static final Path SCRIPT = Path.of("scripts/volmr").toAbsolutePath();

  @TempDir
  Path tmp;

  Path jarDir;
  Path jar;
  Path calls;
  Path fakeBin;

  @BeforeEach
  void fakes() throws IOException {
    fakeBin = Files.createDirectories(tmp.resolve("bin"));
    calls = tmp.resolve("java-calls.log");
    FakeTools.executable(fakeBin.resolve("java"), "#!/usr/bin/env bash\n"
        + "echo \"$*\" >> '" + calls + "'\n"
        + "dump=0; for a in \"$@\"; do [ \"$a\" = -Xshare:dump ] && dump=1; done\n"
        + "for a in \"$@\"; do case \"$a\" in\n"
        + "  -XX:DumpLoadedClassList=*) echo java/lang/Object > \"${a#*=}\" ;;\n"
        + "  -XX:SharedArchiveFile=*) [ \"$dump\" = 1 ] && [ \"${FAKE_DUMP_RC:-0}\" = 0 ] && echo archive > \"${a#*=}\" ;;\n"
        + "esac; done\n"
        + "[ \"$dump\" = 1 ] && exit \"${FAKE_DUMP_RC:-0}\"\n"
        + "exit \"${FAKE_RC:-0}\"\n");
    jarDir = Files.createDirectories(tmp.resolve("target"));
    jar = Files.writeString(jarDir.resolve("volmr-9.9-standalone.jar"), "not really a jar");
    Files.setLastModifiedTime(jar, FileTime.fromMillis(System.currentTimeMillis() - 60_000));
  }

  /** Runs the script; returns its exit status and the java options of its first java call (the command's own). */
  private String[] run(Map<String, String> env, String... args) throws Exception {
    String[] r = runAll(env, args);
    return new String[] {r[0], r[1]};
  }

  /** Runs the script; returns its exit status and the java options of each of its java calls. */
  private String[] runAll(Map<String, String> env, String... args) throws Exception {
    Files.deleteIfExists(calls);
    String[] cmd = Stream.concat(Stream.of("bash", SCRIPT.toString()), Stream.of(args)).toArray(String[]::new);
    ProcessBuilder pb = new ProcessBuilder(cmd).redirectErrorStream(true);
    pb.environment().put("PATH", fakeBin + ":/usr/local/bin:/usr/bin:/bin");
    pb.environment().put("VOLMR_JAR", jar.toString());
    pb.environment().remove("VOLMR_CDS");
    pb.environment().putAll(env);
    Process p = pb.start();
    String out = new String(p.getInputStream().readAllBytes(), StandardCharsets.UTF_8);
    assertTrue(p.waitFor(60, TimeUnit.SECONDS));
    List<String> lines = Files.exists(calls) ? Files.readAllLines(calls) : List.of();
    assertFalse(lines.isEmpty(), "a java call: " + out);
    return Stream.concat(Stream.of(Integer.toString(p.exitValue())), lines.stream()).toArray(String[]::new);
  }

  private List<Path> inJarDir(String suffix) throws IOException {
    try (Stream<Path> s = Files.list(jarDir)) {
      return s.filter(f -> f.getFileName().toString().endsWith(suffix)).collect(Collectors.toList());
    }
  }

  @Test
  void theFirstRenderWritesTheArchiveAndLaterCommandsMapIt() throws Exception {
    String[] r = run(Map.of(), "--version");
    assertEquals("0", r[0]);
    assertFalse(r[1].contains("-XX:DumpLoadedClassList") || r[1].contains("-XX:SharedArchiveFile"),
        "no archive yet and not a render: neither written nor mapped: " + r[1]);

    r = runAll(Map.of("FAKE_RC", "1"), "-D", "volmr.render.tile-size=32", "render", "vol", "--out", "o");
    assertEquals("1", r[0], "the command's own exit status");
    assertEquals(2, r.length, "no archive dumped after a failed render: " + List.of(r));
    assertTrue(r[1].contains("-XX:DumpLoadedClassList="), "a render lists its classes: " + r[1]);
    assertTrue(r[1].endsWith("-jar " + jar + " -D volmr.render.tile-size=32 render vol --out o"), r[1]);
    assertTrue(inJarDir(".jsa").isEmpty(), "a failed render leaves no archive");
    assertTrue(inJarDir(".tmp").isEmpty(), "and no temporary file");

    r = runAll(Map.of("FAKE_DUMP_RC", "1"), "render", "vol", "--out", "o");
    assertEquals(3, r.length, "the render and the dump: " + List.of(r));
    assertEquals("0", r[0], "a failed dump is not the render's failure");
    assertTrue(inJarDir(".jsa").isEmpty() && inJarDir(".tmp").isEmpty(), "and leaves nothing");

    r = runAll(Map.of(), "render", "vol", "--out", "o");
    assertEquals("0", r[0]);
    assertEquals(3, r.length, "the render and the dump: " + List.of(r));
    String list = r[1].replaceAll(".*-XX:DumpLoadedClassList=(\\S+).*", "$1");
    assertTrue(r[2].contains("-Xshare:dump") && r[2].contains("-XX:SharedClassListFile=" + list)
        && r[2].endsWith("-cp " + jar), "a second JVM archives the render's classes on the jar's class path: " + r[2]);
    List<Path> archives = inJarDir(".jsa");
    assertEquals(1, archives.size(), "one archive beside the jar: " + archives);
    assertTrue(r[2].contains("-XX:SharedArchiveFile=" + archives.get(0) + "."), "written under a name of its own: " + r[2]);
    assertTrue(inJarDir(".tmp").isEmpty(), "the list and the temporary archive gone");

    r = runAll(Map.of(), "import", "x.nrrd", "--out", "b");
    assertEquals(2, r.length, "one java call: " + List.of(r));
    assertTrue(r[1].contains("-XX:SharedArchiveFile=" + archives.get(0) + " "), "later commands map it: " + r[1]);
    assertFalse(r[1].contains("DumpLoadedClassList"), r[1]);
    r = runAll(Map.of(), "render", "vol", "--out", "o");
    assertEquals(2, r.length, "one java call: " + List.of(r));
    assertTrue(r[1].contains("-XX:SharedArchiveFile=" + archives.get(0) + " "), "later renders too: " + r[1]);

    r = run(Map.of("VOLMR_CDS", "0"), "render", "vol", "--out", "o");
    assertFalse(r[1].contains("-XX:DumpLoadedClassList") || r[1].contains("-XX:SharedArchiveFile"), r[1]);

    // a new build: the archive is older than the jar (made a minute ago), so the next render writes it again
    Files.setLastModifiedTime(archives.get(0), FileTime.fromMillis(System.currentTimeMillis() - 120_000));
    r = run(Map.of(), "import", "x.nrrd", "--out", "b");
    assertFalse(r[1].contains("SharedArchiveFile"), "a stale archive is not mapped: " + r[1]);
    r = runAll(Map.of(), "render", "vol", "--out", "o");
    assertTrue(r[1].contains("-XX:DumpLoadedClassList="), "a stale archive is written again: " + r[1]);
    assertTrue(Files.getLastModifiedTime(archives.get(0)).toMillis() > System.currentTimeMillis() - 30_000, "moved into place anew");
    assertEquals(archives, inJarDir(".jsa"), "under the same name");
  }

  /** Two jars in one folder (two builds side by side) each get an archive of their own: one jar's is never mapped by the other. */
  @Test
  void eachJarInAFolderHasItsOwnArchive() throws Exception {
    String[] r = run(Map.of(), "render", "vol", "--out", "o");
    List<Path> first = inJarDir(".jsa");
    assertEquals(1, first.size(), first.toString());
    jar = Files.copy(jar, jarDir.resolve("volmr-9.8-standalone.jar"));
    Files.setLastModifiedTime(jar, FileTime.fromMillis(System.currentTimeMillis() - 60_000));
    r = runAll(Map.of(), "import", "x.nrrd", "--out", "b");
    assertFalse(r[1].contains("SharedArchiveFile"), "the other jar's archive is not mapped: " + r[1]);
    r = run(Map.of(), "render", "vol", "--out", "o");
    assertEquals(2, inJarDir(".jsa").size(), "a second archive beside the first: " + inJarDir(".jsa"));
    assertTrue(Files.exists(first.get(0)), "the first jar's archive kept");
  }

  /**
   * Renders of any length (an error budget's too) and imports run with the first compiler only; the other commands
   * and VOLMR_QUICK_JIT=0 run with both; JAVA_OPTS comes after it, so a user's own setting wins.
   */
  @Test
  void rendersAndImportsTakeTheFirstCompilerOnly() throws Exception {
    String quick = "-XX:TieredStopAtLevel=1";
    assertTrue(run(Map.of(), "render", "vol", "--out", "o")[1].contains(quick));
    assertTrue(run(Map.of(), "-D", "k=v", "render", "vol", "--frames", "2", "--out", "o")[1].contains(quick));
    assertTrue(run(Map.of(), "render", "vol", "--frames", "36", "--orbit", "360", "--out", "o")[1].contains(quick));
    assertTrue(run(Map.of(), "render", "vol", "--scene=s.json", "--out", "o")[1].contains(quick));
    assertTrue(run(Map.of(), "render", "vol", "--timesteps", "all", "--out", "o")[1].contains(quick));
    assertTrue(run(Map.of(), "import", "x.nrrd", "--out", "frames")[1].contains(quick));
    assertTrue(run(Map.of(), "render", "vol", "--error-budget", "0.01", "--out", "o")[1].contains(quick));
    assertTrue(run(Map.of(), "-conf", "render", "import", "x.nrrd", "--out", "o")[1].contains(quick));
    assertFalse(run(Map.of(), "-D", "render=1", "reference", "vol", "--out", "render")[1].contains(quick));
    assertFalse(run(Map.of(), "reference", "vol", "--out", "o")[1].contains(quick));
    assertFalse(run(Map.of(), "-D", "k=v", "generate", "--out", "render")[1].contains(quick));
    assertFalse(run(Map.of("VOLMR_QUICK_JIT", "0"), "render", "vol", "--out", "o")[1].contains(quick));
    assertFalse(run(Map.of("VOLMR_QUICK_JIT", "0"), "import", "x.nrrd", "--out", "o")[1].contains(quick));
    String line = run(Map.of("JAVA_OPTS", "-XX:TieredStopAtLevel=4"), "render", "vol", "--out", "o")[1];
    assertTrue(line.indexOf(quick) >= 0 && line.indexOf(quick) < line.indexOf("-XX:TieredStopAtLevel=4"), line);
  }

  /**
   * The heap takes transparent huge pages only when asked (VOLMR_THP=1) and only where the kernel gives them on
   * request (madvise): never by default, never where the kernel never or always gives them (the JVM needs no flag);
   * JAVA_OPTS comes after, so a user's own setting wins.
   */
  @Test
  void theHeapTakesTransparentHugePagesOnlyWhenAskedWhereTheKernelGivesThemOnRequest() throws Exception {
    Path sys = Path.of("/sys/kernel/mm/transparent_hugepage/enabled");
    boolean madvise = Files.isReadable(sys) && Files.readString(sys).contains("[madvise]");
    String thp = "-XX:+UseTransparentHugePages";
    assertFalse(run(Map.of(), "render", "vol", "--out", "o")[1].contains(thp));
    assertFalse(run(Map.of(), "import", "x.nrrd", "--out", "b")[1].contains(thp));
    assertFalse(run(Map.of("VOLMR_THP", "0"), "render", "vol", "--out", "o")[1].contains(thp));
    assertEquals(madvise, run(Map.of("VOLMR_THP", "1"), "render", "vol", "--out", "o")[1].contains(thp));
    assertEquals(madvise, run(Map.of("VOLMR_THP", "1"), "import", "x.nrrd", "--out", "b")[1].contains(thp));
    String line = run(Map.of("VOLMR_THP", "1", "JAVA_OPTS", "-XX:-UseTransparentHugePages"), "render", "vol", "--out", "o")[1];
    assertTrue(line.contains("-XX:-UseTransparentHugePages"), line);
    assertTrue(!madvise || line.indexOf("-XX:-UseTransparentHugePages") > line.indexOf(thp), line);
  }

  /**
   * HADOOP_CONF_DIR reaches the JVM as Hadoop's launchers make it reach theirs: its site files are passed as -conf
   * before the command's own options (which come later and so win), and the render is still recognised as one.
   */
  @Test
  void hadoopConfDirsSiteFilesArePassedBeforeTheCommandsOwnOptions() throws Exception {
    Path confDir = Files.createDirectories(tmp.resolve("cluster-conf"));
    Files.writeString(confDir.resolve("core-site.xml"), "<configuration/>");
    Files.writeString(confDir.resolve("mapred-site.xml"), "<configuration/>");
    Files.writeString(confDir.resolve("capacity-scheduler.xml"), "<configuration/>");
    String[] r = run(Map.of("HADOOP_CONF_DIR", confDir.toString()), "-D", "a=b", "render", "vol", "--out", "o");
    assertEquals("0", r[0]);
    assertTrue(r[1].endsWith("-jar " + jar + " -conf " + confDir.resolve("core-site.xml") + " -conf "
        + confDir.resolve("mapred-site.xml") + " -D a=b render vol --out o"), r[1]);
    assertTrue(r[1].contains("-XX:DumpLoadedClassList="), "still a render for the archive: " + r[1]);

    Files.deleteIfExists(calls);
    ProcessBuilder pb = new ProcessBuilder("bash", SCRIPT.toString(), "render", "vol").redirectErrorStream(true);
    pb.environment().put("PATH", fakeBin + ":/usr/local/bin:/usr/bin:/bin");
    pb.environment().put("VOLMR_JAR", jar.toString());
    pb.environment().put("HADOOP_CONF_DIR", tmp.resolve("no-such-dir").toString());
    Process p = pb.start();
    String out = new String(p.getInputStream().readAllBytes(), StandardCharsets.UTF_8);
    assertTrue(p.waitFor(60, TimeUnit.SECONDS));
    assertEquals(2, p.exitValue(), out);
    assertEquals("volmr: error: HADOOP_CONF_DIR=" + tmp.resolve("no-such-dir") + " is not a directory; point it at the "
        + "cluster's configuration directory or unset it", out.strip());
    assertFalse(Files.exists(calls), "no JVM started");
  }

  /** SIGTERM to the script while its render writes the archive reaches the JVM, and the script waits for it. */
  @Test
  void aSignalToTheScriptReachesTheJvmWritingTheArchive() throws Exception {
    Path got = tmp.resolve("java-got");
    FakeTools.executable(fakeBin.resolve("java"), "#!/usr/bin/env bash\n"
        + "trap 'echo TERM > \"" + got + "\"; exit 143' TERM\n"
        + "echo started >> '" + calls + "'\n"
        + "sleep 30 & wait $!\n"
        + "echo not-stopped > '" + got + "'\n");
    ProcessBuilder pb = new ProcessBuilder("bash", SCRIPT.toString(), "render", "vol", "--out", "o").redirectErrorStream(true);
    pb.environment().put("PATH", fakeBin + ":/usr/local/bin:/usr/bin:/bin");
    pb.environment().put("VOLMR_JAR", jar.toString());
    pb.environment().remove("VOLMR_CDS");
    Process p = pb.start();
    long end = System.nanoTime() + TimeUnit.SECONDS.toNanos(20);
    while (!Files.exists(calls) && System.nanoTime() < end) {
      Thread.sleep(20);
    }
    assertTrue(Files.exists(calls), "the JVM started");
    p.destroy(); // SIGTERM to the script
    assertTrue(p.waitFor(20, TimeUnit.SECONDS));
    assertEquals(143, p.exitValue(), "the JVM's own status");
    assertEquals("TERM", Files.readString(got).strip(), "the JVM was told, and ended before the script did");
    assertTrue(inJarDir(".tmp").isEmpty() && inJarDir(".jsa").isEmpty(), "no archive left half-written");
  }
}
