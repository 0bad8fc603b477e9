package org.volmr.image;

import java.io.IOException;

/**
 * A frame's raw composited pixels (see {@code render.Compositing}) at render size, handed out in
 * bands of whole rows, so a writer holds a band or two and never the frame. Band {@code b} holds
 * rows {@code [b * bandHeight(), min(height(), (b + 1) * bandHeight()))}; bands may be asked for
 * in any order and more than once (the job's bands are one row of screen tiles, read back from the
 * reducers' tile files).
 */
public interface RawBands {
  int width();

  int height();

  /** Interleaved channels per pixel (the projection's raw channels). */
  int channels();

  int bandHeight();

  /** Fills {@code dst} (at least {@code rows * width() * channels()} floats) with band {@code band}'s rows, top first. */
  void readBand(int band, float[] dst) throws IOException;

  /** Bands of {@code bandHeight} rows over a whole raw image held in memory. */
  static RawBands of(float[] raw, int w, int h, int channels, int bandHeight) {
    if (bandHeight < 1) {
      throw new IllegalArgumentException("band height must be >= 1, got " + bandHeight);
    }
    if (raw.length < (long) w * h * channels) {
      throw new IllegalArgumentException("raw image of " + raw.length + " floats is smaller than " + w + "x" + h + "x" + channels);
    }
    return new RawBands() {
      @Override
      public int width() {
        return w;
      }

      @Override
      public int height() {
        return h;
      }

      @Override
      public int channels() {
        return channels;
      }

      @Override
      public int bandHeight() {
        return bandHeight;
      }

      @Override
      public void readBand(int band, float[] dst) {
        int y0 = band * bandHeight;
        int rows = Math.min(h, y0 + bandHeight) - y0;
        System.arraycopy(raw, y0 * w * channels, dst, 0, rows * w * channels);
      }
    };
  }
}
