package org.volmr.fuzz;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.ObjectMapper;
import com.fasterxml.jackson.databind.node.ArrayNode;
import com.fasterxml.jackson.databind.node.ObjectNode;
import java.io.File;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.Map;
import java.util.Random;
import java.util.TreeMap;
import java.util.concurrent.ExecutorService;
import java.util.concurrent.Executors;
import java.util.concurrent.Future;
import java.util.concurrent.TimeUnit;
import java.util.concurrent.TimeoutException;
import java.util.regex.Pattern;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileUtil;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.VolumeMeta;

/**
 * A seeded fuzzer for every file VolMR reads: random mutations (bit flips, byte changes,
 * truncation, insertion, deletion, duplicated ranges; for text formats also removed, duplicated and
 * retyped JSON fields, removed or duplicated header lines and extreme numbers) of a valid raw NRRD,
 * gzip NRRD and NIfTI-1 file, a bricked volume's volume.json and bricks.seq, a scene file and a
 * transfer-function file. Each case runs the CLI in process ({@code import}, then the
 * {@code reference} renderer; a few bricks.seq cases run the full MapReduce {@code render} job) under
 * a time limit. Allowed outcomes:
 *
 * <ul>
 *   <li>exit 1 or 2 with exactly one error line on stderr ({@code volmr ...: error: ...}; warning
 *       lines may come before it), no stack trace, no message of an unexpected runtime exception
 *       (null pointer, index out of bounds, ...) and no {@code _SUCCESS} left;
 *   <li>exit 0 with an image byte-identical to the unmutated render;
 *   <li>exit 0 with another image only where nothing could have caught the change: "data changed"
 *       when the mutation replaced voxel bytes of an uncompressed file (raw NRRD, NIfTI: they carry no
 *       checksum) without moving or resizing them; "header changed" when a NRRD or NIfTI header
 *       still parses and the imported volume.json shows a different volume (dims, type, spacing,
 *       value mapping); "metadata edited" when volume.json was changed with its {@code .crc} side
 *       file removed (volume.json has no checksum of its own) and still validates; "valid scene"
 *       or "valid transfer function" when a mutated scene or transfer function is still valid (it
 *       is another scene, not corrupt data; its image must be finite).
 * </ul>
 *
 * <p>Never a hang, an uncaught exception, a stack trace, or a different image from a compressed
 * file or from bricks.seq. {@code -Dvolmr.fuzz.cases=N} (default {@value #DEFAULT_CASES}),
 * {@code -Dvolmr.fuzz.seed=S}, {@code -Dvolmr.fuzz.jobCases=J} (full-job cases, default 3, run when
 * OpenCL is available). Case i uses {@code new Random(seed * 1_000_003 + i)}, so a failure
 * reproduces from its seed and case number. The summary goes to stdout and
 * {@code target/fuzz-summary.txt}.
 */
class FuzzTest {
  static final int DEFAULT_CASES = 3000;
  static final int CASES = Integer.getInteger("volmr.fuzz.cases", DEFAULT_CASES);
  static final long SEED = Long.getLong("volmr.fuzz.seed", 20261216L);
  static final int JOB_CASES = Integer.getInteger("volmr.fuzz.jobCases", 3);
  static final long CASE_SECONDS = 60;
  static final String[] VIEW = {"--projection", "mip", "--view", "30,25", "--size", "16x16"};
  static final String[] EXTREMES = {"0", "-1", "1", "-0", "1e308", "-1e308", "1e-320", "NaN", "Infinity", "-Infinity",
      "2147483647", "2147483648", "-2147483649", "4294967296", "9223372036854775808", "65536", "99999999999", "0.5",
      "1e5", "3", "1e-9", "0.001", "4097"};
  static final Pattern UNEXPECTED = Pattern.compile("NullPointerException|IndexOutOfBounds|out of bounds for length"
      + "|NegativeArraySize|ClassCastException|ArithmeticException|IllegalStateException|NumberFormatException"
      + "|Cannot invoke|Cannot read|Cannot load|because \"|OutOfMemory|StackOverflow|^java\\.|: java\\.");
  static final ObjectMapper JSON = new ObjectMapper();

