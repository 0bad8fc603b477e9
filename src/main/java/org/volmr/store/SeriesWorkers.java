package org.volmr.store;

import java.io.IOException;
import java.util.Arrays;
import java.util.List;
import java.util.concurrent.ExecutionException;
import java.util.concurrent.ExecutorService;
import java.util.concurrent.Executors;
import java.util.concurrent.Future;
import java.util.concurrent.TimeUnit;
import java.util.concurrent.atomic.AtomicInteger;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;

/**
 * A series' independent timesteps ({@link BrickImporter.Timesteps#independent}) imported several at a time, each as
 * it is imported alone (its own folder, its own files, so the same bytes): timesteps are taken in time order, and
 * after a timestep fails no later one is begun; the earliest failure is thrown once every timestep begun has ended,
 * the one the series imported one at a time fails with (nothing is published: the claim's folder goes with it, and no
 * thread writes into it after). Progress counts every brick written, in any timestep.
 */
final class SeriesWorkers {
  /** Writes timestep {@code t} from {@code src}, checked against timestep 0's {@code geometry}, telling {@code told}. */
  @FunctionalInterface
  interface Writer {
    VolumeMeta write(VolumeSource src, int t, VolumeMeta geometry, BrickImporter.Progress told) throws IOException;
  }

  private final BrickImporter.Timesteps steps;
  private final VolumeSource first;
  private final int threads;
  private final BrickImporter.Progress progress;
  private final VolumeMeta[] metas;
  private final Throwable[] failed;
  private final AtomicInteger next = new AtomicInteger();
  private volatile boolean stop;
  private long bricksDone;
  /** Timestep 0's geometry, which every later one must have. */
  private final VolumeMeta geometry = new VolumeMeta();

  /** The series {@code steps}, timestep 0 opened ({@code first}, closed here), {@code threads} at a time. */
  SeriesWorkers(BrickImporter.Timesteps steps, VolumeSource first, int threads, BrickImporter.Progress progress) {
    this.steps = steps;
    this.first = first;
    this.threads = threads;
    this.progress = progress;
    this.metas = new VolumeMeta[steps.count()];
    this.failed = new Throwable[steps.count()];
    geometry.source = first.name();
    geometry.dims = first.dims();
    geometry.dtype = first.dtype().id();
    geometry.spacing = first.spacing().clone();
    geometry.affine = first.affine();
  }

  /** Writes every timestep with {@code writer}; returns their volume.json contents in time order. */
  List<VolumeMeta> run(Writer writer) throws IOException {
    int n = metas.length;
    BrickImporter.Progress told = (done, total) -> {
      synchronized (this) {
        progress.bricksWritten((int) Math.min(Integer.MAX_VALUE, ++bricksDone), total);
      }
    };
    ExecutorService pool = Executors.newFixedThreadPool(threads, r -> {
      Thread th = new Thread(r, "import-timesteps");
      th.setDaemon(true);
      return th;
    });
    try {
      List<Future<?>> all = new java.util.ArrayList<>();
      for (int w = 0; w < threads; w++) {
        all.add(pool.submit(() -> {
          for (int t = next.getAndIncrement(); t < n && !stop; t = next.getAndIncrement()) {
            try (VolumeSource src = t == 0 ? first : steps.open(t)) {
              metas[t] = writer.write(src, t, geometry, told);
            } catch (Throwable e) {
              failed[t] = e;
              stop = true;
            }
          }
        }));
      }
      for (Future<?> f : all) {
        f.get();
      }
    } catch (InterruptedException e) {
      Thread.currentThread().interrupt();
      throw new java.io.InterruptedIOException("import interrupted");
    } catch (ExecutionException e) {
      throw new IllegalStateException(e.getCause());
    } finally {
      stop = true;
      pool.shutdown();
      awaitQuietly(pool);
    }
    for (int t = 0; t < n; t++) {
      if (failed[t] != null) {
        throw rethrown(failed[t]);
      }
    }
    return Arrays.asList(metas);
  }

  /** Waits until {@code pool}'s tasks have ended (none writes into a folder after it is removed), interrupted or not. */
  private static void awaitQuietly(ExecutorService pool) {
    boolean interrupted = false;
    while (true) {
      try {
        if (pool.awaitTermination(1, TimeUnit.MINUTES)) {
          break;
        }
      } catch (InterruptedException e) {
        interrupted = true;
      }
    }
    if (interrupted) {
      Thread.currentThread().interrupt();
    }
  }

  /** {@code e} as thrown from the importer's own thread: itself where it is an IOException or unchecked. */
  private static IOException rethrown(Throwable e) {
    if (e instanceof RuntimeException) {
      throw (RuntimeException) e;
    }
    if (e instanceof Error) {
      throw (Error) e;
    }
    if (e instanceof IOException) {
      return (IOException) e;
    }
    return new IOException(e.getMessage(), e);
  }
}
