package org.volmr.image;

import java.awt.Color;
import java.awt.Font;
import java.awt.Graphics2D;
import java.awt.Image;
import java.awt.RenderingHints;
import java.awt.image.BufferedImage;
import java.awt.image.Raster;
import java.io.IOException;
import java.io.InputStream;
import java.util.Iterator;
import javax.imageio.IIOImage;
import javax.imageio.ImageIO;
import javax.imageio.ImageTypeSpecifier;
import javax.imageio.ImageWriteParam;
import javax.imageio.ImageWriter;
import javax.imageio.metadata.IIOMetadata;
import javax.imageio.metadata.IIOMetadataNode;
import javax.imageio.stream.ImageOutputStream;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.volmr.scene.Scene;

/**
 * The outputs made from all frames, in frame order: {@code movie.gif} (an animated GIF through the
 * JDK's ImageIO GIF writer, one image per frame written as it comes with
 * {@link ImageWriter#writeToSequence}, the delay in the standard GIF metadata tree and looping
 * forever by the NETSCAPE2.0 application extension) and {@code sheet.png} (a contact sheet: every
 * frame scaled down into one cell of a grid as it comes, its frame number drawn on it with Java2D)
 * and {@code movie.mp4} (H.264, each frame piped into ffmpeg as it comes: {@link Mp4Encoder}).
 * No frame is kept after it is added. The files are written under temporary names and renamed by
 * {@link #finish}; {@link #close} without it removes them.
 *
 * <p>Frames are converted to 8-bit RGB: 16-bit values are rounded to 8 bits, grey becomes equal
 * R, G and B, and an alpha channel is composited over black. GIF colours are quantised by the JDK
 * to a palette of at most 256 per frame.
 */
public final class FrameSequenceWriter implements AutoCloseable {
  public static final String GIF = "movie.gif";
  public static final String SHEET = "sheet.png";
  /** Longest side of a sheet cell, in pixels (frames are never scaled up). */
  public static final int SHEET_CELL = 256;
  /** Widest a sheet grows: cells shrink (to no less than {@link #MIN_CELL}) to keep it within this width. */
  public static final int SHEET_MAX_WIDTH = 4096;
  static final int MIN_CELL = 16;
  private static final String GIF_METADATA = "javax_imageio_gif_image_1.0";

  private final int frames;
  private final int width;
  private final int height;
  private final int delayCentis;
  private final FrameWriter.Stream gifOut;
  private final ImageOutputStream gifIos;
  private final ImageWriter gifWriter;
  private final FrameWriter.Stream sheetOut;
  private final Mp4Encoder mp4;
  private final BufferedImage sheet;
  private final int columns;
  private final int cellW;
  private final int cellH;
  private int added;
  private boolean gifClosed;

  /**
   * Opens the outputs for {@code frames} frames of {@code width} x {@code height} pixels.
   *
   * @param ffmpeg the ffmpeg program that encodes movie.mp4, or null for no movie.mp4
   * @param fps frames per second of the GIF and the MP4, 1..100 (the GIF's delay is {@code round(100 / fps)} hundredths
   *     of a second)
   */
  public FrameSequenceWriter(FileSystem fs, Path dir, int frames, int width, int height, boolean gif, boolean sheet,
      String ffmpeg, int fps) throws IOException {
    if (frames < 1 || width < 1 || height < 1) {
      throw new IllegalArgumentException("a frame sequence needs at least one frame of at least 1x1 pixels, got " + frames
          + " of " + width + "x" + height);
    }
    if (fps < 1 || fps > 100) {
      throw new IllegalArgumentException("fps must lie in 1..100, got " + fps);
    }
    this.frames = frames;
    this.width = width;
    this.height = height;
    this.delayCentis = (int) Math.round(100.0 / fps);
    columns = (int) Math.ceil(Math.sqrt(frames));
    int rows = (frames + columns - 1) / columns;
    double longest = Math.max(MIN_CELL, Math.min(SHEET_CELL, SHEET_MAX_WIDTH / columns));
    double s = Math.min(1, longest / Math.max(width, height));
    cellW = Math.max(1, (int) Math.round(width * s));
    cellH = Math.max(1, (int) Math.round(height * s));
    FrameWriter.Stream g = null;
    ImageOutputStream ios = null;
    ImageWriter w = null;
    FrameWriter.Stream sh = null;
    Mp4Encoder m = null;
    boolean ok = false;
    try {
      if (gif) {
        g = new FrameWriter.Stream(fs, new Path(dir, GIF));
        Iterator<ImageWriter> it = ImageIO.getImageWritersByFormatName("gif");
        if (!it.hasNext()) {
          throw new IOException("no GIF writer available in this JVM");
        }
        w = it.next();
        ios = ImageIO.createImageOutputStream(g.out);
        w.setOutput(ios);
        w.prepareWriteSequence(null);
      }
      if (sheet) {
        sh = new FrameWriter.Stream(fs, new Path(dir, SHEET));
      }
      if (ffmpeg != null) {
        m = new Mp4Encoder(ffmpeg, fs, dir, width, height, fps);
      }
      ok = true;
    } finally {
      if (!ok) {
        release(w, ios, g, sh, m);
      }
    }
    this.gifOut = g;
    this.gifIos = ios;
    this.gifWriter = w;
    this.sheetOut = sh;
    this.mp4 = m;
    this.sheet = sheet ? new BufferedImage(columns * cellW, rows * cellH, BufferedImage.TYPE_INT_RGB) : null;
  }

