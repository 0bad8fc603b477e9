package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.ArrayList;
import java.util.List;
import java.util.concurrent.CyclicBarrier;
import java.util.concurrent.ExecutorService;
import java.util.concurrent.Executors;
import java.util.concurrent.Future;
import java.util.concurrent.TimeUnit;
import java.util.concurrent.atomic.AtomicInteger;
import org.junit.jupiter.api.Test;

/**
 * The gate lets at most its number of kernels in at once, and counts the device busy while at
 * least one is in: overlapping kernels once, not twice.
 */
class DeviceGateTest {
  @Test
  void letsInAtMostItsNumberAtOnce() throws Exception {
    DeviceGate gate = new DeviceGate(2);
    AtomicInteger inside = new AtomicInteger();
    AtomicInteger most = new AtomicInteger();
    ExecutorService pool = Executors.newFixedThreadPool(6);
    try {
      List<Future<?>> all = new ArrayList<>();
      for (int i = 0; i < 24; i++) {
        all.add(pool.submit(() -> {
          gate.enter();
          try {
            most.accumulateAndGet(inside.incrementAndGet(), Math::max);
            Thread.sleep(2);
            inside.decrementAndGet();
          } finally {
            gate.exit();
          }
          return null;
        }));
      }
      for (Future<?> f : all) {
        f.get(30, TimeUnit.SECONDS);
      }
    } finally {
      pool.shutdownNow();
    }
    assertEquals(2, most.get(), "two at once, never three (six threads tried)");
    assertThrows(IllegalArgumentException.class, () -> new DeviceGate(0));
  }

  @Test
  void overlappingKernelsCountOnceInTheBusyTime() throws Exception {
    DeviceGate gate = new DeviceGate(2);
    CyclicBarrier bothIn = new CyclicBarrier(2);
    ExecutorService pool = Executors.newFixedThreadPool(2);
    try {
      List<Future<Long>> inside = new ArrayList<>();
      for (int i = 0; i < 2; i++) {
        inside.add(pool.submit(() -> {
          gate.enter();
          long t0 = System.nanoTime();
          long t;
          try {
            bothIn.await(); // both are in before either leaves: at least 50 ms together
            Thread.sleep(50);
          } finally {
            t = System.nanoTime() - t0;
            gate.exit();
          }
          return t;
        }));
      }
      long a = inside.get(0).get(30, TimeUnit.SECONDS);
      long b = inside.get(1).get(30, TimeUnit.SECONDS);
      long busy = gate.busyNanos();
      assertTrue(busy >= Math.max(a, b) - 1_000_000, "at least the longer kernel: " + busy + " ns, kernels " + a + " and " + b);
      assertTrue(busy <= a + b - 40_000_000L, "the 50 ms they shared counted once: " + busy + " ns, kernels " + a + " and " + b);
    } finally {
      pool.shutdownNow();
    }
  }
}
