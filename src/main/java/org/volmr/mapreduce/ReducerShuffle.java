package org.volmr.mapreduce;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.util.Locale;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FSDataInputStream;
import org.apache.hadoop.fs.FSDataOutputStream;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.Job;
import org.apache.hadoop.mapreduce.TaskCounter;
import org.apache.hadoop.mapreduce.TaskInputOutputContext;
import org.apache.hadoop.mapreduce.lib.output.FileOutputFormat;

/**
 * Each reducer's shuffle bytes (its own {@code REDUCE_SHUFFLE_BYTES}), whatever the runner: the job's
 * counters hold only the sum, and Hadoop's local runner reports no task reports, so each reducer
 * writes its count beside its output ({@code shuffle-bytes-NNNNN}, committed with the task, so a
 * failed or speculative attempt's count is dropped with its output), and the client reads them back
 * after the job into the job's configuration ({@link #KEY}, {@link #of}).
 */
public final class ReducerShuffle {
  static final String PREFIX = "shuffle-bytes-";
  /** Set on the finished job's configuration by the client: each reducer's shuffle bytes, comma separated. */
  static final String KEY = "volmr.job.reducer-shuffle-bytes";

  private ReducerShuffle() {}

  /** Writes this reduce task's shuffle bytes into its work output (the shuffle is over when the reduce runs). */
  static void record(TaskInputOutputContext<?, ?, ?, ?> context) throws IOException, InterruptedException {
    long bytes = context.getCounter(TaskCounter.REDUCE_SHUFFLE_BYTES).getValue();
    Path file = new Path(FileOutputFormat.getWorkOutputPath(context),
        PREFIX + String.format(Locale.ROOT, "%05d", context.getTaskAttemptID().getTaskID().getId()));
    try (FSDataOutputStream out = file.getFileSystem(context.getConfiguration()).create(file, true)) {
      out.write(Long.toString(bytes).getBytes(StandardCharsets.US_ASCII));
    }
  }

  /**
   * Reads every reducer's count from the job's committed output {@code dir} onto {@code job}'s
   * configuration; fails naming the file when one is missing or not a count.
   */
  static void collect(Job job, Path dir) throws IOException {
    Configuration conf = job.getConfiguration();
    FileSystem fs = dir.getFileSystem(conf);
    int reducers = job.getNumReduceTasks();
    StringBuilder list = new StringBuilder();
    for (int r = 0; r < reducers; r++) {
      Path file = new Path(dir, PREFIX + String.format(Locale.ROOT, "%05d", r));
      if (!fs.exists(file)) {
        throw new IOException("reducer " + r + " of " + reducers + " wrote no " + file.getName() + " in " + dir);
      }
      String text;
      try (FSDataInputStream in = fs.open(file)) {
        text = new String(in.readNBytes(32), StandardCharsets.US_ASCII).strip();
      }
      if (!text.matches("\\d{1,18}")) {
        throw new IOException(file + ": holds '" + text + "', not a byte count");
      }
      list.append(r == 0 ? "" : ",").append(text);
    }
    conf.set(KEY, list.toString());
  }

  /** Each reducer's shuffle bytes of a job {@link RenderJob#run} finished (empty when not known). */
  public static long[] of(Job job) {
    String v = job.getConfiguration().get(KEY, "");
    if (v.isEmpty()) {
      return new long[0];
    }
    String[] f = v.split(",");
    long[] out = new long[f.length];
    for (int i = 0; i < f.length; i++) {
      out[i] = Long.parseLong(f[i]);
    }
    return out;
  }

  /** The largest over the mean (1 is perfect balance; 1 with no bytes or no reducers). */
  public static double largestOverMean(long[] bytes) {
    long max = 0;
    long sum = 0;
    for (long b : bytes) {
      max = Math.max(max, b);
      sum += b;
    }
    return sum == 0 ? 1 : max / ((double) sum / bytes.length);
  }
}
