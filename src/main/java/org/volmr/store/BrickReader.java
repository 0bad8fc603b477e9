package org.volmr.store;

import java.io.Closeable;
import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.IntWritable;
import org.apache.hadoop.io.SequenceFile;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * The one reader of {@code bricks.seq}: reads a brick by its index (seeking to the offset
 * volume.json records) and checks that the record is the brick volume.json describes (index,
 * stored size) and, unless turned off ({@link StoreKeys#VERIFY_CHECKSUMS}), its CRC32C; every fault
 * is a {@link VolumeFormatException} naming the file and the brick. The brick object is reused
 * from one read to the next.
 */
public final class BrickReader implements Closeable {
  private final VolumeMeta meta;
  private final Path file;
  private final boolean verify;
  private final SequenceFile.Reader reader;
  private final IntWritable fileKey = new IntWritable();
  private final BrickRecord record;
  private long bricksRead;

  /** Opens {@code dir}'s bricks file, checking CRC32C as the configuration says. */
  public BrickReader(Configuration conf, Path dir, VolumeMeta meta) throws IOException {
    this(conf, dir, meta, new Brick());
  }

  /** As above, reading into {@code into}. */
  public BrickReader(Configuration conf, Path dir, VolumeMeta meta, Brick into) throws IOException {
    this.meta = meta;
    this.file = new Path(dir, meta.bricksFile);
    this.verify = StoreKeys.VERIFY_CHECKSUMS.getBoolean(conf::get);
    // made before the reader opens the file: loading BrickRecord registers the old value class name
    this.record = new BrickRecord(into);
    try {
      this.reader = new SequenceFile.Reader(conf, SequenceFile.Reader.file(file));
    } catch (java.io.FileNotFoundException e) {
      throw new VolumeFormatException(file.toString(), "bricks file not found (volume.json lists " + meta.bricks.size()
          + " bricks)", e);
    }
  }

  /** The bricks file. */
  public Path file() {
    return file;
  }

  /** Reads brick {@code index}, checked; the returned object is reused by the next read. */
  public Brick read(int index) throws IOException {
    BrickInfo info = meta.bricks.get(index);
    reader.seek(info.offset);
    if (!reader.next(fileKey, record)) {
      throw new VolumeFormatException(file.toString(), "brick " + index + " missing: the file ends at its offset " + info.offset);
    }
    Brick b = record.get();
    if (fileKey.get() != index || b.index() != index) {
      throw new VolumeFormatException(file.toString(), "offset " + info.offset + " holds brick " + fileKey.get()
          + ", volume.json says brick " + index);
    }
    int[] d = b.dims();
    if (d[0] != info.storedSize[0] || d[1] != info.storedSize[1] || d[2] != info.storedSize[2]) {
      throw new VolumeFormatException(file.toString(), "brick " + index + " is " + d[0] + "x" + d[1] + "x" + d[2]
          + ", volume.json says " + info.storedSize[0] + "x" + info.storedSize[1] + "x" + info.storedSize[2]);
    }
    if (verify) {
      long crc = b.crc32c();
      if (crc != info.crc32c) {
        throw new VolumeFormatException(file.toString(), "brick " + index + " is corrupt: CRC32C "
            + Long.toHexString(crc) + " but volume.json records " + Long.toHexString(info.crc32c));
      }
    }
    bricksRead++;
    return b;
  }

  /** Bricks read so far. */
  public long bricksRead() {
    return bricksRead;
  }

  @Override
  public void close() throws IOException {
    reader.close();
  }
}
