package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;
import static org.junit.jupiter.api.Assertions.fail;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.concurrent.TimeUnit;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import java.util.stream.Stream;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.DynamicTest;
import org.junit.jupiter.api.Tag;
import org.junit.jupiter.api.TestFactory;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ClAssume;

/**
 * The README's tour works as written: every {@code scripts/volmr ...} line of its fenced {@code sh}
 * blocks runs, in order, with bash in one empty folder (its relative paths land there), through a
 * {@code scripts/volmr} there that starts the tool on this test's class path (the real one builds
 * the jar with Maven first). Each must exit 0 and write the files the README says its subcommand
 * writes; the error-budget choice it shows must be the one printed. Commands reading
 * {@code /usr/share/mricron} skip when Debian's mricron-data is absent, and those needing OpenCL
 * when no device opens, each through Assumptions saying why. Tagged {@code readme-tour}: the whole
 * suite runs it, {@code scripts/test --quick} leaves it out (about 20 s of bash and CLI runs).
 */
@Tag("readme-tour")
class ReadmeCommandsTest {
  private static final Path README = Paths.get("README.md");
  private static final Path MRICRON = Paths.get("/usr/share/mricron");
  private static final long TIMEOUT_S = 300;

  @TempDir
  static Path dir;

  /** One README command: the line as written and its words. */
  static final class Command {
    final String line;
    final List<String> words;

    Command(String line) {
      this.line = line;
      this.words = Arrays.asList(line.trim().split("\\s+"));
    }

    String subcommand() {
      return words.get(1);
    }

    /** The value after {@code option}, or null. */
    String option(String option) {
      int i = words.indexOf(option);
      return i < 0 || i + 1 >= words.size() ? null : words.get(i + 1);
    }
  }

  /** The {@code scripts/volmr} lines of the README's {@code ```sh} blocks, continuation lines joined. */
  static List<Command> commands(List<String> readme) {
    List<Command> out = new ArrayList<>();
    boolean inSh = false;
    StringBuilder pending = null;
    for (String raw : readme) {
      String line = raw.strip();
      if (line.startsWith("```")) {
        inSh = !inSh && line.equals("```sh");
        continue;
      }
      if (!inSh) {
        continue;
      }
      if (pending == null && !line.startsWith("scripts/volmr ")) {
        continue;
      }
      pending = pending == null ? new StringBuilder() : pending.append(' ');
      if (line.endsWith("\\")) {
        pending.append(line, 0, line.length() - 1);
        continue;
      }
      pending.append(line);
      out.add(new Command(pending.toString().replaceAll("\\s+", " ").trim()));
      pending = null;
    }
    return out;
  }

  @TestFactory
  Stream<DynamicTest> everyReadmeCommandRunsAsWritten() throws IOException {
    List<String> readme = Files.readAllLines(README, StandardCharsets.UTF_8);
    List<Command> cmds = commands(readme);
    assertTrue(cmds.size() >= 5, "the README's tour has its commands: " + cmds.size() + " found");
    Path scripts = Files.createDirectories(dir.resolve("scripts"));
    Path volmr = scripts.resolve("volmr");
    String java = Paths.get(System.getProperty("java.home"), "bin", "java").toString();
    Files.writeString(volmr, "#!/usr/bin/env bash\nexec '" + java + "' -Xmx1g -Djava.awt.headless=true "
        + "-Dlog4j.configuration=volmr-log4j.properties -cp '" + System.getProperty("java.class.path")
        + "' org.volmr.cli.VolmrTool \"$@\"\n", StandardCharsets.UTF_8);
    assertTrue(volmr.toFile().setExecutable(true), "scripts/volmr made executable");
    return cmds.stream().map(c -> DynamicTest.dynamicTest(c.line, () -> run(c, readme)));
  }

