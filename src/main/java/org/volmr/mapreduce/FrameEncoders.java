package org.volmr.mapreduce;

import java.io.IOException;
import java.util.ArrayDeque;
import java.util.concurrent.ExecutionException;
import java.util.concurrent.ExecutorService;
import java.util.concurrent.Executors;
import java.util.concurrent.Future;
import org.volmr.image.FrameWriter;

/**
 * Frames written on {@code threads} encoder threads through one {@link FrameWriter}, at most
 * {@code threads} frames waiting or being written at once (so memory holds about that many raw
 * frames besides the caller's): the client's parallel assembly and a reducer that writes its own
 * frames ({@link FrameFlow}) both hand frames here. Each frame is written by the same code as when
 * streamed, so its files are the same bytes. The first failure is thrown by the call that waits
 * for it; {@link #close} without {@link #finish} cancels what is left.
 */
final class FrameEncoders implements AutoCloseable {
  private final FrameWriter writer;
  private final int threads;
  private final ExecutorService pool;
  private final ArrayDeque<Future<?>> inFlight = new ArrayDeque<>();

  FrameEncoders(FrameWriter writer, int threads) {
    this.writer = writer;
    this.threads = Math.max(1, threads);
    this.pool = Executors.newFixedThreadPool(this.threads, r -> {
      Thread t = new Thread(r, "volmr-frame-writer");
      t.setDaemon(true);
      return t;
    });
  }

  /** Hands frame {@code frame}'s raw pixels to an encoder, first waiting while {@code threads} frames are in flight. */
  void write(int frame, float[] raw, int w, int h) throws IOException {
    inFlight.add(pool.submit(() -> {
      writer.write(frame, raw, w, h);
      return null;
    }));
    while (inFlight.size() >= threads) {
      await(inFlight.poll());
    }
  }

  /** Waits until every frame handed over is written. */
  void finish() throws IOException {
    while (!inFlight.isEmpty()) {
      await(inFlight.poll());
    }
  }

  /** Cancels the frames not yet written and stops the threads. */
  @Override
  public void close() {
    for (Future<?> f : inFlight) {
      f.cancel(true);
    }
    inFlight.clear();
    pool.shutdownNow();
  }

  private static void await(Future<?> f) throws IOException {
    try {
      f.get();
    } catch (InterruptedException e) {
      Thread.currentThread().interrupt();
      throw new java.io.InterruptedIOException("interrupted while writing frames");
    } catch (ExecutionException e) {
      Throwable c = e.getCause();
      if (c instanceof IOException io) {
        throw io;
      }
      if (c instanceof RuntimeException re) {
        throw re;
      }
      if (c instanceof Error er) {
        throw er;
      }
      throw new IOException(c);
    }
  }
}