  /**
   * Writes what {@code scene} asks of {@code outputs} {@code gif}, {@code sheet} and {@code mp4}
   * into {@code dir} from its frame PNGs ({@code frame-NNNNN.png}, read one at a time in frame
   * order); nothing when it asks for none.
   */
  public static void write(Configuration conf, Path dir, Scene scene) throws IOException {
    boolean gif = scene.wants("gif");
    boolean sheet = scene.wants("sheet");
    String ffmpeg = scene.wants("mp4") ? ImageKeys.FFMPEG.get(conf::get) : null;
    if (!gif && !sheet && ffmpeg == null) {
      return;
    }
    FileSystem fs = FrameWriter.imageFs(conf, dir);
    FrameSequenceWriter out = null;
    try {
      for (int f = 0; f < scene.frames; f++) {
        Path p = new Path(dir, FrameWriter.stem(f) + ".png");
        BufferedImage img;
        try (InputStream in = fs.open(p)) {
          img = ImageIO.read(in);
        }
        if (img == null) {
          throw new IOException(p + ": not a PNG image");
        }
        if (out == null) {
          out = new FrameSequenceWriter(fs, dir, scene.frames, img.getWidth(), img.getHeight(), gif, sheet, ffmpeg,
              scene.fps);
        }
        out.add(img);
      }
      out.finish();
    } finally {
      if (out != null) {
        out.close();
      }
    }
  }

  /** Grid columns of the sheet: {@code ceil(sqrt(frames))}. */
  public int columns() {
    return columns;
  }

  /** Cell size of the sheet: the frame scaled down, aspect kept. */
  public int[] cellSize() {
    return new int[] {cellW, cellH};
  }

  /** Adds the next frame (they come in frame order). */
  public void add(BufferedImage frame) throws IOException {
    if (added >= frames) {
      throw new IllegalStateException("all " + frames + " frames were added already");
    }
    if (frame.getWidth() != width || frame.getHeight() != height) {
      throw new IllegalArgumentException("frame " + added + " is " + frame.getWidth() + "x" + frame.getHeight() + ", expected "
          + width + "x" + height);
    }
    BufferedImage rgb = toRgb8(frame);
    if (gifWriter != null) {
      ImageWriteParam param = gifWriter.getDefaultWriteParam();
      IIOMetadata meta = gifWriter.getDefaultImageMetadata(new ImageTypeSpecifier(rgb), param);
      gifFrameMetadata(meta, added == 0);
      gifWriter.writeToSequence(new IIOImage(rgb, null, meta), param);
    }
    if (sheet != null) {
      drawCell(rgb, added);
    }
    if (mp4 != null) {
      mp4.add(rgb);
    }
    added++;
  }

  /** Ends the GIF, writes the sheet, waits for the MP4's encoder, and renames each to its name. */
  public void finish() throws IOException {
    if (added != frames) {
      throw new IllegalStateException(added + " of " + frames + " frames were added");
    }
    if (gifWriter != null) {
      gifWriter.endWriteSequence();
      gifClosed = true;
      gifIos.close();
      gifOut.commit();
    }
    if (sheet != null && !ImageIO.write(sheet, "png", sheetOut.out)) {
      throw new IOException("no PNG writer available in this JVM");
    }
    if (sheetOut != null) {
      sheetOut.commit();
    }
    if (mp4 != null) {
      mp4.finish();
    }
  }

  @Override
  public void close() throws IOException {
    release(gifWriter, gifClosed ? null : gifIos, gifOut, sheetOut, mp4);
  }

