package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.volume.VolumeGenerator.Shape;

class VolumeGeneratorTest {
  @TempDir
  Path dir;

  private static byte[] read(Path f) throws IOException {
    try (VolumeSource src = NrrdReader.open(f)) {
      return VolumeFiles.readAll(src);
    }
  }

  @Test
  void marschnerLobbKnownValues() {
    // z = 1: sin = 1; r = 0: cos(2 pi 6 cos 0) = 1  -> (0 + 0.25 * 2) / 2.5
    assertEquals(0.2, VolumeGenerator.marschnerLobb(0, 0, 1), 1e-12);
    // z = -1: sin = -1 -> (2 + 0.5) / 2.5
    assertEquals(1.0, VolumeGenerator.marschnerLobb(0, 0, -1), 1e-12);
    // origin: (1 + 0.5) / 2.5
    assertEquals(0.6, VolumeGenerator.marschnerLobb(0, 0, 0), 1e-12);
    // r = 1: cos(pi / 2) = 0, cos(0) = 1 -> same as the origin
    assertEquals(0.6, VolumeGenerator.marschnerLobb(0.6, 0.8, 0), 1e-12);
    // r where cos(pi r / 2) = 1/12: the inner cosine is cos(pi) = -1 -> 1 / 2.5
    double r = 2 / Math.PI * Math.acos(1.0 / 12);
    assertEquals(0.4, VolumeGenerator.marschnerLobb(r, 0, 0), 1e-12);
    assertEquals(0.4, VolumeGenerator.marschnerLobb(0, -r, 0), 1e-12);
    // z = 0.5, r = 0: (1 - sin(pi/4) + 0.5) / 2.5
    assertEquals((1.5 - Math.sqrt(0.5)) / 2.5, VolumeGenerator.marschnerLobb(0, 0, 0.5), 1e-12);
  }

  @Test
  void marschnerLobbStaysInTheUnitIntervalAndSpansIt() {
    double min = 1;
    double max = 0;
    for (int i = 0; i <= 80; i++) {
      for (int j = 0; j <= 80; j++) {
        for (int k = 0; k <= 80; k++) {
          double v = VolumeGenerator.marschnerLobb(-1 + i / 40.0, -1 + j / 40.0, -1 + k / 40.0);
          assertTrue(v >= 0 && v <= 1, "value " + v);
          min = Math.min(min, v);
          max = Math.max(max, v);
        }
      }
    }
    assertTrue(min < 0.02, "min " + min);
    assertTrue(max > 0.98, "max " + max);
  }

  @Test
  void coordinatesAreCellCentred() {
    assertEquals(-0.75, VolumeGenerator.coordinate(0, 4), 1e-15);
    assertEquals(0.75, VolumeGenerator.coordinate(3, 4), 1e-15);
    assertEquals(0.0, VolumeGenerator.coordinate(1, 3), 1e-15);
    assertEquals(0.0, VolumeGenerator.coordinate(0, 1), 1e-15);
  }

  @Test
  void generatedMarschnerLobbMatchesTheFormulaPerVoxel() throws IOException {
    int[] dims = {12, 10, 8};
    Path f = dir.resolve("ml.nrrd");
    VolumeGenerator.writeNrrd(Shape.MARSCHNER_LOBB, dims, DType.UINT8, 0, false, f);
    byte[] all = read(f);
    assertEquals(12 * 10 * 8, all.length);
    int[][] probes = {{0, 0, 0}, {11, 9, 7}, {5, 4, 3}, {6, 5, 0}, {3, 8, 6}};
    for (int[] p : probes) {
      double x = -1 + (2.0 * p[0] + 1) / 12;
      double y = -1 + (2.0 * p[1] + 1) / 10;
      double z = -1 + (2.0 * p[2] + 1) / 8;
      double r = Math.hypot(x, y);
      double v = (1 - Math.sin(Math.PI * z / 2) + 0.25 * (1 + Math.cos(12 * Math.PI * Math.cos(Math.PI * r / 2))))
          / 2.5;
      int i = p[0] + 12 * (p[1] + 10 * p[2]);
      assertEquals(Math.round(v * 255), all[i] & 0xff, Arrays.toString(p));
    }
  }

  @Test
  void float32OutputKeepsTheUnscaledValue() throws IOException {
    int[] dims = {5, 5, 5};
    try (VolumeSource src = VolumeGenerator.source(Shape.MARSCHNER_LOBB, dims, DType.FLOAT32, 0)) {
      assertSame(DType.FLOAT32, src.dtype());
      byte[] all = VolumeFiles.readAll(src);
      // voxel (2,2,4): x = y = 0, z = 0.8
      float expected = (float) ((1 - Math.sin(Math.PI * 0.4) + 0.5) / 2.5);
      assertEquals(expected, DType.FLOAT32.get(all, 2 + 5 * (2 + 5 * 4)), 0);
    }
  }

