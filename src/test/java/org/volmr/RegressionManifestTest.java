package org.volmr;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;
import static org.junit.jupiter.api.Assertions.fail;

import java.io.IOException;
import java.io.InputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.security.MessageDigest;
import java.util.ArrayList;
import java.util.HexFormat;
import java.util.List;
import java.util.Map;
import java.util.TreeMap;
import java.util.TreeSet;
import java.util.stream.Stream;
import java.util.zip.ZipEntry;
import java.util.zip.ZipInputStream;
import java.util.zip.ZipOutputStream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.cl.ClContext;
import org.volmr.cl.ClKeys;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.ImageTolerance;
import org.volmr.tradeoff.Tradeoff;

/**
 * Nothing changes for users unless a change says so: the SHA-256 of every PNG and PFM (and
 * isosurface depth image) the whole job writes, through the command line with the local runner,
 * for a fixed matrix, compared with {@code src/test/resources/regression-manifest.txt}.
 *
 * <p>The matrix: every projection x interpolation (nearest, trilinear, cubic) x camera kind
 * (orthographic, perspective) x bricking (bricks of 7 and of 16, both with 3 ghost voxels) on an
 * oblique two-frame orbit; a multi-frame job of each sweep; the options that reach other code
 * (plane cutting, the image sampler, 2D scale, 16-bit and transparent PNGs, a background colour, a
 * transfer-function file); and the error columns (samples, RMSE, PSNR, max, SSIM) of a
 * {@code tradeoff} run, whose timings are left out.
 *
 * <p>A change that means to alter numerics regenerates the manifest in a commit of its own and
 * says why: {@code mvn test -Dtest=RegressionManifestTest -Dvolmr.manifest.update=true}, which
 * also writes {@code regression-images.zip}, a copy of every file the manifest hashes.
 *
 * <p>Bytes depend on what compiles the kernels, not on the CPU's model name: the manifest's
 * {@code # key} lines hold the OpenCL platform's version (PoCL's release and LLVM version), the
 * driver's, the compile target (PoCL's device version names the LLVM triple and CPU, e.g.
 * {@code pthread-x86_64-pc-linux-gnu-skylake-avx512}; other devices add their name) and the
 * compiler flags of every kernel built ({@link #buildKey}). Where this build's key is the
 * manifest's, every entry must match byte for byte. Elsewhere an entry whose bytes differ is
 * compared with its stored reference within the per-projection bounds of {@link ImageTolerance}
 * (docs/accuracy.md), and the test prints which way it compared. Those bounds are tested both
 * ways here ({@link #anotherBuildStaysWithinTheTolerances}, {@link
 * #aTurnedViewOrStretchedLatticeIsRejected}) and in {@code ImageToleranceTest}. Without an
 * OpenCL device the class is skipped and says so ({@link ClAssume}).
 */
class RegressionManifestTest {
  static final Path MANIFEST = Paths.get("src/test/resources/regression-manifest.txt");
  /** Every file the manifest names, for comparing within tolerances where the build differs. */
  static final Path REFERENCES = Paths.get("src/test/resources/regression-images.zip");
  static final String KEY = "# key ";
  static final String[] PROJECTIONS = {"mip", "minip", "average", "sum", "slice", "iso", "dvr"};
  static final String[] INTERPOLATIONS = {"nearest", "trilinear", "cubic"};
  static final String[] CAMERAS = {"orthographic", "perspective"};
  static final int[] BRICKS = {7, 16};

  @TempDir
  static Path tmp;

  static Configuration conf;
  static final Map<Integer, Path> volumes = new TreeMap<>();

