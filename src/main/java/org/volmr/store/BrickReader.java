package org.volmr.store;

import java.io.Closeable;
import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.ChecksumException;
import org.apache.hadoop.fs.FSDataInputStream;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.IntWritable;
import org.apache.hadoop.io.SequenceFile;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * The one reader of {@code bricks.seq}: reads a brick by its index (seeking to the offset
 * volume.json records) and checks every byte of the record before it allocates anything for it:
 * the record's offset and end against the file's length, its record and key lengths against the
 * size volume.json's brick geometry gives (stored dims x dtype), then the record itself (index,
 * stored size) and, unless turned off ({@link StoreKeys#VERIFY_CHECKSUMS}), its CRC32C. A corrupt
 * length therefore fails at once instead of making Hadoop's SequenceFile.Reader allocate what it
 * says; a failed Hadoop checksum ({@code .crc}) is reported naming the brick. Every fault is a
 * {@link VolumeFormatException} naming the file and the brick. Where the volume stores cell ranges
 * beside the bricks ({@link CellRangesFile}), each brick comes with its own ({@link Brick#cells()}),
 * as checked, and so its labels where the volume has a label map ({@link LabelsFile}, {@link Brick#labels()}).
 * The brick object is reused from one read to the next.
 */
public final class BrickReader implements Closeable {
  /** SequenceFile's escape before a sync mark, in place of a record length. */
  private static final int SYNC_ESCAPE = -1;
  /** Bytes of a sync mark after its escape. */
  private static final int SYNC_HASH_BYTES = 16;
  /** A serialised IntWritable key. */
  private static final int KEY_BYTES = 4;
  /** A BrickRecord's header before its voxels: index, dtype code, 3 dims, byte count. */
  private static final int RECORD_HEADER_BYTES = 4 + 1 + 3 * 4 + 4;

  private final VolumeMeta meta;
  private final Path file;
  private final String name;
  private final boolean verify;
  private final long fileLength;
  private final FSDataInputStream in;
  private final SequenceFile.Reader reader;
  private final IntWritable fileKey = new IntWritable();
  private final BrickRecord record;
  /** The volume's stored cell ranges, read with each brick; null where it has none. */
  private final CellRangesFile cells;
  /** The volume's label map, read with each brick; null where it has none. */
  private LabelsFile labels;
  private long bricksRead;

  /** Opens {@code dir}'s bricks file, checking CRC32C as the configuration says. */
  public BrickReader(Configuration conf, Path dir, VolumeMeta meta) throws IOException {
    this(conf, dir, meta, new Brick());
  }

  /** As above, reading into {@code into}. */
  public BrickReader(Configuration conf, Path dir, VolumeMeta meta, Brick into) throws IOException {
    this.meta = meta;
    this.file = new Path(dir, meta.bricksFile);
    this.name = file.toString();
    this.verify = StoreKeys.VERIFY_CHECKSUMS.getBoolean(conf::get);
    // made before the reader opens the file: loading BrickRecord registers the old value class name
    this.record = new BrickRecord(into);
    FileSystem fs = file.getFileSystem(conf);
    try {
      this.fileLength = fs.getFileStatus(file).getLen();
      this.in = fs.open(file);
    } catch (java.io.FileNotFoundException e) {
      throw new VolumeFormatException(name, "bricks file not found (volume.json lists " + meta.bricks.size()
          + " bricks)", e);
    }
    SequenceFile.Reader r = null;
    try {
      r = new SequenceFile.Reader(conf, SequenceFile.Reader.stream(in), SequenceFile.Reader.length(fileLength));
    } catch (ChecksumException e) {
      throw new VolumeFormatException(name, "header is corrupt: Hadoop's checksum (." + file.getName()
          + ".crc) fails at byte " + e.getPos(), e);
    } catch (IOException | RuntimeException e) {
      throw new VolumeFormatException(name, "header is corrupt (not a readable bricks file: " + headerFault(e)
          + "); import the volume again", e);
    } finally {
      if (r == null) {
        in.close();
      }
    }
    this.reader = r;
    boolean opened = false;
    CellRangesFile c = null;
    try {
      c = CellRangesFile.open(conf, dir, meta, verify);
      this.labels = LabelsFile.open(conf, dir, meta, verify);
      opened = true;
    } finally {
      if (!opened) {
        // the cell ranges or labels failed: close the files before the exception leaves
        if (c != null) {
          c.close();
        }
        closeQuietly();
      }
    }
    this.cells = c;
  }

  private void closeQuietly() {
    try {
      reader.close();
    } catch (IOException ignored) {
      // the failure on its way out says what went wrong
    }
    try {
      in.close();
    } catch (IOException ignored) {
      // as above
    }
  }

  /**
   * A volume file that existed when the command opened it and is gone when a read reopens it (the local file
   * system's checksummed reads reopen it, HDFS reads reopen blocks): the directory was removed or moved meanwhile.
   */
  static VolumeFormatException removed(String file, String what, java.io.FileNotFoundException e) {
    return new VolumeFormatException(file, "no longer exists (reading " + what + "): the volume directory was removed or "
        + "moved while this command ran; restore it, or import the volume again, and rerun", e);
  }

  /**
   * Reads no labels from here on, for renders that do not use them ({@code Scene#readsLabels});
   * returns this.
   */
  public BrickReader withoutLabels() throws IOException {
    if (labels != null) {
      LabelsFile l = labels;
      labels = null;
      l.close();
    }
    return this;
  }

  /** The bricks file. */
  public Path file() {
    return file;
  }

  /** Reads brick {@code index}, checked; the returned object is reused by the next read. */
  public Brick read(int index) throws IOException {
    BrickInfo info = meta.bricks.get(index);
    String at = "brick " + index + " (offset " + info.offset + ")";
    try {
      checkRecordFrame(info, at);
      record.expect(meta.dataType(), info.storedSize);
      reader.seek(info.offset);
      if (!reader.next(fileKey, record)) {
        throw new VolumeFormatException(name, at + " missing: the file ends at its offset");
      }
    } catch (VolumeFormatException e) {
      throw e;
    } catch (ChecksumException e) {
      throw new VolumeFormatException(name, at + " is corrupt: Hadoop's checksum (." + file.getName()
          + ".crc) fails at byte " + e.getPos(), e);
    } catch (java.io.EOFException e) {
      throw new VolumeFormatException(name, at + " is corrupt: the file ends inside its record", e);
    } catch (java.io.FileNotFoundException e) {
      throw removed(name, at, e);
    } catch (IOException e) {
      throw new VolumeFormatException(name, at + " is corrupt: " + oneLine(e), e);
    }
    Brick b = record.get();
    if (fileKey.get() != index || b.index() != index) {
      throw new VolumeFormatException(name, "offset " + info.offset + " holds brick " + fileKey.get()
          + ", volume.json says brick " + index);
    }
    int[] d = b.dims();
    if (d[0] != info.storedSize[0] || d[1] != info.storedSize[1] || d[2] != info.storedSize[2]) {
      throw new VolumeFormatException(name, "brick " + index + " is " + d[0] + "x" + d[1] + "x" + d[2]
          + ", volume.json says " + info.storedSize[0] + "x" + info.storedSize[1] + "x" + info.storedSize[2]);
    }
    if (b.dtype() != meta.dataType()) {
      throw new VolumeFormatException(name, "brick " + index + " holds " + b.dtype().id() + " voxels, volume.json says "
          + meta.dtype);
    }
    if (verify) {
      long crc = b.crc32c();
      if (crc != info.crc32c) {
        throw new VolumeFormatException(name, "brick " + index + " is corrupt: CRC32C "
            + Long.toHexString(crc) + " but volume.json records " + Long.toHexString(info.crc32c));
      }
    }
    if (cells != null) {
      cells.read(info, b.cellsToFill());
      b.cellsRead();
    }
    if (labels != null) {
      labels.read(info, b.labelsToFill());
      b.labelsRead();
    }
    bricksRead++;
    return b;
  }

  /**
   * Checks the record at {@code info.offset} before SequenceFile.Reader reads it (it allocates the
   * record length it finds): offset and end inside the file, an optional sync mark, then the record
   * and key lengths a brick of volume.json's stored size and dtype has.
   */
  private void checkRecordFrame(BrickInfo info, String at) throws IOException {
    if (info.offset < 0 || info.offset + 2L * Integer.BYTES > fileLength || info.offset + info.length > fileLength) {
      throw new VolumeFormatException(name, at + " lies outside the file: its record of " + info.length
          + " bytes does not fit in the file's " + fileLength + " bytes");
    }
    int[] s = info.storedSize;
    DType dtype = meta.dataType();
    long voxelBytes = Brick.bytesFor(dtype, s);
    long expected = KEY_BYTES + RECORD_HEADER_BYTES + voxelBytes;
    String geometry = s[0] + "x" + s[1] + "x" + s[2] + " " + dtype.id() + " = " + voxelBytes + " bytes";
    in.seek(info.offset);
    long pos = info.offset;
    int recordLength = in.readInt();
    pos += Integer.BYTES;
    if (recordLength == SYNC_ESCAPE) {
      in.readFully(new byte[SYNC_HASH_BYTES]);
      recordLength = in.readInt();
      pos += SYNC_HASH_BYTES + Integer.BYTES;
    }
    if (recordLength != expected) {
      throw new VolumeFormatException(name, at + " is corrupt: record length " + recordLength + " does not match "
          + geometry + " (a record of " + expected + " bytes)");
    }
    int keyLength = in.readInt();
    pos += Integer.BYTES;
    if (keyLength != KEY_BYTES) {
      throw new VolumeFormatException(name, at + " is corrupt: key length " + keyLength + ", expected " + KEY_BYTES);
    }
    long end = pos + recordLength;
    if (end != info.offset + info.length || end > fileLength) {
      throw new VolumeFormatException(name, at + " is corrupt: its record ends at byte " + end + ", volume.json says "
          + (info.offset + info.length) + " and the file has " + fileLength);
    }
  }

  /**
   * An exception's message on one line, without the Java class names Hadoop puts before a cause's
   * message, and with the file's bytes it may quote (a corrupt class name) shown as printable text.
   */
  /**
   * What broke in a bricks file's header, in words: the reader's own message names its classes and
   * buffers ("WritableName can't load class: org.apache.hadoop.io.IntW?itable", "Range [0, 0 + -72)
   * out of bounds for length 0").
   */
  private static String headerFault(Exception e) {
    String m = String.valueOf(e.getMessage());
    if (e instanceof java.io.EOFException) {
      return "it ends inside its header";
    }
    if (m.contains("can't load class") || e.getCause() instanceof ClassNotFoundException) {
      return "a class name recorded in its header is damaged";
    }
    if (m.contains("not a SequenceFile")) {
      return "it does not start with a bricks file's magic bytes";
    }
    return "its header's fields do not parse";
  }

  private static String oneLine(Exception e) {
    String m = e.getMessage() == null ? e.getClass().getSimpleName() : e.getMessage();
    m = m.replaceAll("(?:java|org\\.apache\\.hadoop)\\.[\\w.$]*(?:Exception|Error): ", "");
    StringBuilder b = new StringBuilder();
    for (char c : m.toCharArray()) {
      b.append(c >= 0x20 && c < 0x7f ? c : Character.isWhitespace(c) ? ' ' : '?');
    }
    return org.volmr.config.Echo.oneLine(b.toString());
  }

  /** Bricks read so far. */
  public long bricksRead() {
    return bricksRead;
  }

  @Override
  public void close() throws IOException {
    try {
      reader.close();
    } finally {
      try {
        in.close();
      } finally {
        try {
          if (cells != null) {
            cells.close();
          }
        } finally {
          if (labels != null) {
            labels.close();
          }
        }
      }
    }
  }
}