  private static void run(Command c, List<String> readme) throws Exception {
    assertFalse(c.line.matches(".*['\"`$|<>;&].*"), "a plain command (the test reads its words without a shell): " + c.line);
    if (c.line.contains(MRICRON.toString())) {
      Assumptions.assumeTrue(Files.isDirectory(MRICRON), MRICRON + " is absent (Debian's mricron-data, which scripts/test installs)");
    }
    if (List.of("render", "tradeoff").contains(c.subcommand())) {
      ClAssume.openClAvailable();
    }
    Path out = dir.resolve("out-" + Math.abs(c.line.hashCode()) + ".txt");
    Path err = dir.resolve("err-" + Math.abs(c.line.hashCode()) + ".txt");
    Process p = new ProcessBuilder("bash", "-c", c.line).directory(dir.toFile()).redirectOutput(out.toFile())
        .redirectError(err.toFile()).start();
    if (!p.waitFor(TIMEOUT_S, TimeUnit.SECONDS)) {
      p.destroyForcibly().waitFor();
      fail(c.line + ": still running after " + TIMEOUT_S + " s: make the README command smaller");
    }
    String stdout = Files.readString(out, StandardCharsets.UTF_8);
    String stderr = Files.readString(err, StandardCharsets.UTF_8);
    String said = "\n  stdout: " + stdout.strip() + "\n  stderr: " + stderr.strip();
    assertEquals(0, p.exitValue(), c.line + " exits 0" + said);
    String target = c.option("--out");
    assertTrue(target != null, "every README command names --out: " + c.line);
    Path o = dir.resolve(target);
    switch (c.subcommand()) {
      case "generate":
        assertTrue(Files.size(o) > 0, "generate writes " + target + said);
        break;
      case "import":
        // "The import writes bricks.seq and, last, volume.json"
        for (String f : List.of("bricks.seq", "volume.json")) {
          assertTrue(Files.isRegularFile(o.resolve(f)), "import writes " + target + "/" + f + said);
        }
        break;
      case "render":
        // "it writes frame-NNNNN.png and frame-NNNNN.pfm per frame, then _SUCCESS"
        int frames = c.option("--frames") == null ? 1 : Integer.parseInt(c.option("--frames"));
        for (int i = 0; i < frames; i++) {
          for (String ext : List.of("png", "pfm")) {
            String f = String.format("frame-%05d.%s", i, ext);
            assertTrue(Files.isRegularFile(o.resolve(f)), "render writes " + target + "/" + f + said);
          }
        }
        assertTrue(Files.isRegularFile(o.resolve("_SUCCESS")), "render writes " + target + "/_SUCCESS" + said);
        String outputs = c.option("--outputs") == null ? "" : c.option("--outputs");
        if (outputs.contains("gif")) {
          assertTrue(Files.isRegularFile(o.resolve("movie.gif")), "render writes " + target + "/movie.gif" + said);
        }
        if (outputs.contains("sheet")) {
          assertTrue(Files.isRegularFile(o.resolve("sheet.png")), "render writes " + target + "/sheet.png" + said);
        }
        if (c.option("--error-budget") != null) {
          checkBudgetLine(c, stdout, readme);
        }
        break;
      case "tradeoff":
        // "OUTDIR/tradeoff.csv has one row per setting and OUTDIR/tradeoff.png plots RMSE against time"
        for (String f : List.of("tradeoff.csv", "tradeoff.png")) {
          assertTrue(Files.isRegularFile(o.resolve(f)), "tradeoff writes " + target + "/" + f + said);
        }
        break;
      default:
        fail("the README runs 'volmr " + c.subcommand() + "': say here which files the README says it writes");
    }
  }

  /** The README shows what --error-budget prints: the settings it names must be the ones chosen now. */
  private static void checkBudgetLine(Command c, String stdout, List<String> readme) {
    String budget = c.option("--error-budget");
    String prefix = "error budget " + budget + ": chose ";
    String printed = stdout.lines().filter(l -> l.startsWith(prefix)).findFirst().orElse(null);
    assertTrue(printed != null, c.line + " prints '" + prefix + "...': " + stdout);
    String shown = readme.stream().map(String::strip).filter(l -> l.startsWith(prefix)).findFirst().orElse(null);
    assertTrue(shown != null, "README shows the line " + c.line + " prints");
    Matcher p = Pattern.compile("chose ([^(]*)\\(").matcher(printed);
    Matcher s = Pattern.compile("chose ([^(]*)\\(").matcher(shown);
    assertTrue(p.find() && s.find(), printed + " / " + shown);
    assertEquals(s.group(1).trim(), p.group(1).trim(), "the settings README.md shows for " + c.line);
  }
}
