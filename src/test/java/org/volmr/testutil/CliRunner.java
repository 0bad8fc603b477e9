package org.volmr.testutil;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.io.InputStream;
import java.io.PrintStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.util.ToolRunner;
import org.volmr.cli.VolmrTool;
import org.volmr.image.PfmReader;

/**
 * Runs the {@code volmr} tool in-process through {@link ToolRunner}, as {@code main} does, and
 * captures what it prints on System.out and System.err. System.out/err are swapped before the
 * tool runs, so picocli's error writer (made per run by {@link VolmrTool#run}) writes into the
 * capture; Hadoop's log4j console appender was bound to the real System.err before any swap
 * (see the static block), so log lines never pollute the captured stderr.
 */
public final class CliRunner {
  static {
    // initialise logging now, while System.err is the real one: reload4j's ConsoleAppender binds
    // the stream it writes to when it is configured
    org.slf4j.LoggerFactory.getLogger(CliRunner.class).isDebugEnabled();
  }

  private CliRunner() {}

  /** What one run printed and returned. */
  public static final class Result {
    public final int exit;
    public final String out;
    public final String err;
    private final String command;

    public Result(int exit, String out, String err, String command) {
      this.exit = exit;
      this.out = out;
      this.err = err;
      this.command = command;
    }

    /** Non-blank lines printed on stderr. */
    public List<String> errLines() {
      return err.lines().filter(l -> !l.isBlank()).collect(java.util.stream.Collectors.toList());
    }

    /** Throws unless the run exited 0; the error carries everything the tool printed. */
    public Result ok() {
      if (exit != 0) {
        throw new AssertionError(describe());
      }
      return this;
    }

    public String describe() {
      return "volmr " + command + "\n  exit " + exit + "\n  stdout: " + out.strip() + "\n  stderr: " + err.strip();
    }
  }

  /**
   * A configuration for the local job runner on the local file system, with Hadoop's scratch
   * and staging folders under {@code base} (the local runner ignores hadoop.tmp.dir for staging).
   */
  public static Configuration localConf(java.nio.file.Path base) {
    Configuration conf = new Configuration();
    conf.set("mapreduce.framework.name", "local");
    conf.set("fs.defaultFS", "file:///");
    conf.set("hadoop.tmp.dir", base.resolve("hadoop-tmp").toAbsolutePath().toString());
    conf.set("mapreduce.jobtracker.staging.root.dir", base.resolve("staging").toAbsolutePath().toString());
    // no progress lines: a command slower than the default 5 s interval (a loaded machine) would
    // otherwise add lines to the stderr that tests count; ProgressReportingTest sets its own interval
    conf.set("volmr.cli.progress-interval-ms", "3600000");
    return conf;
  }

  /**
   * Runs {@code volmr args...} with a copy of {@code conf} (ToolRunner writes generic options
   * such as {@code -D} into the configuration it is given; the caller's stays as it was).
   */
  public static synchronized Result run(Configuration conf, String... args) throws Exception {
    PrintStream realOut = System.out;
    PrintStream realErr = System.err;
    ByteArrayOutputStream out = new ByteArrayOutputStream();
    ByteArrayOutputStream err = new ByteArrayOutputStream();
    int exit;
    try (PrintStream o = new PrintStream(out, true, StandardCharsets.UTF_8);
        PrintStream e = new PrintStream(err, true, StandardCharsets.UTF_8)) {
      System.setOut(o);
      System.setErr(e);
      try {
        exit = ToolRunner.run(new Configuration(conf), new VolmrTool(), args);
      } finally {
        System.setOut(realOut);
        System.setErr(realErr);
      }
    }
    return new Result(exit, out.toString(StandardCharsets.UTF_8), err.toString(StandardCharsets.UTF_8),
        String.join(" ", args));
  }

  /** Reads a PFM file from the local file system. */
  public static PfmReader readPfm(java.nio.file.Path file) throws IOException {
    try (InputStream in = Files.newInputStream(file)) {
      return PfmReader.read(new java.io.BufferedInputStream(in), file.toString());
    }
  }
}
