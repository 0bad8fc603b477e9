package org.volmr.fuzz;

import static org.volmr.fuzz.FuzzTest.*;
import static org.volmr.fuzz.Mutations.*;
import static org.volmr.fuzz.Oracle.*;

import com.fasterxml.jackson.databind.JsonNode;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.Map;
import java.util.Random;
import java.util.TreeMap;
import org.volmr.image.PfmReader;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.VolumeMeta;

/**
 * The fuzzer's targets of mutated files ({@link FuzzTest.Target}): raw and gzip NRRD, NIfTI-1,
 * MetaImage, VTK image and DICOM sources (imported, then rendered by {@code reference}), a bricked volume's volume.json and
 * bricks.seq, scene and transfer-function files, each case judged as {@link FuzzTest} describes.
 */
final class FileTargets {
  private FileTargets() {}

  static Mutation mutate(Target t, Random r) throws Exception {
    byte[] o = originals.get(t);
    switch (t) {
      case NRRD_RAW -> {
        int h = dataStart.get(t);
        int pick = r.nextInt(10);
        if (pick < 3) {
          return mutateNrrdHeader(r, o, h);
        }
        return pick < 7 ? mutateBytes(r, o, 0, h) : mutateBytes(r, o, 0, o.length);
      }
      case NRRD_GZIP -> {
        int h = indexOf(o, "\n\n".getBytes(StandardCharsets.US_ASCII)) + 2;
        int pick = r.nextInt(10);
        if (pick < 2) {
          return mutateNrrdHeader(r, o, h);
        }
        return pick < 4 ? mutateBytes(r, o, 0, h) : mutateBytes(r, o, h, o.length);
      }
      case NIFTI -> {
        return r.nextInt(10) < 7 ? mutateBytes(r, o, 0, 352) : mutateBytes(r, o, 0, o.length);
      }
      case MHA_RAW, MHA_ZLIB, VTI_BINARY, VTI_ZLIB -> {
        return SourceFiles.mutate(t, r);
      }
      case DICOM -> {
        return r.nextInt(10) < 7 ? mutateBytes(r, o, 0, dataStart.get(t)) : mutateBytes(r, o, 0, o.length);
      }
      case BRICKS_SEQ -> {
        return mutateBytes(r, o, 0, o.length);
      }
      default -> {
        int pick = r.nextInt(10);
        if (pick < 3) {
          return extremeNumber(r, o);
        }
        return pick < 7 ? mutateJson(r, o) : mutateBytes(r, o, 0, o.length);
      }
    }
  }

  static Outcome sourceCase(Target t, Random r, Path dir) throws Exception {
    return judgeSource(t, mutate(t, r), dir);
  }

  /** Imports and renders a mutated source file in {@code dir} and judges the outcome as {@link FuzzTest} describes. */
  static Outcome judgeSource(Target t, Mutation m, Path dir) throws Exception {
    Path src = dir.resolve("in" + ext(t));
    Files.write(src, m.bytes);
    Path vol = dir.resolve("vol");
    CliRunner.Result imp = CliRunner.run(conf, "import", src.toString(), "--brick", "6", "--out", vol.toString());
    if (imp.exit != 0) {
      return refused(imp, vol, m.what, "import", EITHER, src.toString());
    }
    Path out = dir.resolve("ref");
    CliRunner.Result ref = run(vol, out, VIEW);
    if (ref.exit != 0) {
      // a render whose work is bounded names the spacing or step at fault (docs/usage.md, "Limits")
      Outcome o = refused(ref, out, m.what, "reference", EITHER, vol.toString(), "spacing", "--step");
      return o.failure() != null ? o : new Outcome("imports, render refused: " + o.kind(), null);
    }
    byte[] img = Files.readAllBytes(out.resolve("frame-00000.pfm"));
    if (Arrays.equals(img, baseImageFor(t, dir))) {
      return new Outcome("exit 0, identical image", null);
    }
    String meta = describe(Files.readString(vol.resolve(VolumeMeta.META_FILE)));
    // bytes replaced in the voxel data, or in a range that runs from the header into them while the
    // volume's description stayed the same (the header bytes it changed are ones the reader ignores)
    boolean touchesVoxels = m.inPlace && dataStart.containsKey(t) && m.to > dataStart.get(t);
    boolean voxelsOnly = touchesVoxels && (m.from >= dataStart.get(t) || meta.equals(baseMeta.get(t)));
    if (voxelsOnly && t != Target.NRRD_GZIP) {
      return new Outcome("exit 0, data changed (uncompressed voxels, no checksum)", null);
    }
    if (!meta.equals(baseMeta.get(t))) {
      return new Outcome("exit 0, header changed (valid header of another volume)", null);
    }
    return new Outcome(null, "different image with the same volume description: " + m.what);
  }