  private static void release(ImageWriter w, ImageOutputStream ios, FrameWriter.Stream gif, FrameWriter.Stream sheet,
      Mp4Encoder mp4) throws IOException {
    try {
      if (w != null) {
        w.dispose();
      }
      if (ios != null) {
        ios.close();
      }
    } finally {
      try {
        if (gif != null) {
          gif.close();
        }
      } finally {
        try {
          if (sheet != null) {
            sheet.close();
          }
        } finally {
          if (mp4 != null) {
            mp4.close();
          }
        }
      }
    }
  }

  /** The delay, no disposal, and (on the first frame) NETSCAPE2.0 looping forever, in the GIF image metadata tree. */
  private void gifFrameMetadata(IIOMetadata meta, boolean first) throws IOException {
    IIOMetadataNode root = (IIOMetadataNode) meta.getAsTree(GIF_METADATA);
    IIOMetadataNode gce = child(root, "GraphicControlExtension");
    gce.setAttribute("disposalMethod", "none");
    gce.setAttribute("userInputFlag", "FALSE");
    gce.setAttribute("transparentColorFlag", "FALSE");
    gce.setAttribute("delayTime", Integer.toString(delayCentis));
    gce.setAttribute("transparentColorIndex", "0");
    if (first) {
      IIOMetadataNode apps = child(root, "ApplicationExtensions");
      IIOMetadataNode app = new IIOMetadataNode("ApplicationExtension");
      app.setAttribute("applicationID", "NETSCAPE");
      app.setAttribute("authenticationCode", "2.0");
      app.setUserObject(new byte[] {1, 0, 0}); // sub-block 1: loop count 0, forever
      apps.appendChild(app);
    }
    meta.setFromTree(GIF_METADATA, root);
  }

  private static IIOMetadataNode child(IIOMetadataNode root, String name) {
    for (int i = 0; i < root.getLength(); i++) {
      if (root.item(i).getNodeName().equalsIgnoreCase(name)) {
        return (IIOMetadataNode) root.item(i);
      }
    }
    IIOMetadataNode n = new IIOMetadataNode(name);
    root.appendChild(n);
    return n;
  }

  /** The frame scaled into its cell, its number drawn in the cell's top-left corner. */
  private void drawCell(BufferedImage rgb, int frame) {
    int x = (frame % columns) * cellW;
    int y = (frame / columns) * cellH;
    Graphics2D g = sheet.createGraphics();
    try {
      Image scaled = cellW == width && cellH == height ? rgb : rgb.getScaledInstance(cellW, cellH, Image.SCALE_AREA_AVERAGING);
      g.drawImage(scaled, x, y, null);
      g.setRenderingHint(RenderingHints.KEY_TEXT_ANTIALIASING, RenderingHints.VALUE_TEXT_ANTIALIAS_ON);
      int size = Math.max(9, Math.min(24, cellH / 8));
      g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, size));
      String label = Integer.toString(frame);
      int tx = x + 2;
      int ty = y + g.getFontMetrics().getAscent() + 1;
      g.setColor(Color.BLACK);
      g.drawString(label, tx + 1, ty + 1);
      g.setColor(Color.WHITE);
      g.drawString(label, tx, ty);
    } finally {
      g.dispose();
    }
  }

  /**
   * The frame as 8-bit sRGB from its raw samples (no colour-space conversion, so a grey PNG's
   * values stay its values): 16-bit samples rounded to 8 bits, grey to R = G = B, alpha
   * composited over black.
   */
  static BufferedImage toRgb8(BufferedImage img) {
    Raster r = img.getRaster();
    int w = img.getWidth();
    int h = img.getHeight();
    int bands = r.getNumBands();
    boolean alpha = img.getColorModel().hasAlpha();
    int colours = bands - (alpha ? 1 : 0);
    if (colours != 1 && colours != 3) {
      throw new IllegalArgumentException("frame of " + bands + " bands: expected grey or RGB, with or without alpha");
    }
    double max = (1 << r.getSampleModel().getSampleSize(0)) - 1;
    BufferedImage out = new BufferedImage(w, h, BufferedImage.TYPE_INT_RGB);
    int[] px = new int[bands * w];
    int[] row = new int[w];
    for (int y = 0; y < h; y++) {
      r.getPixels(0, y, w, 1, px);
      for (int x = 0; x < w; x++) {
        double a = alpha ? px[bands * x + bands - 1] / max : 1;
        int rgb = 0;
        for (int c = 0; c < 3; c++) {
          int v = (int) Math.round(px[bands * x + (colours == 1 ? 0 : c)] / max * a * 255);
          rgb = (rgb << 8) | v;
        }
        row[x] = rgb;
      }
      out.setRGB(0, y, w, 1, row, 0, w);
    }
    return out;
  }
}
