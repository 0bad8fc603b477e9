package org.volmr.mapreduce;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.TaskAttemptContext;
import org.apache.hadoop.mapreduce.TaskAttemptID;
import org.apache.hadoop.mapreduce.TaskType;
import org.volmr.config.ConfigKey;
import org.volmr.config.KeyHolder;

/**
 * TEST ONLY: faults injected into one task's first attempt, so that integration tests can show
 * that a retried or speculated attempt gives the same bytes as a clean run. Only attempt 0 of the
 * named task is affected, so its retry (attempt 1 and later) runs clean; with the local job
 * runner, which never retries, the job fails. All keys are off by default.
 */
public final class InjectedFaults implements KeyHolder {
  public static final ConfigKey MAP_TASK = ConfigKey.of("volmr.test.fault.map-task", "-1",
      "TEST ONLY: the first attempt of map task N fails (or stalls or hangs, see volmr.test.fault.map-stall-ms and "
          + "volmr.test.fault.map-hang-ms) after rendering and emitting its first (brick, frame) record; retries run clean (set "
          + "mapreduce.map.maxattempts > 1); -1 is off.");
  public static final ConfigKey MAP_STALL_MS = ConfigKey.of("volmr.test.fault.map-stall-ms", "0",
      "TEST ONLY: with volmr.test.fault.map-task, the first attempt stalls this many milliseconds (reporting progress) instead "
          + "of failing, then goes on, so that a speculative attempt can overtake it; 0 fails instead.");
  public static final ConfigKey MAP_HANG_MS = ConfigKey.of("volmr.test.fault.map-hang-ms", "0",
      "TEST ONLY: with volmr.test.fault.map-task, the first attempt hangs this many milliseconds without reporting progress, "
          + "as a task stuck in a call that never returns, so that mapreduce.task.timeout (when shorter) has it killed and "
          + "retried; it goes on if still alive after the hang; takes precedence over volmr.test.fault.map-stall-ms; 0 is off.");
  public static final ConfigKey REDUCE_TASK = ConfigKey.of("volmr.test.fault.reduce-task", "-1",
      "TEST ONLY: the first attempt of reduce task N fails after writing its first finished tile; retries run clean (set "
          + "mapreduce.reduce.maxattempts > 1); the failed attempt's partial output is discarded by the output committer; -1 is off.");

  /** The exception an injected failure throws. */
  public static final class InjectedFaultException extends IOException {
    private static final long serialVersionUID = 1L;

    InjectedFaultException(String message) {
      super(message);
    }
  }

  private final String what;
  private final long stallMs;
  private final long hangMs;
  private boolean armed;

  /** No faults (public also because the lookup that finds every layer's keys, {@link KeyHolder}, requires it). */
  public InjectedFaults() {
    this("", 0, 0, false);
  }

  private InjectedFaults(String what, long stallMs, long hangMs, boolean armed) {
    this.what = what;
    this.stallMs = stallMs;
    this.hangMs = hangMs;
    this.armed = armed;
  }

  /** The faults of this attempt: armed when it is attempt 0 of the task the configuration names for its type. */
  static InjectedFaults of(Configuration conf, TaskAttemptContext context) {
    TaskAttemptID id = context.getTaskAttemptID();
    TaskType type = id.getTaskType();
    ConfigKey key = type == TaskType.MAP ? MAP_TASK : type == TaskType.REDUCE ? REDUCE_TASK : null;
    if (key == null) {
      return new InjectedFaults();
    }
    int task = key.getInt(conf::get);
    long stall = type == TaskType.MAP ? MAP_STALL_MS.getInt(conf::get, 0, Integer.MAX_VALUE) : 0;
    long hang = type == TaskType.MAP ? MAP_HANG_MS.getInt(conf::get, 0, Integer.MAX_VALUE) : 0;
    boolean armed = task >= 0 && id.getTaskID().getId() == task && id.getId() == 0;
    return new InjectedFaults(key.key() + "=" + task + ": attempt " + id, stall, hang, armed);
  }

  /**
   * Called after a unit of work (a map record, a reduce group): fails the armed attempt once, or,
   * with a stall, holds it for the stall reporting progress and then lets it go on, or, with a
   * hang, holds it as long without a word (no progress, no status) and then lets it go on.
   */
  void afterWork(TaskAttemptContext context) throws IOException, InterruptedException {
    if (!armed) {
      return;
    }
    armed = false;
    if (hangMs > 0) {
      Thread.sleep(hangMs);
      return;
    }
    if (stallMs <= 0) {
      throw new InjectedFaultException("injected test fault (" + what + " fails after its first unit of work)");
    }
    context.setStatus("injected test stall (" + what + ", " + stallMs + " ms)");
    long end = System.nanoTime() + stallMs * 1_000_000L;
    while (System.nanoTime() < end) {
      context.progress();
      Thread.sleep(Math.min(100, Math.max(1, (end - System.nanoTime()) / 1_000_000L)));
    }
  }
}
