package org.volmr.store;

import java.io.Closeable;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.util.Arrays;
import java.util.zip.CRC32C;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.ChecksumException;
import org.apache.hadoop.fs.FSDataInputStream;
import org.apache.hadoop.fs.FileSystem;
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
final class CellRangesFile implements Closeable {
  /** The file's first bytes. */
  static final byte[] MAGIC = "VOLMRCEL".getBytes(StandardCharsets.US_ASCII);
  /** Bytes before the first record: the magic and the cells' edge. */
  static final int HEADER_BYTES = MAGIC.length + Integer.BYTES;

  private final String name;
  private final Path file;
  private final boolean verify;
  private final long fileLength;
  private final FSDataInputStream in;
  private byte[] buf = new byte[0];
  private final CRC32C crc = new CRC32C();

  private CellRangesFile(Path file, boolean verify, long fileLength, FSDataInputStream in) {
    this.file = file;
    this.name = file.toString();
    this.verify = verify;
    this.fileLength = fileLength;
    this.in = in;
  }

  /**
   * Opens {@code dir}'s cell ranges file, or returns null where the volume has none or its cells
   * have another edge than this build's {@link CellRanges#CELL} (then renderers compute them).
   */
  static CellRangesFile open(Configuration conf, Path dir, VolumeMeta meta, boolean verify) throws IOException {
    if (meta.cellsFile == null || meta.cellEdge != CellRanges.CELL) {
      return null;
    }
    Path file = new Path(dir, meta.cellsFile);
    FileSystem fs = file.getFileSystem(conf);
    long length;
    FSDataInputStream in;
    try {
      length = fs.getFileStatus(file).getLen();
      in = fs.open(file);
    } catch (java.io.FileNotFoundException e) {
      throw new VolumeFormatException(file.toString(), "cell ranges file not found (volume.json names it as cellsFile; "
          + "import the volume again to rewrite it)", e);
    }
    CellRangesFile f = new CellRangesFile(file, verify, length, in);
    boolean ok = false;
    try {
      f.checkHeader();
      ok = true;
      return f;
    } finally {
      if (!ok) {
        in.close();
      }
    }
  }

  private void checkHeader() throws IOException {
    if (fileLength < HEADER_BYTES) {
      throw new VolumeFormatException(name, "is " + fileLength + " bytes, shorter than its " + HEADER_BYTES + "-byte header");
    }
    byte[] h = new byte[HEADER_BYTES];
    readFully(0, h, HEADER_BYTES, "the header");
    if (!Arrays.equals(Arrays.copyOf(h, MAGIC.length), MAGIC)) {
      throw new VolumeFormatException(name, "does not start with " + new String(MAGIC, StandardCharsets.US_ASCII)
          + ": not a cell ranges file");
    }
    int edge = java.nio.ByteBuffer.wrap(h, MAGIC.length, Integer.BYTES).getInt();
    if (edge != CellRanges.CELL) {
      throw new VolumeFormatException(name, "holds cells of " + edge + " voxels, volume.json says " + CellRanges.CELL);
    }
  }

  /** Reads brick {@code info}'s cell ranges into {@code into}, checked. */
  void read(BrickInfo info, CellRanges into) throws IOException {
    String at = "the cell ranges of brick " + info.index + " (offset " + info.cellsOffset + ")";
    int len = CellRanges.recordBytes(info.storedSize);
    if (info.cellsOffset < HEADER_BYTES || info.cellsOffset + len > fileLength) {
      throw new VolumeFormatException(name, at + " lie outside the file: " + len + " bytes from the offset do not fit in "
          + "the file's " + fileLength + " bytes after its header");
    }
    if (buf.length < len) {
      buf = new byte[len];
    }
    readFully(info.cellsOffset, buf, len, at);
    if (verify) {
      crc.reset();
      crc.update(buf, 0, len);
      if (crc.getValue() != info.cellsCrc32c) {
        throw new VolumeFormatException(name, at + " are corrupt: CRC32C " + Long.toHexString(crc.getValue())
            + " but volume.json records " + Long.toHexString(info.cellsCrc32c));
      }
    }
    try {
      into.fromBytes(buf, 0, len, info.index, info.storedSize);
    } catch (IllegalArgumentException e) {
      throw new VolumeFormatException(name, at + " are corrupt: " + e.getMessage(), e);
    }
  }

  private void readFully(long pos, byte[] b, int len, String what) throws IOException {
    try {
      in.readFully(pos, b, 0, len);
    } catch (ChecksumException e) {
      throw new VolumeFormatException(name, what + ": Hadoop's checksum (." + file.getName() + ".crc) fails at byte "
          + e.getPos(), e);
    } catch (java.io.EOFException e) {
      throw new VolumeFormatException(name, what + ": the file ends inside it", e);
    } catch (java.io.FileNotFoundException e) {
      throw BrickReader.removed(name, what, e);
    }
  }

  @Override
  public void close() throws IOException {
    in.close();
  }
}
