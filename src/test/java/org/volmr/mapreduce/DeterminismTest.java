package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Locale;
import java.util.SplittableRandom;
import java.util.TreeMap;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Job;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.CsvSource;
import org.volmr.image.FrameWriter;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;
import org.volmr.render.RenderKeys;
import org.volmr.scene.SceneSpec;

/**
 * Determinism: for one bricking, the same job writes the same bytes (every PNG and PFM, the
 * isosurface depth image included) whatever the number of input splits
 * ({@code volmr.input.bricks-per-split} 1: one brick per split, 0: all bricks of a file block in
 * one split), the number of concurrent map slots of the local runner
 * ({@code mapreduce.local.map.tasks.maximum} 1 or 2, so two map tasks share the JVM's OpenCL
 * context and program cache), the number of reducers (1, 2, 3) and whether a map task's bricks
 * alternate between two renderers ({@link RenderKeys#OVERLAP_BRICKS}, which only a split of several
 * bricks exercises). Three settings cover each value of each factor: (splits, slots, reducers,
 * overlap) = (0, 1, 1, on), (1, 2, 3, on), (0, 1, 2, off); 21 local jobs.
 *
 * <p>Why byte equality holds here: every brick renders the same fragments whichever task it runs
 * in (the lattice and the brick-local positions depend only on the frame and the brick), and every
 * tile's fragments meet in one reduce group sorted by depth rank. Max, min, nearest hit and the
 * slice's single sample do not depend on the order at all; DVR fragments carry the brick's depth
 * rank and average and sum fragments the brick's index, so float compositing and summation run in
 * one fixed order. (With every average and sum fragment at rank 0, as before this test, the order
 * was that of Hadoop's merge and of one map's combiner, and one split against one per brick gave
 * different last bits.)
 *
 * <p>Across different brickings (brick size, not split count) only MIP, MinIP and slice are
 * bit-exact: they pick one sample per pixel, and the samples are the same. DVR, average and sum
 * regroup the same samples into different per-brick float partial sums and composites, so they
 * agree only within float rounding (the bounds in the README's accuracy table:
 * DVR 1e-5, average and sum 1e-5 relative), and the isosurface may differ on float ties; that is
 * {@code BrickingInvarianceTest}'s business, not this class's.
 */
class DeterminismTest {
  static final int[] DIMS = {56, 48, 40};
  static final int BRICK = 24;
  static final int SIZE = 48;
  /** (bricks per split, map slots, reducers, bricks overlapped: 1 on, 0 off). */
  static final int[][] SETTINGS = {{0, 1, 1, 1}, {1, 2, 3, 1}, {0, 1, 2, 0}};

  @TempDir
  static Path tmp;

  static Configuration conf;
  static org.apache.hadoop.fs.Path volume;
  static VolumeMeta meta;

