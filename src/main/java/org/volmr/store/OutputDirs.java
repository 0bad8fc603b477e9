package org.volmr.store;

import java.io.IOException;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;

/** The one rule for output directories: they must not exist, so nothing is overwritten or mixed. */
public final class OutputDirs {
  private OutputDirs() {}

  /** @throws IllegalArgumentException naming the directory when it already exists */
  public static void requireAbsent(FileSystem fs, Path dir) throws IOException {
    if (fs.exists(dir)) {
      throw new IllegalArgumentException("output directory " + dir + " already exists: choose a new one or remove it");
    }
  }
}
