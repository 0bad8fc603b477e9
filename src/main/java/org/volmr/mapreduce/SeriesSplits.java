package org.volmr.mapreduce;

import java.util.ArrayList;
import java.util.Comparator;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.InputSplit;
import org.volmr.volume.SplitRuns;

/**
 * How a render over a series' timesteps groups them into splits: a split holds one run of bricks
 * ({@link SplitRuns}, cut in each timestep as that timestep alone would be) over several
 * consecutive timesteps, one part a timestep, so that a map task's set-up is paid once for several
 * frames rather than once a frame. How many ({@link JobKeys#TIMESTEPS_PER_SPLIT}): the user's count;
 * else on the local runner enough that each run's timesteps make about {@link #SPLITS_PER_CORE}
 * splits a core; else (a cluster) as many as keep the split within a block and a quarter
 * ({@link SplitRuns#limit}, as a run of bricks is) and on a host that holds every part's records
 * (the parts are files of their own, whose blocks lie where the file system put them), as Hadoop's
 * CombineFileInputFormat groups small files. A timestep that culls every brick of the run adds no
 * part; the run's next timestep joins the same split. With one timestep a split (a series of one
 * timestep, or a count of 1) the splits are those of each timestep alone, in the same order.
 */
final class SeriesSplits {
  private SeriesSplits() {}

  /** On the local runner, about this many splits a core for each run of bricks' timesteps. */
  static final int SPLITS_PER_CORE = 4;

  /**
   * Timesteps a split of a render over {@code timesteps} timesteps: the user's {@link JobKeys#TIMESTEPS_PER_SPLIT}, else
   * on the local runner {@code ceil(timesteps / (SPLITS_PER_CORE * cores))}, else 0: as many as a block and one host hold.
   */
  static int timestepsPerSplit(Configuration conf, int timesteps) {
    int asked = JobKeys.TIMESTEPS_PER_SPLIT.getInt(conf::get, 0, Integer.MAX_VALUE);
    int most = Math.max(1, timesteps);
    if (asked > 0) {
      return Math.min(asked, most);
    }
    if (!RenderJob.isLocal(conf)) {
      return 0;
    }
    int splits = SPLITS_PER_CORE * Runtime.getRuntime().availableProcessors();
    return Math.max(1, (most + splits - 1) / splits);
  }

  /** The most frames one map task of a render over {@code timesteps} timesteps renders (one a timestep). */
  static int mostTimestepsPerTask(Configuration conf, int timesteps) {
    int k = timestepsPerSplit(conf, timesteps);
    return k == 0 ? Math.max(1, timesteps) : k;
  }

  /**
   * One timestep's run of bricks, as the split of that timestep alone: its run (the bricks that identify it across
   * timesteps; null outside a series), the needed bricks in file order, their records' byte range and the hosts of the block holding most of
   * them, and the file's block size.
   */
  record Part(int timestep, List<Integer> run, int[] bricks, Path file, long start, long length, String[] hosts,
      long blockBytes) {
    /** The split of this part alone. */
    BrickSplit split() {
      return new BrickSplit(file, start, length, hosts.clone(), bricks, timestep);
    }
  }

  /**
   * The splits of {@code parts} (each timestep's in frame order, within a timestep in run order), {@code perSplit}
   * parts of one run a split, or (0) as many as fit a block and a quarter of the first part's file and share a host.
   * Ordered by their first part's place in {@code parts}.
   */
  static List<InputSplit> group(List<Part> parts, int perSplit) {
    if (perSplit < 0) {
      throw new IllegalArgumentException("timesteps a split must be >= 0, got " + perSplit);
    }
    Map<List<Integer>, Group> open = new LinkedHashMap<>();
    List<Group> closed = new ArrayList<>();
    for (int i = 0; i < parts.size(); i++) {
      Part p = parts.get(i);
      Group g = open.get(p.run());
      if (g != null && g.fits(p, perSplit)) {
        g.add(p);
        continue;
      }
      if (g != null) {
        closed.add(g);
      }
      g = new Group(i);
      g.add(p);
      open.put(p.run(), g);
    }
    closed.addAll(open.values());
    closed.sort(Comparator.comparingInt(g -> g.first));
    List<InputSplit> out = new ArrayList<>(closed.size());
    for (Group g : closed) {
      out.add(g.split());
    }
    return out;
  }

  /** The parts of one split being formed. */
  private static final class Group {
    final int first;
    final List<Part> parts = new ArrayList<>();
    /** Each host's bytes of the parts' records (the hosts of the block holding most of each part). */
    final Map<String, Long> hostBytes = new LinkedHashMap<>();
    long bytes;

    Group(int first) {
      this.first = first;
    }

    boolean fits(Part p, int perSplit) {
      if (perSplit > 0) {
        return parts.size() < perSplit;
      }
      return bytes + p.length() <= SplitRuns.limit(parts.get(0).blockBytes()) && !commonHosts(p).isEmpty();
    }

    /** The hosts that hold every part so far and {@code p}. */
    private List<String> commonHosts(Part p) {
      List<String> common = new ArrayList<>();
      for (String h : p.hosts()) {
        Long b = hostBytes.get(h);
        if (b != null && b == bytes) {
          common.add(h);
        }
      }
      return common;
    }

    void add(Part p) {
      parts.add(p);
      bytes += p.length();
      for (String h : p.hosts()) {
        hostBytes.merge(h, p.length(), Long::sum);
      }
    }

    BrickSplit split() {
      if (parts.size() == 1) {
        return parts.get(0).split();
      }
      int[] timesteps = new int[parts.size()];
      int[][] bricks = new int[parts.size()][];
      for (int i = 0; i < parts.size(); i++) {
        timesteps[i] = parts.get(i).timestep();
        bricks[i] = parts.get(i).bricks();
      }
      long most = hostBytes.values().stream().mapToLong(Long::longValue).max().orElse(0);
      String[] hosts = hostBytes.entrySet().stream().filter(e -> e.getValue() == most).map(Map.Entry::getKey)
          .toArray(String[]::new);
      Part p0 = parts.get(0);
      return new BrickSplit(p0.file(), p0.start(), bytes, hosts, timesteps, bricks);
    }
  }
}
