package org.volmr.mapreduce;

import java.io.Closeable;
import java.io.IOException;
import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileStatus;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.SequenceFile;
import org.volmr.image.RawBands;
import org.volmr.render.Compositing;
import org.volmr.render.Fragment;
import org.volmr.render.TileGrid;
import org.volmr.scene.Projection;

/**
 * The reducers' finished tiles of one frame at a time as {@link RawBands}: a band is one row of
 * screen tiles, gathered from every reducer's part file. Each part file holds its tiles sorted by
 * (frame, tile), and tiles are numbered row-major, so a frame's tile rows follow one another in
 * every file: the first read of a band notes where the next band starts in each file, and any
 * band read again (the PFM is written from the bottom up, after the PNG from the top down) is
 * found with one seek per file. Held: one tile record per file and the index (a position per file
 * and tile row), never the frame.
 */
final class TileBands implements RawBands, Closeable {
  private final Path[] paths;
  private final List<SequenceFile.Reader> readers = new ArrayList<>();
  private final SubImageKey key = new SubImageKey();
  private final FragmentWritable value = new FragmentWritable();
  private final TileGrid grid;
  private final Projection projection;
  private final int ch;
  /** starts[r][b]: where band b of the current frame begins in file r, known for b <= known[r]. */
  private final long[][] starts;
  private final int[] known;
  private int frame = -1;

  TileBands(Configuration conf, FileStatus[] parts, TileGrid grid, Projection projection) throws IOException {
    this.grid = grid;
    this.projection = projection;
    this.ch = projection.channels();
    this.paths = new Path[parts.length];
    this.starts = new long[parts.length][grid.tilesY() + 1];
    this.known = new int[parts.length];
    try {
      for (int i = 0; i < parts.length; i++) {
        paths[i] = parts[i].getPath();
        SequenceFile.Reader r = new SequenceFile.Reader(conf, SequenceFile.Reader.file(paths[i]));
        readers.add(r);
        if (r.isBlockCompressed()) {
          throw new IOException(paths[i] + ": tiles are block-compressed; the frame assembly seeks to tile rows and needs "
              + "them uncompressed or record-compressed (mapreduce.output.fileoutputformat.compress.type)");
        }
        starts[i][0] = r.getPosition();
      }
    } catch (IOException | RuntimeException e) {
      close();
      throw e;
    }
  }

  /** Starts frame {@code f}: every file must stand at its first tile of this frame or later. */
  void startFrame(int f) throws IOException {
    if (frame >= 0) {
      endFrame();
    }
    frame = f;
    java.util.Arrays.fill(known, 0);
  }

  /** Moves every file past the current frame's tiles. */
  private void endFrame() throws IOException {
    int rowsOfTiles = grid.tilesY();
    for (int r = 0; r < readers.size(); r++) {
      while (known[r] < rowsOfTiles) {
        scan(r, known[r], null);
      }
      starts[r][0] = starts[r][rowsOfTiles];
    }
  }

  /** After the last frame: fails unless every file has been read to its end. */
  void finish(int frames) throws IOException {
    endFrame();
    for (int r = 0; r < readers.size(); r++) {
      SequenceFile.Reader reader = readers.get(r);
      reader.seek(starts[r][0]);
      if (reader.next(key, value)) {
        throw new IOException(paths[r] + ": holds a tile for frame " + key.frame() + " after the last frame " + (frames - 1)
            + " or out of order");
      }
    }
  }

  @Override
  public int width() {
    return grid.width();
  }

  @Override
  public int height() {
    return grid.height();
  }

  @Override
  public int channels() {
    return ch;
  }

  @Override
  public int bandHeight() {
    return grid.tileSize();
  }

  @Override
  public void readBand(int band, float[] dst) throws IOException {
    if (band < 0 || band >= grid.tilesY()) {
      throw new IllegalArgumentException("tile row " + band + " of " + grid.tilesY());
    }
    int rows = Math.min(grid.height(), (band + 1) * grid.tileSize()) - band * grid.tileSize();
    Compositing.clear(projection, dst, rows * grid.width());
    for (int r = 0; r < readers.size(); r++) {
      while (known[r] < band) {
        scan(r, known[r], null);
      }
      scan(r, band, dst);
    }
  }

  /** Reads file {@code r}'s tiles of tile row {@code band} of the current frame, into {@code dst} when given; notes where the next row starts. */
  private void scan(int r, int band, float[] dst) throws IOException {
    SequenceFile.Reader reader = readers.get(r);
    reader.seek(starts[r][band]);
    int tilesX = grid.tilesX();
    while (true) {
      long pos = reader.getPosition();
      if (!reader.next(key, value)) {
        note(r, band, pos);
        return;
      }
      int row = key.tile() / tilesX;
      if (key.frame() != frame || row != band) {
        if (key.frame() < frame || (key.frame() == frame && row < band)) {
          throw new IOException(paths[r] + ": tile " + key.tile() + " of frame " + key.frame() + " out of order (after tile row "
              + band + " of frame " + frame + ")");
        }
        note(r, band, pos);
        return;
      }
      Fragment v = value.get();
      int[] rect = grid.rect(key.tile());
      if (v.x0() != rect[0] || v.y0() != rect[1] || v.width() != rect[2] || v.height() != rect[3] || v.channels() != ch) {
        throw new IOException(paths[r] + ": tile " + key.tile() + " of frame " + frame + " has shape " + v + ", expected "
            + rect[2] + "x" + rect[3] + "x" + ch + " at (" + rect[0] + "," + rect[1] + ")");
      }
      if (dst != null) {
        int rowFloats = v.width() * ch;
        int top = band * grid.tileSize();
        for (int y = 0; y < v.height(); y++) {
          System.arraycopy(v.data(), y * rowFloats, dst, ((v.y0() - top + y) * grid.width() + v.x0()) * ch, rowFloats);
        }
      }
    }
  }

  private void note(int r, int band, long nextStart) {
    starts[r][band + 1] = nextStart;
    known[r] = Math.max(known[r], band + 1);
  }

  @Override
  public void close() throws IOException {
    IOException first = null;
    for (SequenceFile.Reader r : readers) {
      try {
        r.close();
      } catch (IOException e) {
        if (first == null) {
          first = e;
        }
      }
    }
    readers.clear();
    if (first != null) {
      throw first;
    }
  }
}
