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
import org.apache.hadoop.mapreduce.TaskAttemptContext;
import org.apache.hadoop.mapreduce.lib.output.FileOutputFormat;

/**
 * Carries a task's fatal error to the client whatever the runner: each failing task writes its
 * message to {@code <job output>/_errors/<attempt>}, and the driver reads them back. (YARN also
 * reports task diagnostics, but the local runner reports none.)
 */
final class TaskErrors {
  static final String DIR = "_errors";

  private TaskErrors() {}

  /** Records {@code e} for the client; never throws (the original error must propagate). */
  static void record(TaskAttemptContext context, Throwable e) {
    try {
      Path out = FileOutputFormat.getOutputPath(context);
      if (out == null) {
        return;
      }
      Path file = new Path(new Path(out, DIR), context.getTaskAttemptID().toString());
      FileSystem fs = file.getFileSystem(context.getConfiguration());
      String msg = e.getMessage() == null ? e.toString() : e.getMessage();
      try (FSDataOutputStream o = fs.create(file, true)) {
        o.write(msg.getBytes(StandardCharsets.UTF_8));
      }
    } catch (IOException | RuntimeException ignored) {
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
