package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayInputStream;
import java.io.ByteArrayOutputStream;
import java.io.DataInputStream;
import java.io.DataOutputStream;
import java.nio.file.Files;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.HashSet;
import java.util.List;
import java.util.Map;
import java.util.Set;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.InputSplit;
import org.apache.hadoop.mapreduce.JobID;
import org.apache.hadoop.mapreduce.TaskAttemptID;
import org.apache.hadoop.mapreduce.task.JobContextImpl;
import org.apache.hadoop.mapreduce.task.TaskAttemptContextImpl;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.render.RenderPlan;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.SeriesFiles;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.SplitRuns;
import org.volmr.volume.VolumeMeta;

/**
 * A series' splits of several timesteps ({@link SeriesSplits}): every (timestep, needed brick) in
 * exactly one split, at most the count asked a split, each split one run of bricks over timesteps in
 * frame order, a count of one the splits of each timestep alone; on a cluster, grouped only within
 * a block's bytes and on hosts holding every part; the record reader reads each part as its
 * timestep alone.
 */
class SeriesSplitsTest {
  @TempDir
  static java.nio.file.Path tmp;

  static final int[] DIMS = {24, 20, 16};
  static final int STEPS = 5;
  static Configuration base;
  static Path series;
  static VolumeMeta top;

  @BeforeAll
  static void importSeries() throws Exception {
    base = CliRunner.localConf(tmp);
    List<String> args = new ArrayList<>(List.of("import"));
    java.nio.file.Path src = Files.createDirectories(tmp.resolve("src"));
    for (int t = 0; t < STEPS; t++) {
      java.nio.file.Path f = src.resolve("step" + t + ".nrrd");
      SeriesFiles.nrrd(f, DIMS, t);
      args.add(f.toString());
    }
    java.nio.file.Path out = tmp.resolve("series");
    // bricks of 8: 3x3x2 = 18 a timestep, in 16 KiB blocks' runs of whole boxes
    args.addAll(List.of("--brick", "8", "--out", out.toString()));
    CliRunner.run(base, args.toArray(new String[0])).ok();
    series = new Path(out.toUri());
    top = VolumeStore.readMeta(base, series);
    assertEquals(STEPS, top.timestepCount());
  }

  /** A DVR scene whose ramp makes the blob's empty corners transparent: each timestep culls its own bricks. */
  static Scene scene(int frames) {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.view = "30,20";
    s.width = 20;
    s.height = 16;
    s.frames = frames;
    return s.build();
  }

  static Configuration conf(int first, int count, int step, int perSplit, int timestepsPerSplit) {
    Configuration c = new Configuration(base);
    c.setBoolean("fs.file.impl.disable.cache", true);
    c.setLong("fs.local.block.size", 16 << 10); // several runs of boxes a timestep
    VolumeInputFormat.setVolumeDir(c, series);
    c.set(JobKeys.SCENE.key(), scene(count).toJson());
    c.setInt(JobKeys.BRICKS_PER_SPLIT.key(), perSplit);
    c.setInt(JobKeys.TIMESTEPS_PER_SPLIT.key(), timestepsPerSplit);
    SeriesFrames.set(c, first, count, step, SeriesFrames.PER_TIMESTEP);
    return c;
  }

  static List<InputSplit> splits(Configuration c) throws Exception {
    return new VolumeInputFormat().getSplits(new JobContextImpl(c, new JobID("test", 1)));
  }

  /** Per timestep of {@code c}'s series, the bricks its frame needs. */
  static Map<Integer, Set<Integer>> needed(Configuration c) throws Exception {
    SeriesFrames sf = SeriesFrames.of(c);
    Scene s = RenderJob.getScene(c);
    Map<Integer, Set<Integer>> out = new HashMap<>();
    for (int t : sf.timesteps()) {
      VolumeMeta m = sf.timestepMeta(c, series, top, t);
      out.put(t, new HashSet<>(new RenderPlan(s, m, true, sf.framesOf(t, s.frames)).neededBricks()));
    }
    return out;
  }

  /** Per brick index, the index of its run of whole boxes before culling in {@code c}'s blocks. */
  static int[] runOf(Configuration c, int t) throws Exception {
    VolumeMeta m = VolumeStore.readTimestep(c, series, top, t);
    long block = VolumeStore.bricksFile(c, VolumeStore.timestepDir(series, t), m).getBlockSize();
    int[] runOf = new int[m.bricks.size()];
    List<List<BrickInfo>> runs = SplitRuns.of(m, 0, block, b -> true);
    for (int r = 0; r < runs.size(); r++) {
      for (BrickInfo b : runs.get(r)) {
        runOf[b.index] = r;
      }
    }
    return runOf;
  }

