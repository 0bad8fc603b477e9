package org.volmr.image;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;

import java.awt.Transparency;
import java.awt.color.ColorSpace;
import java.awt.image.BufferedImage;
import java.awt.image.ComponentColorModel;
import java.awt.image.DataBuffer;
import java.awt.image.WritableRaster;
import java.io.ByteArrayInputStream;
import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.util.Iterator;
import java.util.LinkedHashMap;
import java.util.Map;
import java.util.Random;
import javax.imageio.IIOImage;
import javax.imageio.ImageIO;
import javax.imageio.ImageTypeSpecifier;
import javax.imageio.ImageWriteParam;
import javax.imageio.ImageWriter;
import javax.imageio.metadata.IIOMetadata;
import javax.imageio.metadata.IIOMetadataNode;
import javax.imageio.stream.ImageOutputStream;
import org.junit.jupiter.api.Test;

/**
 * The row-by-row PNG and PFM writers give the very bytes of the whole-image encoders they
 * replaced: the PNG against the JDK's writer fed one {@link BufferedImage} with the same metadata
 * (the way frames were written before), for grey and RGB, with and without alpha, 8 and 16 bits,
 * with text chunks, one row and many rows, values outside [0, 1] and NaN included.
 */
class ImageWritersTest {
  /** The FLEVEL field (0 fastest .. 3 best) of the zlib header that opens a PNG's first IDAT chunk. */
  private static int zlibLevel(byte[] png) {
    for (int i = 8; i + 8 <= png.length; ) {
      int len = ((png[i] & 0xff) << 24) | ((png[i + 1] & 0xff) << 16) | ((png[i + 2] & 0xff) << 8) | (png[i + 3] & 0xff);
      String type = new String(png, i + 4, 4, java.nio.charset.StandardCharsets.US_ASCII);
      if ("IDAT".equals(type)) {
        int cmf = png[i + 8] & 0xff;
        int flg = png[i + 9] & 0xff;
        assertEquals(8, cmf & 0x0f, "deflate");
        assertEquals(0, (cmf * 256 + flg) % 31, "zlib header check");
        return flg >> 6;
      }
      i += 12 + len;
    }
    throw new AssertionError("no IDAT chunk");
  }

  @Test
  void streamedPngHasTheBytesOfTheWholeImagePng() throws IOException {
    Random rnd = new Random(7);
    Map<String, String> text = new LinkedHashMap<>();
    text.put("Software", "VolMR test");
    text.put("volmr.scene", "{\"a\":\"\u00e9\"}");
    int[][] sizes = {{1, 1}, {37, 1}, {1, 29}, {53, 41}, {300, 70}};
    for (int[] s : sizes) {
      for (int bands : new int[] {1, 3}) {
        for (boolean alpha : new boolean[] {false, true}) {
          for (int bits : new int[] {8, 16}) {
            int w = s[0];
            int h = s[1];
            float[] unit = values(rnd, w * h * bands);
            float[] a = alpha ? values(rnd, w * h) : null;
            Map<String, String> t = (w + bands) % 2 == 0 ? text : null;
            ByteArrayOutputStream streamed = new ByteArrayOutputStream();
            ImageWriters.writePng(streamed, unit, bands, a, w, h, bits, t);
            byte[] whole = wholeImagePng(unit, bands, a, w, h, bits, t);
            assertArrayEquals(whole, streamed.toByteArray(), w + "x" + h + " bands " + bands + " alpha " + alpha + " bits " + bits);
            assertEquals(0, zlibLevel(streamed.toByteArray()), "frames are deflated at zlib's fastest level");
          }
        }
      }
    }
  }

  @Test
  void rowsAreAskedForOnceEachTopToBottom() throws IOException {
    int w = 19;
    int h = 23;
    int[] next = {0};
    ByteArrayOutputStream out = new ByteArrayOutputStream();
    ImageWriters.writePng(out, 1, false, w, h, 8, null, (y, unit, alpha) -> {
      assertEquals(next[0], y, "row asked for out of order");
      next[0]++;
      java.util.Arrays.fill(unit, y / (float) (h - 1));
    });
    assertEquals(h, next[0]);
    BufferedImage back = ImageIO.read(new ByteArrayInputStream(out.toByteArray()));
    assertEquals(w, back.getWidth());
    assertEquals(h, back.getHeight());
    for (int y = 0; y < h; y++) {
      assertEquals(Math.round(y / (double) (h - 1) * 255), back.getRaster().getSample(w / 2, y, 0), "row " + y);
    }
  }

  @Test
  void anEncoderErrorReachesTheCallerAsTheIoException() {
    IOException e = assertThrows(IOException.class, () -> ImageWriters.writePng(new ByteArrayOutputStream(), 1, false, 4, 4, 8,
        null, (y, unit, alpha) -> {
          if (y == 2) {
            throw new IOException("tile file truncated");
          }
        }));
    assertEquals("tile file truncated", e.getMessage());
  }

