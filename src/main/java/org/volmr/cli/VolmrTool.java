package org.volmr.cli;

import java.io.PrintWriter;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.conf.Configured;
import org.apache.hadoop.util.Tool;
import org.apache.hadoop.util.ToolRunner;
import org.volmr.config.Echo;
import picocli.CommandLine;
import picocli.CommandLine.Command;

/**
 * The {@code volmr} command: one Hadoop {@link Tool} (so {@code -D}, {@code -conf}, {@code -fs}
 * and the other generic options work, before the subcommand) dispatching to picocli subcommands.
 * Exit codes: 0 success, 1 failure (bad data, failed job), 2 bad usage or parameter.
 */
@Command(name = "volmr", mixinStandardHelpOptions = true, version = "VolMR 0.1.0",
    description = "Volume rendering as a Hadoop MapReduce job with OpenCL kernels.",
    subcommands = {GenerateCommand.class, ImportCommand.class, RenderCommand.class, ReferenceCommand.class,
        TradeoffCommand.class, BenchCommand.class,
        CommandLine.HelpCommand.class})
public final class VolmrTool extends Configured implements Tool {
  public static final int EXIT_FAILURE = 1;
  public static final int EXIT_USAGE = 2;

  public static void main(String[] args) throws Exception {
    System.exit(ToolRunner.run(new Configuration(), new VolmrTool(), args));
  }

  @Override
  public int run(String[] args) {
    Configuration conf = getConf() != null ? getConf() : new Configuration();
    CommandLine cl = new CommandLine(this, new Factory(conf));
    cl.setExecutionExceptionHandler(VolmrTool::handle);
    cl.setParameterExceptionHandler(VolmrTool::handleBadArguments);
    return cl.execute(args);
  }

  /** One line naming the fault; the stack trace only with VOLMR_DEBUG set. */
  private static int handle(Exception e, CommandLine cmd, CommandLine.ParseResult parsed) {
    PrintWriter err = cmd.getErr();
    String msg = e.getMessage() == null ? e.toString() : e.getMessage();
    err.println("volmr " + cmd.getCommandName() + ": error: " + Echo.oneLine(msg));
    if (System.getenv("VOLMR_DEBUG") != null) {
      e.printStackTrace(err);
    }
    err.flush();
    return e instanceof IllegalArgumentException ? EXIT_USAGE : EXIT_FAILURE;
  }

  /** Bad arguments (picocli's parse errors): one line, the value echoed cut short, and where the usage is. */
  private static int handleBadArguments(CommandLine.ParameterException e, String[] args) {
    CommandLine cmd = e.getCommandLine();
    PrintWriter err = cmd.getErr();
    String name = cmd.getCommandSpec().qualifiedName();
    err.println(name + ": error: " + Echo.oneLine(e.getMessage()) + " (see '" + name + " --help')");
    err.flush();
    return EXIT_USAGE;
  }

  /** Hands the Hadoop configuration to subcommands that take it. */
  private static final class Factory implements CommandLine.IFactory {
    private final Configuration conf;

    Factory(Configuration conf) {
      this.conf = conf;
    }

    @Override
    public <K> K create(Class<K> cls) throws Exception {
      K obj = CommandLine.defaultFactory().create(cls);
      if (obj instanceof NeedsConf) {
        ((NeedsConf) obj).setConf(conf);
      }
      return obj;
    }
  }

  /** A subcommand that uses the Hadoop configuration. */
  interface NeedsConf {
    void setConf(Configuration conf);
  }
}