  @Test
  void noiseIsDeterministicPerSeedAndDiffersBetweenSeeds() throws IOException {
    int[] dims = {32, 32, 32};
    Path a = dir.resolve("a.nrrd");
    Path b = dir.resolve("b.nrrd");
    Path c = dir.resolve("c.nrrd");
    VolumeGenerator.writeNrrd(Shape.NOISE, dims, DType.FLOAT32, 42, false, a);
    VolumeGenerator.writeNrrd(Shape.NOISE, dims, DType.FLOAT32, 42, true, b);
    VolumeGenerator.writeNrrd(Shape.NOISE, dims, DType.FLOAT32, 43, false, c);
    byte[] va = read(a);
    assertArrayEquals(va, read(b));
    byte[] vc = read(c);
    assertFalse(Arrays.equals(va, vc));
    int n = 32 * 32 * 32;
    double sum = 0;
    int same = 0;
    for (int i = 0; i < n; i++) {
      double v = DType.FLOAT32.get(va, i);
      assertTrue(v >= 0 && v <= 1, "value " + v);
      sum += v;
      if (v == DType.FLOAT32.get(vc, i)) {
        same++;
      }
    }
    assertEquals(0.5, sum / n, 0.01);
    assertTrue(same < 10, same + " equal voxels between seeds");
    // slices are not copies of one another
    assertFalse(Arrays.equals(Arrays.copyOfRange(va, 0, 4096), Arrays.copyOfRange(va, 4096, 8192)));
  }

  /** The fraction of non-zero voxels of the vessels from {@code seed} at n^3, and their values' range checked. */
  private static double vesselFraction(int n, long seed) {
    int[] dims = {n, n, n};
    double[] v = new double[n * n];
    long nonZero = 0;
    double max = 0;
    for (int z = 0; z < n; z++) {
      VolumeGenerator.sliceValues(Shape.VESSELS, dims, seed, z, v);
      for (double x : v) {
        assertTrue(x >= 0 && x <= 1, "value " + x);
        nonZero += x > 0 ? 1 : 0;
        max = Math.max(max, x);
      }
    }
    assertTrue(max > 0.9, "brightest vessel voxel " + max); // the trunk's axis, peak 1
    return (double) nonZero / ((long) n * n * n);
  }

  @Test
  void vesselsAreAboutOnePercentOfTheVoxelsAtEverySizeAndSeed() {
    for (long seed : new long[] {1, 2, 3}) {
      for (int n : new int[] {64, 128}) {
        double f = vesselFraction(n, seed);
        assertTrue(f > 0.008 && f < 0.013, "seed " + seed + " " + n + "^3: non-zero fraction " + f);
      }
    }
  }

  @Test
  void vesselsAreDeterministicPerSeedAndDifferBetweenSeeds() throws IOException {
    int[] dims = {48, 40, 36};
    Path a = dir.resolve("a.nrrd");
    Path b = dir.resolve("b.nrrd");
    Path c = dir.resolve("c.nrrd");
    VolumeGenerator.writeNrrd(Shape.VESSELS, dims, DType.UINT8, 7, false, a);
    VolumeGenerator.writeNrrd(Shape.VESSELS, dims, DType.UINT8, 7, true, b);
    VolumeGenerator.writeNrrd(Shape.VESSELS, dims, DType.UINT8, 8, false, c);
    byte[] va = read(a);
    assertArrayEquals(va, read(b));
    assertFalse(Arrays.equals(va, read(c)));
    // the corners are background, a voxel reads as the slice gives it
    assertEquals(0, DType.UINT8.get(va, 0));
    for (int i : new int[] {0, 1234, 20000, va.length - 1}) {
      int x = i % 48, y = (i / 48) % 40, z = i / (48 * 40);
      assertEquals(VolumeGenerator.toStored(VolumeGenerator.value(Shape.VESSELS, dims, 7, x, y, z), DType.UINT8),
          DType.UINT8.get(va, i), "voxel " + i);
    }
    assertEquals("generator:vessels(seed=7)", VolumeGenerator.source(Shape.VESSELS, dims, DType.UINT8, 7).name());
  }

  @Test
  void noiseDoesNotDependOnHowItIsSliced() throws IOException {
    int[] dims = {7, 5, 6};
    byte[] whole = new byte[7 * 5 * 6 * 2];
    try (VolumeSource src = VolumeGenerator.source(Shape.NOISE, dims, DType.UINT16, 9)) {
      src.readSlices(6, whole, 0);
    }
    byte[] pieces = new byte[whole.length];
    try (VolumeSource src = VolumeGenerator.source(Shape.NOISE, dims, DType.UINT16, 9)) {
      src.readSlices(1, pieces, 0);
      src.readSlices(3, pieces, 70);
      src.readSlices(2, pieces, 280);
    }
    assertArrayEquals(whole, pieces);
    double[] slice4 = new double[35];
    VolumeGenerator.sliceValues(Shape.NOISE, dims, 9, 4, slice4);
    for (int i = 0; i < 35; i++) {
      assertEquals(Math.round(slice4[i] * 65535), DType.UINT16.get(whole, 4 * 35 + i));
    }
    assertEquals(slice4[3 * 7 + 2], VolumeGenerator.value(Shape.NOISE, dims, 9, 2, 3, 4));
  }

