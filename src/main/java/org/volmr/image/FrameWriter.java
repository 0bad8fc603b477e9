package org.volmr.image;

import java.io.IOException;
import java.io.OutputStream;
import java.util.Locale;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FSDataOutputStream;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.volmr.render.Compositing;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.volume.VolumeMeta;

/**
 * Writes finished frames as {@code frame-NNNNN.png} and {@code frame-NNNNN.pfm} into an output
 * directory on any Hadoop FileSystem, each through a temporary name and a rename, and marks the
 * directory complete with {@code _SUCCESS} only after the last frame.
 */
public final class FrameWriter {
  public static final String SUCCESS = "_SUCCESS";

  private final FileSystem fs;
  private final Path dir;
  private final Projection projection;
  private final VolumeMeta meta;

  public FrameWriter(Configuration conf, Path dir, Scene scene, VolumeMeta meta) throws IOException {
    FileSystem f = dir.getFileSystem(conf);
    // images need no .crc side files on the local file system
    this.fs = f instanceof org.apache.hadoop.fs.LocalFileSystem ? ((org.apache.hadoop.fs.LocalFileSystem) f).getRaw() : f;
    this.dir = dir;
    this.projection = scene.projectionMode();
    this.meta = meta;
  }

  /** File name stem of a frame: {@code frame-00000}, sorting in frame order. */
  public static String stem(int frame) {
    return String.format(Locale.ROOT, "frame-%05d", frame);
  }

  /**
   * Writes one finished frame (see {@link Compositing#finish}): MIP, MinIP and average as 8-bit
   * grey PNG over the volume's value range, ray sum as 8-bit grey PNG over the frame's own range,
   * each with a greyscale PFM in its units; DVR as 8-bit RGB PNG plus RGB PFM.
   */
  public void write(int frame, float[] finished, int w, int h) throws IOException {
    write(frame, finished, null, w, h);
  }

  /** As {@link #write(int, float[], int, int)}, plus {@code frame-NNNNN-depth.pfm} when {@code depth} is given. */
  public void write(int frame, float[] finished, float[] depth, int w, int h) throws IOException {
    String stem = stem(frame);
    if (depth != null) {
      try (Stream s = new Stream(new Path(dir, stem + "-depth.pfm"))) {
        ImageWriters.writePfm(s.out, depth, w, h, 1);
        s.commit();
      }
    }
    try (Stream s = new Stream(new Path(dir, stem + ".png"))) {
      if (projection == Projection.SUM) {
        float lo = Float.POSITIVE_INFINITY;
        float hi = Float.NEGATIVE_INFINITY;
        for (int i = 0; i < w * h; i++) {
          lo = Math.min(lo, finished[i]);
          hi = Math.max(hi, finished[i]);
        }
        ImageWriters.writeGreyPng(s.out, finished, w, h, lo, hi);
      } else if (projection == Projection.ISO) {
        ImageWriters.writeGreyPng(s.out, finished, w, h, 0, 1);
      } else if (projection != Projection.DVR) {
        ImageWriters.writeGreyPng(s.out, finished, w, h, meta.valueRange[0], meta.valueRange[1]);
      } else {
        ImageWriters.writeRgbPng(s.out, finished, w, h);
      }
      s.commit();
    }
    try (Stream s = new Stream(new Path(dir, stem + ".pfm"))) {
      ImageWriters.writePfm(s.out, finished, w, h, Compositing.finishedChannels(projection));
      s.commit();
    }
  }

  /** Marks the directory complete. */
  public void markSuccess() throws IOException {
    fs.create(new Path(dir, SUCCESS), true).close();
  }

  /** Output to a temporary name, renamed on {@link #commit}, deleted if never committed. */
  private final class Stream implements AutoCloseable {
    final Path target;
    final Path tmp;
    final OutputStream out;
    private boolean committed;

    Stream(Path target) throws IOException {
      this.target = target;
      this.tmp = new Path(target.getParent(), "_" + target.getName() + ".tmp");
      FSDataOutputStream o = fs.create(tmp, true);
      this.out = new java.io.BufferedOutputStream(o, 1 << 16);
    }

    void commit() throws IOException {
      out.close();
      if (!fs.rename(tmp, target)) {
        throw new IOException("could not rename " + tmp + " to " + target);
      }
      committed = true;
    }

    @Override
    public void close() throws IOException {
      if (!committed) {
        try {
          out.close();
        } finally {
          fs.delete(tmp, false);
        }
      }
    }
  }
}
