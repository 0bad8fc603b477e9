package org.volmr.volume;

import java.io.IOException;

/** Small helpers over {@link VolumeSource}s, for tests and the reference renderer. */
public final class VolumeFiles {
  /** Largest byte array a JVM reliably allocates. */
  static final long MAX_ARRAY_BYTES = Integer.MAX_VALUE - 8;

  private VolumeFiles() {}

  /**
   * Reads every z-slice of a freshly opened {@code src} into one array, in {@code src.dtype()}
   * layout (little-endian, x fastest, then y, then z). Does not close {@code src}.
   *
   * @throws IllegalArgumentException naming the source when the volume does not fit in one array
   * @throws IOException from reading, e.g. a truncated file
   */
  public static byte[] readAll(VolumeSource src) throws IOException {
    int[] d = src.dims();
    long slice = src.sliceBytes();
    long total = slice * d[2];
    if (total > MAX_ARRAY_BYTES) {
      throw new IllegalArgumentException(src.name() + ": volume " + d[0] + "x" + d[1] + "x" + d[2] + " "
          + src.dtype() + " is " + total + " bytes, more than one Java array holds (" + MAX_ARRAY_BYTES + ")");
    }
    byte[] all = new byte[(int) total];
    for (int z = 0; z < d[2]; z++) {
      src.readSlices(1, all, (int) (z * slice));
    }
    return all;
  }
}
