package org.volmr;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.attribute.PosixFilePermissions;
import java.util.concurrent.TimeUnit;
import org.junit.jupiter.api.BeforeEach;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * {@code scripts/gpu-check} on a machine without an NVIDIA OpenCL platform (a fake {@code clinfo}
 * that lists only PoCL, or fails): it says so, exits 3 and builds, tests and benches nothing (a
 * fake {@code mvn} and {@code java} earlier on PATH record any call).
 */
class GpuCheckScriptTest {
  static final Path SCRIPT = Path.of("scripts/gpu-check").toAbsolutePath();

  @TempDir
  Path tmp;

  Path fakeBin;
  Path calls;

  @BeforeEach
  void fakes() throws IOException {
    fakeBin = Files.createDirectories(tmp.resolve("bin"));
    calls = tmp.resolve("calls.log");
    for (String tool : new String[] {"mvn", "java"}) {
      exe(tool, "#!/usr/bin/env bash\necho \"" + tool + " $*\" >> \"" + calls + "\"\nexit 0\n");
    }
  }

  private void exe(String name, String body) throws IOException {
    Path p = fakeBin.resolve(name);
    Files.writeString(p, body);
    Files.setPosixFilePermissions(p, PosixFilePermissions.fromString("rwxr-xr-x"));
  }

  private String[] run() throws Exception {
    ProcessBuilder pb = new ProcessBuilder("bash", SCRIPT.toString()).redirectErrorStream(true);
    pb.environment().put("PATH", fakeBin + ":/usr/local/bin:/usr/bin:/bin");
    Process p = pb.start();
    String out = new String(p.getInputStream().readAllBytes(), StandardCharsets.UTF_8);
    assertTrue(p.waitFor(60, TimeUnit.SECONDS), "gpu-check finished");
    return new String[] {Integer.toString(p.exitValue()), out};
  }

  @Test
  void onlyPoclListedSaysSoAndExits3() throws Exception {
    exe("clinfo", "#!/usr/bin/env bash\necho 'Platform #0: Portable Computing Language'\n"
        + "echo ' `-- Device #0: pthread-skylake-avx512-Intel(R) Xeon(R) Processor'\n");
    String[] r = run();
    assertEquals("3", r[0], r[1]);
    assertTrue(r[1].contains("no NVIDIA OpenCL platform"), r[1]);
    assertTrue(r[1].contains("Portable Computing Language"), "it shows what clinfo lists: " + r[1]);
    assertFalse(Files.exists(calls), "nothing was built, tested or benched");
  }

  @Test
  void aFailingClinfoSaysSoAndExits3() throws Exception {
    exe("clinfo", "#!/usr/bin/env bash\necho 'Number of platforms 0' >&2\nexit 1\n");
    String[] r = run();
    assertEquals("3", r[0], r[1]);
    assertTrue(r[1].contains("no NVIDIA OpenCL platform"), r[1]);
    assertFalse(Files.exists(calls), "nothing was built, tested or benched");
  }
}
