package org.volmr.mapreduce;

import java.io.IOException;
import org.volmr.image.FrameWriter;
import org.volmr.render.Compositing;
import org.volmr.render.Fragment;
import org.volmr.render.TileGrid;
import org.volmr.scene.Projection;

/**
 * A reducer's frames when it writes them itself: its share is every frame {@code f} with
 * {@code f mod reducers == partition}, whose tiles arrive frame by frame in tile order. Each
 * finished tile is placed into the current frame's raw pixels (cleared to empty, as the client's
 * assembly clears a band); when a later frame's first tile comes (or at {@link #finish}) the frame
 * goes to one of {@code threads} encoders ({@link FrameEncoders}, as the client's assembly uses)
 * while the reducer composites on. Frames of the share that got no tile are written empty. The
 * files are those the client's assembly writes from the same tiles, byte for byte (the same
 * {@link FrameWriter}, from the same raw pixels).
 */
final class FrameFlow {
  private final Projection projection;
  private final TileGrid grid;
  private final int frames;
  private final int partition;
  private final int reducers;
  private final FrameEncoders encoders;
  /** The frame being filled, and the next frame of the share not yet handed to an encoder. */
  private int current = -1;
  private int next;
  private float[] raw;

  FrameFlow(FrameWriter writer, Projection projection, TileGrid grid, int frames, int partition, int reducers, int threads) {
    if (reducers < 1 || partition < 0 || partition >= reducers) {
      throw new IllegalArgumentException("reducer " + partition + " of " + reducers);
    }
    this.projection = projection;
    this.grid = grid;
    this.frames = frames;
    this.partition = partition;
    this.reducers = reducers;
    this.next = partition;
    this.encoders = new FrameEncoders(writer, threads);
  }

  /** Places a finished tile of {@code frame} (frames come in increasing order). */
  void tile(int frame, Fragment tile) throws IOException {
    if (frame != current) {
      if (frame < 0 || frame >= frames || Math.floorMod(frame, reducers) != partition || frame < next) {
        throw new IOException("reducer " + partition + " of " + reducers + " got a tile of frame " + frame
            + (frame < next ? " after that frame was written" : ", which is not its share of the " + frames + " frames"));
      }
      if (current >= 0) {
        hand(current, raw);
      }
      // frames of this share with no tile before this one: empty
      while (next < frame) {
        hand(next, empty());
      }
      current = frame;
      raw = empty();
    }
    grid.place(tile, raw, projection.channels());
  }

  private float[] empty() {
    float[] r = new float[grid.width() * grid.height() * projection.channels()];
    Compositing.clear(projection, r, grid.width() * grid.height());
    return r;
  }

  /** Hands {@code frame}'s pixels to an encoder. */
  private void hand(int frame, float[] pixels) throws IOException {
    next = frame + reducers;
    encoders.write(frame, pixels, grid.width(), grid.height());
  }

  /** Writes the current frame and the rest of the share (empty), and waits for every encoder. */
  void finish() throws IOException {
    try {
      if (current >= 0) {
        hand(current, raw);
        current = -1;
        raw = null;
      }
      while (next < frames) {
        hand(next, empty());
      }
      encoders.finish();
    } finally {
      encoders.close();
    }
  }

  /** Stops the encoders (after a failure: what they were writing stays in the task's discarded work directory). */
  void abort() {
    encoders.close();
  }
}
