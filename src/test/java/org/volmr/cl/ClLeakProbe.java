package org.volmr.cl;

import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.Locale;

/**
 * Measures whether memory stays flat over many brick renders (the workload of
 * {@link ClObjectLeakTest}, repeated): prints the JVM heap in use and committed after a GC and the
 * process RSS (Linux {@code /proc/self/status}) after each round of 10,000 bricks, with the live
 * OpenCL object counts. Not a test; run it by hand (docs/measurements.md gives the command):
 * {@code java -cp target/classes:target/test-classes:CLASSPATH org.volmr.cl.ClLeakProbe [rounds]}.
 */
public final class ClLeakProbe {
  private ClLeakProbe() {}

  public static void main(String[] args) throws Exception {
    int rounds = args.length > 0 ? Integer.parseInt(args[0]) : 10;
    ClObjectLeakTest.open();
    ClObjectLeakTest.render(ClObjectLeakTest.BRICKS, b -> { }, () -> { });
    String first = sample("after round 1 (" + ClObjectLeakTest.BRICKS + " bricks)");
    System.out.println(first);
    long t0 = System.nanoTime();
    for (int i = 1; i < rounds; i++) {
      ClObjectLeakTest.render(ClObjectLeakTest.BRICKS, b -> { }, () -> { });
      System.out.println(sample("after round " + (i + 1)));
    }
    double s = (System.nanoTime() - t0) / 1e9;
    System.out.printf(Locale.ROOT, "rounds 2..%d: %.1f s with the GCs, %.0f bricks/s%n", rounds, s, (rounds - 1) * ClObjectLeakTest.BRICKS / s);
  }

  private static String sample(String when) throws Exception {
    for (int i = 0; i < 3; i++) {
      System.gc();
      Thread.sleep(100);
    }
    Runtime rt = Runtime.getRuntime();
    long heap = rt.totalMemory() - rt.freeMemory();
    return String.format(Locale.ROOT, "%s: heap used %.1f MiB (committed %.0f MiB), RSS %s, live OpenCL objects %s", when,
        heap / 1048576.0, rt.totalMemory() / 1048576.0, rss(), ClObjects.snapshot());
  }

  private static String rss() throws java.io.IOException {
    return Files.readAllLines(Paths.get("/proc/self/status")).stream().filter(l -> l.startsWith("VmRSS:"))
        .map(l -> l.substring(6).strip()).findFirst().orElse("?");
  }
}