  @Test
  void pfmRowsGoBottomToTopAndMatchTheWholeImagePfm() throws IOException {
    Random rnd = new Random(3);
    int w = 13;
    int h = 9;
    float[] data = values(rnd, w * h * 3);
    ByteArrayOutputStream whole = new ByteArrayOutputStream();
    ImageWriters.writePfm(whole, data, w, h, 3);
    ByteArrayOutputStream rows = new ByteArrayOutputStream();
    ImageWriters.PfmOut pfm = new ImageWriters.PfmOut(rows, w, h, 3);
    for (int y = h - 1; y >= 0; y--) {
      pfm.row(y, java.util.Arrays.copyOfRange(data, y * w * 3, (y + 1) * w * 3));
    }
    assertArrayEquals(whole.toByteArray(), rows.toByteArray());
    PfmReader back = PfmReader.read(new ByteArrayInputStream(rows.toByteArray()), "rows.pfm");
    assertArrayEquals(data, back.data);
    ImageWriters.PfmOut wrong = new ImageWriters.PfmOut(new ByteArrayOutputStream(), w, h, 1);
    assertThrows(IllegalStateException.class, () -> wrong.row(0, new float[w]));
  }

  private static float[] values(Random rnd, int n) {
    float[] v = new float[n];
    for (int i = 0; i < n; i++) {
      v[i] = (float) (rnd.nextDouble() * 1.2 - 0.1);
    }
    if (n > 3) {
      v[1] = Float.NaN;
      v[2] = 1f;
      v[3] = 0f;
    }
    return v;
  }

  /** The frame PNG encoder as it was before rows were streamed: a whole BufferedImage to ImageIO. */
  static byte[] wholeImagePng(float[] unit, int bands, float[] alpha, int w, int h, int bits, Map<String, String> text)
      throws IOException {
    boolean hasAlpha = alpha != null;
    int type = bits == 8 ? DataBuffer.TYPE_BYTE : DataBuffer.TYPE_USHORT;
    ColorSpace cs = ColorSpace.getInstance(bands == 1 ? ColorSpace.CS_GRAY : ColorSpace.CS_sRGB);
    ComponentColorModel cm = new ComponentColorModel(cs, hasAlpha, false,
        hasAlpha ? Transparency.TRANSLUCENT : Transparency.OPAQUE, type);
    WritableRaster r = cm.createCompatibleWritableRaster(w, h);
    int nb = bands + (hasAlpha ? 1 : 0);
    double max = bits == 8 ? 255 : 65535;
    int[] row = new int[nb * w];
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < w; x++) {
        int p = y * w + x;
        for (int b = 0; b < bands; b++) {
          row[nb * x + b] = quantize(unit[bands * p + b], max);
        }
        if (hasAlpha) {
          row[nb * x + bands] = quantize(alpha[p], max);
        }
      }
      r.setPixels(0, y, w, 1, row);
    }
    BufferedImage img = new BufferedImage(cm, r, false, null);
    Iterator<ImageWriter> writers = ImageIO.getImageWritersByFormatName("png");
    ImageWriter writer = writers.next();
    ByteArrayOutputStream out = new ByteArrayOutputStream();
    try {
      ImageWriteParam param = writer.getDefaultWriteParam();
      param.setCompressionMode(ImageWriteParam.MODE_EXPLICIT);
      param.setCompressionQuality(ImageWriters.PNG_QUALITY);
      IIOMetadata meta = writer.getDefaultImageMetadata(new ImageTypeSpecifier(img), param);
      if (text != null) {
        IIOMetadataNode root = new IIOMetadataNode(ImageWriters.PNG_METADATA);
        IIOMetadataNode chunk = new IIOMetadataNode("tEXt");
        for (Map.Entry<String, String> e : text.entrySet()) {
          IIOMetadataNode entry = new IIOMetadataNode("tEXtEntry");
          entry.setAttribute("keyword", e.getKey());
          entry.setAttribute("value", ImageWriters.ascii(e.getValue()));
          chunk.appendChild(entry);
        }
        root.appendChild(chunk);
        meta.mergeTree(ImageWriters.PNG_METADATA, root);
      }
      try (ImageOutputStream ios = ImageIO.createImageOutputStream(out)) {
        writer.setOutput(ios);
        writer.write(null, new IIOImage(img, null, meta), param);
      }
    } finally {
      writer.dispose();
    }
    return out.toByteArray();
  }

  private static int quantize(double v, double max) {
    if (!(v > 0)) {
      return 0;
    }
    return v >= 1 ? (int) max : (int) Math.round(v * max);
  }
}
