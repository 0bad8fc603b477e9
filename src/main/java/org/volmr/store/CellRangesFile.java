package org.volmr.store;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.CellRanges;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * The cell ranges file beside the bricks ({@link VolumeMeta#cellsFile}, written by
 * {@link BrickImporter}): an 8-byte magic, the cells' edge in voxels (big-endian int), then one
 * record per brick ({@link CellRanges#toBytes}) at the offset and with the CRC32C volume.json
 * records for it. Reads check every byte before they trust it: the header, each record's place and
 * length (from the brick's stored size, never from the file) and, unless turned off
 * ({@link StoreKeys#VERIFY_CHECKSUMS}), its CRC32C; every fault is a {@link VolumeFormatException}
 * naming the file and the brick.
 */
final class CellRangesFile extends SideFile {
  /** The file's first bytes. */
  static final byte[] MAGIC = "VOLMRCEL".getBytes(StandardCharsets.US_ASCII);
  /** Bytes before the first record: the magic and the cells' edge. */
  static final int HEADER_BYTES = MAGIC.length + Integer.BYTES;

  private CellRangesFile(Opened o, boolean verify) {
    super(o, verify, HEADER_BYTES);
  }

  /**
   * Opens {@code dir}'s cell ranges file, or returns null where the volume has none or its cells
   * have another edge than this build's {@link CellRanges#CELL} (then renderers compute them).
   */
  static CellRangesFile open(Configuration conf, Path dir, VolumeMeta meta, boolean verify) throws IOException {
    if (meta.cellsFile == null || meta.cellEdge != CellRanges.CELL) {
      return null;
    }
    Opened o = SideFile.open(conf, dir, meta.cellsFile, "cell ranges file not found (volume.json names it as cellsFile; "
        + "import the volume again to rewrite it)");
    return checked(new CellRangesFile(o, verify), CellRangesFile::checkHeader);
  }

  private void checkHeader() throws IOException {
    byte[] h = header(MAGIC, "a cell ranges file");
    int edge = java.nio.ByteBuffer.wrap(h, MAGIC.length, Integer.BYTES).getInt();
    if (edge != CellRanges.CELL) {
      throw new VolumeFormatException(name, "holds cells of " + edge + " voxels, volume.json says " + CellRanges.CELL);
    }
  }

  /** Reads brick {@code info}'s cell ranges into {@code into}, checked. */
  void read(BrickInfo info, CellRanges into) throws IOException {
    String at = "the cell ranges of brick " + info.index + " (offset " + info.cellsOffset + ")";
    int len = CellRanges.recordBytes(info.storedSize);
    byte[] buf = record(info.cellsOffset, len, info.cellsCrc32c, at);
    try {
      into.fromBytes(buf, 0, len, info.index, info.storedSize);
    } catch (IllegalArgumentException e) {
      throw new VolumeFormatException(name, at + " are corrupt: " + e.getMessage(), e);
    }
  }
}
