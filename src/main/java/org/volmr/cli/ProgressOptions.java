package org.volmr.cli;

import picocli.CommandLine.Option;

/** {@code --quiet}, shared by the commands that report progress. */
final class ProgressOptions {
  @Option(names = {"-q", "--quiet"}, description = "no progress bar, progress lines or summary on stderr (errors and "
      + "warnings still print; the result line on stdout stays)")
  boolean quiet;
}
