package org.volmr.fuzz;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import static org.volmr.fuzz.Mutations.*;
import static org.volmr.fuzz.Oracle.*;

import com.fasterxml.jackson.databind.node.ObjectNode;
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
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileUtil;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.PfmReader;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.VolumeMeta;

/**
 * A seeded fuzzer for every file VolMR reads: random mutations (bit flips, byte changes,
 * truncation, insertion, deletion, duplicated ranges; for text formats also removed, duplicated and
 * retyped JSON fields, removed or duplicated header lines and extreme numbers) of a valid raw NRRD,
 * gzip NRRD and NIfTI-1 file, a raw and a zlib MetaImage (.mha), a base64 and a zlib-appended VTK
 * image (.vti; {@link SourceFiles}), a multi-frame DICOM file, a bricked volume's volume.json and bricks.seq, a scene file and a
 * transfer-function file ({@link FileTargets}, mutations in {@link Mutations}); and the inputs at
 * the edges, each with its own oracle ({@link EdgeTargets}: float64 and extreme float32 values,
 * anisotropic and degenerate spacing, signed and 1-bit image stacks, repeated NRRD fields, keyframe
 * files and sweeps). Each case runs the CLI in process ({@code import}, then the {@code reference}
 * renderer; a few bricks.seq cases run the full MapReduce {@code render} job) under a time limit.
 * Allowed outcomes of the file targets:
 *
 * <ul>
 *   <li>a refusal of the form {@link org.volmr.testutil.ErrorForm#check} demands (one
 *       {@code volmr CMD: error: } line naming the file, no library's name, no stack trace) with
 *       the exit code of docs/usage.md's table: 1 or 2 for a source file (its data or its header),
 *       1 for volume.json and bricks.seq, 2 for scene and transfer-function files; no
 *       {@code _SUCCESS} left;
 *   <li>exit 0 with an image byte-identical to the unmutated render;
 *   <li>exit 0 with another image only where nothing could have caught the change: "data changed"
 *       when the mutation replaced voxel bytes of an uncompressed file (raw NRRD, NIfTI: they carry no
 *       checksum) without moving or resizing them; "header changed" when a NRRD or NIfTI header
 *       still parses and the imported volume.json shows a different volume (dims, type, spacing,
 *       value mapping); "metadata edited" when volume.json was changed with its {@code .crc} side
 *       file removed (volume.json has no checksum of its own) and still validates; "valid scene"
 *       or "valid transfer function" when a mutated scene or transfer function is still valid (it
 *       is another scene, not corrupt data: its image must be finite, and as wide and high as a
 *       scene's whole-number width and height say; a fractional one must be refused).
 * </ul>
 *
 * <p>Never a hang, an uncaught exception, a stack trace, or a different image from a compressed
 * file or from bricks.seq. {@code -Dvolmr.fuzz.cases=N} (default {@value #DEFAULT_CASES}, the
 * suite's; {@code scripts/fuzz N} runs more), {@code -Dvolmr.fuzz.seed=S}, {@code
 * -Dvolmr.fuzz.jobCases=J} (full-job cases, default 3, run when OpenCL is available). Case i uses
 * {@code new Random(seed * 1_000_003 + i)}, so a failure reproduces from its seed and case number.
 * The summary (cases, seconds and outcomes per target, the first failures) goes to stdout,
 * {@code target/fuzz-summary.txt} and, as a table, {@code target/fuzz-summary.md}.
 */
class FuzzTest {
  static final int DEFAULT_CASES = 3000;
  static final int CASES = Integer.getInteger("volmr.fuzz.cases", DEFAULT_CASES);
  static final long SEED = Long.getLong("volmr.fuzz.seed", 20261216L);
  static final int JOB_CASES = Integer.getInteger("volmr.fuzz.jobCases", 3);
  static final long CASE_SECONDS = 60;
  static final int FAILURES_SHOWN = Integer.getInteger("volmr.fuzz.failuresShown", 30);
  static final String[] VIEW = {"--projection", "mip", "--view", "30,25", "--size", "16x16"};

  enum Target { NRRD_RAW, NRRD_GZIP, NIFTI, MHA_RAW, MHA_ZLIB, VTI_BINARY, VTI_ZLIB, DICOM, VOLUME_JSON, BRICKS_SEQ, SCENE,
    TRANSFER_FUNCTION }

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
    SourceFiles.put(voxels);
    originals.put(Target.DICOM, dicom(12, 11, 10, voxels));
    dataStart.put(Target.DICOM, originals.get(Target.DICOM).length - 2 * voxels.length);
    for (Target t : new Target[] {Target.NRRD_RAW, Target.NRRD_GZIP, Target.NIFTI, Target.MHA_RAW, Target.MHA_ZLIB,
        Target.VTI_BINARY, Target.VTI_ZLIB, Target.DICOM}) {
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
    return switch (t) {
      case NIFTI -> ".nii";
      case MHA_RAW, MHA_ZLIB -> ".mha";
      case VTI_BINARY, VTI_ZLIB -> ".vti";
      case DICOM -> ".dcm";
      default -> ".nrrd";
    };
  }

