package org.volmr.cli;

import java.io.PrintStream;
import java.util.Locale;
import me.tongfei.progressbar.ProgressBar;
import me.tongfei.progressbar.ProgressBarBuilder;
import org.apache.hadoop.conf.Configuration;

/**
 * Progress of one long command on stderr, and its summary. On a terminal ({@link System#console()}
 * present) a progress bar (me.tongfei:progressbar); otherwise plain lines such as
 * {@code render: frame 12/36 (33%), bricks read 3/8, ETA 25 s}, at most one per
 * {@link CliKeys#PROGRESS_INTERVAL} and none before the first interval has passed (a short
 * command prints only its summary); with {@code --quiet} nothing. Errors are not its business:
 * they print whatever this is told.
 */
final class Progress implements AutoCloseable {
  /** Bar ticks per unit, so that fractions of a frame move the bar. */
  private static final int TICKS = 100;
  /** Share of the work done before an ETA is worth showing (the first units carry start-up costs). */
  private static final double MIN_DONE_FOR_ETA = 0.02;
  /** How often the bar is worth refreshing. */
  private static final long BAR_REFRESH_NANOS = 250_000_000L;

  private final String task;
  private final String unit;
  private final long total;
  private final boolean quiet;
  private final long intervalNanos;
  private final PrintStream err;
  private long lastShown;
  private double done;
  /** The first progress seen above zero (or where the current phase began), and when: the ETA is the rate since then. */
  private double firstDone;
  private long firstSeen;
  private int phase;
  private boolean rearm;
  private final java.util.function.LongSupplier clock;
  private ProgressBar bar;

  private Progress(Configuration conf, boolean quiet, String task, String unit, long total, long startNanos) {
    this(conf, quiet, task, unit, total, startNanos, System::nanoTime, System.err);
  }

  /** As above, reading the time from {@code clock} (nanoseconds) and printing lines on {@code err} (tests). */
  Progress(Configuration conf, boolean quiet, String task, String unit, long total, long startNanos,
      java.util.function.LongSupplier clock, PrintStream err) {
    this.clock = clock;
    this.lastShown = startNanos;
    this.task = task;
    this.unit = unit;
    this.total = Math.max(1, total);
    this.quiet = quiet;
    this.intervalNanos = intervalMillis(conf) * 1_000_000L;
    this.err = err;
    if (!quiet && err == System.err && System.console() != null && !"dumb".equals(System.getenv("TERM"))) {
      try {
        bar = new ProgressBarBuilder().setTaskName(task).setInitialMax(this.total * TICKS).setUnit(" " + unit + "s", TICKS)
            .setUpdateIntervalMillis((int) (BAR_REFRESH_NANOS / 1_000_000)).build();
      } catch (RuntimeException | LinkageError e) {
        // no usable terminal library (another jline first on a cluster's class path): plain lines
        bar = null;
      }
    }
  }

  /**
   * Progress of {@code total} units named {@code unit} ("frame", "brick", "setting") for {@code task}.
   *
   * @throws IllegalArgumentException for a bad {@link CliKeys#PROGRESS_INTERVAL}
   */
  static Progress start(Configuration conf, boolean quiet, String task, String unit, long total) {
    return new Progress(conf, quiet, task, unit, total, System.nanoTime());
  }

  /** As above, for work that began at {@code startNanos} ({@link System#nanoTime}) before its total was known. */
  static Progress start(Configuration conf, boolean quiet, String task, String unit, long total, long startNanos) {
    return new Progress(conf, quiet, task, unit, total, startNanos);
  }

  /**
   * The interval between progress lines; commands call it first, so a bad value is a bad parameter found before any work.
   *
   * @throws IllegalArgumentException when it is not an integer in 0..3600000
   */
  static int intervalMillis(Configuration conf) {
    return CliKeys.PROGRESS_INTERVAL.getInt(conf::get, 0, 3_600_000);
  }

  /** Whether {@link #update} would show something now (callers with costly progress to compute ask first). */
  boolean due() {
    if (quiet) {
      return false;
    }
    long wait = bar != null ? BAR_REFRESH_NANOS : intervalNanos;
    return clock.getAsLong() - lastShown >= wait;
  }

  /**
   * The work enters phase {@code n} (a render: 0 ray casting in the mappers, 1 compositing in the reducers, 2 writing
   * frames), whose units go at a speed of their own: from a change of phase on, the ETA is the rate since the phase
   * began, so that a slow last phase is not timed by a fast first one.
   */
  void phase(int n) {
    if (n != phase) {
      phase = n;
      rearm = true; // the next update is where the phase's rate is timed from
    }
  }

  /** {@code units} of the total are done (a fraction for a frame half rendered); {@code detail} is appended when not null. */
  void update(double units, String detail) {
    done = Math.max(done, Math.min(total, units));
    if (rearm || (phase == 0 && firstDone == 0 && done > 0)) {
      rearm = false;
      firstDone = done;
      firstSeen = clock.getAsLong();
    }
    if (!due()) {
      return;
    }
    lastShown = clock.getAsLong();
    if (bar != null) {
      bar.stepTo(Math.round(done * TICKS));
      if (detail != null) {
        bar.setExtraMessage(detail);
      }
      return;
    }
    StringBuilder s = new StringBuilder(task).append(": ");
    int percent = (int) Math.floor(100 * done / total);
    if (total > 1) {
      s.append(unit).append(' ').append((long) Math.floor(done)).append('/').append(total).append(" (").append(percent).append("%)");
    } else {
      s.append(percent).append('%');
    }
    if (detail != null) {
      s.append(", ").append(detail);
    }
    if (firstDone > 0 && done > firstDone && done / total >= MIN_DONE_FOR_ETA) {
      // the rate since the first work was seen in this phase: start-up (job set-up, kernel builds) does not repeat
      s.append(", ETA ").append(duration((lastShown - firstSeen) / 1e9 * (total - done) / (done - firstDone)));
    }
    err.println(s);
  }

  /** The work is complete: ends the bar at its total and prints {@code line} (unless quiet). */
  void summary(String line) {
    done = total;
    close();
    if (!quiet) {
      err.println(line);
    }
  }

  /** Ends the bar, where there is one (it stays on screen at its last state). */
  @Override
  public void close() {
    if (bar != null) {
      bar.stepTo(Math.round(done * TICKS));
      bar.close();
      bar = null;
    }
  }

  /** {@code 25 s}, {@code 4 min 10 s}, {@code 2 h 5 min}. */
  static String duration(double seconds) {
    long s = Math.round(Math.max(0, seconds));
    if (s < 120) {
      return s + " s";
    }
    if (s < 7200) {
      return (s / 60) + " min " + (s % 60) + " s";
    }
    return (s / 3600) + " h " + (s % 3600 / 60) + " min";
  }

  /** {@code 12.3 MiB}. */
  static String bytes(long n) {
    if (n < 1024) {
      return n + " B";
    }
    String[] u = {"KiB", "MiB", "GiB", "TiB"};
    double v = n;
    int i = -1;
    while (v >= 1024 && i < u.length - 1) {
      v /= 1024;
      i++;
    }
    return String.format(Locale.ROOT, "%.1f %s", v, u[i]);
  }

  /** Seconds with one decimal. */
  static String seconds(double s) {
    return String.format(Locale.ROOT, "%.1f s", s);
  }
}