  /** The baseline image of a source target's unmutated import (the raw NRRD's is computed once). */
  static byte[] baseImageFor(Target t, Path dir) throws Exception {
    if (t == Target.NRRD_RAW) {
      return baseImage;
    }
    synchronized (baseImages) {
      byte[] b = baseImages.get(t);
      if (b == null) {
        b = reference(tmp.resolve("vol-" + t), tmp.resolve("base-ref-" + t), VIEW);
        baseImages.put(t, b);
      }
      return b;
    }
  }

  static final Map<Target, byte[]> baseImages = new TreeMap<>();

  static Outcome volumeCase(Target t, Random r, Path dir, boolean job) throws Exception {
    Path vol = dir.resolve("vol");
    Files.createDirectories(vol);
    try (var files = Files.list(baseVolume)) {
      for (Path f : (Iterable<Path>) files::iterator) {
        Files.copy(f, vol.resolve(f.getFileName()));
      }
    }
    String name = t == Target.VOLUME_JSON ? VolumeMeta.META_FILE : VolumeMeta.BRICKS_FILE;
    Mutation m = mutate(t, r);
    Files.write(vol.resolve(name), m.bytes);
    // mostly as a hand edit would leave it (no .crc), sometimes with Hadoop's checksum file still there
    boolean keepCrc = r.nextInt(5) == 0;
    if (!keepCrc) {
      Files.delete(vol.resolve("." + name + ".crc"));
    }
    boolean changed = !Arrays.equals(m.bytes, originals.get(t));
    Path out = dir.resolve("out");
    CliRunner.Result res = job ? CliRunner.run(conf, "render", vol.toString(), VIEW[0], VIEW[1], VIEW[2], VIEW[3], VIEW[4],
        VIEW[5], "--out", out.toString()) : run(vol, out, VIEW);
    if (res.exit != 0) {
      // the line names the file at fault, volume.json or the file it disagrees with
      return refused(res, out, m.what, job ? "render" : "reference", DATA, vol.toString());
    }
    byte[] img = Files.readAllBytes(out.resolve("frame-00000.pfm"));
    byte[] base = job ? baseJobImage : baseImage;
    if (Arrays.equals(img, base)) {
      return new Outcome("exit 0, identical image", null);
    }
    if (keepCrc && changed) {
      return new Outcome(null, "rendered despite Hadoop's .crc: " + m.what);
    }
    if (t == Target.VOLUME_JSON) {
      return new Outcome("exit 0, metadata edited (volume.json without .crc, still valid)", null);
    }
    return new Outcome(null, "corrupt bricks.seq rendered a different image: " + m.what);
  }

  static Outcome sceneCase(Target t, Random r, Path dir) throws Exception {
    Mutation m = mutate(t, r);
    Path f = dir.resolve(t == Target.SCENE ? "scene.json" : "tf.json");
    Files.write(f, m.bytes);
    Path out = dir.resolve("out");
    CliRunner.Result res = t == Target.SCENE ? run(baseVolume, out, "--scene", f.toString())
        : run(baseVolume, out, "--projection", "dvr", "--view", "30,25", "--size", "16x16", "--tf", f.toString());
    if (res.exit != 0) {
      return refused(res, out, m.what, "reference", CONTENT, f.toString());
    }
    String size = t == Target.SCENE ? sizeFault(m.bytes, pfm(out, 0)) : null;
    if (size != null) {
      return new Outcome(null, size + ": " + m.what);
    }
    float[] px = pfmPixels(out);
    for (float v : px) {
      if (!Float.isFinite(v)) {
        return new Outcome(null, "non-finite pixel from a valid scene: " + m.what);
      }
    }
    byte[] img = Files.readAllBytes(out.resolve("frame-00000.pfm"));
    if (t == Target.SCENE && Arrays.equals(img, baseDvrImage)) {
      return new Outcome("exit 0, identical image", null);
    }
    return new Outcome(t == Target.SCENE ? "exit 0, valid scene" : "exit 0, valid transfer function", null);
  }

  /**
   * Whether a scene that rendered has the size it asks for: a {@code width} or {@code height} that
   * is a number must be a whole one (12.7 is refused, not cut to 12) and the frame's; null when so.
   */
  static String sizeFault(byte[] scene, PfmReader img) {
    JsonNode root;
    try {
      root = JSON.readTree(scene);
    } catch (java.io.IOException e) {
      return "exit 0 for a scene that is not JSON";
    }
    int[] got = {img.width, img.height};
    String[] fields = {"width", "height"};
    for (int a = 0; a < 2; a++) {
      JsonNode n = root == null ? null : root.get(fields[a]);
      if (n != null && n.isNumber() && (n.doubleValue() != Math.rint(n.doubleValue()) || n.doubleValue() != got[a])) {
        return "scene " + fields[a] + " " + n + " rendered a frame " + got[a] + " wide/high";
      }
    }
    return null;
  }

}
