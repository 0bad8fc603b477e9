package org.volmr.cli;

import java.util.List;
import java.util.concurrent.TimeUnit;
import org.apache.hadoop.util.ShutdownHookManager;
import org.volmr.store.OutputDirs;
import sun.misc.Signal;

/**
 * A command stopped by a signal says so in one line, {@code volmr render: stopped by SIGTERM; nothing written to OUT},
 * and nothing else: the job the stop kills fails on the command's thread, and that failure is not reported
 * ({@link #stopping}). The JVM exits with 128 plus the signal's number, as shells expect (143 for SIGTERM). The line is
 * printed by a shutdown hook that runs after the output claims' hooks ({@link OutputDirs#interrupted}), so it can say
 * what became of each output.
 */
final class Stop implements AutoCloseable {
  /** After the output claims' hooks (which kill the job and remove its files), before Hadoop closes file systems. */
  private static final int PRIORITY = org.apache.hadoop.fs.FileSystem.SHUTDOWN_HOOK_PRIORITY + 10;

  /** The signal that began the shutdown, once one has. */
  private static volatile String signal;

  private final String command;
  private final Runnable hook = this::say;
  private volatile boolean running = true;

  private Stop(String command) {
    this.command = command;
    ShutdownHookManager.get().addShutdownHook(hook, PRIORITY, 5, TimeUnit.SECONDS);
  }

  /**
   * Notes which signal shuts the JVM down (SIGTERM, SIGINT, SIGHUP), then lets the JVM's own handler shut it down as it
   * would have. A signal the JVM does not handle (ignored where the process was started) is left as it is.
   */
  static void record(String name) {
    try {
      Signal sig = new Signal(name);
      sun.misc.SignalHandler[] previous = new sun.misc.SignalHandler[1];
      previous[0] = Signal.handle(sig, s -> {
        signal = "SIG" + s.getName();
        previous[0].handle(s);
      });
      if (previous[0] == sun.misc.SignalHandler.SIG_IGN || previous[0] == sun.misc.SignalHandler.SIG_DFL) {
        Signal.handle(sig, previous[0]);
      }
    } catch (IllegalArgumentException e) {
      // the signal is ignored or reserved here: the JVM keeps its own behaviour
    }
  }

  /** Watches {@code command} while it runs: should the JVM shut down before {@link #close}, says so in one line. */
  static Stop watch(String command) {
    return new Stop(command);
  }

  /** Whether the JVM is being stopped (a signal arrived, or the shutdown hooks run). */
  static boolean stopping() {
    return signal != null || ShutdownHookManager.get().isShutdownInProgress();
  }

  /** The line, from the components it is made of; {@code outputs} as {@link OutputDirs#interrupted} gives them. */
  static String line(String command, String signal, List<String> outputs) {
    return "volmr " + command + ": stopped" + (signal != null ? " by " + signal : "") + "; "
        + (outputs.isEmpty() ? "nothing written" : String.join("; ", outputs));
  }

  private void say() {
    if (running) {
      System.err.println(line(command, signal, OutputDirs.interrupted()));
      System.err.flush();
    }
  }

  /** The command ended on its own: nothing to say at shutdown. */
  @Override
  public void close() {
    if (stopping()) {
      return; // ended by the stop (its job killed): the hook says why
    }
    running = false;
    try {
      ShutdownHookManager.get().removeShutdownHook(hook);
    } catch (IllegalStateException shuttingDown) {
      // the hook runs and finds the command ended
    }
  }
}
