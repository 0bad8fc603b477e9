package org.volmr.image;

import java.awt.image.BufferedImage;
import java.io.BufferedOutputStream;
import java.io.IOException;
import java.io.InputStream;
import java.io.InterruptedIOException;
import java.io.OutputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.StandardCopyOption;
import java.util.List;
import java.util.Set;
import java.util.concurrent.ConcurrentHashMap;
import java.util.concurrent.TimeUnit;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.volmr.config.ConfigKey;
import org.volmr.config.Echo;
import org.volmr.scene.Scene;

/**
 * {@code movie.mp4}: H.264 (yuv420p) in MP4, encoded by an {@code ffmpeg} process
 * ({@link ImageKeys#FFMPEG}) that reads the frames as raw 8-bit RGB on its standard input, one
 * after the other in frame order, so nothing here holds more than one frame row. ffmpeg converts
 * them to BT.709 limited-range YUV 4:2:0 (tagged so), encodes them with libx264 at CRF
 * {@value #CRF} and moves the index to the front of the file ({@code +faststart}) so a player
 * starts before the whole file has arrived. H.264 in 4:2:0 wants even dimensions: an odd width or
 * height gets one more column or row, a copy of the last one (a black one would bleed into the
 * last pixels' colour). The file is written under a temporary name and renamed when ffmpeg has
 * succeeded; {@link #close} without {@link #finish} kills ffmpeg, waits for it and removes the
 * temporary file. A failing ffmpeg is reported with its exit status and the last line it wrote
 * to its standard error.
 */
public final class Mp4Encoder implements AutoCloseable {
  public static final String MP4 = "movie.mp4";
  /** libx264's constant rate factor: 18, visually lossless for most content (its default is 23). */
  static final int CRF = 18;
  private static final int STDERR_KEPT = 8192;
  /** ffmpeg programs found to have libx264, so that the check before a render runs once per JVM. */
  private static final Set<String> CHECKED = ConcurrentHashMap.newKeySet();

  private final int width;
  private final int height;
  private final int paddedW;
  private final int paddedH;
  private final FileSystem fs;
  private final Path target;
  /** The file ffmpeg writes: the target's temporary name on the local file system, else a local temporary file. */
  private final java.nio.file.Path encoded;
  /** The target's own local file when it is on the local file system (renamed onto), else null (copied onto). */
  private final java.nio.file.Path localTarget;
  private final Process process;
  private final OutputStream stdin;
  private final Thread stderrReader;
  private final byte[] stderrTail = new byte[STDERR_KEPT];
  private long stderrBytes;
  private final int[] argb;
  private final byte[] row;
  private boolean finished;

  /**
   * Starts {@code ffmpeg} for a movie of {@code width} x {@code height} frames at {@code fps} into
   * {@code dir/movie.mp4} on {@code fs}.
   */
  Mp4Encoder(String ffmpeg, FileSystem fs, Path dir, int width, int height, int fps) throws IOException {
    this.width = width;
    this.height = height;
    this.paddedW = width + (width & 1);
    this.paddedH = height + (height & 1);
    this.fs = fs;
    this.target = new Path(dir, MP4);
    java.io.File local = FrameWriter.Stream.plainLocalFile(fs, FrameWriter.Stream.tmpOf(target));
    if (local != null) {
      encoded = local.toPath();
      localTarget = FrameWriter.Stream.plainLocalFile(fs, target).toPath();
      Files.createDirectories(encoded.getParent());
    } else {
      encoded = Files.createTempFile("volmr-movie-", ".mp4");
      localTarget = null;
    }
    List<String> cmd = List.of(ffmpeg, "-hide_banner", "-nostats", "-loglevel", "error",
        "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", paddedW + "x" + paddedH, "-framerate", Integer.toString(fps),
        "-i", "pipe:0", "-an",
        "-vf", "scale=out_color_matrix=bt709:out_range=tv",
        "-c:v", "libx264", "-crf", Integer.toString(CRF), "-pix_fmt", "yuv420p",
        "-colorspace", "bt709", "-color_primaries", "bt709", "-color_trc", "bt709",
        "-movflags", "+faststart", "-f", "mp4", "-y", encoded.toString());
    Process p;
    try {
      p = new ProcessBuilder(cmd).redirectOutput(ProcessBuilder.Redirect.DISCARD).start();
    } catch (IOException e) {
      Files.deleteIfExists(encoded);
      throw new IOException(target + ": could not start " + Echo.quote(ffmpeg) + " to encode it: " + e.getMessage(), e);
    }
    process = p;
    stdin = new BufferedOutputStream(p.getOutputStream(), 1 << 16);
    stderrReader = new Thread(this::readStderr, "volmr-mp4-stderr");
    stderrReader.setDaemon(true);
    stderrReader.start();
    argb = new int[width];
    row = new byte[3 * paddedW];
  }

