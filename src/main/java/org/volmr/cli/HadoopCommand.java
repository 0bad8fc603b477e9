package org.volmr.cli;

import java.util.concurrent.Callable;
import org.apache.hadoop.conf.Configuration;

/** A subcommand that runs against the Hadoop configuration {@link VolmrTool} was given. */
abstract class HadoopCommand implements Callable<Integer>, VolmrTool.NeedsConf {
  /** The configuration, with Hadoop's generic options (-D, -conf, -fs) applied. */
  protected Configuration conf;

  @Override
  public void setConf(Configuration conf) {
    this.conf = conf;
  }
}
