package org.volmr.store;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.DataOutputBuffer;
import org.apache.hadoop.io.SequenceFile;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.BrickOrder;
import org.volmr.volume.VolumeMeta;

/**
 * Rewrites a freshly imported bricks file, whose records follow each other layer of bricks by layer,
 * in another {@link BrickOrder}: each record copied as it is (its bytes and CRC32C unchanged), one at
 * a time, and the bricks' offsets and lengths in {@code meta} set to where they now lie. The import
 * streams its source slab by slab and appends each record once every record before it in Morton order
 * is cut, holding the bricks that wait ({@link BrickImporter#heldBytes}: close to half the volume for a
 * cube of bricks); where they would exceed its buffer it writes the records layer by layer instead and
 * this second pass, which keeps one record in memory, puts them in order (its cost: docs/usage.md).
 */
final class BrickReorder {
  private BrickReorder() {}

  /** Rewrites {@code dir}'s bricks file of {@code meta} (written layer by layer) in {@code order} and records it in {@code meta}. */
  static void reorder(Configuration conf, Path dir, VolumeMeta meta, String order) throws IOException {
    Path file = new Path(dir, meta.bricksFile);
    Path raster = new Path(dir, "." + meta.bricksFile + ".raster");
    FileSystem fs = file.getFileSystem(conf);
    if (!fs.rename(file, raster)) {
      throw new IOException("cannot rename " + file + " to " + raster + " to put its bricks in " + order + " order");
    }
    int[] seq = BrickOrder.sequence(order, meta.grid().counts());
    long end;
    try (SequenceFile.Reader in = new SequenceFile.Reader(conf, SequenceFile.Reader.file(raster));
        SequenceFile.Writer out = BrickImporter.bricksWriter(conf, fs, file)) {
      DataOutputBuffer key = new DataOutputBuffer();
      SequenceFile.ValueBytes value = in.createValueBytes();
      for (int index : seq) {
        BrickInfo b = meta.bricks.get(index);
        in.seek(b.offset);
        key.reset();
        if (in.nextRaw(key, value) < 0) {
          throw new IOException(raster + ": no record at offset " + b.offset + " for brick " + index);
        }
        b.offset = out.getLength();
        out.appendRaw(key.getData(), 0, key.getLength(), value);
      }
      out.hsync();
      end = out.getLength();
    }
    for (int r = 0; r < seq.length; r++) {
      BrickInfo b = meta.bricks.get(seq[r]);
      b.length = (r + 1 < seq.length ? meta.bricks.get(seq[r + 1]).offset : end) - b.offset;
    }
    meta.brickOrder = order;
    if (!fs.delete(raster, false)) {
      throw new IOException("cannot remove " + raster + " after writing " + file);
    }
  }
}
