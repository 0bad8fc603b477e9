package org.volmr.image;

import org.volmr.config.Echo;
import java.io.ByteArrayOutputStream;
import java.io.DataInputStream;
import java.io.IOException;
import java.io.InputStream;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;

/** Reads PFM files (as written by {@link ImageWriters#writePfm}, either byte order) into top-down rows. */
public final class PfmReader {
  public final int width;
  public final int height;
  public final int channels;
  /** Row-major, row 0 at the top. */
  public final float[] data;

  private PfmReader(int width, int height, int channels, float[] data) {
    this.width = width;
    this.height = height;
    this.channels = channels;
    this.data = data;
  }

  public static PfmReader read(InputStream in, String name) throws IOException {
    DataInputStream d = new DataInputStream(in);
    String magic = token(d);
    int ch;
    if ("Pf".equals(magic)) {
      ch = 1;
    } else if ("PF".equals(magic)) {
      ch = 3;
    } else {
      throw new IOException(name + ": not a PFM file (magic " + Echo.quote(magic) + ")");
    }
    int w = Integer.parseInt(token(d));
    int h = Integer.parseInt(token(d));
    double scale = Double.parseDouble(token(d));
    ByteOrder order = scale < 0 ? ByteOrder.LITTLE_ENDIAN : ByteOrder.BIG_ENDIAN;
    byte[] raw = new byte[4 * w * h * ch];
    d.readFully(raw);
    float[] rows = new float[w * h * ch];
    ByteBuffer.wrap(raw).order(order).asFloatBuffer().get(rows);
    float[] top = new float[rows.length];
    int rl = w * ch;
    for (int y = 0; y < h; y++) {
      System.arraycopy(rows, (h - 1 - y) * rl, top, y * rl, rl);
    }
    return new PfmReader(w, h, ch, top);
  }

  private static String token(DataInputStream d) throws IOException {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    int c;
    while ((c = d.read()) != -1 && Character.isWhitespace(c)) {
      // skip leading whitespace
    }
    while (c != -1 && !Character.isWhitespace(c)) {
      b.write(c);
      c = d.read();
    }
    return b.toString(StandardCharsets.US_ASCII);
  }
}
