package org.volmr.testutil;

import org.junit.jupiter.api.Assumptions;
import org.volmr.cl.ClContext;

/** Skips a test (through Assumptions, saying why) when no OpenCL device can be opened. */
public final class ClAssume {
  private ClAssume() {}

  public static void openClAvailable() {
    StringBuilder why = new StringBuilder();
    boolean ok = ClContext.available(why);
    Assumptions.assumeTrue(ok, () -> "no OpenCL device: " + why + " (scripts/test installs pocl-opencl-icd)");
  }
}