  /**
   * A multi-frame DICOM file (explicit VR little endian): {@code z} frames of x by y 16-bit unsigned
   * samples stacked 1 mm apart along the normal (SpacingBetweenSlices), pixel data last.
   */
  static byte[] dicom(int x, int y, int z, byte[] voxels) throws java.io.IOException {
    short[] px = new short[voxels.length];
    for (int i = 0; i < px.length; i++) {
      px[i] = (short) (voxels[i] & 0xff);
    }
    Path f = tmp.resolve("base-dicom-written.dcm");
    new org.volmr.volume.DicomTestWriter().str(0x00080060, "CS", "CT").str(0x0020000E, "UI", "1.2.826.0.1.3680043.2.1")
        .str(0x00180088, "DS", "1").str(0x00200032, "DS", "0\\0\\0").str(0x00200037, "DS", "1\\0\\0\\0\\1\\0")
        .us(0x00280002, 1).str(0x00280004, "CS", "MONOCHROME2").str(0x00280008, "IS", "" + z).us(0x00280010, y)
        .us(0x00280011, x).str(0x00280030, "DS", "1\\1").us(0x00280100, 16).us(0x00280101, 16).us(0x00280102, 15)
        .us(0x00280103, 0).pixels16(px).write(f, "1.2.840.10008.1.2.1");
    return Files.readAllBytes(f);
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

  /**
   * The volume a volume.json describes: dims, type, spacing, value mapping, brick layout; without
   * {@code source} (the imported file's path, which differs between the base import and every
   * case) and without per-brick values, checksums and the value range (which follow the voxels).
   * Nothing left depends on a path or a time, so two imports of the same volume describe it alike.
   */
  static String describe(String volumeJson) throws Exception {
    ObjectNode n = (ObjectNode) JSON.readTree(volumeJson);
    n.remove("source");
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

  // ---- one case ----

  static Outcome runCase(Target t, int i, Random r, boolean job) throws Exception {
    Path dir = Files.createDirectories(tmp.resolve("case-" + i));
    try {
      return switch (t) {
        case NRRD_RAW, NRRD_GZIP, NIFTI, MHA_RAW, MHA_ZLIB, VTI_BINARY, VTI_ZLIB, DICOM -> FileTargets.sourceCase(t, r, dir);
        case VOLUME_JSON, BRICKS_SEQ -> FileTargets.volumeCase(t, r, dir, job);
        case SCENE, TRANSFER_FUNCTION -> FileTargets.sceneCase(t, r, dir);
      };
    } finally {
      FileUtil.fullyDelete(dir.toFile());
    }
  }

  /** A case of an edge target, in its own folder, removed afterwards. */
  static Outcome edgeCase(EdgeTargets.Edge e, int i, Random r) throws Exception {
    Path dir = Files.createDirectories(tmp.resolve("case-" + i));
    try {
      return EdgeTargets.edgeCase(e, r, dir);
    } finally {
      FileUtil.fullyDelete(dir.toFile());
    }
  }

  static PfmReader pfm(Path out, int frame) throws Exception {
    return CliRunner.readPfm(out.resolve(String.format("frame-%05d.pfm", frame)));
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

  /**
   * The oracle can fail: a raw NRRD whose header is the base's but one voxel differs (what a reader
   * that misreads a voxel delivers), judged as a case that moved bytes, is a failure, not "header
   * changed"; the unchanged file under another name renders the identical image with the same
   * description.
   */
  @Test
  void oracleFailsADifferentImageOfTheSameVolume() throws Exception {
    byte[] o = originals.get(Target.NRRD_RAW);
    Mutations.Mutation same = new Mutations.Mutation();
    same.bytes = o.clone();
    same.what = "the base file under another name";
    Outcome copy = FileTargets.judgeSource(Target.NRRD_RAW, same, Files.createDirectories(tmp.resolve("oracle-same")));
    assertEquals(new Outcome("exit 0, identical image", null), copy);
    Mutations.Mutation planted = new Mutations.Mutation();
    planted.bytes = o.clone();
    int centre = dataStart.get(Target.NRRD_RAW) + 6 + 12 * (5 + 11 * 5); // voxel (6,5,5) of the 12 x 11 x 10 sphere
    planted.bytes[centre] = (byte) (planted.bytes[centre] == 0 ? 255 : 0);
    planted.what = "planted: voxel (6,5,5) misread";
    Outcome judged = FileTargets.judgeSource(Target.NRRD_RAW, planted, Files.createDirectories(tmp.resolve("oracle-planted")));
    assertEquals("different image with the same volume description: " + planted.what, judged.failure(), judged.toString());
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
    EdgeTargets.Edge[] edges = EdgeTargets.Edge.values();
    Map<String, Integer> perTarget = new TreeMap<>();
    Map<String, Double> seconds = new TreeMap<>();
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
        int pick = r.nextInt(targets.length + edges.length);
        Target t = pick < targets.length ? targets[pick] : null;
        EdgeTargets.Edge edge = t == null ? edges[pick - targets.length] : null;
        String name = t != null ? t.toString() : edge.toString();
        boolean job = jobs && t == Target.BRICKS_SEQ && jobsRun < JOB_CASES;
        if (job) {
          jobsRun++;
        }
        final int idx = i;
        long c0 = System.nanoTime();
        Future<Outcome> f = ex.submit(() -> t != null ? runCase(t, idx, r, job) : edgeCase(edge, idx, r));
        Outcome o;
        try {
          o = f.get(CASE_SECONDS, TimeUnit.SECONDS);
        } catch (TimeoutException e) {
          failures.add("case " + i + " (" + name + "): no answer in " + CASE_SECONDS + " s (a hang)");
          break; // the hung case still holds CliRunner
        } catch (java.util.concurrent.ExecutionException e) {
          o = new Outcome(null, "uncaught " + e.getCause());
        }
        String key = name + (job ? " (job)" : "");
        perTarget.merge(key, 1, Integer::sum);
        seconds.merge(key, (System.nanoTime() - c0) / 1e9, Double::sum);
        if (o.failure() != null) {
          failures.add("case " + i + " (" + key + "): " + o.failure());
          outcomes.merge(name + " | FAILURE", 1, Integer::sum);
        } else {
          outcomes.merge(name + " | " + o.kind(), 1, Integer::sum);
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
    perTarget.forEach((k, v) -> sum.append(String.format(java.util.Locale.ROOT, "  cases %-28s %5d  %7.1f s%n", k, v,
        seconds.get(k))));
    outcomes.forEach((k, v) -> sum.append(String.format("  %5d  %s%n", v, k)));
    failures.stream().limit(FAILURES_SHOWN).forEach(f -> sum.append("  FAIL ").append(f).append('\n'));
    System.out.print(sum);
    Files.createDirectories(Path.of("target"));
    Files.writeString(Path.of("target", "fuzz-summary.txt"), sum.toString());
    Files.writeString(Path.of("target", "fuzz-summary.md"), markdown(done, s, perTarget, seconds, outcomes, failures));
    assertEquals(CASES, done, "every case ran");
    assertTrue(failures.isEmpty(), sum.toString());
  }

  /**
   * The summary as a page: one row a target (cases, seconds, outcomes: each exit-0 class, refusals
   * counted by exit code; failures), then the first failures in full.
   */
  static String markdown(int done, double s, Map<String, Integer> perTarget, Map<String, Double> seconds,
      Map<String, Integer> outcomes, List<String> failures) {
    StringBuilder md = new StringBuilder();
    md.append(String.format(java.util.Locale.ROOT, "%d cases, seed %d, %.1f s of cases, %d failures.%n%n", done, SEED, s,
        failures.size()));
    md.append("| target | cases | time (s) | outcomes | failures |\n|---|---|---|---|---|\n");
    perTarget.forEach((k, v) -> {
      String target = k.replace(" (job)", "");
      Map<String, Integer> kinds = new TreeMap<>();
      int failed = 0;
      for (Map.Entry<String, Integer> e : outcomes.entrySet()) {
        if (k.contains("(job)") || !e.getKey().startsWith(target + " | ")) {
          continue;
        }
        String kind = e.getKey().substring(target.length() + 3);
        if (kind.equals("FAILURE")) {
          failed = e.getValue();
        } else {
          kinds.merge(kind.matches("exit [12]: .*") ? kind.substring(0, 6) : kind, e.getValue(), Integer::sum);
        }
      }
      StringBuilder o = new StringBuilder();
      kinds.forEach((kind, n) -> o.append(o.length() == 0 ? "" : "; ").append(n).append(' ').append(kind));
      md.append(String.format(java.util.Locale.ROOT, "| %s | %d | %.1f | %s | %s |%n", k, v, seconds.get(k),
          k.contains("(job)") ? "(counted with " + target + ")" : o, k.contains("(job)") ? "" : failed));
    });
    if (!failures.isEmpty()) {
      md.append("\nFirst failures (of ").append(failures.size()).append("):\n\n");
      failures.stream().limit(FAILURES_SHOWN).forEach(f -> md.append("- ").append(f.replace("|", "\\|")).append('\n'));
    }
    return md.toString();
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
