package org.volmr.render;

import java.util.concurrent.Semaphore;

/**
 * What several {@link BrickRenderer}s on one device share: at most {@code kernels} of their
 * chunks cast at once (each renderer keeps its own device thread, so its own chunks stay in order),
 * and the wall time during which at least one was casting, which is the device's busy time however
 * many overlapped (summing each kernel's own time would count overlapping kernels twice).
 */
public final class DeviceGate {
  private final Semaphore slots;
  private int casting;
  private long busySince;
  private long busyNanos;

  public DeviceGate(int kernels) {
    if (kernels < 1) {
      throw new IllegalArgumentException("at least one kernel must be let through, got " + kernels);
    }
    this.slots = new Semaphore(kernels, true);
  }

  /** Waits for a slot; the kernel then casts until {@link #exit}. */
  public void enter() throws InterruptedException {
    slots.acquire();
    synchronized (this) {
      if (casting++ == 0) {
        busySince = System.nanoTime();
      }
    }
  }

  /** The kernel let in by {@link #enter} has ended. */
  public void exit() {
    synchronized (this) {
      if (--casting == 0) {
        busyNanos += System.nanoTime() - busySince;
      }
    }
    slots.release();
  }

  /** Nanoseconds so far during which at least one kernel was casting (up to now while one is). */
  public synchronized long busyNanos() {
    return busyNanos + (casting > 0 ? System.nanoTime() - busySince : 0);
  }
}