  @BeforeAll
  static void importOnce() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    SplittableRandom r = new SplittableRandom(314);
    int n = DIMS[0] * DIMS[1] * DIMS[2];
    byte[] b = new byte[4 * n];
    int i = 0;
    for (int z = 0; z < DIMS[2]; z++) {
      for (int y = 0; y < DIMS[1]; y++) {
        for (int x = 0; x < DIMS[0]; x++) {
          double ml = VolumeGenerator.marschnerLobb(VolumeGenerator.coordinate(x, DIMS[0]), VolumeGenerator.coordinate(y, DIMS[1]),
              VolumeGenerator.coordinate(z, DIMS[2]));
          DType.FLOAT32.put(b, i++, 100 * ml + 20 * r.nextDouble());
        }
      }
    }
    volume = new org.apache.hadoop.fs.Path(tmp.resolve("vol").toUri());
    // ghost 2: enough for isosurfaces with trilinear sampling
    // with a random label map, for the rows with labels
    meta = new BrickImporter(conf).withLabels(new ArraySource(DIMS, new double[] {1, 1, 1}, DType.UINT16,
        org.volmr.testutil.LabelMaps.random(DIMS, 314))).importVolume(new ArraySource(DIMS, new double[] {1, 1, 1}, DType.FLOAT32, b),
        new int[] {BRICK, BRICK, BRICK}, 2, volume);
    assertEquals(3 * 2 * 2, meta.bricks.size(), "bricks");
  }

  @ParameterizedTest(name = "{0} {1} {2}")
  @CsvSource({"mip, trilinear, whole", "minip, trilinear, whole", "average, trilinear, whole", "sum, trilinear, whole",
      "dvr, trilinear, whole", "iso, trilinear, whole", "slice, trilinear, whole", "dvr, trilinear, cut", "sum, nearest, cut",
      "mip, trilinear-jitter, whole", "dvr, trilinear-jitter, cut", "iso, trilinear-jitter, whole", "dvr-shaded, trilinear, whole",
      "dvr-shaded, nearest, cut", "dvr-labels, trilinear, cut", "dvr-labels, nearest-jitter, whole", "mip-mask, nearest, cut",
      "average-mask, trilinear, whole", "iso-labels, trilinear, whole"})
  void sameBytesWhateverSplitsSlotsAndReducers(String label, String interpolationAndJitter, String cut) throws Exception {
    String interpolation = interpolationAndJitter.replace("-jitter", "");
    String projection = shadedLabel(label.replaceFirst("-(labels|mask)$", ""));
    SceneSpec s = new SceneSpec();
    // jittered rows: each ray has its own lattice, hashed from its global pixel
    s.jitter = interpolationAndJitter.endsWith("-jitter");
    s.jitterSeed = 99;
    if ("cut".equals(cut)) {
      // a crop box whose x faces lie inside bricks, and two oblique clip planes
      s.crop = new double[][] {{4.5, 50.25}, {2, 47}, {0, 39}};
      s.clipPlanes = new double[][] {{1, -1, 0.5, 20}, {-0.3, -0.2, -1, -14}};
    }
    s.projection = projection;
    s.interpolation = interpolation;
    s.view = "37.5,23.25";
    s.width = SIZE;
    s.height = SIZE;
    s.step = 0.5;
    if ("iso".equals(projection)) {
      s.iso = 65.0;
    }
    if ("slice".equals(projection)) {
      s.slice = 3.5;
    }
    if ("dvr".equals(projection)) {
      s.transferFunction = transferFunction();
    }
    shadeIf(label, s);
    if ("dvr-labels".equals(label)) {
      s.labels = BrickingInvarianceTest.labelTable();
    }
    if (label.endsWith("-mask")) {
      s.maskLabels = new int[] {1, 4};
    }
    if ("iso-labels".equals(label)) {
      s.iso = null;
      s.isoLabels = new int[] {3, 5};
    }
    TreeMap<String, byte[]> base = null;
    String baseName = null;
    for (int[] c : SETTINGS) {
      String name = String.format(Locale.ROOT, "%s-%s%s-%s-bps%d-slots%d-r%d-overlap%d", label, interpolation,
          s.jitter ? "-jitter" : "", cut, c[0], c[1], c[2], c[3]);
      Configuration jc = new Configuration(conf);
      jc.set(RenderKeys.OVERLAP_BRICKS.key(), c[3] == 1 ? "true" : "false");
      jc.setInt(JobKeys.BRICKS_PER_SPLIT.key(), c[0]);
      jc.setInt("mapreduce.local.map.tasks.maximum", c[1]);
      jc.setInt(RenderKeys.TILE_SIZE.key(), 16);
      Path out = tmp.resolve(name);
      Job job = RenderJob.run(jc, volume, s.build(), new org.apache.hadoop.fs.Path(out.toUri()), c[2]);
      assertTrue(Files.exists(out.resolve(FrameWriter.SUCCESS)), name + ": _SUCCESS");
      // the settings took effect: one split per brick the scene needs (isosurfaces and slices cull
      // bricks at getSplits) or one split (the 430 kB file lies in one block); c[2] reducers
      long bricks = job.getCounters().findCounter(RenderCounters.BRICKS_READ).getValue();
      Job probe = Job.getInstance(job.getConfiguration());
      assertEquals(c[0] == 1 ? bricks : 1, new VolumeInputFormat().getSplits(probe).size(), name + ": input splits");
      assertEquals(c[2], job.getNumReduceTasks(), name + ": reducers");
      TreeMap<String, byte[]> files = images(out);
      assertTrue(files.containsKey(FrameWriter.stem(0) + ".png") && files.containsKey(FrameWriter.stem(0) + ".pfm"),
          name + ": PNG and PFM written, got " + files.keySet());
      if ("iso".equals(projection)) {
        assertTrue(files.containsKey(FrameWriter.stem(0) + "-depth.pfm"), name + ": depth image written, got " + files.keySet());
      }
      if (base == null) {
        base = files;
        baseName = name;
        float[] img = CliRunner.readPfm(out.resolve(FrameWriter.stem(0) + ".pfm")).data;
        assertTrue(Images.spread(img) > 1e-3, name + ": the image is not blank");
        continue;
      }
      assertSameFiles(base, files, name + " vs " + baseName);
    }
  }

  /**
   * Frames written by the reducers themselves ({@link JobKeys#REDUCE_WRITE_FRAMES}, whole frames
   * dealt frame mod R) are the files the client assembles from the reducers' tiles, byte for byte:
   * 5 frames over 3 reducers (so reducers get two and one frames), isosurfaces with depth images.
   */
  @ParameterizedTest(name = "{0}")
  @CsvSource({"dvr", "iso", "mip", "dvr-shaded"})
  void framesWrittenByTheReducersAreTheAssembledBytes(String label) throws Exception {
    String projection = shadedLabel(label);
    SceneSpec s = orbit(projection);
    shadeIf(label, s);
    TreeMap<String, byte[]> base = null;
    for (String mode : new String[] {"false", "true"}) {
      Configuration jc = new Configuration(conf);
      jc.set(JobKeys.REDUCE_WRITE_FRAMES.key(), mode);
      Path out = tmp.resolve(label + "-reducer-frames-" + mode);
      Job job = RenderJob.run(jc, volume, s.build(), new org.apache.hadoop.fs.Path(out.toUri()), 3);
      assertEquals(Boolean.parseBoolean(mode), RenderJob.framesInReducers(job.getConfiguration()), mode + ": the job's decision");
      TreeMap<String, byte[]> files = images(out);
      assertEquals("iso".equals(projection) ? 15 : 10, files.size(), mode + ": files " + files.keySet());
      try (Stream<Path> left = Files.list(out)) {
        assertTrue(left.noneMatch(p -> p.getFileName().toString().equals(RenderJob.TILES_DIR)), mode + ": the tiles folder is gone");
      }
      if (base == null) {
        base = files;
        continue;
      }
      assertSameFiles(base, files, "frames written by the reducers against the client's assembly");
    }
  }

  @org.junit.jupiter.api.Test
  void theReducersWriteFramesWhenEachGetsOneAndTheyFit() {
    Configuration c = new Configuration(false);
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.frames = 4;
    Scene four = s.build();
    assertTrue(RenderJob.framesInReducers(c, four, new int[] {512, 512}, 4), "auto: 4 frames, 4 reducers");
    assertTrue(!RenderJob.framesInReducers(c, four, new int[] {512, 512}, 5), "auto: a reducer would get no frame");
    assertTrue(!RenderJob.framesInReducers(c, four, new int[] {4096, 4096}, 1), "auto: 256 MiB frames are streamed by the client");
    c.set(JobKeys.REDUCE_WRITE_FRAMES.key(), "true");
    assertTrue(RenderJob.framesInReducers(c, four, new int[] {4096, 4096}, 5), "asked");
    c.set(JobKeys.REDUCE_WRITE_FRAMES.key(), "false");
    assertTrue(!RenderJob.framesInReducers(c, four, new int[] {8, 8}, 1), "refused");
    c.set(JobKeys.REDUCE_WRITE_FRAMES.key(), "sometimes");
    IllegalArgumentException e = org.junit.jupiter.api.Assertions.assertThrows(IllegalArgumentException.class,
        () -> RenderJob.framesInReducers(c, four, new int[] {8, 8}, 1));
    assertTrue(e.getMessage().contains(JobKeys.REDUCE_WRITE_FRAMES.key()) && e.getMessage().contains("sometimes"), e.getMessage());
  }

  /**
   * DVR's map-side compositing ({@link JobKeys#MAP_COMPOSITE_MIB}) changes what the shuffle carries,
   * never a byte of the frames: off, on with the whole volume in one split (one piece per frame and
   * tile), on with splits of three bricks (the grid's rows: one piece per row and tile), and on with
   * a budget too small to hold the groups (they are given up and their fragments pass through).
   */
  @org.junit.jupiter.api.Test
  void mapSideCompositingChangesTheShuffleNotTheFrames() throws Exception {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.view = "37.5,23.25";
    s.width = 192;
    s.height = 192;
    s.frames = 6;
    s.orbit = 300;
    s.transferFunction = transferFunction();
    // (MiB, bricks per split)
    int[][] settings = {{0, 0}, {256, 0}, {256, 3}, {1, 0}};
    TreeMap<String, byte[]> base = null;
    long[] written = new long[settings.length];
    long[] bytes = new long[settings.length];
    for (int i = 0; i < settings.length; i++) {
      String name = "dvr-composite-" + settings[i][0] + "-bps" + settings[i][1];
      Configuration jc = new Configuration(conf);
      jc.setInt(JobKeys.MAP_COMPOSITE_MIB.key(), settings[i][0]);
      jc.setInt(JobKeys.BRICKS_PER_SPLIT.key(), settings[i][1]);
      jc.setInt(RenderKeys.TILE_SIZE.key(), 16);
      Path out = tmp.resolve(name);
      org.apache.hadoop.mapreduce.Counters k = RenderJob.run(jc, volume, s.build(), new org.apache.hadoop.fs.Path(out.toUri()), 2)
          .getCounters();
      long fragments = k.findCounter(RenderCounters.FRAGMENTS).getValue();
      long tiles = k.findCounter(RenderCounters.TILES_COMPOSITED).getValue();
      long shed = k.findCounter(RenderCounters.MAP_COMPOSITE_SHED).getValue();
      written[i] = k.findCounter(RenderCounters.FRAGMENTS_WRITTEN).getValue();
      bytes[i] = k.findCounter(RenderCounters.FRAGMENT_BYTES).getValue();
      String at = name + ": " + fragments + " fragments cut, " + written[i] + " records written, " + tiles + " tiles, " + shed
          + " groups given up";
      switch (i) {
        case 0 -> assertEquals(fragments, written[i], at);
        case 1 -> {
          assertEquals(tiles, written[i], at);
          assertEquals(0, shed, at);
        }
        case 2 -> assertTrue(written[i] > tiles && written[i] < 0.8 * fragments, at);
        default -> assertTrue(shed > 0 && written[i] > written[1], at);
      }
      TreeMap<String, byte[]> files = images(out);
      assertEquals(12, files.size(), name + ": files " + files.keySet());
      if (base == null) {
        base = files;
        continue;
      }
      assertSameFiles(base, files, name + " against the job without map-side compositing");
    }
    assertTrue(bytes[1] < 0.6 * bytes[0], "bytes written: " + bytes[1] + " merged against " + bytes[0]);
  }

  /**
   * Frames encoded on several threads after the job ({@link JobKeys#WRITE_THREADS}) are the same
   * files, byte for byte, as frames streamed one by one: an orbit of 5 frames, DVR and isosurface
   * (which also writes depth images).
   */
  @ParameterizedTest(name = "{0}")
  @CsvSource({"dvr", "iso"})
  void framesWrittenOnSeveralThreadsAreTheSameBytes(String projection) throws Exception {
    SceneSpec s = orbit(projection);
    TreeMap<String, byte[]> base = null;
    for (int threads : new int[] {1, 3, 0}) {
      Configuration jc = new Configuration(conf);
      jc.setInt(JobKeys.WRITE_THREADS.key(), threads);
      jc.set(JobKeys.REDUCE_WRITE_FRAMES.key(), "false"); // the client's encoders (the reducers': the test above)
      Path out = tmp.resolve(projection + "-write-threads-" + threads);
      RenderJob.run(jc, volume, s.build(), new org.apache.hadoop.fs.Path(out.toUri()), 2);
      TreeMap<String, byte[]> files = images(out);
      assertEquals("iso".equals(projection) ? 15 : 10, files.size(), threads + " threads: files " + files.keySet());
      if (base == null) {
        base = files;
        continue;
      }
      assertSameFiles(base, files, threads + " threads against frame-by-frame writing");
    }
    Configuration three = new Configuration(conf);
    three.setInt(JobKeys.WRITE_THREADS.key(), 3);
    assertEquals(3, RenderJob.writeThreads(three, s.build(), new int[] {SIZE, SIZE}), "three threads where asked");
    assertEquals(1, RenderJob.writeThreads(three, s.build(), new int[] {8192, 8192}), "large frames are streamed");
    s.frames = 1;
    assertEquals(1, RenderJob.writeThreads(three, s.build(), new int[] {SIZE, SIZE}), "one frame is streamed");
  }

  /** The PNG and PFM files of an output directory, by name. */
  /** The DVR transfer function of these tests: transparent at 0, more opaque towards 1. */
  private static TransferFunction transferFunction() {
    TransferFunction tf = new TransferFunction();
    tf.space = "normalized";
    tf.points.add(new TransferFunction.Point(0.0, 0, 0, 0, 0));
    tf.points.add(new TransferFunction.Point(0.5, 0.2, 0.5, 0.9, 0.02));
    tf.points.add(new TransferFunction.Point(1.0, 1, 0.8, 0.4, 0.2));
    return tf;
  }

  /** The same file names, and every file the same bytes. */
  /** The projection of a case's label: {@code dvr-shaded} is DVR ({@link #shadeIf}). */
  private static String shadedLabel(String label) {
    return "dvr-shaded".equals(label) ? "dvr" : label;
  }

  /** For {@code dvr-shaded}: lit from above the view's right, with a gradient opacity (the gradients read the ghosts). */
  private static void shadeIf(String label, SceneSpec s) {
    if (!"dvr-shaded".equals(label)) {
      return;
    }
    s.shade = true;
    s.light = new double[] {50, 30};
    TransferFunction tf = s.transferFunction != null ? s.transferFunction : TransferFunction.defaultRamp();
    tf.gradientOpacity = java.util.List.of(new TransferFunction.GradientPoint(0, 0.3), new TransferFunction.GradientPoint(40, 1));
    s.transferFunction = tf;
  }

  private static void assertSameFiles(TreeMap<String, byte[]> base, TreeMap<String, byte[]> files, String what) {
    assertEquals(base.keySet(), files.keySet(), what + ": same files");
    for (String f : base.keySet()) {
      assertArrayEquals(base.get(f), files.get(f), what + ": " + f + " differs");
    }
  }

  /** A 5-frame orbit of {@code projection} over the volume (isosurfaces at 65). */
  private static SceneSpec orbit(String projection) {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.view = "37.5,23.25";
    s.width = SIZE;
    s.height = SIZE;
    s.frames = 5;
    s.orbit = 200;
    if ("iso".equals(projection)) {
      s.iso = 65.0;
    }
    return s;
  }

  private static TreeMap<String, byte[]> images(Path dir) throws Exception {
    TreeMap<String, byte[]> m = new TreeMap<>();
    try (Stream<Path> files = Files.list(dir)) {
      for (Path p : (Iterable<Path>) files::iterator) {
        String n = p.getFileName().toString();
        if (Files.isRegularFile(p) && (n.endsWith(".png") || n.endsWith(".pfm"))) {
          m.put(n, Files.readAllBytes(p));
        }
      }
    }
    return m;
  }
}
