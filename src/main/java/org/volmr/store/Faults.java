package org.volmr.store;

import java.util.Locale;
import org.apache.hadoop.fs.FSError;
import org.apache.hadoop.util.DiskChecker;

/**
 * Running out of memory or disk, in one line with its remedy. Hadoop reports a full disk as
 * {@link FSError} (an {@code Error}, from the local file system), as an {@code IOException}
 * saying "No space left on device", or as a {@link DiskChecker.DiskErrorException} when no local
 * directory has room for a spill; the JVM reports a full heap as {@link OutOfMemoryError}.
 */
public final class Faults {
  private Faults() {}

  /** Whether {@code e} or one of its causes is an {@link OutOfMemoryError}. */
  public static boolean outOfMemory(Throwable e) {
    for (Throwable t = e; t != null; t = t.getCause() == t ? null : t.getCause()) {
      if (t instanceof OutOfMemoryError) {
        return true;
      }
    }
    return false;
  }

  /** Whether {@code e} or one of its causes says the disk (or quota) is full. */
  public static boolean diskFull(Throwable e) {
    for (Throwable t = e; t != null; t = t.getCause() == t ? null : t.getCause()) {
      String m = t.getMessage() == null ? "" : t.getMessage();
      if (t instanceof FSError || t instanceof DiskChecker.DiskErrorException || m.contains("No space left on device")
          || m.contains("Disk quota exceeded")) {
        return true;
      }
    }
    return false;
  }

  /**
   * The one line for {@code what} (e.g. "map task for bricks 12-15", "import of x.nrrd") failing
   * with {@code e} when it ran out of memory or disk, null for any other failure.
   *
   * @param memoryRemedy what to change when memory ran out, e.g. "use --scale or more heap"
   * @param diskRemedy what to change when the disk is full
   */
  public static String describe(String what, Throwable e, String memoryRemedy, String diskRemedy) {
    if (outOfMemory(e)) {
      return what + " ran out of memory (heap " + bytes(Runtime.getRuntime().maxMemory()) + "): " + rootMessage(e) + "; "
          + memoryRemedy;
    }
    if (diskFull(e)) {
      return what + " ran out of disk space: " + rootMessage(e) + "; " + diskRemedy;
    }
    return null;
  }

  /** The message of the innermost cause that has one (an FSError's own message is its cause's toString). */
  public static String rootMessage(Throwable e) {
    String msg = null;
    for (Throwable t = e; t != null; t = t.getCause() == t ? null : t.getCause()) {
      if (t.getMessage() != null && !t.getMessage().isBlank()) {
        msg = t.getMessage();
      }
    }
    return msg == null ? e.getClass().getSimpleName() : msg.strip().lines().findFirst().orElse("");
  }

  /** {@code 1 GiB}, {@code 512 MiB}, {@code 1.5 GiB}. */
  static String bytes(long n) {
    String[] units = {"B", "KiB", "MiB", "GiB", "TiB"};
    double v = n;
    int u = 0;
    while (v >= 1024 && u < units.length - 1) {
      v /= 1024;
      u++;
    }
    return (v == Math.rint(v) ? String.valueOf((long) v) : String.format(Locale.ROOT, "%.1f", v)) + " " + units[u];
  }
}