  @Test
  void slicesMadeAheadInParallelBatchesAreEachSlicesOwn() throws IOException {
    // more slices than one batch holds (at most 4 per thread of the common pool), read across the
    // batches' ends in uneven pieces: every slice is what sliceValues makes for its index alone
    int nz = 4 * (java.util.concurrent.ForkJoinPool.getCommonPoolParallelism() + 1) * 2 + 3;
    int[] dims = {9, 7, nz};
    for (Shape shape : new Shape[] {Shape.NOISE, Shape.MARSCHNER_LOBB}) {
      int slice = 9 * 7 * 4;
      byte[] all = new byte[slice * nz];
      try (VolumeSource src = VolumeGenerator.source(shape, dims, DType.FLOAT32, 5)) {
        int z = 0;
        for (int piece = 1; z < nz; piece = piece % 5 + 1) {
          int n = Math.min(piece, nz - z);
          src.readSlices(n, all, z * slice);
          z += n;
        }
      }
      double[] expected = new double[9 * 7];
      for (int z = 0; z < nz; z++) {
        VolumeGenerator.sliceValues(shape, dims, 5, z, expected);
        for (int i = 0; i < expected.length; i++) {
          assertEquals((float) expected[i], DType.FLOAT32.get(all, z * 9 * 7 + i), 0, shape + " slice " + z + " voxel " + i);
        }
      }
    }
  }

  @Test
  void sphereCentreIsTheMaximumAndCornersAreEmpty() throws IOException {
    int[] dims = {9, 5, 7};
    Path f = dir.resolve("s.nrrd");
    VolumeGenerator.writeNrrd(Shape.SPHERE, dims, DType.UINT16, 0, false, f);
    byte[] all = read(f);
    int centre = 4 + 9 * (2 + 5 * 3);
    assertEquals(65535, DType.UINT16.get(all, centre));
    int n = 9 * 5 * 7;
    for (int i = 0; i < n; i++) {
      if (i != centre) {
        assertTrue(DType.UINT16.get(all, i) < 65535, "voxel " + i);
      }
    }
    assertEquals(0, DType.UINT16.get(all, 0));
    assertEquals(0, DType.UINT16.get(all, n - 1));
    // normalised per axis: one step along x (2/9) and along y (2/5)
    assertEquals(Math.round((1 - (2.0 / 9) / 0.8) * 65535), DType.UINT16.get(all, centre + 1));
    assertEquals(Math.round((1 - (2.0 / 5) / 0.8) * 65535), DType.UINT16.get(all, centre + 9));
    // symmetric under x -> n - 1 - x
    assertEquals(DType.UINT16.get(all, centre - 3), DType.UINT16.get(all, centre + 3));
  }

  @Test
  void mapsTheUnitIntervalToEachType() {
    assertEquals(255, VolumeGenerator.toStored(1, DType.UINT8));
    assertEquals(128, VolumeGenerator.toStored(0.5, DType.UINT8));
    assertEquals(127, VolumeGenerator.toStored(1, DType.INT8));
    assertEquals(32767, VolumeGenerator.toStored(1, DType.INT16));
    assertEquals(65535, VolumeGenerator.toStored(1, DType.UINT16));
    assertEquals(4294967295.0, VolumeGenerator.toStored(1, DType.UINT32));
    assertEquals(Integer.MAX_VALUE, VolumeGenerator.toStored(1, DType.INT32));
    assertEquals(0.3, VolumeGenerator.toStored(0.3, DType.FLOAT64));
    assertEquals(0, VolumeGenerator.toStored(-0.2, DType.UINT8));
  }

  @Test
  void parsesShapeNames() {
    assertSame(Shape.SPHERE, Shape.parse("sphere"));
    assertSame(Shape.MARSCHNER_LOBB, Shape.parse("Marschner-Lobb"));
    assertSame(Shape.NOISE, Shape.parse(" noise "));
    assertSame(Shape.VESSELS, Shape.parse("Vessels"));
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> Shape.parse("cube"));
    assertTrue(e.getMessage().contains("'cube'") && e.getMessage().contains("marschner-lobb"), e.getMessage());
  }

  @Test
  void writesAWholeFileOnlyOnSuccess() throws IOException {
    Path f = dir.resolve("big.nrrd");
    assertThrows(IllegalArgumentException.class,
        () -> VolumeGenerator.writeNrrd(Shape.SPHERE, new int[] {4, 4, -1}, DType.UINT8, 0, false, f));
    assertFalse(Files.exists(f));
    assertEquals(0, dir.toFile().list().length);
  }
}
