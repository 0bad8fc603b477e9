package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayInputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.config.Echo;
import org.volmr.mapreduce.RenderJob;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.StrictJson;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * The small limits: frames, reducers, JSON file sizes, transfer-function points and a render's
 * samples each have a documented bound that fails with one line (exit 2: a bad parameter or file
 * content) before the job starts, and a huge bad value is echoed cut short, never whole.
 */
class LimitsTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path volume;
  static int outs;

  @BeforeAll
  static void goodVolume() throws Exception {
    conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("good.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "12,12,12", "--out", nrrd.toString()).ok();
    volume = tmp.resolve("vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", volume.toString()).ok();
  }

  /** Runs render, expects {@code exit} and one short stderr line, and no output directory; returns the line. */
  static String renderFails(int exit, String... flags) throws Exception {
    return renderFails(conf, volume, exit, flags);
  }

  /** As {@link #renderFails(int, String...)} with a configuration and volume of its own. */
  static String renderFails(Configuration conf, Path volume, int exit, String... flags) throws Exception {
    Path out = tmp.resolve("out-" + outs++);
    String[] args = new String[flags.length + 4];
    args[0] = "render";
    args[1] = volume.toString();
    System.arraycopy(flags, 0, args, 2, flags.length);
    args[flags.length + 2] = "--out";
    args[flags.length + 3] = out.toString();
    CliRunner.Result r = CliRunner.run(conf, args);
    List<String> lines = r.errLines();
    assertEquals(exit, r.exit, r.describe().substring(0, Math.min(2000, r.describe().length())));
    assertEquals(1, lines.size(), "one line: " + r.err.substring(0, Math.min(2000, r.err.length())));
    assertTrue(lines.get(0).length() < 1000, "a short line: " + lines.get(0).length() + " characters");
    assertFalse(Files.exists(out), "no output directory");
    return lines.get(0);
  }

  @Test
  void framesAndReducersHaveLimits() throws Exception {
    String line = renderFails(2, "--frames", "1000000");
    assertTrue(line.contains("frames") && line.contains(Integer.toString(Scene.MAX_FRAMES)) && line.contains("1000000"), line);
    line = renderFails(2, "--reducers", "10000");
    assertTrue(line.contains("reducers") && line.contains(Integer.toString(RenderJob.MAX_REDUCERS)) && line.contains("10000"),
        line);
    // a vanishing step once hung the render (found by FuzzTest): it has a floor
    line = renderFails(2, "--step", "1e-320");
    assertTrue(line.contains("step must be a number of voxels, at least " + Scene.MIN_STEP), line);
    // a keyframe path whose last key is a billion frames away is refused the same way
    Path keys = tmp.resolve("keys.json");
    Files.writeString(keys, "[{\"frame\": 0, \"eye\": [0, 0, 40]}, {\"frame\": 1000000000, \"eye\": [40, 0, 0]}]");
    line = renderFails(2, "--keyframes", keys.toString());
    assertTrue(line.contains("frames must be between 1 and " + Scene.MAX_FRAMES), line);
  }

  @Test
  void hugeBadValuesAreEchoedCutShort() throws Exception {
    String huge = "x".repeat(10_000_000);
    String line = renderFails(2, "--projection", huge);
    assertTrue(line.contains("unknown projection 'xxxx") && line.contains("(10000000 characters)"), line);
    // picocli's own conversion errors too, and values with line breaks stay on one line
    line = renderFails(2, "--frames", "9".repeat(5_000_000));
    assertTrue(line.contains("--frames") && line.contains("characters)"), line);
    line = renderFails(2, "--view", "1,2\nsecond line");
    assertTrue(line.contains("bad view '1,2?second line'"), line);
    assertEquals("'abc'", Echo.quote("abc"));
    assertEquals("'" + "y".repeat(Echo.MAX_CHARS) + "... (81 characters)'", Echo.quote("y".repeat(81)));
  }

  @Test
  void jsonFilesLargerThanTheLimitAreRefusedBeforeParsing() throws Exception {
    Path scene = tmp.resolve("big-scene.json");
    // valid JSON all the way: only the size is wrong
    Files.writeString(scene, "{\"projection\": \"mip\"" + " ".repeat(StrictJson.MAX_FILE_BYTES) + "}");
    String line = renderFails(2, "--scene", scene.toString());
    assertTrue(line.contains(scene.toString()) && line.contains("larger than 16 MiB"), line);
    Path tf = tmp.resolve("big-tf.json");
    Files.writeString(tf, "{\"points\": [{\"value\": 0, \"color\": [0, 0, 0], \"opacity\": 0}]"
        + " ".repeat(StrictJson.MAX_FILE_BYTES) + "}");
    line = renderFails(2, "--projection", "dvr", "--tf", tf.toString());
    assertTrue(line.contains(tf.toString()) && line.contains("larger than 16 MiB"), line);
    // volume.json has its own, larger limit; the same check, shown with a small one
    byte[] good = Files.readAllBytes(volume.resolve(VolumeMeta.META_FILE));
    assertEquals(good.length, StrictJson.readFile(new ByteArrayInputStream(good), "volume.json", good.length).length);
    VolumeFormatException e = assertThrows(VolumeFormatException.class,
        () -> StrictJson.readFile(new ByteArrayInputStream(good), "volume.json", good.length - 1));
    assertTrue(e.getMessage().startsWith("volume.json: is larger than"), e.getMessage());
  }

  @Test
  void aMillionPointTransferFunctionIsRefusedNamingItsCount() throws Exception {
    StringBuilder b = new StringBuilder(13_000_000).append("{\"points\": [");
    for (int i = 0; i < 1_000_000; i++) {
      b.append(i == 0 ? "" : ",").append("{\"value\":0}");
    }
    byte[] json = b.append("]}").toString().getBytes(StandardCharsets.UTF_8);
    assertTrue(json.length < StrictJson.MAX_FILE_BYTES, "under the size limit, so the points limit decides");
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> TransferFunction.read(new ByteArrayInputStream(json), "tf.json"));
    assertTrue(e.getMessage().equals("tf.json: points holds 1000000 control points, at most " + TransferFunction.MAX_POINTS
        + " are allowed"), e.getMessage());
    // the same through a scene file, and through the command line (exit 2)
    Path tf = tmp.resolve("million.json");
    Files.write(tf, json);
    String line = renderFails(2, "--projection", "dvr", "--tf", tf.toString());
    assertTrue(line.contains("points holds 1000000 control points"), line);
  }

  /** A copy of the test volume whose volume.json gives {@code spacing} (as one imported before import checked it would). */
  static Path withSpacing(String name, double... spacing) throws Exception {
    Path dir = tmp.resolve(name);
    Files.createDirectory(dir);
    try (java.util.stream.Stream<Path> files = Files.list(volume)) {
      for (Path f : (Iterable<Path>) files::iterator) {
        Files.copy(f, dir.resolve(f.getFileName()));
      }
    }
    Path json = dir.resolve(VolumeMeta.META_FILE);
    VolumeMeta m;
    try (java.io.InputStream in = Files.newInputStream(json)) {
      m = VolumeMeta.read(in, json.toString());
    }
    m.spacing = spacing;
    try (java.io.OutputStream out = Files.newOutputStream(json)) {
      m.write(out);
    }
    Files.delete(dir.resolve(".volume.json.crc")); // an edit by hand
    return dir;
  }

  @Test
  void aRendersSamplesAreBoundedBeforeTheJobStarts() throws Exception {
    // spacing 1,1,1e-6 viewed along x ran past 120 s; 1e-9 failed inside the job with "32000000000 samples along one ray"
    Path aniso = withSpacing("aniso", 1, 1, 1e-6);
    String line = renderFails(conf, aniso, 2, "--view", "+x");
    assertTrue(line.startsWith("volmr render: error: 24000001 samples along one ray (a path of 12 world units at a step of "
        + "0.5 voxels of the smallest spacing, 1e-6), more than volmr.render.max-samples-per-ray allows (1048576): use a "
        + "larger --step (at least 11.4), or import the volume again with less anisotropic --spacing (it has 1,1,1e-6"), line);
    line = renderFails(conf, aniso, 2, "--view", "+x", "--projection", "dvr");
    assertTrue(line.contains("samples along one ray"), "every projection: " + line);
    CliRunner.Result r = CliRunner.run(conf, "reference", aniso.toString(), "--view", "+x", "--out", tmp.resolve("ref-aniso")
        .toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("samples along one ray"), "the reference renderer too: " + r.err);
    line = renderFails(conf, aniso, 2, "--view", "+x", "--error-budget", "0.01");
    assertTrue(line.contains("samples along one ray"), "the calibration of --error-budget too: " + line);
    // per frame and per job, with the limits set lower
    Configuration low = new Configuration(conf);
    low.set("volmr.render.max-samples-per-frame", "1000");
    line = renderFails(low, volume, 2);
    assertTrue(line.contains("samples in one frame") && line.contains("volmr.render.max-samples-per-frame allows (1000): "
        + "use a larger --step, a smaller --size or a larger --scale"), line);
    Configuration lowJob = new Configuration(conf);
    lowJob.set("volmr.render.max-samples-per-job", "10000");
    line = renderFails(lowJob, volume, 2, "--frames", "20");
    assertTrue(line.contains("samples over 20 frames, more than volmr.render.max-samples-per-job allows (10000)"), line);
    Configuration bad = new Configuration(conf);
    bad.set("volmr.render.max-samples-per-ray", "many");
    line = renderFails(bad, volume, 2);
    assertTrue(line.contains("volmr.render.max-samples-per-ray must be an integer, got 'many'"), line);
  }

  @Test
  void aVolumeOutOfTheCamerasRangeOrAStepPastEveryRayIsRefused() throws Exception {
    // spacing 1e300 rendered blank with exit 0
    String line = renderFails(conf, withSpacing("huge", 1e300, 1e300, 1e300), 2);
    assertTrue(line.contains("the volume's spacing 1e300,1e300,1e300 makes it 1.2e301 world units across, more than the "
        + "1e150"), line);
    line = renderFails(conf, withSpacing("tiny", 1e-300, 1e-300, 1e-300), 2);
    assertTrue(line.contains("the volume's spacing 1e-300,1e-300,1e-300 is below 1e-9 world units"), line);
    // a step of twice the depth rendered blank without a word
    line = renderFails(2, "--step", "24");
    assertTrue(line.endsWith("--step 24 voxels (24 world units) is longer than every ray's path through the volume (at "
        + "most 12 world units), so no ray would take more than one sample (its chord's midpoint): use a --step of at most 12"),
        line);
  }
}
