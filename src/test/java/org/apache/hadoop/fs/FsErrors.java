package org.apache.hadoop.fs;

import java.io.IOException;

/** Test access to {@link FSError}'s package-private constructor: the error Hadoop's local file system throws when a write fails. */
public final class FsErrors {
  private FsErrors() {}

  /** What RawLocalFileSystem's output stream throws when the disk is full. */
  public static FSError diskFull() {
    return new FSError(new IOException("No space left on device"));
  }
}
