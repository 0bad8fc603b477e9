package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.SeriesFiles;
import org.volmr.volume.VolumeMeta;

/**
 * {@code render --timesteps}: a series rendered in one job, one frame per timestep, gives exactly
 * the images of each timestep imported and rendered alone (PFM bytes, PNG pixels), with the
 * series' global range or each timestep's own; bricks are read once per timestep and culled per
 * timestep; an orbit advances with the frames; the same bytes however many timesteps a map task's
 * split holds.
 */
class SeriesRenderTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static final int[] DIMS = {24, 20, 16};
  static final int STEPS = 3;
  static Path series;
  static Path[] alone = new Path[STEPS];
  /** Each timestep alone with its value range set to the series' global one. */
  static Path[] aloneGlobal = new Path[STEPS];

  @BeforeAll
  static void volumes() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    Path src = Files.createDirectories(tmp.resolve("src"));
    List<String> files = new ArrayList<>();
    for (int t = 0; t < STEPS; t++) {
      Path f = src.resolve("step" + t + ".nrrd");
      SeriesFiles.nrrd(f, DIMS, t);
      files.add(f.toString());
      alone[t] = tmp.resolve("alone" + t);
      CliRunner.run(conf, "import", f.toString(), "--brick", "8", "--out", alone[t].toString()).ok();
    }
    series = tmp.resolve("series");
    List<String> args = new ArrayList<>(List.of("import"));
    args.addAll(files);
    args.addAll(List.of("--brick", "8", "--out", series.toString()));
    CliRunner.run(conf, args.toArray(new String[0])).ok();
    double[] global = VolumeStore.readMeta(conf, hp(series)).seriesRange();
    for (int t = 0; t < STEPS; t++) {
      aloneGlobal[t] = tmp.resolve("aloneGlobal" + t);
      CliRunner.run(conf, "import", files.get(t), "--brick", "8", "--out", aloneGlobal[t].toString()).ok();
      VolumeMeta m = VolumeStore.readMeta(conf, hp(aloneGlobal[t]));
      m.valueRange = global.clone();
      VolumeStore.writeMeta(conf, hp(aloneGlobal[t]), m);
    }
  }

  static org.apache.hadoop.fs.Path hp(Path p) {
    return new org.apache.hadoop.fs.Path(p.toUri());
  }

  private static CliRunner.Result render(Path dir, String out, String... more) throws Exception {
    return render(conf, dir, out, more);
  }

  private static CliRunner.Result render(Configuration c, Path dir, String out, String... more) throws Exception {
    List<String> a = new ArrayList<>(List.of("render", dir.toString(), "--out", tmp.resolve(out).toString()));
    a.addAll(List.of(more));
    return CliRunner.run(c, a.toArray(new String[0]));
  }

  /** The PNG's pixels (its image data, without the text chunks that name the frame). */
  private static int[] pixels(Path png) throws Exception {
    java.awt.image.BufferedImage im = javax.imageio.ImageIO.read(png.toFile());
    return im.getRaster().getPixels(0, 0, im.getWidth(), im.getHeight(), (int[]) null);
  }

  private static void assertFrameEquals(Path want, Path got, String what) throws Exception {
    assertArrayEquals(Files.readAllBytes(want.resolveSibling(want.getFileName() + ".pfm")),
        Files.readAllBytes(got.resolveSibling(got.getFileName() + ".pfm")), what + ": PFM bytes");
    assertArrayEquals(pixels(want.resolveSibling(want.getFileName() + ".png")),
        pixels(got.resolveSibling(got.getFileName() + ".png")), what + ": PNG pixels");
  }

  private static long bricksRead(CliRunner.Result r) {
    java.util.regex.Matcher m = java.util.regex.Pattern.compile("(\\d+) bricks read").matcher(r.out);
    assertTrue(m.find(), r.describe());
    return Long.parseLong(m.group(1));
  }

  @Test
  void perTimestepFramesEqualEachTimestepRenderedAlone() throws Exception {
    for (String[] p : new String[][] {{"mip"}, {"dvr"}}) {
      String tag = p[0];
      CliRunner.Result r = render(series, "s-" + tag, "--projection", tag, "--view", "30,20", "--timesteps", "all",
          "--value-range", "per-timestep").ok();
      assertTrue(r.out.contains("rendered 3 frame(s)"), r.out);
      assertTrue(r.err.contains("render: series: 3 timestep(s), 0 to 2"), r.describe());
      long aloneRead = 0;
      for (int t = 0; t < STEPS; t++) {
        aloneRead += bricksRead(render(alone[t], "a-" + tag + t, "--projection", tag, "--view", "30,20").ok());
        assertFrameEquals(tmp.resolve("a-" + tag + t).resolve("frame-00000"),
            tmp.resolve("s-" + tag).resolve(String.format("frame-%05d", t)), tag + " timestep " + t);
      }
      // each brick read once per timestep, culled by its own timestep's ranges
      assertEquals(aloneRead, bricksRead(r), r.describe());
    }
  }

  @Test
  void globalRangeFramesEqualEachTimestepAloneWithThatRange() throws Exception {
    // one brick a split and two reducers: the same bytes
    Configuration oneBrick = new Configuration(conf);
    oneBrick.setInt("volmr.input.bricks-per-split", 1);
    CliRunner.Result r = render(oneBrick, series, "g-mip", "--projection", "mip", "--view", "+z", "--timesteps", "all",
        "--reducers", "2").ok();
    assertTrue(r.err.contains("value range global"), r.describe());
    render(series, "p-mip", "--projection", "mip", "--view", "+z", "--timesteps", "all", "--value-range",
        "per-timestep").ok();
    for (int t = 0; t < STEPS; t++) {
      render(aloneGlobal[t], "ag-mip" + t, "--projection", "mip", "--view", "+z").ok();
      assertFrameEquals(tmp.resolve("ag-mip" + t).resolve("frame-00000"),
          tmp.resolve("g-mip").resolve(String.format("frame-%05d", t)), "global timestep " + t);
    }
    // the range matters: timestep 0's grey levels differ between the two
    assertFalse(java.util.Arrays.equals(pixels(tmp.resolve("g-mip/frame-00000.png")),
        pixels(tmp.resolve("p-mip/frame-00000.png"))));
  }

  @Test
  void aRangeOfTimestepsAndAnOrbitAdvanceWithTheFrames() throws Exception {
    render(series, "o", "--projection", "mip", "--timesteps", "1:2", "--orbit", "90", "--value-range", "per-timestep").ok();
    assertTrue(Files.exists(tmp.resolve("o/frame-00001.png")));
    assertFalse(Files.exists(tmp.resolve("o/frame-00002.png")));
    // the same orbit over timestep 1 alone, two frames: frame 0 and frame 1's cameras are the series' frames'
    render(alone[1], "o1", "--projection", "mip", "--frames", "2", "--orbit", "90").ok();
    assertFrameEquals(tmp.resolve("o1/frame-00000"), tmp.resolve("o/frame-00000"), "orbit frame 0");
    render(alone[2], "o2", "--projection", "mip", "--frames", "2", "--orbit", "90").ok();
    assertFrameEquals(tmp.resolve("o2/frame-00001"), tmp.resolve("o/frame-00001"), "orbit frame 1 of timestep 2");
  }

  @Test
  void aSweepAdvancesWithTheFrames() throws Exception {
    String[] common = {"--projection", "mip", "--view", "+z", "--sweep", "window:0,10:5,30"};
    List<String> a = new ArrayList<>(List.of(common));
    a.addAll(List.of("--timesteps", "all"));
    render(series, "sw", a.toArray(new String[0])).ok();
    for (int t = 0; t < STEPS; t++) {
      List<String> b = new ArrayList<>(List.of(common));
      b.addAll(List.of("--frames", "3"));
      render(alone[t], "sw" + t, b.toArray(new String[0])).ok();
      String stem = String.format("frame-%05d", t);
      // frame t of the same sweep over timestep t alone: the window of frame t, the voxels of timestep t
      assertFrameEquals(tmp.resolve("sw" + t).resolve(stem), tmp.resolve("sw").resolve(stem), "sweep frame " + t);
    }
  }

  /** {@code conf} with {@code k} timesteps a split and {@code perSplit} bricks a split (0: by file block). */
  private static Configuration split(int k, int perSplit) {
    Configuration c = new Configuration(conf);
    c.setInt(org.volmr.mapreduce.JobKeys.TIMESTEPS_PER_SPLIT.key(), k);
    c.setInt(org.volmr.mapreduce.JobKeys.BRICKS_PER_SPLIT.key(), perSplit);
    return c;
  }

  @Test
  void framesAreTheSameBytesWhateverTheTimestepsASplitHolds() throws Exception {
    // DVR (composited map-side per timestep) and MIP (through the combiner), each timestep against itself alone: one,
    // two (not dividing the 3 timesteps) or every timestep a split; the 18 bricks by file block (one split a timestep)
    // or 4 a split; two reducers
    String[] view = {"--view", "30,20", "--value-range", "per-timestep", "--reducers", "2"};
    for (String tag : new String[] {"dvr", "mip"}) {
      long read = 0;
      for (int t = 0; t < STEPS; t++) {
        read += bricksRead(render(alone[t], "ka-" + tag + t, "--projection", tag, "--view", "30,20").ok());
      }
      int[][] choices = tag.equals("dvr") ? new int[][] {{1, 0}, {2, 4}, {3, 0}, {3, 4}} : new int[][] {{2, 4}, {3, 0}};
      for (int[] ch : choices) {
        String out = "k" + ch[0] + "-" + ch[1] + "-" + tag;
        List<String> a = new ArrayList<>(List.of("--projection", tag, "--timesteps", "all"));
        a.addAll(List.of(view));
        CliRunner.Result r = render(split(ch[0], ch[1]), series, out, a.toArray(new String[0])).ok();
        for (int t = 0; t < STEPS; t++) {
          assertFrameEquals(tmp.resolve("ka-" + tag + t).resolve("frame-00000"),
              tmp.resolve(out).resolve(String.format("frame-%05d", t)), out + " timestep " + t);
        }
        assertEquals(read, bricksRead(r), "each brick read once per timestep: " + r.describe());
      }
    }
    // every other timestep, two a split: frames 0 and 1 are timesteps 0 and 2
    List<String> a = new ArrayList<>(List.of("--projection", "dvr", "--timesteps", "0:2:2"));
    a.addAll(List.of(view));
    render(split(2, 4), series, "k-step", a.toArray(new String[0])).ok();
    assertFrameEquals(tmp.resolve("ka-dvr0/frame-00000"), tmp.resolve("k-step/frame-00000"), "every other: timestep 0");
    assertFrameEquals(tmp.resolve("ka-dvr2/frame-00000"), tmp.resolve("k-step/frame-00001"), "every other: timestep 2");
    assertFalse(Files.exists(tmp.resolve("k-step/frame-00002.png")));
  }

  @Test
  void aDamagedBrickFailsTheRenderNamingItsTimestep() throws Exception {
    Path copy = tmp.resolve("damaged");
    org.apache.commons.io.FileUtils.copyDirectory(series.toFile(), copy.toFile());
    VolumeMeta top = VolumeStore.readMeta(conf, hp(copy));
    VolumeMeta m2 = VolumeStore.readTimestep(conf, hp(copy), top, 2);
    org.volmr.testutil.Corrupt.flipVoxelByte(copy.resolve(VolumeMeta.timestepDir(2)), m2, m2.bricks.get(3), 0x10);
    // a split of each timestep, and one split of all three whose task reads timestep 2 last
    for (Configuration c : List.of(conf, split(3, 0))) {
      CliRunner.Result r = render(c, copy, "dmg", "--projection", "mip", "--timesteps", "all");
      assertNull(org.volmr.testutil.ErrorForm.check(r, "render", java.util.Set.of(1), List.of("timestep 2")));
      assertTrue(r.err.contains("timestep 2: ") && r.err.contains(VolumeMeta.timestepDir(2) + "/bricks.seq: brick 3 is corrupt"),
          r.describe());
      assertFalse(r.err.contains("timestep 0") || r.err.contains("timesteps"), r.describe());
      assertFalse(Files.exists(tmp.resolve("dmg")));
    }
  }

  @Test
  void badChoicesNameTheTimesteps() throws Exception {
    CliRunner.Result r = render(series, "bad1", "--timesteps", "1:5");
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("--timesteps 1:5: timestep 5 does not exist; the volume holds 3 timesteps (0 to 2)"),
        r.describe());
    r = render(series, "bad2", "--timesteps", "all", "--frames", "4");
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("--frames 4: --timesteps chooses 3 timesteps"), r.describe());
    r = render(series, "bad3", "--value-range", "both");
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("--value-range must be global or per-timestep"), r.describe());
    assertFalse(Files.exists(tmp.resolve("bad1")) || Files.exists(tmp.resolve("bad2")) || Files.exists(tmp.resolve("bad3")));
  }
}
