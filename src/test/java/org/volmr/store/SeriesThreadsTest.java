package org.volmr.store;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Files;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ArraySource;
import org.volmr.volume.Affine;
import org.volmr.volume.BrickOrder;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeSource;

/**
 * A series' timesteps imported several at once fail as the series imported one at a time fails: the earliest bad
 * timestep's error, naming its file and what is wrong, however much sooner a later one fails, and nothing written;
 * and how many are imported at once is bounded by the cores and the heap.
 */
class SeriesThreadsTest {
  @TempDir
  java.nio.file.Path tmp;

  private final Configuration conf = new Configuration();
  private static final int[] DIMS = {12, 10, 9};

  /** A source of {@code inner}'s voxels named {@code name}. */
  private static VolumeSource named(String name, ArraySource inner) {
    return new VolumeSource() {
      @Override
      public int[] dims() {
        return inner.dims();
      }

      @Override
      public double[] spacing() {
        return inner.spacing();
      }

      @Override
      public DType dtype() {
        return inner.dtype();
      }

      @Override
      public Affine affine() {
        return inner.affine();
      }

      @Override
      public String name() {
        return name;
      }

      @Override
      public void readSlices(int nz, byte[] dst, int offset) throws IOException {
        inner.readSlices(nz, dst, offset);
      }

      @Override
      public void close() {}
    };
  }

  /**
   * Six timesteps of {@link #DIMS}: timestep {@code badDims} with one slice fewer (refused when it is opened), timestep
   * {@code nan} with a NaN in its last voxel (refused once all its other voxels are read).
   */
  private static BrickImporter.Timesteps series(int badDims, int nan) {
    return new BrickImporter.Timesteps() {
      @Override
      public int count() {
        return 6;
      }

      @Override
      public VolumeSource open(int t) {
        int[] d = t == badDims ? new int[] {DIMS[0], DIMS[1], DIMS[2] - 1} : DIMS;
        ArraySource a = ArraySource.randomFloat(d, new double[] {1, 1, 1}, t, 0, 1);
        if (t == nan) {
          DType.FLOAT32.put(a.bytes(), d[0] * d[1] * d[2] - 1, Double.NaN);
        }
        return named("t" + t + ".nrrd", a);
      }

      @Override
      public boolean independent() {
        return true;
      }
    };
  }

  private String failure(int threads, int badDims, int nan, String out) throws IOException {
    Path dir = new Path(tmp.resolve(out).toUri());
    IOException e = assertThrows(IOException.class, () -> new BrickImporter(conf).withBrickOrder(BrickOrder.MORTON)
        .withThreads(threads).importSeries(series(badDims, nan), new int[] {4, 4, 4}, 2, dir, 1, 0, null));
    assertFalse(Files.exists(tmp.resolve(out)), out + " written");
    try (var left = Files.list(tmp)) {
      assertTrue(left.noneMatch(p -> p.getFileName().toString().startsWith("." + out)), "temporary folder left of " + out);
    }
    return e.getMessage();
  }

  @Test
  void theEarliestBadTimestepsErrorIsThrownAndNothingIsWritten() throws IOException {
    // timestep 2's dims are refused at once, timestep 4's NaN only at its end
    String serial = failure(1, 2, 4, "a1");
    assertTrue(serial.contains("t2.nrrd") && serial.contains("dims 12,10,8"), serial);
    assertEquals(serial, failure(3, 2, 4, "a3"));
    // timestep 1's NaN comes after timestep 3's refusal, which a thread reaches first: timestep 1's is the error
    String late = failure(1, 3, 1, "b1");
    assertTrue(late.contains("t1.nrrd") && late.contains("NaN") && late.contains("(11,9,8)"), late);
    for (int threads : new int[] {2, 3, 6}) {
      assertEquals(late, failure(threads, 3, 1, "b" + threads + "x"));
    }
    // a failing timestep 0 stops the series as it does alone
    String zero = failure(4, 5, 0, "c4");
    assertTrue(zero.contains("t0.nrrd") && zero.contains("NaN"), zero);
    assertEquals(zero, failure(1, 5, 0, "c1"));
  }

  @Test
  void timestepsAtOnceAreBoundedByCoresHeapAndCount() {
    int cores = Runtime.getRuntime().availableProcessors();
    long heap = Runtime.getRuntime().maxMemory();
    assertEquals(Math.min(4, cores), BrickImporter.timestepThreads(100, 1 << 20));
    assertEquals(1, BrickImporter.timestepThreads(1, 1 << 20));
    assertEquals(Math.min(2, cores), BrickImporter.timestepThreads(2, 1 << 20));
    // no more than a quarter of the heap: one timestep's layer of that size, one at a time
    assertEquals(1, BrickImporter.timestepThreads(100, heap / 4));
    assertEquals(1, BrickImporter.timestepThreads(100, heap));
    assertTrue(BrickImporter.timestepThreads(100, heap / 8) <= 2);
    assertThrows(IllegalArgumentException.class, () -> new BrickImporter(conf).withThreads(0));
  }
}
