package org.volmr.mapreduce;

import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.JobID;
import org.apache.log4j.AppenderSkeleton;
import org.apache.log4j.Level;
import org.apache.log4j.Logger;
import org.apache.log4j.spi.LoggingEvent;

/**
 * The local runner's own account of a failed job. A task can fail outside the mapper and reducer
 * code that {@link TaskErrors} wraps (the sort buffer allocated before the mapper runs, the final
 * spill to a full disk after it), and the local runner reports no task diagnostics: its job status
 * says only "NA". It does log the task's exception, as {@code WARN <job id>} with the throwable,
 * on the {@code LocalJobRunner} logger; this listens there while a job runs and turns the
 * exceptions logged for that job into one line each. Quiet loggers stay quiet: when WARN would not
 * have reached the console, the logger is raised to WARN for this listener alone and put back
 * afterwards. Without log4j (reload4j) on the class path, it hears nothing.
 */
final class LocalRunnerErrors implements AutoCloseable {
  private static final String LOGGER = "org.apache.hadoop.mapred.LocalJobRunner";
  private static final List<LocalRunnerErrors> ACTIVE = new ArrayList<>();
  private static Object installed;

  private final List<Logged> seen = new ArrayList<>();
  private final boolean listening;

  private LocalRunnerErrors(boolean listening) {
    this.listening = listening;
  }

  /** Listens while the local runner runs a job with {@code conf}; does nothing for other runners. */
  static LocalRunnerErrors watch(Configuration conf) {
    if (!RenderJob.isLocal(conf)) {
      return new LocalRunnerErrors(false);
    }
    LocalRunnerErrors w = new LocalRunnerErrors(true);
    synchronized (ACTIVE) {
      try {
        if (ACTIVE.isEmpty()) {
          installed = Capture.install();
        }
        ACTIVE.add(w);
      } catch (LinkageError noLog4j) {
        return new LocalRunnerErrors(false);
      }
    }
    return w;
  }

  /**
   * One line per distinct exception the local runner logged for {@code jobId}: out of memory and
   * out of disk with their remedy, otherwise the innermost cause's message.
   */
  List<String> lines(JobID jobId) {
    List<String> out = new ArrayList<>();
    for (Throwable t : exceptions(jobId)) {
      String line = org.volmr.store.Faults.describe("a task of " + jobId, t, TaskErrors.MEMORY_REMEDY, TaskErrors.DISK_REMEDY);
      if (line == null) {
        line = org.volmr.store.Faults.rootMessage(t);
      }
      if (!line.isEmpty() && !out.contains(line)) {
        out.add(line);
      }
    }
    return out;
  }

  /** The first exception logged for {@code jobId}, or null. */
  Throwable first(JobID jobId) {
    List<Throwable> e = exceptions(jobId);
    return e.isEmpty() ? null : e.get(0);
  }

  private synchronized List<Throwable> exceptions(JobID jobId) {
    List<Throwable> out = new ArrayList<>();
    for (Logged l : seen) {
      if (jobId != null && l.message.equals(jobId.toString())) {
        out.add(l.error);
      }
    }
    return out;
  }

  private synchronized void offer(String message, Throwable t) {
    seen.add(new Logged(message, t));
    notifyAll();
  }

  /**
   * Waits up to {@code millis} for the local runner to log an exception for {@code jobId}, when it
   * has logged none yet: it marks a job failed a moment before it logs why, so a client polling the
   * job's state can see the failure first. Returns at once when not listening.
   */
  synchronized void awaitFirst(JobID jobId, long millis) throws InterruptedException {
    long end = System.nanoTime() + millis * 1_000_000L;
    while (listening && exceptions(jobId).isEmpty()) {
      long left = (end - System.nanoTime()) / 1_000_000L;
      if (left <= 0) {
        return;
      }
      wait(left);
    }
  }

  @Override
  public void close() {
    if (!listening) {
      return;
    }
    synchronized (ACTIVE) {
      ACTIVE.remove(this);
      if (ACTIVE.isEmpty() && installed != null) {
        Capture.uninstall(installed);
        installed = null;
      }
    }
  }

  /** A logged throwable with the message it was logged with (the job id). */
  private record Logged(String message, Throwable error) {}

  /** The log4j side, loaded only when log4j is there. */
  private static final class Capture extends AppenderSkeleton {
    private final Level level;
    private final boolean additive;

    private Capture(Level level, boolean additive) {
      this.level = level;
      this.additive = additive;
    }

    static Object install() {
      Logger log = Logger.getLogger(LOGGER);
      Capture c = new Capture(log.getLevel(), log.getAdditivity());
      if (!log.isEnabledFor(Level.WARN)) {
        // the console was not to show these: hear them here alone
        log.setLevel(Level.WARN);
        log.setAdditivity(false);
      }
      log.addAppender(c);
      return c;
    }

    static void uninstall(Object o) {
      Capture c = (Capture) o;
      Logger log = Logger.getLogger(LOGGER);
      log.removeAppender(c);
      log.setLevel(c.level);
      log.setAdditivity(c.additive);
    }

    @Override
    protected void append(LoggingEvent e) {
      if (e.getThrowableInformation() == null || e.getThrowableInformation().getThrowable() == null) {
        return;
      }
      String msg = String.valueOf(e.getMessage());
      Throwable t = e.getThrowableInformation().getThrowable();
      synchronized (ACTIVE) {
        for (LocalRunnerErrors w : ACTIVE) {
          w.offer(msg, t);
        }
      }
    }

    @Override
    public void close() {}

    @Override
    public boolean requiresLayout() {
      return false;
    }
  }
}
