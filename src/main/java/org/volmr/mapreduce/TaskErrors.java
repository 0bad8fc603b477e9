package org.volmr.mapreduce;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FSDataOutputStream;
import org.apache.hadoop.fs.FileStatus;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.InputSplit;
import org.apache.hadoop.mapreduce.TaskAttemptContext;
import org.apache.hadoop.mapreduce.TaskType;
import org.apache.hadoop.mapreduce.lib.output.FileOutputFormat;
import org.volmr.store.Faults;

/**
 * Carries a task's fatal error to the client whatever the runner: each failing task writes its
 * message to {@code <job output>/_errors/<attempt>}, and the driver reads them back. (YARN also
 * reports task diagnostics, but the local runner reports none.) Running out of memory or disk is
 * recorded as one line naming the task and the remedy ({@link #line}).
 */
final class TaskErrors {
  static final String DIR = "_errors";
  static final String MEMORY_REMEDY = "use --scale, a smaller --size, -D volmr.render.max-rays-per-launch or -D volmr.render.tile-size, or more heap "
      + "(JAVA_OPTS=-Xmx8g for the local runner, -D mapreduce.map.memory.mb / mapreduce.reduce.memory.mb on YARN)";
  static final String DISK_REMEDY = "free space where --out, hadoop.tmp.dir and mapreduce.cluster.local.dir point, "
      + "or point them at a larger disk";

  private TaskErrors() {}

  /**
   * "map task for bricks 12-15" for a split of bricks (with " of timestep 3" or " of timesteps 0-12" in a series), "map
   * task for SPLIT" otherwise.
   */
  static String mapTask(InputSplit split) {
    if (split instanceof BrickSplit s) {
      int[] b = s.bricks();
      int[] steps = new int[s.parts()];
      for (int p = 0; p < steps.length; p++) {
        steps[p] = s.timestep(p);
      }
      String of = steps[0] < 0 ? "" : steps.length == 1 ? " of timestep " + steps[0] : " of timesteps " + ranges(steps);
      if (b.length == 0) {
        return "map task for no bricks" + of;
      }
      return "map task for brick" + (b.length == 1 ? " " + b[0] : "s " + ranges(b)) + of;
    }
    return "map task for " + split;
  }

  /** The task {@code context} runs, for a message. */
  static String task(TaskAttemptContext context) {
    TaskType type = context.getTaskAttemptID().getTaskType();
    if (type == TaskType.MAP && context instanceof org.apache.hadoop.mapreduce.MapContext) {
      return mapTask(((org.apache.hadoop.mapreduce.MapContext<?, ?, ?, ?>) context).getInputSplit());
    }
    return (type == TaskType.REDUCE ? "reduce task " : "task ") + context.getTaskAttemptID().getTaskID().getId();
  }

  /** {@code 12-15, 20, 22-23}. */
  static String ranges(int[] b) {
    StringBuilder sb = new StringBuilder();
    for (int i = 0; i < b.length; ) {
      int j = i;
      while (j + 1 < b.length && b[j + 1] == b[j] + 1) {
        j++;
      }
      sb.append(sb.length() == 0 ? "" : ", ").append(b[i]).append(j > i ? "-" + b[j] : "");
      i = j + 1;
    }
    return sb.toString();
  }

  /** The one line for {@code task} failing with {@code e}: memory and disk with their remedy, else the error's message. */
  static String line(String task, Throwable e) {
    String fault = Faults.describe(task, e, MEMORY_REMEDY, DISK_REMEDY);
    if (fault != null) {
      return fault;
    }
    return e.getMessage() == null ? e.toString() : e.getMessage();
  }

  /** {@code timestep N} for a map task over a series' timestep N (of a split of several: the one it works on), else null. */
  static String timestep(TaskAttemptContext context) {
    if (context instanceof org.apache.hadoop.mapreduce.MapContext<?, ?, ?, ?> m && m.getInputSplit() instanceof BrickSplit b
        && b.workingTimestep() >= 0) {
      return "timestep " + b.workingTimestep();
    }
    return null;
  }

  /** Records {@code e} for the client; never throws (the original error must propagate). */
  static void record(TaskAttemptContext context, Throwable e) {
    record(context, task(context), e);
  }

  /** As {@link #record(TaskAttemptContext, Throwable)} for the task described as {@code task}. */
  static void record(TaskAttemptContext context, String task, Throwable e) {
    if (e instanceof InterruptedException || e instanceof java.io.InterruptedIOException
        || e instanceof java.nio.channels.ClosedByInterruptException || Thread.currentThread().isInterrupted()) {
      // a killed job: nothing to explain, and writing it would only fail (Hadoop logging the interrupted chmod)
      return;
    }
    try {
      Path out = FileOutputFormat.getOutputPath(context);
      if (out == null) {
        return;
      }
      Path file = new Path(new Path(out, DIR), context.getTaskAttemptID().toString());
      FileSystem fs = file.getFileSystem(context.getConfiguration());
      String msg = line(task, e);
      String step = timestep(context);
      if (step != null && !msg.contains(step)) {
        msg = step + ": " + msg; // a series' map task says whose bricks failed
      }
      try (FSDataOutputStream o = fs.create(file, true)) {
        o.write(msg.getBytes(StandardCharsets.UTF_8));
      }
    } catch (IOException | RuntimeException | Error ignored) {
      // best effort: the task fails with the original exception either way
    }
  }

  /** Distinct messages recorded under the job output {@code out}. */
  static List<String> read(Configuration conf, Path out) throws IOException {
    List<String> msgs = new ArrayList<>();
    Path dir = new Path(out, DIR);
    FileSystem fs = dir.getFileSystem(conf);
    if (!fs.exists(dir)) {
      return msgs;
    }
    for (FileStatus st : fs.listStatus(dir)) {
      try (var in = fs.open(st.getPath())) {
        String m = new String(in.readAllBytes(), StandardCharsets.UTF_8).strip();
        if (!m.isEmpty() && !msgs.contains(m)) {
          msgs.add(m);
        }
      }
    }
    return msgs;
  }
}
