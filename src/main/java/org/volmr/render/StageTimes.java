package org.volmr.render;

import java.util.EnumMap;
import java.util.Map;

/**
 * Wall time spent per stage of a render, accumulated with {@link System#nanoTime}: the bench's
 * time split. The brick renderer fills convert, upload, ray set-up, kernel and fragment cut; the
 * drivers add read, composite (and the job's shuffle and write, from its counters and clock).
 */
public final class StageTimes {
  /** The stages of a render, in pipeline order. */
  public enum Stage {
    READ, CONVERT, UPLOAD, RAY_SETUP, KERNEL, FRAGMENT_CUT, SHUFFLE, COMPOSITE, WRITE;

    /** Lower-case name for tables and CSV columns. */
    public String label() {
      return name().toLowerCase(java.util.Locale.ROOT).replace('_', ' ');
    }
  }

  private final long[] nanos = new long[Stage.values().length];
  private long deviceWait;

  public void add(Stage s, long ns) {
    nanos[s.ordinal()] += ns;
  }

  /** Adds every stage of {@code o}. */
  public void addAll(StageTimes o) {
    for (int i = 0; i < nanos.length; i++) {
      nanos[i] += o.nanos[i];
    }
    deviceWait += o.deviceWait;
  }

  /** Takes away every stage of {@code o} (an earlier copy of these times: what came since). */
  public void subtract(StageTimes o) {
    for (int i = 0; i < nanos.length; i++) {
      nanos[i] -= o.nanos[i];
    }
    deviceWait -= o.deviceWait;
  }

  /**
   * Adds time the host's thread spent waiting for the device (for a kernel or before using it);
   * without streaming every kernel is waited for in full.
   */
  public void addDeviceWait(long ns) {
    deviceWait += ns;
  }

  public long deviceWaitNanos() {
    return deviceWait;
  }

  /**
   * Kernel time the host did not wait for, in seconds: what streaming hid behind the host's own
   * stages (0 without streaming). The stages' sum minus this is the wall time they took.
   */
  public double overlapSeconds() {
    return Math.max(0, nanos[Stage.KERNEL.ordinal()] - deviceWait) * 1e-9;
  }

  public long nanos(Stage s) {
    return nanos[s.ordinal()];
  }

  public double seconds(Stage s) {
    return nanos[s.ordinal()] * 1e-9;
  }

  /** A copy. */
  public StageTimes copy() {
    StageTimes t = new StageTimes();
    t.addAll(this);
    return t;
  }

  /** Seconds per stage, in pipeline order. */
  public Map<Stage, Double> asSeconds() {
    Map<Stage, Double> m = new EnumMap<>(Stage.class);
    for (Stage s : Stage.values()) {
      m.put(s, seconds(s));
    }
    return m;
  }
}