  enum Target { NRRD_RAW, NRRD_GZIP, NIFTI, VOLUME_JSON, BRICKS_SEQ, SCENE, TRANSFER_FUNCTION }

  @TempDir
  static Path tmp;

  static Configuration conf;
  static final Map<Target, byte[]> originals = new TreeMap<>();
  /** Where voxel bytes start in the uncompressed source files. */
  static final Map<Target, Integer> dataStart = new TreeMap<>();
  static Path baseVolume;
  static byte[] baseImage;
  static byte[] baseDvrImage;
  static byte[] baseJobImage;
  static final Map<Target, String> baseMeta = new TreeMap<>();

  @BeforeAll
  static void inputs() throws Exception {
    conf = CliRunner.localConf(tmp);
    Path raw = tmp.resolve("base-raw.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "12,11,10", "--encoding", "raw", "--out", raw.toString()).ok();
    Path gz = tmp.resolve("base-gz.nrrd");
    CliRunner.run(conf, "generate", "--shape", "noise", "--dims", "9,10,8", "--encoding", "gzip", "--out", gz.toString()).ok();
    byte[] rawBytes = Files.readAllBytes(raw);
    int header = indexOf(rawBytes, "\n\n".getBytes(StandardCharsets.US_ASCII)) + 2;
    originals.put(Target.NRRD_RAW, rawBytes);
    dataStart.put(Target.NRRD_RAW, header);
    originals.put(Target.NRRD_GZIP, Files.readAllBytes(gz));
    byte[] voxels = Arrays.copyOfRange(rawBytes, header, rawBytes.length);
    originals.put(Target.NIFTI, nifti(12, 11, 10, voxels));
    dataStart.put(Target.NIFTI, 352);
    for (Target t : new Target[] {Target.NRRD_RAW, Target.NRRD_GZIP, Target.NIFTI}) {
      Path src = tmp.resolve("base-" + t + ext(t));
      Files.write(src, originals.get(t));
      Path vol = tmp.resolve("vol-" + t);
      CliRunner.run(conf, "import", src.toString(), "--brick", "6", "--out", vol.toString()).ok();
      baseMeta.put(t, describe(Files.readString(vol.resolve(VolumeMeta.META_FILE))));
      if (t == Target.NRRD_RAW) {
        baseVolume = vol;
      }
    }
    baseImage = reference(baseVolume, tmp.resolve("base-ref"), VIEW);
    originals.put(Target.VOLUME_JSON, Files.readAllBytes(baseVolume.resolve(VolumeMeta.META_FILE)));
    originals.put(Target.BRICKS_SEQ, Files.readAllBytes(baseVolume.resolve(VolumeMeta.BRICKS_FILE)));
    String tf = "{\"space\": \"normalized\", \"unitDistance\": 1.5, \"points\": ["
        + "{\"value\": 0, \"color\": [0, 0, 0], \"opacity\": 0}, {\"value\": 0.4, \"color\": [0.9, 0.5, 0.1], \"opacity\": 0.2},"
        + " {\"value\": 1, \"color\": [1, 1, 1], \"opacity\": 0.6}]}";
    originals.put(Target.TRANSFER_FUNCTION, tf.getBytes(StandardCharsets.UTF_8));
    String scene = "{\"projection\": \"dvr\", \"view\": \"30,25\", \"width\": 16, \"height\": 16, \"step\": 0.5, "
        + "\"zoom\": 1.2, \"interpolation\": \"trilinear\", \"ertThreshold\": 0.99, \"transferFunction\": " + tf + "}";
    originals.put(Target.SCENE, scene.getBytes(StandardCharsets.UTF_8));
    Path sceneFile = tmp.resolve("base-scene.json");
    Files.write(sceneFile, originals.get(Target.SCENE));
    baseDvrImage = reference(baseVolume, tmp.resolve("base-dvr"), "--scene", sceneFile.toString());
  }

  static String ext(Target t) {
    return t == Target.NIFTI ? ".nii" : ".nrrd";
  }

  /** A NIfTI-1 single file (.nii), little endian, uint8, spacing 1, vox_offset 352. */
  static byte[] nifti(int x, int y, int z, byte[] voxels) {
    ByteBuffer b = ByteBuffer.allocate(352 + voxels.length).order(ByteOrder.LITTLE_ENDIAN);
    b.putInt(0, 348);
    short[] dim = {3, (short) x, (short) y, (short) z, 1, 1, 1, 1};
    for (int i = 0; i < 8; i++) {
      b.putShort(40 + 2 * i, dim[i]);
      b.putFloat(76 + 4 * i, 1f);
    }
    b.putShort(70, (short) 2);
    b.putShort(72, (short) 8);
    b.putFloat(108, 352f);
    b.putFloat(112, 1f);
    b.put(344, (byte) 'n').put(345, (byte) '+').put(346, (byte) '1');
    b.position(352);
    b.put(voxels);
    return b.array();
  }

  /** The volume a volume.json describes, without per-brick values and checksums. */
  static String describe(String volumeJson) throws Exception {
    ObjectNode n = (ObjectNode) JSON.readTree(volumeJson);
    n.remove("bricks");
    n.remove("valueRange");
    return n.toString();
  }

  static int indexOf(byte[] hay, byte[] needle) {
    outer:
    for (int i = 0; i + needle.length <= hay.length; i++) {
      for (int j = 0; j < needle.length; j++) {
        if (hay[i + j] != needle[j]) {
          continue outer;
        }
      }
      return i;
    }
    return -1;
  }

  static byte[] reference(Path vol, Path out, String... flags) throws Exception {
    String[] args = new String[flags.length + 4];
    args[0] = "reference";
    args[1] = vol.toString();
    System.arraycopy(flags, 0, args, 2, flags.length);
    args[flags.length + 2] = "--out";
    args[flags.length + 3] = out.toString();
    CliRunner.run(conf, args).ok();
    return Files.readAllBytes(out.resolve("frame-00000.pfm"));
  }

  // ---- mutations ----

  /** One mutation: the bytes, what was done, and whether it only replaced bytes in place in [from, to). */
  static final class Mutation {
    byte[] bytes;
    String what;
    int from = -1;
    int to = -1;
    boolean inPlace;
  }

  static Mutation mutateBytes(Random r, byte[] in, int focusFrom, int focusTo) {
    Mutation m = new Mutation();
    byte[] b = in.clone();
    int span = Math.max(1, focusTo - focusFrom);
    int at = focusFrom + r.nextInt(span);
    switch (r.nextInt(7)) {
      case 0 -> {
        int bit = r.nextInt(8);
        b[at] ^= (byte) (1 << bit);
        m.what = "flip bit " + bit + " at " + at;
        m.inPlace = true;
        m.from = at;
        m.to = at + 1;
      }
      case 1 -> {
        int n = 1 + r.nextInt(4);
        for (int i = 0; i < n && at + i < b.length; i++) {
          b[at + i] = (byte) (r.nextBoolean() ? r.nextInt(256) : (r.nextBoolean() ? 0xff : 0));
        }
        m.what = "set " + n + " bytes at " + at;
        m.inPlace = true;
        m.from = at;
        m.to = Math.min(b.length, at + n);
      }
      case 2 -> {
        b = Arrays.copyOf(b, at);
        m.what = "truncate to " + at;
      }
      case 3 -> {
        byte[] ins = new byte[1 + r.nextInt(16)];
        r.nextBytes(ins);
        b = splice(b, at, 0, ins);
        m.what = "insert " + ins.length + " bytes at " + at;
      }
      case 4 -> {
        int n = 1 + r.nextInt(Math.min(64, b.length - at));
        b = splice(b, at, n, new byte[0]);
        m.what = "delete " + n + " bytes at " + at;
      }
      case 5 -> {
        int n = 1 + r.nextInt(Math.min(64, b.length - at));
        b = splice(b, at, 0, Arrays.copyOfRange(b, at, at + n));
        m.what = "duplicate " + n + " bytes at " + at;
      }
      default -> {
        // a 32-bit field overwritten with an extreme value (lengths, dims, counts)
        int[] values = {Integer.MAX_VALUE, Integer.MIN_VALUE, -1, 0, 2_147_483_000, 1 << 30, 65536};
        int v = values[r.nextInt(values.length)];
        int p = Math.min(at, b.length - 4);
        if (p < 0) {
          m.what = "no-op on a short file";
          break;
        }
        ByteBuffer.wrap(b).order(r.nextBoolean() ? ByteOrder.BIG_ENDIAN : ByteOrder.LITTLE_ENDIAN).putInt(p, v);
        m.what = "int " + v + " at " + p;
        m.inPlace = true;
        m.from = p;
        m.to = p + 4;
      }
    }
    m.bytes = b;
    return m;
  }

  static byte[] splice(byte[] b, int at, int remove, byte[] insert) {
    byte[] out = new byte[b.length - remove + insert.length];
    System.arraycopy(b, 0, out, 0, at);
    System.arraycopy(insert, 0, out, at, insert.length);
    System.arraycopy(b, at + remove, out, at + insert.length, b.length - at - remove);
    return out;
  }

  /** A NRRD header edited line by line: a line removed, duplicated, or a field's value made extreme. */
  static Mutation mutateNrrdHeader(Random r, byte[] in, int headerEnd) {
    String head = new String(in, 0, headerEnd, StandardCharsets.ISO_8859_1);
    List<String> lines = new ArrayList<>(Arrays.asList(head.split("\n", -1)));
    // lines: magic, fields..., "", "" (the blank line and the split's tail)
    int i = 1 + r.nextInt(Math.max(1, lines.size() - 3));
    Mutation m = new Mutation();
    switch (r.nextInt(3)) {
      case 0 -> {
        m.what = "remove header line '" + lines.get(i) + "'";
        lines.remove(i);
      }
      case 1 -> {
        m.what = "duplicate header line '" + lines.get(i) + "'";
        lines.add(i, lines.get(i));
      }
      default -> {
        String line = lines.get(i);
        int colon = line.indexOf(':');
        String[] values = line.substring(colon + 1).trim().split(" ");
        values[r.nextInt(values.length)] = EXTREMES[r.nextInt(EXTREMES.length)];
        String edited = line.substring(0, colon + 1) + " " + String.join(" ", values);
        m.what = "header line '" + line + "' -> '" + edited + "'";
        lines.set(i, edited);
      }
    }
    byte[] h = String.join("\n", lines).getBytes(StandardCharsets.ISO_8859_1);
    m.bytes = splice(in, 0, headerEnd, h);
    return m;
  }

  /** A JSON document edited as a tree: a field removed, duplicated, retyped or given an extreme number. */
  static Mutation mutateJson(Random r, byte[] in) throws Exception {
    JsonNode root = JSON.readTree(in);
    List<JsonNode> containers = new ArrayList<>();
    collect(root, containers);
    JsonNode c = containers.get(r.nextInt(containers.size()));
    Mutation m = new Mutation();
    String text;
    if (c instanceof ObjectNode o && o.size() > 0) {
      List<String> names = new ArrayList<>();
      o.fieldNames().forEachRemaining(names::add);
      String f = names.get(r.nextInt(names.size()));
      switch (r.nextInt(4)) {
        case 0 -> {
          o.remove(f);
          m.what = "remove field '" + f + "'";
          text = root.toString();
        }
        case 1 -> {
          // a duplicate key cannot live in a tree: write it into the text
          String s = root.toString();
          String key = "\"" + f + "\":";
          int at = s.indexOf(key);
          String dup = key + o.get(f).toString() + ",";
          text = at < 0 ? s : s.substring(0, at) + dup + s.substring(at);
          m.what = "duplicate field '" + f + "'";
        }
        case 2 -> {
          JsonNode[] kinds = {JSON.nullNode(), JSON.getNodeFactory().textNode("x"), JSON.createArrayNode(),
              JSON.createObjectNode(), JSON.getNodeFactory().booleanNode(true)};
          JsonNode v = kinds[r.nextInt(kinds.length)];
          o.set(f, v);
          m.what = "field '" + f + "' = " + v;
          text = root.toString();
        }
        default -> {
          String v = EXTREMES[r.nextInt(EXTREMES.length)];
          m.what = "field '" + f + "' = " + v;
          text = setRaw(root, o, f, v);
        }
      }
    } else {
      ArrayNode a = (ArrayNode) c;
      int i = a.size() == 0 ? 0 : r.nextInt(a.size());
      switch (r.nextInt(3)) {
        case 0 -> {
          if (a.size() > 0) {
            a.remove(i);
          }
          m.what = "remove element " + i;
          text = root.toString();
        }
        case 1 -> {
          if (a.size() > 0) {
            a.insert(i, a.get(i).deepCopy());
          }
          m.what = "duplicate element " + i;
          text = root.toString();
        }
        default -> {
          String v = EXTREMES[r.nextInt(EXTREMES.length)];
          if (a.size() > 0) {
            a.set(i, JSON.getNodeFactory().textNode("\u0000" + v));
          }
          m.what = "element " + i + " = " + v;
          text = root.toString().replace("\"\\u0000" + v + "\"", v);
        }
      }
    }
    m.bytes = text.getBytes(StandardCharsets.UTF_8);
    return m;
  }

  /** A numeric field anywhere in the document (step, zoom, sizes, opacities, offsets...) set to an extreme number. */
  static Mutation extremeNumber(Random r, byte[] in) throws Exception {
    JsonNode root = JSON.readTree(in);
    List<JsonNode> containers = new ArrayList<>();
    collect(root, containers);
    List<Object[]> numeric = new ArrayList<>();
    for (JsonNode c : containers) {
      if (c instanceof ObjectNode o) {
        o.fields().forEachRemaining(e -> {
          if (e.getValue().isNumber()) {
            numeric.add(new Object[] {o, e.getKey()});
          }
        });
      }
    }
    Object[] pick = numeric.get(r.nextInt(numeric.size()));
    String v = EXTREMES[r.nextInt(EXTREMES.length)];
    Mutation m = new Mutation();
    m.what = "number '" + pick[1] + "' = " + v;
    m.bytes = setRaw(root, (ObjectNode) pick[0], (String) pick[1], v).getBytes(StandardCharsets.UTF_8);
    return m;
  }

  /** The document with {@code o.f} set to the raw JSON token {@code v} (NaN and Infinity as Jackson writes them unquoted). */
  static String setRaw(JsonNode root, ObjectNode o, String f, String v) {
    o.put(f, "\u0000" + v);
    return root.toString().replace("\"\\u0000" + v + "\"", v);
  }

  static void collect(JsonNode n, List<JsonNode> out) {
    if (n.isContainerNode()) {
      out.add(n);
      for (JsonNode c : n) {
        collect(c, out);
      }
    }
  }

  // ---- one case ----

  /** What a case showed: an outcome class (for the summary) or a failure. */
  record Outcome(String kind, String failure) {}

  static Outcome runCase(Target t, int i, Random r, boolean job) throws Exception {
    Path dir = Files.createDirectories(tmp.resolve("case-" + i));
    try {
      return switch (t) {
        case NRRD_RAW, NRRD_GZIP, NIFTI -> sourceCase(t, r, dir);
        case VOLUME_JSON, BRICKS_SEQ -> volumeCase(t, r, dir, job);
        case SCENE, TRANSFER_FUNCTION -> sceneCase(t, r, dir);
      };
    } finally {
      FileUtil.fullyDelete(dir.toFile());
    }
  }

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
    Mutation m = mutate(t, r);
    Path src = dir.resolve("in" + ext(t));
    Files.write(src, m.bytes);
    Path vol = dir.resolve("vol");
    CliRunner.Result imp = CliRunner.run(conf, "import", src.toString(), "--brick", "6", "--out", vol.toString());
    if (imp.exit != 0) {
      return refused(imp, vol, m);
    }
    Path out = dir.resolve("ref");
    CliRunner.Result ref = run(vol, out, VIEW);
    if (ref.exit != 0) {
      Outcome o = refused(ref, out, m);
      return o.failure != null ? o : new Outcome("imports, render refused: " + o.kind, null);
    }
    byte[] img = Files.readAllBytes(out.resolve("frame-00000.pfm"));
    if (Arrays.equals(img, baseImageFor(t, dir))) {
      return new Outcome("exit 0, identical image", null);
    }
    boolean voxelsOnly = m.inPlace && dataStart.containsKey(t) && m.from >= dataStart.get(t);
    if (voxelsOnly && t != Target.NRRD_GZIP) {
      return new Outcome("exit 0, data changed (uncompressed voxels, no checksum)", null);
    }
    String meta = describe(Files.readString(vol.resolve(VolumeMeta.META_FILE)));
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
      return refused(res, out, m);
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
      return refused(res, out, m);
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

  static float[] pfmPixels(Path out) throws Exception {
    try (var in = Files.newInputStream(out.resolve("frame-00000.pfm"))) {
      return org.volmr.image.PfmReader.read(new java.io.BufferedInputStream(in), "pfm").data;
    }
  }

  static CliRunner.Result run(Path vol, Path out, String... flags) throws Exception {
    String[] args = new String[flags.length + 4];
    args[0] = "reference";
    args[1] = vol.toString();
    System.arraycopy(flags, 0, args, 2, flags.length);
    args[flags.length + 2] = "--out";
    args[flags.length + 3] = out.toString();
    return CliRunner.run(conf, args);
  }

  /** A refusal: checks the one-line rule and names the outcome by exit code and the message's first words. */
  static Outcome refused(CliRunner.Result res, Path out, Mutation m) {
    List<String> lines = res.errLines();
    List<String> errors = lines.stream().filter(l -> !l.startsWith("volmr: warning:")).toList();
    String why = m.what + " -> exit " + res.exit + ", stderr: " + clip(res.err);
    if (res.exit != 1 && res.exit != 2) {
      return new Outcome(null, "exit " + res.exit + ": " + why);
    }
    if (errors.size() != 1 || res.err.contains("\tat ") || res.err.contains("Exception in thread")) {
      return new Outcome(null, "not one error line: " + why);
    }
    String line = errors.get(0);
    int e = line.indexOf(": error: ");
    if (!line.startsWith("volmr ") || e < 0) {
      return new Outcome(null, "not a volmr error line: " + why);
    }
    String msg = line.substring(e + ": error: ".length());
    if (UNEXPECTED.matcher(msg).find()) {
      return new Outcome(null, "unexpected exception: " + why);
    }
    if (Files.exists(out.resolve("_SUCCESS"))) {
      return new Outcome(null, "_SUCCESS left after a failure: " + why);
    }
    return new Outcome("exit " + res.exit + ": " + firstWords(msg), null);
  }

  /** The message without paths, numbers or quoted values, first five words: a class of refusals. */
  static String firstWords(String msg) {
    String s = msg.replaceAll("^\\S*[/\\\\.]\\S*?: ", "").replaceAll("'[^']*'", "'…'").replaceAll("-?\\d[\\d.eE+-]*", "N");
    String[] w = s.split("\\s+");
    return String.join(" ", Arrays.copyOf(w, Math.min(5, w.length))).replaceAll("[:,]$", "");
  }

  static String clip(String s) {
    String t = s.strip().replace('\n', '|');
    return t.length() > 400 ? t.substring(0, 400) + "..." : t;
  }

  @Test
  void mutatedInputsFailCleanlyOrRenderTheSameImage() throws Exception {
    boolean jobs = JOB_CASES > 0 && openCl();
    if (jobs) {
      Path out = tmp.resolve("base-job");
      CliRunner.run(conf, "render", baseVolume.toString(), VIEW[0], VIEW[1], VIEW[2], VIEW[3], VIEW[4], VIEW[5], "--out",
          out.toString()).ok();
      baseJobImage = Files.readAllBytes(out.resolve("frame-00000.pfm"));
    }
    Target[] targets = Target.values();
    Map<String, Integer> perTarget = new TreeMap<>();
    Map<String, Integer> outcomes = new TreeMap<>();
    List<String> failures = new ArrayList<>();
    ExecutorService ex = Executors.newSingleThreadExecutor(run -> {
      Thread th = new Thread(run, "fuzz-case");
      th.setDaemon(true);
      return th;
    });
    long t0 = System.nanoTime();
    int jobsRun = 0;
    int done = 0;
    try {
      for (int i = 0; i < CASES; i++) {
        Random r = new Random(SEED * 1_000_003L + i);
        Target t = targets[r.nextInt(targets.length)];
        boolean job = jobs && t == Target.BRICKS_SEQ && jobsRun < JOB_CASES;
        if (job) {
          jobsRun++;
        }
        final int idx = i;
        Future<Outcome> f = ex.submit(() -> runCase(t, idx, r, job));
        Outcome o;
        try {
          o = f.get(CASE_SECONDS, TimeUnit.SECONDS);
        } catch (TimeoutException e) {
          failures.add("case " + i + " (" + t + "): no answer in " + CASE_SECONDS + " s (a hang)");
          break; // the hung case still holds CliRunner
        } catch (java.util.concurrent.ExecutionException e) {
          o = new Outcome(null, "uncaught " + e.getCause());
        }
        String key = t + (job ? " (job)" : "");
        perTarget.merge(key, 1, Integer::sum);
        if (o.failure != null) {
          failures.add("case " + i + " (" + key + "): " + o.failure);
          outcomes.merge(t + " | FAILURE", 1, Integer::sum);
        } else {
          outcomes.merge(t + " | " + o.kind, 1, Integer::sum);
        }
        done++;
      }
    } finally {
      ex.shutdownNow();
    }
    double s = (System.nanoTime() - t0) / 1e9;
    StringBuilder sum = new StringBuilder();
    sum.append(String.format(java.util.Locale.ROOT, "fuzz: %d cases (seed %d) in %.1f s, %d failures%n", done, SEED, s,
        failures.size()));
    perTarget.forEach((k, v) -> sum.append(String.format("  cases %-28s %5d%n", k, v)));
    outcomes.forEach((k, v) -> sum.append(String.format("  %5d  %s%n", v, k)));
    failures.stream().limit(30).forEach(f -> sum.append("  FAIL ").append(f).append('\n'));
    System.out.print(sum);
    Files.createDirectories(Path.of("target"));
    Files.writeString(Path.of("target", "fuzz-summary.txt"), sum.toString());
    assertEquals(CASES, done, "every case ran");
    assertTrue(failures.isEmpty(), sum.toString());
  }

  static boolean openCl() {
    try {
      org.volmr.testutil.ClAssume.openClAvailable();
      return true;
    } catch (org.opentest4j.TestAbortedException e) {
      return false;
    }
  }
}
