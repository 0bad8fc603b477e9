package org.volmr.cl;

/** An OpenCL failure: no platform, a failed build (with the compiler log), or a failed call. */
public class ClException extends RuntimeException {
  private static final long serialVersionUID = 1L;

  public ClException(String message) {
    super(message);
  }

  public ClException(String message, Throwable cause) {
    super(message, cause);
  }
}