  /**
   * Refuses, with one line naming what to install, a scene asking for {@code mp4} when the
   * configured ffmpeg cannot be run or has no H.264 encoder; nothing for other scenes.
   */
  public static void require(Scene scene, ConfigKey.Lookup conf) {
    if (!scene.wants("mp4")) {
      return;
    }
    String ffmpeg = ImageKeys.FFMPEG.get(conf);
    if (CHECKED.contains(ffmpeg)) {
      return;
    }
    String fix = "install ffmpeg (apt-get install ffmpeg as root, or scripts/setup) or set " + ImageKeys.FFMPEG.key()
        + " to its path";
    String encoders;
    try {
      Process p = new ProcessBuilder(ffmpeg, "-hide_banner", "-encoders").redirectErrorStream(true).start();
      p.getOutputStream().close();
      try (InputStream in = p.getInputStream()) {
        encoders = new String(in.readNBytes(1 << 20), StandardCharsets.UTF_8);
        in.transferTo(OutputStream.nullOutputStream());
      } finally {
        reap(p);
      }
    } catch (IOException e) {
      throw new IllegalArgumentException("--outputs mp4 needs ffmpeg, and " + Echo.quote(ffmpeg) + " cannot be run: " + fix);
    }
    if (!encoders.contains(" libx264 ")) {
      throw new IllegalArgumentException("--outputs mp4 needs ffmpeg with its H.264 encoder, which " + Echo.quote(ffmpeg)
          + " lacks: " + fix);
    }
    CHECKED.add(ffmpeg);
  }

  /** Waits for a process that has been told to end, killing it after 30 s; never leaves it unreaped. */
  private static void reap(Process p) {
    boolean interrupted = false;
    try {
      while (true) {
        try {
          if (!p.waitFor(30, TimeUnit.SECONDS)) {
            p.destroyForcibly();
            p.waitFor();
          }
          return;
        } catch (InterruptedException e) {
          interrupted = true;
          p.destroyForcibly();
        }
      }
    } finally {
      if (interrupted) {
        Thread.currentThread().interrupt();
      }
    }
  }

  /** Sends the next frame (8-bit RGB, {@code width} x {@code height}), padded to even dimensions. */
  void add(BufferedImage rgb) throws IOException {
    try {
      for (int y = 0; y < paddedH; y++) {
        rgb.getRGB(0, Math.min(y, height - 1), width, 1, argb, 0, width);
        for (int x = 0; x < paddedW; x++) {
          int v = argb[Math.min(x, width - 1)];
          row[3 * x] = (byte) (v >> 16);
          row[3 * x + 1] = (byte) (v >> 8);
          row[3 * x + 2] = (byte) v;
        }
        stdin.write(row);
      }
    } catch (IOException e) {
      throw failure("stopped reading frames", e);
    }
  }

  /** Ends the input, waits for ffmpeg and, when it succeeded, puts the movie under its name. */
  void finish() throws IOException {
    try {
      stdin.close();
    } catch (IOException e) {
      throw failure("stopped reading frames", e);
    }
    int exit;
    try {
      exit = process.waitFor();
      stderrReader.join();
    } catch (InterruptedException e) {
      Thread.currentThread().interrupt();
      throw new InterruptedIOException("interrupted while encoding " + target);
    }
    if (exit != 0) {
      throw failure("failed with exit status " + exit, null);
    }
    if (localTarget != null) {
      Files.move(encoded, localTarget, StandardCopyOption.ATOMIC_MOVE);
    } else {
      try (FrameWriter.Stream s = new FrameWriter.Stream(fs, target)) {
        Files.copy(encoded, s.out);
        s.commit();
      }
      Files.delete(encoded);
    }
    finished = true;
  }

  /** Kills ffmpeg when it has not finished, waits for it, and removes what it wrote. */
  @Override
  public void close() throws IOException {
    try {
      if (process.isAlive()) {
        process.destroyForcibly();
      }
      reap(process);
      try {
        stdin.close();
      } catch (IOException e) {
        // ffmpeg is gone: nothing more can reach it
      }
    } finally {
      if (!finished) {
        Files.deleteIfExists(encoded);
      }
    }
  }

  /** The error of an ffmpeg that {@code what}: its exit status and its last line on standard error, once it has ended. */
  private IOException failure(String what, IOException cause) {
    String detail = what;
    if (cause != null) {
      // a write to a closed pipe: ffmpeg ended early; say why it did
      try {
        if (process.waitFor(10, TimeUnit.SECONDS)) {
          stderrReader.join(1000);
          detail = what + " (exit status " + process.exitValue() + ")";
        }
      } catch (InterruptedException e) {
        Thread.currentThread().interrupt();
      }
    }
    String last = lastStderrLine();
    return new IOException(target.getName() + ": the encoder (ffmpeg) " + detail + (last.isEmpty() ? "" : ": " + last), cause);
  }

  private void readStderr() {
    byte[] buf = new byte[4096];
    try (InputStream err = process.getErrorStream()) {
      for (int n; (n = err.read(buf)) > 0;) {
        synchronized (stderrTail) {
          for (int i = 0; i < n; i++) {
            stderrTail[(int) (stderrBytes++ % STDERR_KEPT)] = buf[i];
          }
        }
      }
    } catch (IOException e) {
      // the process is gone; what it wrote so far is kept
    }
  }

  /** The last non-empty line ffmpeg wrote to its standard error (at most 300 characters), or "". */
  private String lastStderrLine() {
    String text;
    synchronized (stderrTail) {
      int n = (int) Math.min(stderrBytes, STDERR_KEPT);
      byte[] b = new byte[n];
      for (int i = 0; i < n; i++) {
        b[i] = stderrTail[(int) ((stderrBytes - n + i) % STDERR_KEPT)];
      }
      text = new String(b, StandardCharsets.UTF_8);
    }
    String[] lines = text.split("\r?\n|\r");
    for (int i = lines.length - 1; i >= 0; i--) {
      String l = lines[i].trim();
      if (!l.isEmpty()) {
        return l.length() > 300 ? l.substring(0, 300) + "..." : l;
      }
    }
    return "";
  }
}
