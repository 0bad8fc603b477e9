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
import org.volmr.volume.VolumeFormatException;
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
final class LabelsFile implements Closeable {
  /** The file's first bytes. */
  static final byte[] MAGIC = "VOLMRLBL".getBytes(StandardCharsets.US_ASCII);

  private final String name;
  private final Path file;
  private final boolean verify;
  private final long fileLength;
  private final FSDataInputStream in;
  private byte[] buf = new byte[0];
  private final CRC32C crc = new CRC32C();

  private LabelsFile(Path file, boolean verify, long fileLength, FSDataInputStream in) {
    this.file = file;
    this.name = file.toString();
    this.verify = verify;
    this.fileLength = fileLength;
    this.in = in;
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
    Path file = new Path(dir, meta.labelsFile);
    FileSystem fs = file.getFileSystem(conf);
    long length;
    FSDataInputStream in;
    try {
      length = fs.getFileStatus(file).getLen();
      in = fs.open(file);
    } catch (java.io.FileNotFoundException e) {
      throw new VolumeFormatException(file.toString(), "label map file not found (volume.json names it as labelsFile; "
          + "import the volume and its labels again)", e);
    }
    LabelsFile f = new LabelsFile(file, verify, length, in);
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
    if (fileLength < MAGIC.length) {
      throw new VolumeFormatException(name, "is " + fileLength + " bytes, shorter than its " + MAGIC.length + "-byte header");
    }
    byte[] h = new byte[MAGIC.length];
    readFully(0, h, h.length, "the header");
    if (!Arrays.equals(h, MAGIC)) {
      throw new VolumeFormatException(name, "does not start with " + new String(MAGIC, StandardCharsets.US_ASCII)
          + ": not a label map file");
    }
  }

  /** Reads brick {@code info}'s labels into {@code into} (at least its stored voxel count long), checked. */
  void read(BrickInfo info, short[] into) throws IOException {
    String at = "the labels of brick " + info.index + " (offset " + info.labelsOffset + ")";
    int len = recordBytes(info.storedSize);
    long off = info.labelsOffset;
    if (off < MAGIC.length || off + len > fileLength) {
      throw new VolumeFormatException(name, at + " lie outside the file: " + len + " bytes from the offset do not fit in "
          + "the file's " + fileLength + " bytes after its header");
    }
    if (buf.length < len) {
      buf = new byte[len];
    }
    readFully(off, buf, len, at);
    if (verify) {
      crc.reset();
      crc.update(buf, 0, len);
      if (crc.getValue() != info.labelsCrc32c) {
        throw new VolumeFormatException(name, at + " are corrupt: CRC32C " + Long.toHexString(crc.getValue())
            + " but volume.json records " + Long.toHexString(info.labelsCrc32c));
      }
    }
    for (int v = 0, n = len / 2; v < n; v++) {
      into[v] = (short) ((buf[2 * v] & 0xff) | (buf[2 * v + 1] & 0xff) << 8);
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
