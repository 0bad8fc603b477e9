package org.volmr.testutil;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.attribute.PosixFilePermissions;

/** Fake executables for the script tests: a shell script that stands in for a tool on PATH. */
public final class FakeTools {
  private FakeTools() {}

  /** Writes {@code body} (a whole script, shebang included) to {@code file} and makes it executable; returns {@code file}. */
  public static Path executable(Path file, String body) throws IOException {
    Files.writeString(file, body);
    Files.setPosixFilePermissions(file, PosixFilePermissions.fromString("rwxr-xr-x"));
    return file;
  }
}
