package org.volmr.testutil;

import java.awt.image.BufferedImage;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import org.junit.jupiter.api.Assumptions;

/**
 * movie.mp4 read back with Debian's ffprobe and ffmpeg (scripts/setup installs them): its stream's
 * fields, and its frames decoded to 8-bit RGB. {@link #assumeInstalled} skips a test, naming the
 * tools, where they are not.
 */
public final class Movies {
  private Movies() {}

  /**
   * Largest mean absolute difference (8-bit levels over R, G and B) allowed between a frame and its
   * decoded copy. YUV 4:2:0 keeps one colour per 2x2 pixels, so a pixel on a sharp colour edge can
   * come back far off in R, G or B (up to 170 levels of blue at Mp4EncoderTest's yellow disk on a
   * blue field), but luma is kept per pixel: {@link #LUMA_MEAN_TOLERANCE} and {@link #LUMA_TOLERANCE}
   * bound what CRF 18's quantisation costs it. Measured on Mp4EncoderTest's frames (65x49, a smooth field and a
   * sharp disk): RGB mean 3.25-3.33, luma mean 1.26-1.59, luma at most 12.4-20.6; the bounds leave
   * room for another libx264 build or thread count.
   */
  public static final double MEAN_TOLERANCE = 5;
  /** Largest mean absolute difference of BT.709 luma, 8-bit levels. */
  public static final double LUMA_MEAN_TOLERANCE = 2.5;
  /** Largest absolute difference of any pixel's BT.709 luma, 8-bit levels. */
  public static final double LUMA_TOLERANCE = 32;

  /** Whether {@link #difference}'s result lies within the three bounds above. */
  public static boolean withinTolerance(double[] difference) {
    return difference[0] <= MEAN_TOLERANCE && difference[2] <= LUMA_MEAN_TOLERANCE && difference[3] <= LUMA_TOLERANCE;
  }

  /** Skips the test when ffprobe or ffmpeg cannot be run. */
  public static void assumeInstalled() {
    Assumptions.assumeTrue(runs("ffprobe") && runs("ffmpeg"),
        "ffprobe and ffmpeg not installed (scripts/setup installs Debian's ffmpeg): the MP4 checks are skipped");
  }

  private static boolean runs(String tool) {
    try {
      Process p = new ProcessBuilder(tool, "-version").redirectErrorStream(true)
          .redirectOutput(ProcessBuilder.Redirect.DISCARD).start();
      return p.waitFor() == 0;
    } catch (IOException e) {
      return false;
    } catch (InterruptedException e) {
      Thread.currentThread().interrupt();
      return false;
    }
  }

  /**
   * The first video stream's {@code codec_name}, {@code pix_fmt}, {@code width}, {@code height},
   * {@code r_frame_rate} and {@code nb_read_frames} (ffprobe decodes and counts every frame), and
   * the container's {@code format_name}.
   */
  public static Map<String, String> probe(Path mp4) throws IOException, InterruptedException {
    String out = run(List.of("ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames", "-show_entries",
        "stream=codec_name,pix_fmt,width,height,r_frame_rate,nb_read_frames:format=format_name", "-of",
        "default=noprint_wrappers=1", mp4.toString()));
    Map<String, String> m = new LinkedHashMap<>();
    for (String line : out.split("\n")) {
      int eq = line.indexOf('=');
      if (eq > 0) {
        m.put(line.substring(0, eq).trim(), line.substring(eq + 1).trim());
      }
    }
    return m;
  }

  /** Every frame of {@code mp4} ({@code w} x {@code h} pixels, as stored) decoded by ffmpeg to 8-bit RGB, in order. */
  public static List<BufferedImage> decode(Path mp4, int w, int h) throws IOException, InterruptedException {
    Process p = new ProcessBuilder("ffmpeg", "-v", "error", "-i", mp4.toString(), "-f", "rawvideo", "-pix_fmt", "rgb24",
        "pipe:1").redirectError(ProcessBuilder.Redirect.DISCARD).start();
    p.getOutputStream().close();
    byte[] raw = p.getInputStream().readAllBytes();
    if (p.waitFor() != 0) {
      throw new IOException("ffmpeg could not decode " + mp4);
    }
    int size = 3 * w * h;
    if (raw.length % size != 0) {
      throw new IOException(raw.length + " decoded bytes are not whole " + w + "x" + h + " frames");
    }
    List<BufferedImage> frames = new ArrayList<>();
    for (int off = 0; off < raw.length; off += size) {
      BufferedImage b = new BufferedImage(w, h, BufferedImage.TYPE_INT_RGB);
      for (int i = 0; i < w * h; i++) {
        int k = off + 3 * i;
        b.setRGB(i % w, i / w, (raw[k] & 0xff) << 16 | (raw[k + 1] & 0xff) << 8 | (raw[k + 2] & 0xff));
      }
      frames.add(b);
    }
    return frames;
  }

  /**
   * How {@code b} differs from {@code a}, pixel for pixel: the mean absolute difference over R, G
   * and B (8-bit levels), the largest of one channel, and the mean and largest absolute difference
   * of BT.709 luma ({@code 0.2126 R + 0.7152 G + 0.0722 B}), which YUV 4:2:0 keeps per pixel while
   * it keeps colour per 2x2 pixels.
   */
  public static double[] difference(BufferedImage a, BufferedImage b) {
    double sum = 0;
    int max = 0;
    double luma = 0;
    double lumaSum = 0;
    for (int y = 0; y < a.getHeight(); y++) {
      for (int x = 0; x < a.getWidth(); x++) {
        int p = a.getRGB(x, y);
        int q = b.getRGB(x, y);
        double[] dc = new double[3];
        for (int c = 0; c < 3; c++) {
          int s = 16 - 8 * c;
          dc[c] = ((p >> s) & 0xff) - ((q >> s) & 0xff);
          sum += Math.abs(dc[c]);
          max = Math.max(max, (int) Math.abs(dc[c]));
        }
        double dl = Math.abs(0.2126 * dc[0] + 0.7152 * dc[1] + 0.0722 * dc[2]);
        lumaSum += dl;
        luma = Math.max(luma, dl);
      }
    }
    int n = a.getWidth() * a.getHeight();
    return new double[] {sum / (3.0 * n), max, lumaSum / n, luma};
  }

  private static String run(List<String> cmd) throws IOException, InterruptedException {
    Process p = new ProcessBuilder(cmd).redirectErrorStream(true).start();
    p.getOutputStream().close();
    String out = new String(p.getInputStream().readAllBytes(), StandardCharsets.UTF_8);
    if (p.waitFor() != 0) {
      throw new IOException(String.join(" ", cmd) + " failed: " + out);
    }
    return out;
  }
}
