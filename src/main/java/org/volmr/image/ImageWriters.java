package org.volmr.image;

import java.awt.image.BufferedImage;
import java.awt.image.WritableRaster;
import java.io.IOException;
import java.io.OutputStream;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import javax.imageio.ImageIO;

/**
 * Image encoders: PNG through {@link ImageIO}, and PFM (portable float map: {@code Pf} greyscale
 * or {@code PF} RGB, little-endian, rows stored bottom to top as the format defines). Input
 * pixels are row-major with row 0 at the top.
 */
public final class ImageWriters {
  private ImageWriters() {}

  /** 8-bit greyscale PNG; values are mapped linearly from [lo, hi] to [0, 255] and clamped. */
  public static void writeGreyPng(OutputStream out, float[] grey, int w, int h, double lo, double hi) throws IOException {
    BufferedImage img = new BufferedImage(w, h, BufferedImage.TYPE_BYTE_GRAY);
    WritableRaster r = img.getRaster();
    double scale = hi > lo ? 255.0 / (hi - lo) : 0;
    int[] row = new int[w];
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < w; x++) {
        row[x] = to8((grey[y * w + x] - lo) * scale);
      }
      r.setPixels(0, y, w, 1, row);
    }
    write(img, out);
  }

  /** 8-bit RGB PNG from colours in [0, 1] (clamped). */
  public static void writeRgbPng(OutputStream out, float[] rgb, int w, int h) throws IOException {
    BufferedImage img = new BufferedImage(w, h, BufferedImage.TYPE_3BYTE_BGR);
    WritableRaster r = img.getRaster();
    int[] row = new int[3 * w];
    for (int y = 0; y < h; y++) {
      for (int i = 0; i < 3 * w; i++) {
        row[i] = to8(rgb[3 * y * w + i] * 255.0);
      }
      r.setPixels(0, y, w, 1, row);
    }
    write(img, out);
  }

  private static int to8(double v) {
    if (!(v > 0)) {
      return 0;
    }
    return v >= 255 ? 255 : (int) Math.round(v);
  }

  private static void write(BufferedImage img, OutputStream out) throws IOException {
    if (!ImageIO.write(img, "png", out)) {
      throw new IOException("no PNG writer available in this JVM");
    }
  }

  /** PFM with 1 (greyscale) or 3 (RGB) channels. */
  public static void writePfm(OutputStream out, float[] data, int w, int h, int channels) throws IOException {
    if (channels != 1 && channels != 3) {
      throw new IllegalArgumentException("PFM holds 1 or 3 channels, not " + channels);
    }
    out.write(((channels == 1 ? "Pf" : "PF") + "\n" + w + " " + h + "\n-1.0\n").getBytes(StandardCharsets.US_ASCII));
    ByteBuffer row = ByteBuffer.allocate(4 * w * channels).order(ByteOrder.LITTLE_ENDIAN);
    for (int y = h - 1; y >= 0; y--) {
      row.clear();
      row.asFloatBuffer().put(data, y * w * channels, w * channels);
      out.write(row.array());
    }
  }
}
