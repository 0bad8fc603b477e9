package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.file.Files;
import java.nio.file.Path;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

class RawReaderTest {
  @TempDir
  Path dir;

  @Test
  void sizeMismatchNamesBothByteCounts() throws IOException {
    Path f = dir.resolve("v.raw");
    Files.write(f, new byte[1000]);
    VolumeFormatException e = assertThrows(VolumeFormatException.class,
        () -> RawReader.open(f, new int[] {8, 8, 8}, DType.UINT16, null, false));
    assertEquals(f + ": dims 8,8,8 as dtype uint16 need 1024 bytes but the file has 1000 bytes", e.getMessage());
    Files.write(f, new byte[1025]);
    e = assertThrows(VolumeFormatException.class,
        () -> RawReader.open(f, new int[] {8, 8, 8}, DType.UINT16, null, false));
    assertTrue(e.getMessage().contains("1024 bytes") && e.getMessage().contains("1025 bytes"), e.getMessage());
  }

  @Test
  void readsLittleEndianFloatsWithSpacing() throws IOException {
    ByteBuffer b = ByteBuffer.allocate(4 * 6).order(ByteOrder.LITTLE_ENDIAN);
    for (int i = 0; i < 6; i++) {
      b.putFloat(i * 1.5f - 2);
    }
    Path f = dir.resolve("f.raw");
    Files.write(f, b.array());
    try (VolumeSource src = RawReader.open(f, new int[] {1, 2, 3}, DType.FLOAT32, new double[] {2, 3, 4}, false)) {
      assertSame(DType.FLOAT32, src.dtype());
      assertArrayEquals(new int[] {1, 2, 3}, src.dims());
      assertArrayEquals(new double[] {2, 3, 4}, src.spacing());
      byte[] all = VolumeFiles.readAll(src);
      assertArrayEquals(b.array(), all);
      assertEquals(5.5, DType.FLOAT32.get(all, 5));
    }
  }

  @Test
  void convertsBigEndianAndDefaultsSpacing() throws IOException {
    ByteBuffer b = ByteBuffer.allocate(4 * 4).order(ByteOrder.BIG_ENDIAN);
    b.putInt(-1).putInt(0x01020304).putInt(Integer.MIN_VALUE).putInt(5);
    Path f = dir.resolve("be.raw");
    Files.write(f, b.array());
    try (VolumeSource src = RawReader.open(f, new int[] {2, 2, 1}, DType.UINT32, null, true)) {
      assertArrayEquals(new double[] {1, 1, 1}, src.spacing());
      byte[] all = VolumeFiles.readAll(src);
      assertEquals(4294967295.0, DType.UINT32.get(all, 0));
      assertEquals(0x01020304, DType.UINT32.get(all, 1));
      assertEquals(2147483648.0, DType.UINT32.get(all, 2));
      assertEquals(5, DType.UINT32.get(all, 3));
    }
  }

  @Test
  void rejectsBadParametersAndNamesMissingFiles() throws IOException {
    Path f = dir.resolve("p.raw");
    Files.write(f, new byte[8]);
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> RawReader.open(f, new int[] {2, 4}, DType.UINT8, null, false));
    assertTrue(e.getMessage().contains("three"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class,
        () -> RawReader.open(f, new int[] {2, 2, 2}, DType.UINT8, new double[] {1, 0, 1}, false));
    assertTrue(e.getMessage().contains("spacing"), e.getMessage());
    Path missing = dir.resolve("gone.raw");
    IOException io = assertThrows(IOException.class,
        () -> RawReader.open(missing, new int[] {2, 2, 2}, DType.UINT8, null, false));
    assertTrue(io.getMessage().contains(missing.toString()) && io.getMessage().contains("not found"),
        io.getMessage());
  }

  @Test
  void unreadableFilesSayWhyAndWhatToDo() throws IOException {
    Path f = dir.resolve("secret.raw");
    String denied = RawReader.unreadable(f, new java.nio.file.AccessDeniedException(f.toString())).getMessage();
    assertEquals(f + ": permission denied; make the file readable (chmod u+r) or run as a user who may read it", denied);
    Path plain = Files.write(dir.resolve("plain"), new byte[1]);
    Path under = plain.resolve("x.raw");
    IOException e = assertThrows(IOException.class, () -> RawReader.open(under, new int[] {1, 1, 1}, DType.UINT8, null, false));
    assertEquals(under + ": cannot be read (not a directory); check the file", e.getMessage());
    Path folder = Files.createDirectories(dir.resolve("folder.raw"));
    e = assertThrows(IOException.class, () -> RawReader.open(folder, new int[] {1, 1, 1}, DType.UINT8, null, false));
    assertTrue(e.getMessage().startsWith(folder + ": is a directory, not a volume file; name the file itself"), e.getMessage());
    Path gone = dir.resolve("gone.raw");
    e = assertThrows(IOException.class, () -> RawReader.open(gone, new int[] {1, 1, 1}, DType.UINT8, null, false));
    assertEquals(gone + ": file not found; check the name and the folder", e.getMessage());
  }

  @Test
  void spacingMeetsTheOneRule() throws IOException {
    Path f = Files.write(dir.resolve("one.raw"), new byte[1]);
    for (double[] bad : new double[][] {{1, 1, 1e-6}, {1, 0, 1}, {1, Double.NaN, 1}, {1e13, 1e13, 1e13}}) {
      IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
          () -> RawReader.open(f, new int[] {1, 1, 1}, DType.UINT8, bad, false));
      assertTrue(e.getMessage().startsWith(f + ": spacing ") && e.getMessage().equals(f + ": spacing " + Spacing.list(bad)
          + ": " + Spacing.fault(bad)), e.getMessage());
    }
    // at the bound: accepted
    RawReader.open(f, new int[] {1, 1, 1}, DType.UINT8, new double[] {1e-2, 1, 1e2}, false).close();
  }
}
