package org.volmr.store;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * The label map file beside the bricks ({@link VolumeMeta#labelsFile}, written by
 * {@link BrickImporter} for {@code import --labels}): an 8-byte magic, then one record per brick
 * at the offset and with the CRC32C volume.json records for it ({@link BrickInfo#labelsOffset},
 * {@link BrickInfo#labelsCrc32c}). A record is the brick's stored extent (ghosts included, the
 * same voxels as its intensity record) as little-endian unsigned 16-bit labels, x fastest: a
 * second channel of the same bricks. Reads check the record's place and length (from the brick's
 * stored size, never from the file) and, unless turned off ({@link StoreKeys#VERIFY_CHECKSUMS}),
 * its CRC32C; every fault is a {@link VolumeFormatException} naming the file and the brick.
 */
final class LabelsFile extends SideFile {
  /** The file's first bytes. */
  static final byte[] MAGIC = "VOLMRLBL".getBytes(StandardCharsets.US_ASCII);

  private LabelsFile(Opened o, boolean verify) {
    super(o, verify, MAGIC.length);
  }

  /** Bytes of brick {@code info}'s record. */
  static int recordBytes(int[] storedSize) {
    return storedSize[0] * storedSize[1] * storedSize[2] * Short.BYTES;
  }

  /** Opens {@code dir}'s label file, or returns null where the volume has none. */
  static LabelsFile open(Configuration conf, Path dir, VolumeMeta meta, boolean verify) throws IOException {
    if (meta.labelsFile == null) {
      return null;
    }
    Opened o = SideFile.open(conf, dir, meta.labelsFile, "label map file not found (volume.json names it as labelsFile; "
        + "import the volume and its labels again)");
    return checked(new LabelsFile(o, verify), f -> f.header(MAGIC, "a label map file"));
  }

  /** Reads brick {@code info}'s labels into {@code into} (at least its stored voxel count long), checked. */
  void read(BrickInfo info, short[] into) throws IOException {
    int len = recordBytes(info.storedSize);
    byte[] buf = record(info.labelsOffset, len, info.labelsCrc32c,
        "the labels of brick " + info.index + " (offset " + info.labelsOffset + ")");
    for (int v = 0, n = len / 2; v < n; v++) {
      into[v] = (short) ((buf[2 * v] & 0xff) | (buf[2 * v + 1] & 0xff) << 8);
    }
  }
}
