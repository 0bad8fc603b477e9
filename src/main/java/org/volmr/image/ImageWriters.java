package org.volmr.image;

import java.awt.Transparency;
import java.awt.color.ColorSpace;
import java.awt.image.BufferedImage;
import java.awt.image.ComponentColorModel;
import java.awt.image.DataBuffer;
import java.awt.image.WritableRaster;
import java.io.IOException;
import java.io.OutputStream;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.util.Iterator;
import java.util.Map;
import javax.imageio.IIOImage;
import javax.imageio.ImageIO;
import javax.imageio.ImageTypeSpecifier;
import javax.imageio.ImageWriteParam;
import javax.imageio.ImageWriter;
import javax.imageio.metadata.IIOMetadata;
import javax.imageio.metadata.IIOMetadataNode;
import javax.imageio.stream.ImageOutputStream;

/**
 * Image encoders: PNG (8 or 16 bits, grey or RGB, optional alpha) through {@link ImageIO}, and PFM (portable float map: {@code Pf} greyscale
 * or {@code PF} RGB, little-endian, rows stored bottom to top as the format defines). Input
 * pixels are row-major with row 0 at the top.
 */
public final class ImageWriters {
  private ImageWriters() {}

  /**
   * PNG of {@code bands} (1 grey or 3 RGB) channels with values in [0, 1] (clamped), 8 or 16 bits
   * per channel, plus an alpha channel when {@code alpha} is given (straight, not premultiplied),
   * and a tEXt chunk per entry of {@code text} (keyword to value, in order; may be null). Values
   * are written as ASCII: a character outside it becomes {@code \}{@code uXXXX}, as in JSON.
   */
  public static void writePng(OutputStream out, float[] unit, int bands, float[] alpha, int w, int h, int bits,
      Map<String, String> text) throws IOException {
    if (bands != 1 && bands != 3) {
      throw new IllegalArgumentException("PNG of 1 or 3 colour channels, not " + bands);
    }
    if (bits != 8 && bits != 16) {
      throw new IllegalArgumentException("PNG bit depth must be 8 or 16, got " + bits);
    }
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
    if (!writers.hasNext()) {
      throw new IOException("no PNG writer available in this JVM");
    }
    ImageWriter writer = writers.next();
    try {
      ImageWriteParam param = writer.getDefaultWriteParam();
      IIOMetadata meta = writer.getDefaultImageMetadata(new ImageTypeSpecifier(img), param);
      if (text != null && !text.isEmpty()) {
        IIOMetadataNode root = new IIOMetadataNode(PNG_METADATA);
        IIOMetadataNode chunk = new IIOMetadataNode("tEXt");
        for (Map.Entry<String, String> e : text.entrySet()) {
          IIOMetadataNode entry = new IIOMetadataNode("tEXtEntry");
          entry.setAttribute("keyword", e.getKey());
          entry.setAttribute("value", ascii(e.getValue()));
          chunk.appendChild(entry);
        }
        root.appendChild(chunk);
        meta.mergeTree(PNG_METADATA, root);
      }
      try (ImageOutputStream ios = ImageIO.createImageOutputStream(out)) {
        writer.setOutput(ios);
        writer.write(null, new IIOImage(img, null, meta), param);
      }
    } finally {
      writer.dispose();
    }
  }

  /** The native metadata format of the JDK's PNG plugin. */
  public static final String PNG_METADATA = "javax_imageio_png_1.0";

  /** {@code s} with every character outside printable ASCII (and newline) written as {@code \}{@code uXXXX}. */
  static String ascii(String s) {
    StringBuilder b = new StringBuilder(s.length());
    for (int i = 0; i < s.length(); i++) {
      char c = s.charAt(i);
      if ((c >= 0x20 && c < 0x7f) || c == '\n') {
        b.append(c);
      } else {
        b.append(String.format(java.util.Locale.ROOT, "\\u%04x", (int) c));
      }
    }
    return b.toString();
  }

  /** The tEXt chunks of a PNG, keyword to value in file order. */
  public static Map<String, String> readPngText(java.io.InputStream in) throws IOException {
    try (javax.imageio.stream.ImageInputStream iis = ImageIO.createImageInputStream(in)) {
      Iterator<javax.imageio.ImageReader> readers = ImageIO.getImageReaders(iis);
      if (!readers.hasNext()) {
        throw new IOException("not a PNG file");
      }
      javax.imageio.ImageReader reader = readers.next();
      try {
        reader.setInput(iis, true, false);
        IIOMetadata meta = reader.getImageMetadata(0);
        Map<String, String> out = new java.util.LinkedHashMap<>();
        if (!PNG_METADATA.equals(meta.getNativeMetadataFormatName())) {
          return out;
        }
        org.w3c.dom.Node root = meta.getAsTree(PNG_METADATA);
        for (org.w3c.dom.Node n = root.getFirstChild(); n != null; n = n.getNextSibling()) {
          if ("tEXt".equals(n.getNodeName())) {
            for (org.w3c.dom.Node e = n.getFirstChild(); e != null; e = e.getNextSibling()) {
              IIOMetadataNode entry = (IIOMetadataNode) e;
              out.put(entry.getAttribute("keyword"), entry.getAttribute("value"));
            }
          }
        }
        return out;
      } finally {
        reader.dispose();
      }
    }
  }

  private static int quantize(double v, double max) {
    if (!(v > 0)) {
      return 0;
    }
    return v >= 1 ? (int) max : (int) Math.round(v * max);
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
