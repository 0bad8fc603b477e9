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
}
