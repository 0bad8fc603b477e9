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
import org.volmr.volume.VolumeFormatException;

/**
 * A file of per-brick records beside bricks.seq ({@link CellRangesFile}, {@link LabelsFile}): a
 * header that starts with a magic, then one record per brick at the offset, of the length and
 * with the CRC32C that volume.json records for it. The one place their bytes are read and checked:
 * the header's magic, each record's place and length (from the brick's stored size, never from the
 * file) and, unless turned off ({@link StoreKeys#VERIFY_CHECKSUMS}), its CRC32C; every fault is a
 * {@link VolumeFormatException} naming the file.
 */
abstract class SideFile implements Closeable {
  /** The file, as messages name it. */
  final String name;
  private final Path file;
  private final boolean verify;
  private final long fileLength;
  private final FSDataInputStream in;
  private final int headerBytes;
  private byte[] buf = new byte[0];
  private final CRC32C crc = new CRC32C();

  /** An opened side file: its stream and length. */
  static final class Opened {
    final Path file;
    final long length;
    final FSDataInputStream in;

    private Opened(Path file, long length, FSDataInputStream in) {
      this.file = file;
      this.length = length;
      this.in = in;
    }
  }

  SideFile(Opened o, boolean verify, int headerBytes) {
    this.file = o.file;
    this.name = o.file.toString();
    this.verify = verify;
    this.fileLength = o.length;
    this.in = o.in;
    this.headerBytes = headerBytes;
  }

  /**
   * Opens {@code dir}'s {@code fileName}; a missing file is one line naming it and {@code notFound}
   * (what volume.json calls it and what to do).
   */
  static Opened open(Configuration conf, Path dir, String fileName, String notFound) throws IOException {
    Path file = new Path(dir, fileName);
    FileSystem fs = file.getFileSystem(conf);
    try {
      long length = fs.getFileStatus(file).getLen();
      return new Opened(file, length, fs.open(file));
    } catch (java.io.FileNotFoundException e) {
      throw new VolumeFormatException(file.toString(), notFound, e);
    }
  }

  /**
   * Runs {@code check} on a just-made side file, closing its stream where the check fails, and
   * returns it.
   */
  static <F extends SideFile> F checked(F f, HeaderCheck<F> check) throws IOException {
    boolean ok = false;
    try {
      check.check(f);
      ok = true;
      return f;
    } finally {
      if (!ok) {
        f.close();
      }
    }
  }

  /** A check of a side file's header. */
  interface HeaderCheck<F> {
    void check(F f) throws IOException;
  }

  /**
   * Reads the header ({@code headerBytes} long), checks that it starts with {@code magic} and returns
   * it; {@code what} names the kind of file in the refusal ({@code a cell ranges file}).
   */
  byte[] header(byte[] magic, String what) throws IOException {
    if (fileLength < headerBytes) {
      throw new VolumeFormatException(name, "is " + fileLength + " bytes, shorter than its " + headerBytes + "-byte header");
    }
    byte[] h = new byte[headerBytes];
    readFully(0, h, headerBytes, "the header");
    if (!Arrays.equals(Arrays.copyOf(h, magic.length), magic)) {
      throw new VolumeFormatException(name, "does not start with " + new String(magic, StandardCharsets.US_ASCII)
          + ": not " + what);
    }
    return h;
  }

  /**
   * Reads the record of {@code len} bytes at {@code offset}, checked against {@code crc32c}, into
   * this file's buffer, which it returns (valid up to {@code len}); {@code at} names the record in
   * messages ({@code the labels of brick 3 (offset 8)}).
   */
  byte[] record(long offset, int len, long crc32c, String at) throws IOException {
    if (offset < headerBytes || offset + len > fileLength) {
      throw new VolumeFormatException(name, at + " lie outside the file: " + len + " bytes from the offset do not fit in "
          + "the file's " + fileLength + " bytes after its header");
    }
    if (buf.length < len) {
      buf = new byte[len];
    }
    readFully(offset, buf, len, at);
    if (verify) {
      crc.reset();
      crc.update(buf, 0, len);
      if (crc.getValue() != crc32c) {
        throw new VolumeFormatException(name, at + " are corrupt: CRC32C " + Long.toHexString(crc.getValue())
            + " but volume.json records " + Long.toHexString(crc32c));
      }
    }
    return buf;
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
