package org.volmr.image;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.awt.image.BufferedImage;
import java.io.ByteArrayInputStream;
import java.io.ByteArrayOutputStream;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.LinkedHashMap;
import java.util.Map;
import javax.imageio.ImageIO;
import javax.imageio.ImageReader;
import javax.imageio.metadata.IIOMetadataNode;
import javax.imageio.stream.ImageInputStream;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileSystem;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/** movie.gif, sheet.png, PNG text chunks and the viridis table, without OpenCL. */
class FrameSequenceWriterTest {
  @TempDir
  Path tmp;

  /** A frame of one grey level. */
  static BufferedImage frame(int w, int h, int grey) {
    BufferedImage b = new BufferedImage(w, h, BufferedImage.TYPE_BYTE_GRAY);
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < w; x++) {
        b.getRaster().setSample(x, y, 0, grey);
      }
    }
    return b;
  }

  static FileSystem fs() throws Exception {
    return FileSystem.getLocal(new Configuration()).getRaw();
  }

  org.apache.hadoop.fs.Path dir() {
    return new org.apache.hadoop.fs.Path(tmp.toUri());
  }

  @Test
  void gifHoldsEveryFrameInOrderWithTheDelayAndLoopsForever() throws Exception {
    int n = 5;
    int[] greys = {10, 200, 60, 250, 120};
    try (FrameSequenceWriter w = new FrameSequenceWriter(fs(), dir(), n, 20, 12, true, false, null, 25)) {
      for (int i = 0; i < n; i++) {
        w.add(frame(20, 12, greys[i]));
      }
      w.finish();
    }
    assertFalse(Files.exists(tmp.resolve(FrameSequenceWriter.SHEET)), "no sheet asked for");
    try (ImageInputStream in = ImageIO.createImageInputStream(tmp.resolve(FrameSequenceWriter.GIF).toFile())) {
      ImageReader r = ImageIO.getImageReadersByFormatName("gif").next();
      r.setInput(in);
      assertEquals(n, r.getNumImages(true));
      for (int i = 0; i < n; i++) {
        BufferedImage img = r.read(i);
        assertEquals(20, img.getWidth());
        assertEquals(12, img.getHeight());
        assertEquals(greys[i] * 0x010101, img.getRGB(7, 5) & 0xffffff, "frame " + i + " in order, grey " + greys[i]);
        IIOMetadataNode root = (IIOMetadataNode) r.getImageMetadata(i).getAsTree("javax_imageio_gif_image_1.0");
        IIOMetadataNode gce = (IIOMetadataNode) root.getElementsByTagName("GraphicControlExtension").item(0);
        assertEquals("4", gce.getAttribute("delayTime"), "25 fps: 4 hundredths of a second");
        if (i == 0) {
          IIOMetadataNode app = (IIOMetadataNode) root.getElementsByTagName("ApplicationExtension").item(0);
          assertEquals("NETSCAPE", app.getAttribute("applicationID"));
          assertEquals("2.0", app.getAttribute("authenticationCode"));
          assertArrayEquals(new byte[] {1, 0, 0}, (byte[]) app.getUserObject(), "loop count 0: forever");
        }
      }
      r.dispose();
    }
  }

  @Test
  void sheetIsAGridOfScaledFramesWithTheirNumbers() throws Exception {
    int n = 10;
    try (FrameSequenceWriter w = new FrameSequenceWriter(fs(), dir(), n, 512, 256, false, true, null, 10)) {
      assertEquals(4, w.columns(), "ceil(sqrt(10))");
      assertArrayEquals(new int[] {256, 128}, w.cellSize(), "longest side 256, aspect kept");
      for (int i = 0; i < n; i++) {
        w.add(frame(512, 256, 20 * i + 10));
      }
      w.finish();
    }
    assertFalse(Files.exists(tmp.resolve(FrameSequenceWriter.GIF)));
    BufferedImage s = ImageIO.read(tmp.resolve(FrameSequenceWriter.SHEET).toFile());
    assertEquals(4 * 256, s.getWidth());
    assertEquals(3 * 128, s.getHeight(), "10 frames in 4 columns: 3 rows");
    for (int i = 0; i < n; i++) {
      int x = (i % 4) * 256;
      int y = (i / 4) * 128;
      int g = 20 * i + 10;
      assertEquals(g * 0x010101, s.getRGB(x + 200, y + 100) & 0xffffff, "cell " + i + " away from its label");
      int lit = 0;
      for (int yy = y; yy < y + 30; yy++) {
        for (int xx = x; xx < x + 40; xx++) {
          lit += (s.getRGB(xx, yy) & 0xffffff) == 0xffffff ? 1 : 0;
        }
      }
      assertTrue(lit > 5, "frame number drawn in white on cell " + i + ": " + lit + " white pixels");
    }
    assertEquals(0, s.getRGB(3 * 256 + 100, 2 * 128 + 60) & 0xffffff, "empty cells stay black");
    // many frames: cells shrink so the sheet stays within the widest allowed
    org.apache.hadoop.fs.Path many = new org.apache.hadoop.fs.Path(tmp.resolve("many").toUri());
    try (FrameSequenceWriter w = new FrameSequenceWriter(fs(), many, 1000, 512, 512, false, true, null, 10)) {
      assertEquals(32, w.columns());
      assertEquals(128, w.cellSize()[0], "4096 / 32 columns");
    }
    assertFalse(Files.exists(tmp.resolve("many").resolve(FrameSequenceWriter.SHEET)), "closed unfinished: no sheet");
  }

  @Test
  void unfinishedSequencesLeaveNothingAndBadInputIsRefused() throws Exception {
    try (FrameSequenceWriter w = new FrameSequenceWriter(fs(), dir(), 3, 8, 8, true, true, null, 10)) {
      w.add(frame(8, 8, 1));
      assertThrows(IllegalArgumentException.class, () -> w.add(frame(9, 8, 1)), "wrong size");
      assertThrows(IllegalStateException.class, w::finish, "two frames missing");
    }
    try (java.util.stream.Stream<Path> files = Files.list(tmp)) {
      assertEquals(0, files.count(), "no movie, sheet or temporary file left");
    }
    assertThrows(IllegalArgumentException.class, () -> new FrameSequenceWriter(fs(), dir(), 3, 8, 8, true, false, null, 0));
    assertThrows(IllegalArgumentException.class, () -> new FrameSequenceWriter(fs(), dir(), 3, 8, 8, true, false, null, 101));
  }

  @Test
  void framesBecome8BitRgbFromTheirSamples() {
    BufferedImage g16 = new BufferedImage(2, 1, BufferedImage.TYPE_USHORT_GRAY);
    g16.getRaster().setSample(0, 0, 0, 65535);
    g16.getRaster().setSample(1, 0, 0, 33025); // 128.502 / 255 of the range: rounds to 129
    BufferedImage rgb = FrameSequenceWriter.toRgb8(g16);
    assertEquals(0xffffff, rgb.getRGB(0, 0) & 0xffffff);
    assertEquals(0x818181, rgb.getRGB(1, 0) & 0xffffff, "sample values kept, no linear-grey conversion");
    BufferedImage argb = new BufferedImage(1, 1, BufferedImage.TYPE_4BYTE_ABGR);
    argb.getRaster().setPixel(0, 0, new int[] {200, 100, 50, 255});
    assertEquals((200 << 16) | (100 << 8) | 50, FrameSequenceWriter.toRgb8(argb).getRGB(0, 0) & 0xffffff, "opaque as is");
    argb.getRaster().setPixel(0, 0, new int[] {200, 100, 50, 0});
    assertEquals(0, FrameSequenceWriter.toRgb8(argb).getRGB(0, 0) & 0xffffff, "transparent over black");
  }

  @Test
  void viridisEndpointsMatchThePublishedTable() throws Exception {
    // matplotlib's _viridis_data: first, middle (index 128) and last entries
    assertArrayEquals(new float[] {0.267004f, 0.004874f, 0.329415f}, Colormap.viridisEntry(0));
    assertArrayEquals(new float[] {0.127568f, 0.566949f, 0.550556f}, Colormap.viridisEntry(128));
    assertArrayEquals(new float[] {0.993248f, 0.906157f, 0.143936f}, Colormap.viridisEntry(255));
    float[] rgb = Colormap.viridis(new float[] {0, 1, Float.NaN, -3, 7, 128 / 255f});
    assertArrayEquals(new float[] {0.267004f, 0.004874f, 0.329415f, 0.993248f, 0.906157f, 0.143936f, 0.267004f, 0.004874f,
        0.329415f, 0.267004f, 0.004874f, 0.329415f, 0.993248f, 0.906157f, 0.143936f, 0.127568f, 0.566949f, 0.550556f}, rgb);
    // as 8-bit PNG pixels: #440154 and #fde725, viridis' published end colours
    ByteArrayOutputStream out = new ByteArrayOutputStream();
    ImageWriters.writePng(out, Colormap.viridis(new float[] {0, 1}), 3, null, 2, 1, 8, null);
    BufferedImage png = ImageIO.read(new ByteArrayInputStream(out.toByteArray()));
    assertEquals(0x440154, png.getRGB(0, 0) & 0xffffff);
    assertEquals(0xfde725, png.getRGB(1, 0) & 0xffffff);
  }

  @Test
  void pngTextChunksReadBackAndPixelsDoNotDependOnThem() throws Exception {
    float[] unit = {0, 0.25f, 0.5f, 1, 0.75f, 0.1f};
    Map<String, String> text = new LinkedHashMap<>();
    text.put("Software", "VolMR test");
    text.put("volmr.scene", "{\"volume\": \"/data/k\u00f6rper\"}");
    ByteArrayOutputStream with = new ByteArrayOutputStream();
    ImageWriters.writePng(with, unit, 1, null, 3, 2, 8, text);
    ByteArrayOutputStream without = new ByteArrayOutputStream();
    ImageWriters.writePng(without, unit, 1, null, 3, 2, 8, null);
    Map<String, String> back = ImageWriters.readPngText(new ByteArrayInputStream(with.toByteArray()));
    assertEquals("VolMR test", back.get("Software"));
    assertEquals("{\"volume\": \"/data/k\\u00f6rper\"}", back.get("volmr.scene"), "non-ASCII escaped as in JSON");
    assertEquals(Map.of(), ImageWriters.readPngText(new ByteArrayInputStream(without.toByteArray())));
    BufferedImage a = ImageIO.read(new ByteArrayInputStream(with.toByteArray()));
    BufferedImage b = ImageIO.read(new ByteArrayInputStream(without.toByteArray()));
    assertArrayEquals(b.getRaster().getPixels(0, 0, 3, 2, (int[]) null), a.getRaster().getPixels(0, 0, 3, 2, (int[]) null));
    assertArrayEquals(new int[] {0, 64, 128, 255, 191, 26}, a.getRaster().getPixels(0, 0, 3, 2, (int[]) null));
  }
}
