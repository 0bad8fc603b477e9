package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.stream.Stream;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.Arguments;
import org.junit.jupiter.params.provider.MethodSource;

class NrrdWriterTest {
  @TempDir
  Path dir;

  static Stream<Arguments> dtypesAndEncodings() {
    List<Arguments> a = new ArrayList<>();
    for (DType t : DType.values()) {
      a.add(Arguments.of(t, false));
      a.add(Arguments.of(t, true));
    }
    return a.stream();
  }

  /** A value for voxel i that differs between neighbours and uses the type's extremes. */
  static double pattern(DType t, int i) {
    if (t.isFloat()) {
      return i % 7 == 0 ? -1e30 * (t == DType.FLOAT64 ? 1e200 : 1) : i * 0.37 - 11.5;
    }
    if (i % 11 == 0) {
      return t.max();
    }
    if (i % 13 == 0) {
      return t.min();
    }
    double range = Math.min(t.max() - t.min() + 1, 1e6);
    return t.min() + ((i * 2654435761L) % (long) range);
  }

  static byte[] volume(int[] dims, DType t) {
    int n = dims[0] * dims[1] * dims[2];
    byte[] b = new byte[n * t.bytes()];
    for (int i = 0; i < n; i++) {
      t.put(b, i, pattern(t, i));
    }
    return b;
  }

  static void write(Path file, int[] dims, double[] spacing, DType t, boolean gzip, byte[] all) throws IOException {
    int slice = dims[0] * dims[1] * t.bytes();
    NrrdWriter.write(file, dims, spacing, t, gzip, (z, dst) -> System.arraycopy(all, z * slice, dst, 0, slice));
  }

  @ParameterizedTest(name = "{0} gzip={1}")
  @MethodSource("dtypesAndEncodings")
  void roundTripsEveryTypeAndEncoding(DType t, boolean gzip) throws IOException {
    int[] dims = {5, 4, 3};
    double[] spacing = {0.5, 1.25, 3.0e-3};
    byte[] all = volume(dims, t);
    Path file = dir.resolve("v.nrrd");
    write(file, dims, spacing, t, gzip, all);
    try (VolumeSource src = NrrdReader.open(file)) {
      assertArrayEquals(dims, src.dims());
      assertArrayEquals(spacing, src.spacing());
      assertSame(t, src.dtype());
      byte[] back = VolumeFiles.readAll(src);
      assertArrayEquals(all, back);
      for (int i = 0; i < 60; i++) {
        double expected = t == DType.FLOAT32 ? (float) pattern(t, i) : pattern(t, i);
        assertEquals(expected, t.get(back, i), 0, "voxel " + i);
      }
    }
  }

  @Test
  void writesTheDocumentedHeaderFollowedByRawData() throws IOException {
    int[] dims = {3, 2, 2};
    byte[] all = volume(dims, DType.UINT16);
    Path file = dir.resolve("h.nrrd");
    write(file, dims, new double[] {1, 2, 0.5}, DType.UINT16, false, all);
    byte[] bytes = Files.readAllBytes(file);
    String text = new String(bytes, StandardCharsets.ISO_8859_1);
    int end = text.indexOf("\n\n") + 2;
    String header = text.substring(0, end);
    assertTrue(header.startsWith("NRRD0004\n"), header);
    assertTrue(header.contains("\ntype: unsigned short\n"), header);
    assertTrue(header.contains("\ndimension: 3\n"), header);
    assertTrue(header.contains("\nsizes: 3 2 2\n"), header);
    assertTrue(header.contains("\nspacings: 1.0 2.0 0.5\n"), header);
    assertTrue(header.contains("\nendian: little\n"), header);
    assertTrue(header.contains("\nencoding: raw\n"), header);
    assertEquals(end + all.length, bytes.length);
    assertArrayEquals(all, Arrays.copyOfRange(bytes, end, bytes.length));
  }

