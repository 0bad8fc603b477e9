package org.volmr.volume;

import java.io.IOException;

/** Bad volume data: the message names the file and the fault (expected versus found). */
public class VolumeFormatException extends IOException {
  private static final long serialVersionUID = 1L;

  public VolumeFormatException(String file, String fault) {
    super(file + ": " + fault);
  }

  public VolumeFormatException(String file, String fault, Throwable cause) {
    super(file + ": " + fault, cause);
  }
}