  @BeforeAll
  static void importVolumes() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("ml.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "23,19,17", "--dtype", "float32",
        "--out", nrrd.toString()).ok();
    for (int b : BRICKS) {
      Path dir = tmp.resolve("vol-b" + b);
      CliRunner.run(conf, "import", nrrd.toString(), "--brick", Integer.toString(b), "--ghost", "3", "--out", dir.toString())
          .ok();
      volumes.put(b, dir);
    }
  }

  /** One matrix case: its name, bricking and the render command's options. */
  record Case(String name, int brick, List<String> flags) {
    ImageTolerance tolerance() {
      return ImageTolerance.forRender(flags);
    }
  }

  /** What a run of the matrix wrote: every image file's bytes and every trade-off row, by manifest entry. */
  static final class Run {
    final Map<String, byte[]> files = new TreeMap<>();
    final Map<String, String> rows = new TreeMap<>();
    final Map<String, Case> caseOf = new TreeMap<>();

    /** (entry -> SHA-256 of the file, or the trade-off row). */
    Map<String, String> entries() throws Exception {
      Map<String, String> all = new TreeMap<>(rows);
      for (Map.Entry<String, byte[]> e : files.entrySet()) {
        all.put(e.getKey(), sha256(e.getValue()));
      }
      return all;
    }
  }

  /** Renders {@code c} with {@code with} (as {@code tag}) and adds every image file it wrote to {@code run}. */
  static void render(Configuration with, String tag, Case c, Run run) throws Exception {
    Path out = tmp.resolve(tag + "-" + c.name() + "-b" + c.brick());
    List<String> args = new ArrayList<>(List.of("render", volumes.get(c.brick()).toString(), "--out", out.toString()));
    args.addAll(c.flags());
    CliRunner.run(with, args.toArray(new String[0])).ok();
    assertTrue(Files.exists(out.resolve("_SUCCESS")), c.name() + ": no _SUCCESS");
    int before = run.files.size();
    try (Stream<Path> files = Files.list(out)) {
      for (Path f : (Iterable<Path>) files.sorted()::iterator) {
        String fn = f.getFileName().toString();
        if (fn.endsWith(".png") || fn.endsWith(".pfm")) {
          String entry = c.name() + "/b" + c.brick() + "/" + fn;
          run.files.put(entry, Files.readAllBytes(f));
          run.caseOf.put(entry, c);
        }
      }
    }
    assertTrue(run.files.size() > before, c.name() + ": no images written");
  }

  static String sha256(byte[] b) throws Exception {
    return HexFormat.of().formatHex(MessageDigest.getInstance("SHA-256").digest(b));
  }

  static Case c(String name, int brick, String... flags) {
    return new Case(name, brick, List.of(flags));
  }

  /** Every case of the matrix, in a fixed order. */
  static List<Case> cases() throws IOException {
    List<Case> all = new ArrayList<>();
    for (String p : PROJECTIONS) {
      for (String interp : INTERPOLATIONS) {
        for (String cam : CAMERAS) {
          for (int b : BRICKS) {
            all.add(c(p + "-" + interp + "-" + cam, b, "--projection", p, "--interpolation", interp, "--camera", cam,
                "--view", "35,25", "--orbit", "40", "--frames", "2", "--size", "26x22", "--step", "0.7"));
          }
        }
      }
    }
    int b = BRICKS[0];
    all.add(c("sweep-iso", b, "--projection", "iso", "--sweep", "iso:-0.3:0.4", "--frames", "3", "--view", "20,30",
        "--size", "24x24"));
    all.add(c("sweep-slice", b, "--projection", "slice", "--sweep", "slice:-4:5", "--frames", "3", "--view", "-x",
        "--size", "24x20"));
    all.add(c("sweep-window", b, "--projection", "dvr", "--sweep", "window:0,1:0.3,0.9", "--frames", "3", "--view",
        "10,60", "--size", "24x24"));
    all.add(c("planecut-perspective", b, "--projection", "dvr", "--algorithm", "planecut", "--camera", "perspective",
        "--view", "30,10", "--size", "24x24"));
    all.add(c("image-sampler", b, "--projection", "mip", "--sampler", "image", "--view", "50,20", "--size", "24x24"));
    all.add(c("scale2-png16-transparent", b, "--projection", "dvr", "--scale", "2", "--png16", "--transparent",
        "--view", "30,20", "--size", "30x26"));
    all.add(c("background-ert", b, "--projection", "dvr", "--background", "0.2,0.3,0.4", "--ert", "0.9", "--view",
        "-y", "--size", "24x20"));
    Path tf = tmp.resolve("tf.json");
    Files.writeString(tf, "{\"space\": \"normalized\", \"unitDistance\": 2, \"points\": ["
        + "{\"value\": 0, \"color\": [0, 0, 0], \"opacity\": 0}, {\"value\": 0.4, \"color\": [1, 0.5, 0], \"opacity\": 0.1}, "
        + "{\"value\": 0.7, \"color\": [0, 1, 0.2], \"opacity\": 0.6}, {\"value\": 1, \"color\": [1, 1, 1], \"opacity\": 0.9}]}");
    all.add(c("tf-file-zoom", b, "--projection", "dvr", "--tf", tf.toString(), "--zoom", "1.6", "--view", "200,-30",
        "--size", "24x24"));
    all.add(c("lookat-near-far", b, "--projection", "average", "--camera", "perspective", "--eye", "11,-30,25",
        "--center", "11,9,8", "--near", "25", "--far", "45", "--size", "24x24"));
    return all;
  }

  /** The whole matrix and the trade-off rows, rendered with {@code with}. */
  static Run compute(Configuration with, String tag) throws Exception {
    Run run = new Run();
    for (Case c : cases()) {
      render(with, tag, c, run);
    }
    run.rows.putAll(tradeoffErrors(with, tag));
    return run;
  }

  /** The deterministic columns of a tradeoff run (samples and errors), one entry per setting. */
  static Map<String, String> tradeoffErrors(Configuration with, String tag) throws Exception {
    Path out = tmp.resolve(tag + "-tradeoff");
    CliRunner.run(with, "tradeoff", volumes.get(BRICKS[1]).toString(), "--projection", "dvr", "--view", "30,20", "--size",
        "20x20", "--repeats", "1", "--requantize", "--out", out.toString()).ok();
    Map<String, String> h = new TreeMap<>();
    try (InputStream in = Files.newInputStream(out.resolve("tradeoff.csv"))) {
      for (Map<String, String> row : Tradeoff.readCsv(in)) {
        StringBuilder s = new StringBuilder();
        for (String c : List.of("samples", "rmse", "psnr", "max_abs", "ssim")) {
          s.append(c).append('=').append(row.get(c)).append(' ');
        }
        h.put("tradeoff/" + row.get("setting"), s.toString().strip());
      }
    }
    return h;
  }

  /**
   * What decides the bits: the OpenCL platform's and driver's versions, the target the device's
   * compiler emits code for, and the compiler flags of every kernel built (the {@code -D} defines
   * select code and are part of what is tested, {@code -I} folders only say where included source
   * lies; PoCL's POCL_EXTRA_BUILD_FLAGS adds to every build).
   */
  static List<String> buildKey() {
    ClContext cl = ClContext.shared("", "auto");
    List<String> key = new ArrayList<>(cl.compilerIdentity());
    java.util.SortedSet<String> flags = new java.util.TreeSet<>();
    for (String options : cl.builtOptions()) {
      String[] t = options.trim().split("\\s+");
      for (int i = 0; i < t.length; i++) {
        if (t[i].equals("-D") || t[i].equals("-I")) {
          i++;
        } else if (!t[i].startsWith("-D") && !t[i].startsWith("-I") && !t[i].isEmpty()) {
          flags.add(t[i]);
        }
      }
    }
    String extra = System.getenv("POCL_EXTRA_BUILD_FLAGS");
    key.add("options " + String.join(" ", flags) + (extra == null || extra.isBlank() ? "" : " " + extra.trim()));
    return key;
  }

  @Test
  void imagesMatchTheManifest() throws Exception {
    Run run = compute(conf, "out");
    Map<String, String> now = run.entries();
    List<String> key = buildKey();
    if (Boolean.getBoolean("volmr.manifest.update")) {
      StringBuilder s = new StringBuilder("# made on OpenCL device ").append(ClContext.shared("", "auto").deviceName())
          .append('\n');
      key.forEach(k -> s.append(KEY).append(k).append('\n'));
      now.forEach((k, v) -> s.append(k).append(' ').append(v).append('\n'));
      Files.writeString(MANIFEST, s.toString(), StandardCharsets.UTF_8);
      writeReferences(run.files);
      return;
    }
    Map<String, String> want = new TreeMap<>();
    List<String> wantKey = read(want);
    boolean exact = wantKey.equals(key);
    Map<String, byte[]> refs = exact ? Map.of() : readReferences();
    List<String> diffs = new ArrayList<>();
    int identical = 0;
    for (Map.Entry<String, String> e : want.entrySet()) {
      String got = now.get(e.getKey());
      if (got == null) {
        diffs.add("missing " + e.getKey());
      } else if (got.equals(e.getValue())) {
        identical++;
      } else if (exact) {
        diffs.add("changed " + e.getKey() + ": " + e.getValue() + " -> " + got);
      } else {
        String why = withinTolerance(e.getKey(), e.getValue(), run, refs);
        if (why != null) {
          diffs.add("beyond tolerance " + e.getKey() + ": " + why);
        }
      }
    }
    for (String k : now.keySet()) {
      if (!want.containsKey(k)) {
        diffs.add("new " + k);
      }
    }
    String how = exact ? "byte for byte (the build matches the manifest's: " + key + ")"
        : "within tolerances where bytes differ (the manifest was made with " + wantKey + ", this build is " + key + "); "
            + identical + " of " + want.size() + " entries byte-identical";
    System.out.println("RegressionManifestTest compared " + how);
    if (!diffs.isEmpty()) {
      fail(diffs.size() + " of " + want.size() + " manifest entries differ, compared " + how + ":\n  "
          + String.join("\n  ", diffs.subList(0, Math.min(40, diffs.size()))));
    }
    assertEquals(want.size(), now.size());
  }

  /**
   * A build that differs from the manifest's in the ways another device's would (float sample
   * positions, as on a device without cl_khr_fp64, and one ray per work-item instead of packets,
   * as on GPUs) changes bytes in every projection and stays within every tolerance (checked on
   * each interpolation, both cameras, and every case outside the projection x interpolation x
   * camera grid).
   */
  @Test
  void anotherBuildStaysWithinTheTolerances() throws Exception {
    Configuration with = new Configuration(conf);
    with.set(ClKeys.FP64_POSITIONS.key(), "false");
    with.set(ClKeys.PACKET.key(), "0");
    Run run = new Run();
    for (Case c : cases()) {
      if (c.brick() == BRICKS[0] && !c.name().matches(".*-(nearest-perspective|trilinear-orthographic|cubic-perspective)")) {
        render(with, "other-build", c, run);
      }
    }
    Map<String, String> want = new TreeMap<>();
    read(want);
    Map<String, byte[]> refs = readReferences();
    Map<String, Integer> changed = new TreeMap<>();
    List<String> beyond = new ArrayList<>();
    for (Map.Entry<String, byte[]> e : run.files.entrySet()) {
      String name = e.getKey();
      if (!sha256(e.getValue()).equals(want.get(name))) {
        changed.merge(option(run.caseOf.get(name).flags(), "--projection"), 1, Integer::sum);
        String why = withinTolerance(name, want.get(name), run, refs);
        if (why != null) {
          beyond.add(name + ": " + why);
        }
      }
    }
    System.out.println("another build: entries changed per projection " + changed + " of " + run.files.size());
    assertEquals(List.of(), beyond);
    assertEquals(new TreeSet<>(List.of(PROJECTIONS)), changed.keySet(), "projections whose bytes the other build changed");
  }

  /**
   * Regressions are rejected on the tolerant path: a view turned by 0.05 degrees (every
   * projection) and a sample lattice stretched by 1 % (the projections that sample along the ray),
   * compared with the manifest's references; each changed file is beyond its tolerance.
   */
  @Test
  void aTurnedViewOrStretchedLatticeIsRejected() throws Exception {
    Map<String, String> want = new TreeMap<>();
    read(want);
    Map<String, byte[]> refs = readReferences();
    List<String> accepted = new ArrayList<>();
    int checked = 0;
    for (Case c : cases()) {
      if (c.brick() != BRICKS[0] || !c.name().matches("[a-z]+-trilinear-orthographic")) {
        continue;
      }
      List<List<String>> broken = new ArrayList<>(List.of(replace(c.flags(), "--view", "35.05,25")));
      if (!c.name().startsWith("slice")) {
        broken.add(replace(c.flags(), "--step", "0.707"));
      }
      for (List<String> flags : broken) {
        Run run = new Run();
        render(conf, "broken-" + checked, new Case(c.name(), c.brick(), flags), run);
        for (String name : run.files.keySet()) {
          if (name.endsWith(".pfm") && withinTolerance(name, want.get(name), run, refs) == null) {
            accepted.add(name + " with " + flags);
          }
        }
        checked++;
      }
    }
    assertEquals(13, checked);
    assertEquals(List.of(), accepted, "broken renders the tolerances let pass");
  }

  static String option(List<String> flags, String name) {
    return flags.get(flags.indexOf(name) + 1);
  }

  static List<String> replace(List<String> flags, String name, String value) {
    List<String> f = new ArrayList<>(flags);
    f.set(f.indexOf(name) + 1, value);
    return f;
  }

  /** Null when entry {@code name} of {@code run} lies within its tolerance of the reference whose hash is {@code want}. */
  static String withinTolerance(String name, String want, Run run, Map<String, byte[]> refs) throws Exception {
    if (name.startsWith("tradeoff/")) {
      return ImageTolerance.compareTradeoff(want, run.rows.get(name));
    }
    byte[] ref = refs.get(name);
    assertTrue(ref != null && sha256(ref).equals(want), () -> REFERENCES + " does not hold " + name
        + " as the manifest has it: regenerate both with -Dvolmr.manifest.update=true");
    return run.caseOf.get(name).tolerance().compare(name, ref, run.files.get(name));
  }

  /** Writes every reference file into {@link #REFERENCES}, in entry order and with fixed times (the same bytes for the same images). */
  static void writeReferences(Map<String, byte[]> files) throws IOException {
    try (ZipOutputStream z = new ZipOutputStream(Files.newOutputStream(REFERENCES))) {
      z.setLevel(9);
      for (Map.Entry<String, byte[]> e : files.entrySet()) {
        ZipEntry entry = new ZipEntry(e.getKey());
        entry.setTime(0);
        z.putNextEntry(entry);
        z.write(e.getValue());
        z.closeEntry();
      }
    }
  }

  static Map<String, byte[]> readReferences() throws IOException {
    assertTrue(Files.exists(REFERENCES), REFERENCES + " is missing: make it with -Dvolmr.manifest.update=true");
    Map<String, byte[]> m = new TreeMap<>();
    try (ZipInputStream z = new ZipInputStream(Files.newInputStream(REFERENCES))) {
      for (ZipEntry e = z.getNextEntry(); e != null; e = z.getNextEntry()) {
        m.put(e.getName(), z.readAllBytes());
      }
    }
    return m;
  }

  /** Reads the manifest's entries into {@code into}; returns its key lines (what made its bits). */
  static List<String> read(Map<String, String> into) throws IOException {
    assertTrue(Files.exists(MANIFEST), MANIFEST + " is missing: make it with -Dvolmr.manifest.update=true");
    List<String> key = new ArrayList<>();
    for (String line : Files.readAllLines(MANIFEST, StandardCharsets.UTF_8)) {
      if (line.startsWith(KEY)) {
        key.add(line.substring(KEY.length()));
      } else if (!line.isBlank() && !line.startsWith("#")) {
        int sp = line.indexOf(' ');
        into.put(line.substring(0, sp), line.substring(sp + 1));
      }
    }
    return key;
  }
}