  @Test
  void everyTimestepsNeededBricksLieInExactlyOneSplitOfAtMostKTimestepsOfOneRun() throws Exception {
    int[][] choices = {{0, STEPS, 1}, {0, 3, 2}, {1, 3, 1}};
    for (int[] ch : choices) {
      for (int perSplit : new int[] {0, 4}) {
        int oneEach = -1;
        for (int k : new int[] {1, 2, 3, STEPS}) {
          Configuration c = conf(ch[0], ch[1], ch[2], perSplit, k);
          String what = "timesteps " + ch[0] + ":" + ch[1] + ":" + ch[2] + ", bricks a split " + perSplit + ", K " + k;
          Map<Integer, Set<Integer>> need = needed(c);
          SeriesFrames sf = SeriesFrames.of(c);
          Set<List<Integer>> seen = new HashSet<>();
          int multi = 0;
          List<InputSplit> splits = splits(c);
          for (InputSplit is : splits) {
            BrickSplit s = (BrickSplit) is;
            assertTrue(s.parts() >= 1 && s.parts() <= k, what + ": " + s);
            multi += s.parts() > 1 ? 1 : 0;
            long bytes = 0;
            int[] runs = null;
            for (int p = 0; p < s.parts(); p++) {
              int t = s.timestep(p);
              assertTrue(need.containsKey(t), what + ": timestep " + t + " is rendered");
              if (p > 0) {
                assertTrue(t > s.timestep(p - 1), what + ": parts in frame order " + s);
              }
              VolumeMeta m = VolumeStore.readTimestep(c, series, top, t);
              int[] b = s.bricks(p);
              assertTrue(b.length > 0, what + ": no empty part");
              for (int i : b) {
                assertTrue(need.get(t).contains(i), what + ": brick " + i + " is needed in timestep " + t);
                assertTrue(seen.add(List.of(t, i)), what + ": timestep " + t + " brick " + i + " in one split only");
              }
              BrickInfo last = m.bricks.get(b[b.length - 1]);
              bytes += last.offset + last.length - m.bricks.get(b[0]).offset;
              if (perSplit == 0) {
                // every part of a split cut from the same run of boxes
                int[] r = runOf(c, t);
                int run = r[b[0]];
                for (int i : b) {
                  assertEquals(run, r[i], what + ": one run in a part");
                }
                if (runs == null) {
                  runs = new int[] {run};
                } else {
                  assertEquals(runs[0], run, what + ": one run in every part of " + s);
                }
              } else if (p > 0) {
                assertArrayEquals(s.bricks(0), b, what + ": the same bricks in every part of " + s);
              }
            }
            assertEquals(bytes, s.getLength(), what + ": the split's length is every part's bytes");
            assertEquals(new Path(VolumeStore.timestepDir(series, s.timestep(0)), VolumeMeta.BRICKS_FILE).toUri().getPath(),
                s.getPath().toUri().getPath(), what + ": the split's file is its first part's");
          }
          int pairs = 0;
          for (Set<Integer> n : need.values()) {
            pairs += n.size();
          }
          assertEquals(pairs, seen.size(), what + ": every needed (timestep, brick) appears");
          if (k == 1) {
            assertEquals(0, multi, what);
            oneEach = splits.size();
            // one timestep a split: exactly the splits of each timestep alone, in timestep order
            List<InputSplit> alone = new ArrayList<>();
            for (int t : sf.timesteps()) {
              VolumeMeta m = sf.timestepMeta(c, series, top, t);
              for (InputSplit a : VolumeInputFormat.splits(c, VolumeStore.timestepDir(series, t), m, perSplit, need.get(t))) {
                alone.add(new BrickSplit(((BrickSplit) a).getPath(), ((BrickSplit) a).getStart(), ((BrickSplit) a).getLength(),
                    ((BrickSplit) a).getLocations(), ((BrickSplit) a).bricks(), t));
              }
            }
            assertEquals(alone.size(), splits.size(), what);
            for (int i = 0; i < alone.size(); i++) {
              assertEquals(alone.get(i).toString(), splits.get(i).toString(), what + ": split " + i);
              assertArrayEquals(alone.get(i).getLocations(), splits.get(i).getLocations(), what + ": split " + i + " hosts");
            }
          } else if (perSplit == 0 && ch[1] >= k) {
            // the runs of boxes are cut before culling: the same in every timestep
            assertTrue(multi > 0, what + ": some split holds several timesteps");
            assertTrue(splits.size() < oneEach, what + ": fewer splits than one a timestep");
          }
        }
      }
    }
  }

