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
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.cl.ClContext;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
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
 * says why: {@code mvn test -Dtest=RegressionManifestTest -Dvolmr.manifest.update=true}. Bytes
 * depend on the OpenCL device's float arithmetic, so the manifest records the device it was made
 * on; on another device the test is skipped (Assumptions) and says so.
 */
class RegressionManifestTest {
  static final Path MANIFEST = Paths.get("src/test/resources/regression-manifest.txt");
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

  /** One render through the job; returns (case/file -> sha256) for every image file it wrote. */
  static Map<String, String> render(String name, int brick, String... flags) throws Exception {
    Path out = tmp.resolve("out-" + name + "-b" + brick);
    List<String> args = new ArrayList<>(List.of("render", volumes.get(brick).toString(), "--out", out.toString()));
    args.addAll(List.of(flags));
    CliRunner.run(conf, args.toArray(new String[0])).ok();
    assertTrue(Files.exists(out.resolve("_SUCCESS")), name + ": no _SUCCESS");
    Map<String, String> h = new TreeMap<>();
    try (Stream<Path> files = Files.list(out)) {
      for (Path f : (Iterable<Path>) files.sorted()::iterator) {
        String fn = f.getFileName().toString();
        if (fn.endsWith(".png") || fn.endsWith(".pfm")) {
          h.put(name + "/b" + brick + "/" + fn, sha256(Files.readAllBytes(f)));
        }
      }
    }
    assertTrue(!h.isEmpty(), name + ": no images written");
    return h;
  }

  static String sha256(byte[] b) throws Exception {
    return HexFormat.of().formatHex(MessageDigest.getInstance("SHA-256").digest(b));
  }

  static String device() {
    return ClContext.shared("", "auto").deviceName();
  }

  /** Every case of the matrix and its hashes, in a fixed order. */
  static Map<String, String> compute() throws Exception {
    Map<String, String> all = new TreeMap<>();
    for (String p : PROJECTIONS) {
      for (String interp : INTERPOLATIONS) {
        for (String cam : CAMERAS) {
          for (int b : BRICKS) {
            all.putAll(render(p + "-" + interp + "-" + cam, b, "--projection", p, "--interpolation", interp, "--camera", cam,
                "--view", "35,25", "--orbit", "40", "--frames", "2", "--size", "26x22", "--step", "0.7"));
          }
        }
      }
    }
    int b = BRICKS[0];
    all.putAll(render("sweep-iso", b, "--projection", "iso", "--sweep", "iso:-0.3:0.4", "--frames", "3", "--view", "20,30",
        "--size", "24x24"));
    all.putAll(render("sweep-slice", b, "--projection", "slice", "--sweep", "slice:-4:5", "--frames", "3", "--view", "-x",
        "--size", "24x20"));
    all.putAll(render("sweep-window", b, "--projection", "dvr", "--sweep", "window:0,1:0.3,0.9", "--frames", "3", "--view",
        "10,60", "--size", "24x24"));
    all.putAll(render("planecut-perspective", b, "--projection", "dvr", "--algorithm", "planecut", "--camera", "perspective",
        "--view", "30,10", "--size", "24x24"));
    all.putAll(render("image-sampler", b, "--projection", "mip", "--sampler", "image", "--view", "50,20", "--size", "24x24"));
    all.putAll(render("scale2-png16-transparent", b, "--projection", "dvr", "--scale", "2", "--png16", "--transparent",
        "--view", "30,20", "--size", "30x26"));
    all.putAll(render("background-ert", b, "--projection", "dvr", "--background", "0.2,0.3,0.4", "--ert", "0.9", "--view",
        "-y", "--size", "24x20"));
    Path tf = tmp.resolve("tf.json");
    Files.writeString(tf, "{\"space\": \"normalized\", \"unitDistance\": 2, \"points\": ["
        + "{\"value\": 0, \"color\": [0, 0, 0], \"opacity\": 0}, {\"value\": 0.4, \"color\": [1, 0.5, 0], \"opacity\": 0.1}, "
        + "{\"value\": 0.7, \"color\": [0, 1, 0.2], \"opacity\": 0.6}, {\"value\": 1, \"color\": [1, 1, 1], \"opacity\": 0.9}]}");
    all.putAll(render("tf-file-zoom", b, "--projection", "dvr", "--tf", tf.toString(), "--zoom", "1.6", "--view", "200,-30",
        "--size", "24x24"));
    all.putAll(render("lookat-near-far", b, "--projection", "average", "--camera", "perspective", "--eye", "11,-30,25",
        "--center", "11,9,8", "--near", "25", "--far", "45", "--size", "24x24"));
    all.putAll(tradeoffErrors());
    return all;
  }

  /** The deterministic columns of a tradeoff run (samples and errors), one entry per setting. */
  static Map<String, String> tradeoffErrors() throws Exception {
    Path out = tmp.resolve("tradeoff");
    CliRunner.run(conf, "tradeoff", volumes.get(BRICKS[1]).toString(), "--projection", "dvr", "--view", "30,20", "--size",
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

  @Test
  void imagesMatchTheManifest() throws Exception {
    Map<String, String> now = compute();
    String device = device();
    if (Boolean.getBoolean("volmr.manifest.update")) {
      StringBuilder s = new StringBuilder("# device ").append(device).append('\n');
      now.forEach((k, v) -> s.append(k).append(' ').append(v).append('\n'));
      Files.writeString(MANIFEST, s.toString(), StandardCharsets.UTF_8);
      return;
    }
    Map<String, String> want = new TreeMap<>();
    String wantDevice = read(want);
    Assumptions.assumeTrue(wantDevice.equals(device), () -> "the manifest was made on OpenCL device '" + wantDevice
        + "', this is '" + device + "': bytes depend on the device's float arithmetic; regenerate it with "
        + "-Dvolmr.manifest.update=true on this device to compare here");
    List<String> diffs = new ArrayList<>();
    for (Map.Entry<String, String> e : want.entrySet()) {
      String got = now.get(e.getKey());
      if (got == null) {
        diffs.add("missing " + e.getKey());
      } else if (!got.equals(e.getValue())) {
        diffs.add("changed " + e.getKey() + ": " + e.getValue() + " -> " + got);
      }
    }
    for (String k : now.keySet()) {
      if (!want.containsKey(k)) {
        diffs.add("new " + k);
      }
    }
    if (!diffs.isEmpty()) {
      fail(diffs.size() + " of " + want.size() + " manifest entries differ:\n  " + String.join("\n  ", diffs.subList(0,
          Math.min(40, diffs.size()))));
    }
    assertEquals(want.size(), now.size());
  }

  /** Reads the manifest into {@code into}; returns the device it was made on. */
  static String read(Map<String, String> into) throws IOException {
    assertTrue(Files.exists(MANIFEST), MANIFEST + " is missing: make it with -Dvolmr.manifest.update=true");
    String device = "";
    for (String line : Files.readAllLines(MANIFEST, StandardCharsets.UTF_8)) {
      if (line.startsWith("# device ")) {
        device = line.substring("# device ".length());
      } else if (!line.isBlank()) {
        int sp = line.indexOf(' ');
        into.put(line.substring(0, sp), line.substring(sp + 1));
      }
    }
    return device;
  }
}
