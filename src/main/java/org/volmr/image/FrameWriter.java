package org.volmr.image;

import java.io.IOException;
import java.io.OutputStream;
import java.util.Locale;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FSDataOutputStream;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.volmr.render.Compositing;
import org.volmr.render.Resample;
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
  private final Scene scene;
  private final VolumeMeta meta;
  private final String sceneJson;

  public FrameWriter(Configuration conf, Path dir, Scene scene, VolumeMeta meta) throws IOException {
    this.fs = imageFs(conf, dir);
    this.dir = dir;
    this.projection = scene.projectionMode();
    this.scene = scene;
    this.meta = meta;
    this.sceneJson = scene.toJson();
  }

  /** The file system images are written to: {@code dir}'s, without .crc side files on the local file system. */
  static FileSystem imageFs(Configuration conf, Path dir) throws IOException {
    FileSystem f = dir.getFileSystem(conf);
    return f instanceof org.apache.hadoop.fs.LocalFileSystem ? ((org.apache.hadoop.fs.LocalFileSystem) f).getRaw() : f;
  }

  /** File name stem of a frame: {@code frame-00000}, sorting in frame order. */
  public static String stem(int frame) {
    return String.format(Locale.ROOT, "frame-%05d", frame);
  }

  /**
   * Writes one frame from its raw composited pixels (see {@link Compositing}): the PFM holds the
   * finished image in the projection's units (grey for the scalar projections, RGB over the
   * background for DVR); the PNG maps MIP, MinIP, average and slice over the volume's value range,
   * ray sums over the frame's own range, isosurface shading over [0, 1], DVR colour as is. With
   * {@code transparent} the PNG gets an alpha channel (opacity for DVR, coverage otherwise) and DVR
   * colour is not composited over the background. Isosurfaces also get {@code frame-NNNNN-depth.pfm}.
   * A frame rendered below the output size (2D scale S) is scaled up bilinearly. A window given to
   * a grey projection replaces the value range of its PNG; colour map viridis makes the PNG of a
   * one-channel projection RGB. The PNG carries tEXt chunks: {@code Software}, {@code volmr.scene}
   * (the scene's JSON) and {@code volmr.frame} (frame index, camera and swept value, JSON).
   */
  public void write(int frame, float[] raw, int rw, int rh) throws IOException {
    String stem = stem(frame);
    // the 2D scale: rendered at rw x rh, written at the output size
    int[] size = scene.outputSize(meta);
    int w = size[0];
    int h = size[1];
    int px = w * h;
    float[] finished = Compositing.finishAtOutputSize(scene, meta, raw, rw, rh);
    if (projection == Projection.ISO && scene.wants("depth")) {
      try (Stream s = new Stream(fs, new Path(dir, stem + "-depth.pfm"))) {
        ImageWriters.writePfm(s.out, Resample.bilinear(Compositing.depth(raw, rw * rh), rw, rh, 1, w, h), w, h, 1);
        s.commit();
      }
    }
    if (scene.wants("png")) {
      float[] alpha = scene.transparent ? Resample.bilinear(Compositing.alpha(projection, raw, rw * rh), rw, rh, 1, w, h) : null;
      if (projection == Projection.DVR && alpha != null) {
        raw = Resample.bilinear(raw, rw, rh, 4, w, h);
      }
      float[] values = pngValues(frame, raw, finished, alpha, px);
      int bands = projection.finishedChannels();
      if (bands == 1 && "viridis".equals(scene.colormap)) {
        values = Colormap.viridis(values);
        bands = 3;
      }
      try (Stream s = new Stream(fs, new Path(dir, stem + ".png"))) {
        ImageWriters.writePng(s.out, values, bands, alpha, w, h, scene.pngBits, pngText(frame));
        s.commit();
      }
    }
    if (scene.wants("pfm")) {
      try (Stream s = new Stream(fs, new Path(dir, stem + ".pfm"))) {
        ImageWriters.writePfm(s.out, finished, w, h, projection.finishedChannels());
        s.commit();
      }
    }
  }

  /** The tEXt chunks of a frame's PNG: software, the scene, and the frame's index, camera and swept value. */
  private java.util.Map<String, String> pngText(int frame) throws IOException {
    java.util.Map<String, String> text = new java.util.LinkedHashMap<>();
    text.put("Software", org.volmr.config.Version.NAME);
    text.put("volmr.scene", sceneJson);
    java.util.Map<String, Object> f = new java.util.LinkedHashMap<>();
    f.put("frame", frame);
    f.put("frames", scene.frames);
    org.volmr.scene.Camera c = scene.camera(frame, meta);
    java.util.Map<String, Object> cam = new java.util.LinkedHashMap<>();
    cam.put("kind", c.kind().toString().toLowerCase(Locale.ROOT));
    if (c.isPerspective()) {
      cam.put("eye", c.eye());
    }
    cam.put("centre", c.centre());
    cam.put("dir", c.dir());
    cam.put("up", c.up());
    cam.put("width", c.width());
    cam.put("height", c.height());
    f.put("camera", cam);
    String swept = scene.sweepParameter();
    if (swept != null) {
      f.put(swept, "iso".equals(swept) ? scene.isoValue(meta, frame) : "slice".equals(swept) ? scene.sliceOffset(frame)
          : scene.window(meta, frame));
    }
    text.put("volmr.frame", JSON.writeValueAsString(f));
    return text;
  }

  private static final com.fasterxml.jackson.databind.ObjectMapper JSON = new com.fasterxml.jackson.databind.ObjectMapper();

  /** PNG channel values in [0, 1]. */
  private float[] pngValues(int frame, float[] raw, float[] finished, float[] alpha, int px) {
    if (projection == Projection.DVR) {
      if (alpha == null) {
        return finished;
      }
      float[] straight = new float[3 * px];
      for (int i = 0; i < px; i++) {
        float a = raw[4 * i + 3];
        for (int c = 0; c < 3; c++) {
          straight[3 * i + c] = a > 0 ? raw[4 * i + c] / a : 0f;
        }
      }
      return straight;
    }
    double lo;
    double hi;
    if (projection == Projection.ISO) {
      lo = 0;
      hi = 1;
    } else if (projection == Projection.SUM) {
      lo = Double.POSITIVE_INFINITY;
      hi = Double.NEGATIVE_INFINITY;
      for (int i = 0; i < px; i++) {
        lo = Math.min(lo, finished[i]);
        hi = Math.max(hi, finished[i]);
      }
    } else {
      lo = meta.valueRange[0];
      hi = meta.valueRange[1];
    }
    double[] window = projection == Projection.ISO ? null : scene.windowOrNull(frame);
    if (window != null) {
      lo = window[0];
      hi = window[1];
    }
    double scale = hi > lo ? 1 / (hi - lo) : 0;
    float[] out = new float[px];
    for (int i = 0; i < px; i++) {
      out[i] = (float) ((finished[i] - lo) * scale);
    }
    return out;
  }

  /** Marks the directory complete. */
  public void markSuccess() throws IOException {
    fs.create(new Path(dir, SUCCESS), true).close();
  }

  /** Output to a temporary name, renamed on {@link #commit}, deleted if never committed. */
  static final class Stream implements AutoCloseable {
    final FileSystem fs;
    final Path target;
    final Path tmp;
    final OutputStream out;
    private boolean committed;

    Stream(FileSystem fs, Path target) throws IOException {
      this.fs = fs;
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