  @Test
  void theRunsOfBoxesAreTheSameInEveryTimestepSoAWholeSeriesGroupsByRun() throws Exception {
    // all 5 timesteps a split: one split per run of boxes that any timestep needs
    Configuration c = conf(0, STEPS, 1, 0, STEPS);
    Map<Integer, Set<Integer>> need = needed(c);
    Set<Integer> runsNeeded = new HashSet<>();
    for (int t = 0; t < STEPS; t++) {
      int[] r = runOf(c, t);
      for (int b : need.get(t)) {
        runsNeeded.add(r[b]);
      }
    }
    assertTrue(runsNeeded.size() > 1, "several runs: " + runsNeeded);
    assertEquals(runsNeeded.size(), splits(c).size());
  }

  @Test
  void theLocalRunnersCountKeepsAFewSplitsACoreAndTheUsersCountWins() {
    Configuration c = new Configuration(false);
    int cores = Runtime.getRuntime().availableProcessors();
    int per = SeriesSplits.SPLITS_PER_CORE * cores;
    assertEquals((100 + per - 1) / per, SeriesSplits.timestepsPerSplit(c, 100));
    assertEquals(1, SeriesSplits.timestepsPerSplit(c, 1), "a series of one timestep: one");
    assertEquals(1, SeriesSplits.timestepsPerSplit(c, per), "as many timesteps as splits wanted: one each");
    assertEquals(2, SeriesSplits.timestepsPerSplit(c, per + 1));
    c.setInt(JobKeys.TIMESTEPS_PER_SPLIT.key(), 7);
    assertEquals(7, SeriesSplits.timestepsPerSplit(c, 100));
    assertEquals(3, SeriesSplits.timestepsPerSplit(c, 3), "never more than the series holds");
    assertEquals(3, SeriesSplits.mostTimestepsPerTask(c, 3));
    Configuration cluster = new Configuration(false);
    cluster.set("mapreduce.framework.name", "yarn");
    assertEquals(0, SeriesSplits.timestepsPerSplit(cluster, 100), "a cluster: by bytes and hosts");
    assertEquals(100, SeriesSplits.mostTimestepsPerTask(cluster, 100));
    c.setInt(JobKeys.TIMESTEPS_PER_SPLIT.key(), -1);
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> SeriesSplits.timestepsPerSplit(c, 3));
    assertEquals(JobKeys.TIMESTEPS_PER_SPLIT.key() + " must lie in 0.." + Integer.MAX_VALUE + ", got -1", e.getMessage());
  }

  static SeriesSplits.Part part(int t, long length, String... hosts) {
    return new SeriesSplits.Part(t, List.of(0, 1), new int[] {0, 1}, new Path("file:///s/t" + t + "/bricks.seq"), 10,
        length, hosts, 100);
  }

  @Test
  void onAClusterASplitStaysWithinABlockAndAHostThatHoldsEveryPart() throws Exception {
    // a block of 100 bytes: a split of at most 125; parts of 40 bytes
    List<SeriesSplits.Part> parts = List.of(part(0, 40, "a", "b"), part(1, 40, "b", "c"), part(2, 40, "b", "a"),
        part(3, 40, "c"), part(4, 40, "c", "a"), part(5, 40, "a"));
    List<InputSplit> s = SeriesSplits.group(parts, 0);
    // 0-2 share host b and fit 120 bytes; 3 would make 160; 3-4 share c; 5 is on a alone
    assertEquals(3, s.size(), s.toString());
    BrickSplit first = (BrickSplit) s.get(0);
    assertEquals(3, first.parts());
    assertEquals(120, first.getLength());
    assertEquals(10, first.getStart());
    assertEquals(new Path("file:///s/t0/bricks.seq"), first.getPath());
    assertArrayEquals(new String[] {"b"}, first.getLocations(), "the host holding every part");
    BrickSplit second = (BrickSplit) s.get(1);
    assertArrayEquals(new int[] {3, 4}, new int[] {second.timestep(0), second.timestep(1)});
    assertArrayEquals(new String[] {"c"}, second.getLocations());
    BrickSplit third = (BrickSplit) s.get(2);
    assertEquals(1, third.parts());
    assertEquals(5, third.timestep());
    assertArrayEquals(new String[] {"a"}, third.getLocations());
    // a count asked: that many, on the hosts holding most of the split's bytes
    List<InputSplit> two = SeriesSplits.group(parts, 2);
    assertEquals(3, two.size());
    assertArrayEquals(new String[] {"b"}, two.get(0).getLocations());
    assertArrayEquals(new String[] {"b", "a", "c"}, two.get(1).getLocations(), "each holds as much");
    assertArrayEquals(new String[] {"a"}, two.get(2).getLocations());
  }

  @Test
  void aSplitOfSeveralTimestepsCrossesTheWireWhole() throws Exception {
    BrickSplit s = new BrickSplit(new Path("file:///x/bricks.seq"), 5, 77, new String[] {"h"}, new int[] {2, 4, 6},
        new int[][] {{1, 2}, {2}, {0, 1, 2}});
    ByteArrayOutputStream bytes = new ByteArrayOutputStream();
    s.write(new DataOutputStream(bytes));
    // into a split that held something else: every field replaced
    BrickSplit back = new BrickSplit(new Path("file:///y"), 1, 2, new String[0], new int[] {9, 9, 9, 9});
    back.readFields(new DataInputStream(new ByteArrayInputStream(bytes.toByteArray())));
    assertEquals(3, back.parts());
    assertArrayEquals(new int[] {1, 2}, back.bricks(0));
    assertArrayEquals(new int[] {2}, back.bricks(1));
    assertArrayEquals(new int[] {0, 1, 2}, back.bricks(2));
    assertEquals(6, back.timestep(2));
    assertEquals(1, back.partOf(4));
    assertEquals(-1, back.partOf(3));
    assertArrayEquals(new int[] {0, 1, 2}, back.bricks(), "every part's bricks");
    assertEquals(5, back.getStart());
    assertEquals(77, back.getLength());
    assertTrue(back.toString().contains("timesteps 2, 4, 6"), back.toString());
    assertEquals("map task for bricks 0-2 of timesteps 2, 4, 6", TaskErrors.mapTask(back));
    assertEquals(2, back.workingTimestep());
    back.working(2);
    assertEquals(6, back.workingTimestep(), "the part being worked on names its timestep");
  }

  @Test
  void theRecordReaderReadsEachPartAsItsTimestepAlone() throws Exception {
    Configuration c = conf(0, STEPS, 1, 0, 3);
    Map<Integer, Set<Integer>> need = needed(c);
    Scene s = RenderJob.getScene(c);
    int records = 0;
    boolean severalParts = false;
    for (InputSplit is : splits(c)) {
      BrickSplit split = (BrickSplit) is;
      severalParts |= split.parts() > 1;
      TaskAttemptContextImpl ctx = new TaskAttemptContextImpl(c, new TaskAttemptID());
      try (VolumeRecordReader rr = (VolumeRecordReader) new VolumeInputFormat().createRecordReader(split, ctx)) {
        rr.initialize(split, ctx);
        float progress = 0;
        for (int p = 0; p < split.parts(); p++) {
          int t = split.timestep(p);
          VolumeMeta m = VolumeStore.readTimestep(c, series, top, t);
          for (int b : split.bricks(p)) {
            assertTrue(rr.nextKeyValue(), "timestep " + t + " brick " + b);
            assertEquals(t, rr.getCurrentKey().frame(), "the frame of the part's timestep");
            assertEquals(b, rr.getCurrentKey().brick());
            assertEquals(m.bricks.get(b).crc32c, rr.getCurrentValue().crc32c(), "timestep " + t + "'s own brick " + b);
            assertEquals(t, split.workingTimestep(), "the split names the timestep being read");
            float now = rr.getProgress();
            assertTrue(now > progress && now <= 1f, "progress grows over every part: " + progress + " -> " + now);
            progress = now;
            records++;
          }
        }
        assertFalse(rr.nextKeyValue(), "no records past the last part");
        assertEquals(1f, rr.getProgress());
      }
    }
    assertTrue(severalParts);
    int pairs = 0;
    for (Set<Integer> n : need.values()) {
      pairs += n.size();
    }
    assertEquals(pairs, records, "one record per needed (timestep, brick): one frame each, " + s.frames + " frames");
  }
}
