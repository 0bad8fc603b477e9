package org.volmr.image;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.awt.image.BufferedImage;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.Map;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileSystem;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.FakeTools;
import org.volmr.testutil.Movies;

/**
 * movie.mp4 through ffmpeg: what ffprobe reports, frames decoded back against what went in, odd
 * sizes padded, and a missing or failing encoder.
 */
class Mp4EncoderTest {
  @TempDir
  Path tmp;

  static FileSystem fs() throws Exception {
    return FileSystem.getLocal(new Configuration()).getRaw();
  }

  org.apache.hadoop.fs.Path dir() {
    return new org.apache.hadoop.fs.Path(tmp.toUri());
  }

  /** A smooth colour field with a disk that moves with {@code f}, so every frame differs from the others. */
  static BufferedImage frame(int w, int h, int f) {
    BufferedImage b = new BufferedImage(w, h, BufferedImage.TYPE_INT_RGB);
    double cx = 10 + 7 * f;
    double cy = h / 2.0;
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < w; x++) {
        int r = 255 * x / Math.max(1, w - 1);
        int g = 255 * y / Math.max(1, h - 1);
        int bl = 60 + 25 * f;
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) < 64) {
          r = 250;
          g = 240;
          bl = 20;
        }
        b.setRGB(x, y, r << 16 | g << 8 | bl);
      }
    }
    return b;
  }

  private static Scene scene(String... outputs) {
    SceneSpec s = new SceneSpec();
    s.outputs = new java.util.ArrayList<>(List.of(outputs));
    return s.build();
  }

  @Test
  void movieIsH264Yuv420pWithEveryFrameInOrderPaddedToEvenDimensions() throws Exception {
    Movies.assumeInstalled();
    int n = 6;
    int w = 65;
    int h = 49;
    try (FrameSequenceWriter out = new FrameSequenceWriter(fs(), dir(), n, w, h, false, false, "ffmpeg", 25)) {
      for (int f = 0; f < n; f++) {
        out.add(frame(w, h, f));
      }
      out.finish();
    }
    Path mp4 = tmp.resolve(Mp4Encoder.MP4);
    try (java.util.stream.Stream<Path> files = Files.list(tmp)) {
      assertEquals(List.of(mp4), files.toList(), "the movie alone, no temporary file");
    }
    Map<String, String> p = Movies.probe(mp4);
    assertEquals("h264", p.get("codec_name"), p.toString());
    assertEquals("yuv420p", p.get("pix_fmt"), p.toString());
    assertEquals("66", p.get("width"), "65 padded to even: " + p);
    assertEquals("50", p.get("height"), "49 padded to even: " + p);
    assertEquals(Integer.toString(n), p.get("nb_read_frames"), p.toString());
    assertEquals("25/1", p.get("r_frame_rate"), p.toString());
    assertTrue(p.get("format_name").contains("mp4"), p.toString());
    // +faststart: the index (moov) comes before the media data (mdat), so playback starts before the file is whole
    String bytes = new String(Files.readAllBytes(mp4), StandardCharsets.ISO_8859_1);
    assertTrue(bytes.indexOf("moov") >= 0 && bytes.indexOf("moov") < bytes.indexOf("mdat"), "moov before mdat");

    List<BufferedImage> decoded = Movies.decode(mp4, 66, 50);
    assertEquals(n, decoded.size());
    for (int f = 0; f < n; f++) {
      BufferedImage d = decoded.get(f).getSubimage(0, 0, w, h);
      double[] own = Movies.difference(frame(w, h, f), d);
      assertTrue(Movies.withinTolerance(own),
          "decoded frame " + f + " within tolerance: RGB mean " + own[0] + ", luma mean " + own[2] + ", at most " + own[3]);
      for (int k = 0; k < n; k++) {
        if (k != f) {
          assertTrue(Movies.difference(frame(w, h, k), d)[0] > own[0], "decoded frame " + f + " is closer to " + f + " than to " + k);
        }
      }
      // the added column and row repeat the last ones
      BufferedImage lastColumn = frame(w, h, f).getSubimage(w - 1, 0, 1, h);
      assertTrue(Movies.difference(lastColumn, decoded.get(f).getSubimage(w, 0, 1, h))[0] <= Movies.MEAN_TOLERANCE,
          "padding column copies the last column");
      BufferedImage lastRow = frame(w, h, f).getSubimage(0, h - 1, w, 1);
      assertTrue(Movies.difference(lastRow, decoded.get(f).getSubimage(0, h, w, 1))[0] <= Movies.MEAN_TOLERANCE,
          "padding row copies the last row");
    }
  }

  @Test
  void evenDimensionsAreKeptAndTenThousandFramesStreamThrough() throws Exception {
    Movies.assumeInstalled();
    int n = 10_000;
    try (FrameSequenceWriter out = new FrameSequenceWriter(fs(), dir(), n, 16, 12, false, false, "ffmpeg", 10)) {
      for (int f = 0; f < n; f++) {
        out.add(frame(16, 12, f % 4));
      }
      out.finish();
    }
    Map<String, String> p = Movies.probe(tmp.resolve(Mp4Encoder.MP4));
    assertEquals("16", p.get("width"), p.toString());
    assertEquals("12", p.get("height"), p.toString());
    assertEquals("10000", p.get("nb_read_frames"), p.toString());
    assertEquals("10/1", p.get("r_frame_rate"), p.toString());
  }

  @Test
  void onAFileSystemOtherThanThePlainLocalOneTheMovieIsEncodedLocallyAndCopiedUp() throws Exception {
    Movies.assumeInstalled();
    Path localTmp = Path.of(System.getProperty("java.io.tmpdir"));
    long before = countMovieTemporaries(localTmp);
    // Hadoop's checksummed local file system stands in for HDFS: ffmpeg cannot write into it directly
    FileSystem checksummed = FileSystem.getLocal(new Configuration());
    try (FrameSequenceWriter out = new FrameSequenceWriter(checksummed, dir(), 3, 20, 10, false, false, "ffmpeg", 10)) {
      for (int f = 0; f < 3; f++) {
        out.add(frame(20, 10, f));
      }
      out.finish();
    }
    Map<String, String> p = Movies.probe(tmp.resolve(Mp4Encoder.MP4));
    assertEquals("h264", p.get("codec_name"), p.toString());
    assertEquals("3", p.get("nb_read_frames"), p.toString());
    assertFalse(Files.exists(tmp.resolve("_" + Mp4Encoder.MP4 + ".tmp")), "renamed into place");
    assertEquals(before, countMovieTemporaries(localTmp), "the local copy removed");
  }

  private static long countMovieTemporaries(Path dir) throws IOException {
    try (java.util.stream.Stream<Path> files = Files.list(dir)) {
      return files.filter(f -> f.getFileName().toString().startsWith("volmr-movie-")).count();
    }
  }

  @Test
  void anEncoderThatFailsLeavesNoMovieNoProcessAndSaysWhy() throws Exception {
    long before = ProcessHandle.current().children().count();
    // fails at once: the frames (192 KiB each, more than a pipe holds) meet a closed pipe
    String early = FakeTools.executable(tmp.resolve("early"), "#!/bin/sh\necho 'encoder: no space for the movie' >&2\nexit 3\n")
        .toString();
    org.apache.hadoop.fs.Path out1 = new org.apache.hadoop.fs.Path(tmp.resolve("early-out").toUri());
    IOException e1 = assertThrows(IOException.class, () -> {
      try (FrameSequenceWriter w = new FrameSequenceWriter(fs(), out1, 3, 256, 256, false, false, early, 10)) {
        for (int f = 0; f < 3; f++) {
          w.add(frame(256, 256, f));
        }
        w.finish();
      }
    });
    assertTrue(e1.getMessage().contains("movie.mp4") && e1.getMessage().contains("exit status 3")
        && e1.getMessage().contains("encoder: no space for the movie"), e1.getMessage());
    // reads every frame, then fails
    String late = FakeTools.executable(tmp.resolve("late"), "#!/bin/sh\ncat >/dev/null\necho 'encoder: broken' >&2\nexit 1\n")
        .toString();
    org.apache.hadoop.fs.Path out2 = new org.apache.hadoop.fs.Path(tmp.resolve("late-out").toUri());
    IOException e2 = assertThrows(IOException.class, () -> {
      try (FrameSequenceWriter w = new FrameSequenceWriter(fs(), out2, 2, 8, 8, false, false, late, 10)) {
        w.add(frame(8, 8, 0));
        w.add(frame(8, 8, 1));
        w.finish();
      }
    });
    assertTrue(e2.getMessage().contains("failed with exit status 1: encoder: broken"), e2.getMessage());
    for (String d : new String[] {"early-out", "late-out"}) {
      try (java.util.stream.Stream<Path> files = Files.list(tmp.resolve(d))) {
        assertEquals(0, files.count(), d + ": no movie and no temporary file left");
      }
    }
    assertEquals(before, ProcessHandle.current().children().filter(ProcessHandle::isAlive).count(), "every encoder reaped");
  }

  @Test
  void closedUnfinishedStopsTheEncoderAndLeavesNothing() throws Exception {
    Movies.assumeInstalled();
    long before = ProcessHandle.current().children().count();
    try (FrameSequenceWriter w = new FrameSequenceWriter(fs(), dir(), 5, 32, 32, false, false, "ffmpeg", 10)) {
      w.add(frame(32, 32, 0));
      w.add(frame(32, 32, 1));
    }
    try (java.util.stream.Stream<Path> files = Files.list(tmp)) {
      assertEquals(0, files.count(), "no movie and no temporary file left");
    }
    assertEquals(before, ProcessHandle.current().children().filter(ProcessHandle::isAlive).count(), "the encoder reaped");
  }

  @Test
  void aMissingEncoderIsRefusedNamingWhatToInstall() throws Exception {
    String missing = tmp.resolve("no-such-ffmpeg").toString();
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> Mp4Encoder.require(scene("png", "mp4"), k -> ImageKeys.FFMPEG.key().equals(k) ? missing : null));
    assertTrue(e.getMessage().contains("--outputs mp4 needs ffmpeg") && e.getMessage().contains("apt-get install ffmpeg")
        && e.getMessage().contains(ImageKeys.FFMPEG.key()) && e.getMessage().contains(missing), e.getMessage());
    assertFalse(e.getMessage().contains("\n"), "one line");
    // an ffmpeg built without the H.264 encoder
    String noH264 = FakeTools.executable(tmp.resolve("ffmpeg-no-h264"),
        "#!/bin/sh\necho ' V....D mpeg4                MPEG-4 part 2'\n").toString();
    IllegalArgumentException e2 = assertThrows(IllegalArgumentException.class,
        () -> Mp4Encoder.require(scene("png", "mp4"), k -> ImageKeys.FFMPEG.key().equals(k) ? noH264 : null));
    assertTrue(e2.getMessage().contains("H.264 encoder") && e2.getMessage().contains("apt-get install ffmpeg"), e2.getMessage());
    // a scene without mp4 needs no encoder
    Mp4Encoder.require(scene("png", "gif"), k -> ImageKeys.FFMPEG.key().equals(k) ? missing : null);
    String withH264 = FakeTools.executable(tmp.resolve("ffmpeg-h264"),
        "#!/bin/sh\necho ' V....D libx264              libx264 H.264 / AVC'\n").toString();
    Mp4Encoder.require(scene("png", "mp4"), k -> ImageKeys.FFMPEG.key().equals(k) ? withH264 : null);
  }
}
