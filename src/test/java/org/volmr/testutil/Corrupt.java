package org.volmr.testutil;

import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.io.RandomAccessFile;
import java.nio.file.Files;
import java.nio.file.Path;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/** Damages a bricked volume on the local file system the way a bad disk or a stray write would. */
public final class Corrupt {
  private Corrupt() {}

  /**
   * XORs one byte in the middle of brick {@code b}'s voxels with {@code mask} and removes Hadoop's
   * {@code .crc} side file, so that only VolMR's own CRC32C check can catch the change.
   */
  public static void flipVoxelByte(Path volumeDir, VolumeMeta meta, BrickInfo b, int mask) throws IOException {
    // a record is: sync mark (maybe, 20 bytes), lengths and key (12), brick header (21), voxels
    assertTrue(b.length / 2 > 60, "the middle of brick " + b.index + "'s record lies in its voxels");
    try (RandomAccessFile f = new RandomAccessFile(volumeDir.resolve(meta.bricksFile).toFile(), "rw")) {
      long at = b.offset + b.length / 2;
      f.seek(at);
      int v = f.read();
      f.seek(at);
      f.write(v ^ mask);
    }
    Files.deleteIfExists(volumeDir.resolve("." + meta.bricksFile + ".crc"));
  }

  /**
   * Overwrites brick {@code b}'s SequenceFile record length (after the sync mark, when one comes
   * first) with {@code length} and removes the {@code .crc} side file, as a stray write in the
   * record header would; returns the position of the length field.
   */
  public static long setRecordLength(Path volumeDir, VolumeMeta meta, BrickInfo b, int length) throws IOException {
    long at;
    try (RandomAccessFile f = new RandomAccessFile(volumeDir.resolve(meta.bricksFile).toFile(), "rw")) {
      f.seek(b.offset);
      at = f.readInt() == -1 ? b.offset + 20 : b.offset;
      f.seek(at);
      f.writeInt(length);
    }
    Files.deleteIfExists(volumeDir.resolve("." + meta.bricksFile + ".crc"));
    return at;
  }

  /**
   * XORs the byte at {@code at} of {@code file} with {@code mask} and leaves Hadoop's {@code .crc}
   * side file as it was, so that the local file system's checksum catches the change first.
   */
  public static void flipByteKeepingCrc(Path file, long at, int mask) throws IOException {
    try (RandomAccessFile f = new RandomAccessFile(file.toFile(), "rw")) {
      f.seek(at);
      int v = f.read();
      f.seek(at);
      f.write(v ^ mask);
    }
  }
}
