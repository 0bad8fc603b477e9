package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.RandomAccessFile;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.concurrent.CyclicBarrier;
import java.util.concurrent.ExecutorService;
import java.util.concurrent.Executors;
import java.util.concurrent.Future;
import java.util.stream.Collectors;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.FrameWriter;
import org.volmr.mapreduce.RenderJob;
import org.volmr.scene.SceneSpec;
import org.volmr.store.BrickImporter;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.FullDiskFileSystem;
import org.volmr.volume.VolumeSource;
import org.volmr.volume.VolumeSources;

/**
 * Outputs under hostile conditions: two jobs given one output (exactly one publishes a complete
 * output, the other fails naming it); out of memory and out of disk in import and render, each
 * one line with its remedy and no output left; a bad OpenCL device type or device memory cap is a bad parameter, and
 * a render beyond the device memory cap is one line naming the device, the brick and the remedy.
 */
class OutputsAndFailuresTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path nrrd;
  static Path volume;

  @BeforeAll
  static void goodVolume() throws Exception {
    conf = FullDiskFileSystem.configure(CliRunner.localConf(tmp));
    nrrd = tmp.resolve("good.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "24,20,16", "--encoding", "raw", "--out", nrrd.toString()).ok();
    volume = tmp.resolve("vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", volume.toString()).ok();
  }

  static org.apache.hadoop.fs.Path hpath(Path p) {
    return new org.apache.hadoop.fs.Path(p.toUri());
  }

  /** Names in {@code dir} starting with {@code prefix}. */
  static List<String> named(Path dir, String prefix) throws Exception {
    if (!Files.isDirectory(dir)) {
      return List.of();
    }
    try (Stream<Path> s = Files.list(dir)) {
      return s.map(p -> p.getFileName().toString()).filter(n -> n.startsWith(prefix)).sorted().collect(Collectors.toList());
    }
  }

  /** Runs {@code n} copies of {@code task} released together; the outcome of each (null for success, else the error). */
  static List<Throwable> together(int n, java.util.concurrent.Callable<?> task) throws Exception {
    CyclicBarrier start = new CyclicBarrier(n);
    ExecutorService pool = Executors.newFixedThreadPool(n);
    try {
      List<Future<?>> fs = new ArrayList<>();
      for (int i = 0; i < n; i++) {
        fs.add(pool.submit(() -> {
          start.await();
          return task.call();
        }));
      }
      List<Throwable> out = new ArrayList<>();
      for (Future<?> f : fs) {
        try {
          f.get();
          out.add(null);
        } catch (java.util.concurrent.ExecutionException e) {
          out.add(e.getCause());
        }
      }
      return out;
    } finally {
      pool.shutdownNow();
    }
  }

  static void assertOneWinner(List<Throwable> outcomes, Path out) {
    long won = outcomes.stream().filter(t -> t == null).count();
    assertEquals(1, won, "exactly one job publishes: " + outcomes);
    for (Throwable t : outcomes) {
      if (t != null) {
        assertTrue(t instanceof IllegalArgumentException, "the loser fails as a bad output parameter: " + t);
        assertTrue(t.getMessage().contains(out.getFileName().toString())
            && (t.getMessage().contains("already exists") || t.getMessage().contains("appeared")), t.getMessage());
      }
    }
  }

  @Test
  void twoImportsToOneOutputPublishOneCompleteVolume() throws Exception {
    Path out = tmp.resolve("import-race");
    List<Throwable> outcomes = together(2, () -> {
      try (VolumeSource src = VolumeSources.open(nrrd, null, null, null)) {
        return new BrickImporter(conf).importVolume(src, new int[] {8, 8, 8}, 1, hpath(out));
      }
    });
    assertOneWinner(outcomes, out);
    assertTrue(Files.exists(out.resolve("volume.json")) && Files.exists(out.resolve("bricks.seq")), "the winner's volume is complete");
    assertEquals(List.of(), named(tmp, ".import-race.tmp-"), "no temporary directory left");
    CliRunner.run(conf, "render", out.toString(), "--size", "16x16", "--out", tmp.resolve("import-race-render").toString());
  }

  @Test
  void twoRendersToOneOutputPublishOneCompleteSetOfFrames() throws Exception {
    ClAssume.openClAvailable();
    Path out = tmp.resolve("render-race");
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.width = 24;
    s.height = 20;
    s.frames = 3;
    s.orbit = 60;
    List<Throwable> outcomes = together(2, () -> RenderJob.run(new Configuration(conf), hpath(volume), s.build(), hpath(out), 1));
    assertOneWinner(outcomes, out);
    List<String> expected = new ArrayList<>();
    for (int f = 0; f < 3; f++) {
      expected.add(FrameWriter.stem(f) + ".pfm");
      expected.add(FrameWriter.stem(f) + ".png");
    }
    expected.add(FrameWriter.SUCCESS);
    java.util.Collections.sort(expected);
    assertEquals(expected, named(out, "").stream().filter(n -> !n.startsWith(".")).collect(Collectors.toList()),
        "every frame and _SUCCESS, nothing else");
    assertEquals(List.of(), named(tmp, ".render-race.tmp-"), "no temporary directory left");
  }

  @Test
  void badDeviceTypeIsABadParameter() throws Exception {
    Path out = tmp.resolve("device-out");
    CliRunner.Result r = CliRunner.run(conf, "-D", "volmr.cl.device-type=quantum", "render", volume.toString(), "--out",
        out.toString());
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    String line = r.errLines().get(0);
    assertTrue(line.startsWith("volmr render: error: volmr.cl.device-type") && line.contains("'quantum'")
        && line.contains("gpu, cpu"), line);
    assertFalse(Files.exists(out));
  }

  @Test
  void aBadDeviceMemoryCapIsABadParameter() throws Exception {
    Path out = tmp.resolve("bad-cap");
    CliRunner.Result r = CliRunner.run(conf, "-D", "volmr.cl.max-device-memory=-5", "render", volume.toString(), "--out",
        out.toString());
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    assertTrue(r.errLines().get(0).startsWith("volmr render: error: volmr.cl.max-device-memory"), r.describe());
    assertFalse(Files.exists(out));
  }

  @Test
  void aBadRayBoundIsABadParameter() throws Exception {
    for (String bad : new String[] {"0", "268435457", "lots"}) {
      Path out = tmp.resolve("bad-rays-" + bad);
      CliRunner.Result r = CliRunner.run(conf, "-D", "volmr.render.max-rays-per-launch=" + bad, "render", volume.toString(),
          "--out", out.toString());
      assertEquals(2, r.exit, r.describe());
      assertEquals(1, r.errLines().size(), r.describe());
      assertTrue(r.errLines().get(0).startsWith("volmr render: error: volmr.render.max-rays-per-launch must "), r.describe());
      assertTrue(r.errLines().get(0).endsWith("got " + ("lots".equals(bad) ? "'lots'" : bad)), r.describe());
      assertFalse(Files.exists(out));
    }
  }

  @Test
  void renderBeyondTheDeviceMemoryCapNamesTheDeviceTheBrickAndTheRemedy() throws Exception {
    ClAssume.openClAvailable();
    Path out = tmp.resolve("device-full");
    // a brick of 8^3 voxels and its ghosts takes more than 500 bytes, even as stored uint8
    CliRunner.Result r = CliRunner.run(conf, "-D", "volmr.cl.max-device-memory=500", "render", volume.toString(), "--out",
        out.toString());
    assertEquals(1, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), "one line, no stack trace: " + r.describe());
    String line = r.errLines().get(0);
    assertTrue(line.matches("volmr render: error: OpenCL device '.+' \\(.+\\) ran out of memory allocating [0-9.]+ (B|KiB) for brick "
        + "[0-9]+ \\([0-9]+x[0-9]+x[0-9]+ voxels\\) \\(0 B held, limit 500 B \\(volmr.cl.max-device-memory\\)\\): import with "
        + "a smaller --brick.*"), line);
    assertFalse(Files.exists(out));
    assertEquals(List.of(), named(tmp, ".device-full.tmp-"), "no temporary directory left");
  }

  @Test
  void outputUnderARegularFileIsABadParameter() throws Exception {
    Path file = Files.writeString(tmp.resolve("a-file"), "x");
    CliRunner.Result r = CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", file.resolve("out").toString());
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    assertTrue(r.errLines().get(0).contains(file + " is a file"), r.describe());
  }

  /**
   * An output that could never be published is refused before any work, in one line naming it and what to do: a
   * dangling symbolic link (the final rename would fail after the whole job, blaming a concurrent job) and a name
   * holding ':' (a timestamp), for render and for import (whose requantising first pass would also be lost).
   */
  @Test
  void anOutputThatCannotBePublishedIsRefusedBeforeTheWork() throws Exception {
    ClAssume.openClAvailable();
    Path dir = Files.createDirectory(tmp.resolve("unpublishable"));
    Path link = Files.createSymbolicLink(dir.resolve("dangling"), dir.resolve("nowhere"));
    String[][] commands = {
        {"render", volume.toString(), "--size", "16x16", "--frames", "3", "--out", link.toString()},
        {"import", nrrd.toString(), "--brick", "8", "--requantize", "uint8", "--out", link.toString()},
        {"render", volume.toString(), "--size", "16x16", "--out", dir.resolve("run-12:30").toString()},
        {"import", nrrd.toString(), "--brick", "8", "--out", "run-12:30"}};
    for (String[] c : commands) {
      CliRunner.Result r = CliRunner.run(conf, c);
      assertEquals(2, r.exit, r.describe());
      assertEquals(1, r.errLines().size(), r.describe());
      String line = r.errLines().get(0);
      assertTrue(line.startsWith("volmr " + c[0] + ": error: output directory "), line);
      if (c[c.length - 1].equals(link.toString())) {
        assertTrue(line.contains(link + " is a symbolic link to " + dir.resolve("nowhere") + ", which does not exist: remove "),
            line);
      } else {
        assertTrue(line.contains("a name holding ':' cannot be written") && line.contains("run-12-30"), line);
        assertFalse(line.contains("URISyntaxException"), line);
      }
      assertEquals("", r.out, "no work done: " + r.describe());
      assertEquals(List.of("dangling"), named(dir, ""), "nothing made beside the output: " + r.describe());
    }
    assertFalse(Files.exists(Path.of("run-12:30")));
  }

  /**
   * The volume directory removed while a render reads it: the error names the missing file (the task's reader fails
   * first), not the fragment group its cleanup then finds incomplete ("brick 0 of this task's bricks was never
   * rendered"), nor the file system's bare "File ... does not exist". The map task stalls after its first record (a
   * test fault); the directory is removed once the job's counters show that record done.
   */
  @Test
  void aVolumeRemovedDuringTheRenderIsNamedAsMissing() throws Exception {
    ClAssume.openClAvailable();
    Path copy = Files.createDirectory(tmp.resolve("vol-to-remove"));
    try (Stream<Path> s = Files.list(volume)) {
      for (Path f : s.collect(Collectors.toList())) {
        Files.copy(f, copy.resolve(f.getFileName()));
      }
    }
    Configuration jc = new Configuration(conf);
    jc.set("volmr.test.fault.map-task", "0");
    jc.set("volmr.test.fault.map-stall-ms", "8000");
    jc.set("mapreduce.task.progress-report.interval", "100");
    Path out = tmp.resolve("removed-out");
    boolean[] removed = {false};
    org.volmr.scene.Scene scene = org.volmr.scene.Scene.fromJson("{\"projection\": \"dvr\", \"width\": 32, \"height\": 32, "
        + "\"frames\": 2}");
    java.io.IOException e = org.junit.jupiter.api.Assertions.assertThrows(java.io.IOException.class, () -> RenderJob.run(jc,
        hpath(copy), scene, hpath(out), 1, null, job -> {
          try {
            if (!removed[0] && job.getCounters() != null
                && job.getCounters().findCounter(org.volmr.mapreduce.RenderCounters.BRICK_FRAMES).getValue() > 0) {
              try (Stream<Path> s = Files.list(copy)) {
                for (Path f : s.collect(Collectors.toList())) {
                  Files.delete(f);
                }
              }
              Files.delete(copy);
              removed[0] = true;
            }
          } catch (java.io.IOException io) {
            throw new java.io.UncheckedIOException(io);
          }
        }));
    assertTrue(removed[0], "removed while the job ran");
    String line = e.getMessage();
    assertTrue(line.matches(".*" + java.util.regex.Pattern.quote(copy.toString()) + "/(cells\\.bin|bricks\\.seq): no longer "
        + "exists \\(reading .*\\): the volume directory was removed or moved while this command ran; restore it, or import "
        + "the volume again, and rerun"), line);
    assertFalse(line.contains("never rendered"), line);
    assertFalse(Files.exists(out));
    assertEquals(List.of(), named(tmp, ".removed-out.tmp-"));
  }

  @Test
  void importOntoAFullDiskSaysSoInOneLine() throws Exception {
    Path out = tmp.resolve("full-import");
    CliRunner.Result r = CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", "full://" + out);
    assertEquals(1, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), "one line, no stack trace: " + r.describe());
    assertEquals("volmr import: error: import ran out of disk space: No space left on device; free space, or write --out "
        + "(and hadoop.tmp.dir) to a larger disk", r.errLines().get(0));
    assertFalse(Files.exists(out));
    assertEquals(List.of(), named(tmp, ".full-import.tmp-"), "no temporary directory left");
  }

  @Test
  void renderOntoAFullDiskNamesTheTaskAndTheRemedy() throws Exception {
    ClAssume.openClAvailable();
    Path out = tmp.resolve("full-render");
    CliRunner.Result r = CliRunner.run(conf, "render", volume.toString(), "--size", "64x64", "--out", "full://" + out);
    assertEquals(1, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), "one line, no stack trace: " + r.describe());
    String line = r.errLines().get(0);
    assertTrue(line.contains("ran out of disk space: No space left on device; free space"), line);
    assertFalse(line.contains("NA") || line.contains("Exception"), line);
    assertFalse(Files.exists(out));
    assertEquals(List.of(), named(tmp, ".full-render.tmp-"), "no temporary directory left");
  }

  @Test
  void sortBufferLargerThanTheHeapIsOutOfMemoryInOneLine() throws Exception {
    // the map task allocates its sort buffer before the mapper runs: the local runner's own report is all there is
    Path out = tmp.resolve("oom-render");
    CliRunner.Result r = CliRunner.run(conf, "-D", "mapreduce.task.io.sort.mb=2047", "render", volume.toString(), "--out",
        out.toString());
    assertEquals(1, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), "one line, no stack trace: " + r.describe());
    String line = r.errLines().get(0);
    assertTrue(line.contains("ran out of memory (heap ") && line.contains("Java heap space") && line.contains("more heap"), line);
    assertFalse(Files.exists(out));
    assertEquals(List.of(), named(tmp, ".oom-render.tmp-"), "no temporary directory left");
  }

  @Test
  void importOfASliceLargerThanTheHeapIsOutOfMemoryInOneLine() throws Exception {
    // a sparse raw file: one z-slice of 46000 x 46000 bytes (2.1 GB) cannot be held in a 2 GiB heap
    Path raw = tmp.resolve("huge.raw");
    try (RandomAccessFile f = new RandomAccessFile(raw.toFile(), "rw")) {
      f.setLength(46000L * 46000L * 2);
    }
    Path out = tmp.resolve("oom-import");
    CliRunner.Result r = CliRunner.run(conf, "import", raw.toString(), "--dims", "46000,46000,2", "--dtype", "uint8",
        "--brick", "4096", "--out", out.toString());
    Files.delete(raw);
    assertEquals(1, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), "one line, no stack trace: " + r.describe());
    String line = r.errLines().get(0);
    assertTrue(line.startsWith("volmr import: error: import ran out of memory (heap ") && line.contains("use a smaller --brick"),
        line);
    assertFalse(Files.exists(out));
    assertEquals(List.of(), named(tmp, ".oom-import.tmp-"), "no temporary directory left");
  }
}
