package org.volmr.cl;

import java.util.EnumMap;
import java.util.Map;
import java.util.concurrent.atomic.AtomicLong;

/**
 * Counts the OpenCL objects VolMR holds, per kind: incremented where the cl package creates one,
 * decremented where it releases one. Tests take a {@link #snapshot} before and after a workload to
 * show that every context, queue, program, kernel and memory object made is released again.
 */
public final class ClObjects {
  /** The kinds of OpenCL object counted. */
  public enum Kind {
    CONTEXT, QUEUE, PROGRAM, KERNEL, MEM
  }

  private static final AtomicLong[] LIVE = new AtomicLong[Kind.values().length];

  static {
    for (int i = 0; i < LIVE.length; i++) {
      LIVE[i] = new AtomicLong();
    }
  }

  private ClObjects() {}

  static void created(Kind k) {
    LIVE[k.ordinal()].incrementAndGet();
  }

  static void released(Kind k) {
    LIVE[k.ordinal()].decrementAndGet();
  }

  /** Objects of kind {@code k} created and not yet released in this JVM. */
  public static long live(Kind k) {
    return LIVE[k.ordinal()].get();
  }

  /** Every kind's live count. */
  public static Map<Kind, Long> snapshot() {
    Map<Kind, Long> m = new EnumMap<>(Kind.class);
    for (Kind k : Kind.values()) {
      m.put(k, live(k));
    }
    return m;
  }
}
