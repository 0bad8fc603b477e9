package org.volmr.cl;

/**
 * An OpenCL failure: no platform or device, a failed build (one line with the log's first error,
 * the whole log in {@link #buildLog}), the device out of memory, or a failed call. The message is
 * one line naming the device and, where there is one, the remedy.
 */
public class ClException extends RuntimeException {
  private static final long serialVersionUID = 1L;
  private final String buildLog;

  public ClException(String message) {
    super(message);
    this.buildLog = null;
  }

  public ClException(String message, Throwable cause) {
    super(message, cause);
    this.buildLog = null;
  }

  /** A failed build: the message is one line, {@code buildLog} the compiler's whole log. */
  public ClException(String message, String buildLog, Throwable cause) {
    super(message, cause);
    this.buildLog = buildLog;
  }

  /** The compiler's whole log for a failed build, null for other failures. */
  public String buildLog() {
    return buildLog;
  }
}