  @Test
  void gzipEncodingIsRealGzipAndSmallerForRepetitiveData() throws IOException {
    int[] dims = {64, 64, 8};
    Path raw = dir.resolve("r.nrrd");
    Path gz = dir.resolve("g.nrrd");
    NrrdWriter.write(raw, dims, new double[] {1, 1, 1}, DType.UINT8, false, (z, dst) -> Arrays.fill(dst, (byte) z));
    NrrdWriter.write(gz, dims, new double[] {1, 1, 1}, DType.UINT8, true, (z, dst) -> Arrays.fill(dst, (byte) z));
    byte[] bytes = Files.readAllBytes(gz);
    String text = new String(bytes, StandardCharsets.ISO_8859_1);
    assertTrue(text.contains("\nencoding: gzip\n"));
    int end = text.indexOf("\n\n") + 2;
    assertEquals(0x1f, bytes[end] & 0xff);
    assertEquals(0x8b, bytes[end + 1] & 0xff);
    assertTrue(Files.size(gz) < Files.size(raw) / 10);
    try (VolumeSource a = NrrdReader.open(raw); VolumeSource b = NrrdReader.open(gz)) {
      byte[] all = VolumeFiles.readAll(b);
      assertArrayEquals(VolumeFiles.readAll(a), all);
      assertEquals(7, all[7 * 64 * 64 + 100]);
    }
  }

  @Test
  void failingProducerLeavesNoFileAndNoTemporary() {
    Path file = dir.resolve("fail.nrrd");
    IOException e = assertThrows(IOException.class, () -> NrrdWriter.write(file, new int[] {4, 4, 4},
        new double[] {1, 1, 1}, DType.FLOAT32, true, (z, dst) -> {
          if (z == 2) {
            throw new IOException("producer broke at slice 2");
          }
        }));
    assertEquals("producer broke at slice 2", e.getMessage());
    assertFalse(Files.exists(file));
    assertEquals(0, dir.toFile().list().length, Arrays.toString(dir.toFile().list()));
  }

  @Test
  void failingProducerKeepsAnExistingFileUnchanged() throws IOException {
    Path file = dir.resolve("keep.nrrd");
    NrrdWriter.write(file, new int[] {2, 2, 2}, new double[] {1, 1, 1}, DType.UINT8, false,
        (z, dst) -> Arrays.fill(dst, (byte) 9));
    byte[] before = Files.readAllBytes(file);
    assertThrows(IllegalStateException.class, () -> NrrdWriter.write(file, new int[] {2, 2, 2},
        new double[] {1, 1, 1}, DType.UINT8, false, (z, dst) -> {
          throw new IllegalStateException("boom");
        }));
    assertArrayEquals(before, Files.readAllBytes(file));
    assertEquals(1, dir.toFile().list().length);
  }

  @Test
  void replacesAnExistingFile() throws IOException {
    Path file = dir.resolve("over.nrrd");
    NrrdWriter.write(file, new int[] {2, 2, 2}, new double[] {1, 1, 1}, DType.UINT8, false,
        (z, dst) -> Arrays.fill(dst, (byte) 1));
    NrrdWriter.write(file, new int[] {3, 1, 1}, new double[] {1, 1, 1}, DType.UINT8, false,
        (z, dst) -> Arrays.fill(dst, (byte) 2));
    try (VolumeSource src = NrrdReader.open(file)) {
      assertArrayEquals(new int[] {3, 1, 1}, src.dims());
      assertArrayEquals(new byte[] {2, 2, 2}, VolumeFiles.readAll(src));
    }
  }

  @Test
  void rejectsBadParameters() {
    Path file = dir.resolve("bad.nrrd");
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> NrrdWriter.write(file,
        new int[] {4, 0, 4}, new double[] {1, 1, 1}, DType.UINT8, false, (z, dst) -> { }));
    assertTrue(e.getMessage().contains("bad.nrrd") && e.getMessage().contains("at least 1"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class, () -> NrrdWriter.write(file,
        new int[] {4, 4, 4}, new double[] {1, -1, 1}, DType.UINT8, false, (z, dst) -> { }));
    assertTrue(e.getMessage().contains("spacing"), e.getMessage());
    assertFalse(Files.exists(file));
  }
}
