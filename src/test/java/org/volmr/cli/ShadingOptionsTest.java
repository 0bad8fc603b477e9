package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.Set;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.scene.Scene;
import org.volmr.scene.Shading;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.ErrorForm;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.VolumeMeta;
import picocli.CommandLine;

/**
 * The shading flags: {@code --shade}/{@code --no-shade}, {@code --ambient}, {@code --diffuse},
 * {@code --specular}, {@code --specular-power} and {@code --light} override the scene file, which
 * overrides the transfer function; each bad value is one error line naming its flag, exit 2,
 * nothing written; on a projection other than DVR they are ignored with a warning.
 */
class ShadingOptionsTest {
  @TempDir
  static Path tmp;
  static Configuration conf;
  static Path volume;
  static Path shadedTf;
  static Path scene;

  @BeforeAll
  static void inputs() throws Exception {
    conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("s.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "12,11,10", "--encoding", "raw", "--out", nrrd.toString())
        .ok();
    volume = tmp.resolve("vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", volume.toString()).ok();
    shadedTf = tmp.resolve("shaded-tf.json");
    Files.writeString(shadedTf, "{\"space\": \"normalized\", \"shade\": true, \"shading\": {\"ambient\": 0.3, \"diffuse\": 0.4, "
        + "\"specular\": 0.5, \"specularPower\": 20}, \"points\": [{\"value\": 0, \"color\": [1, 1, 1], \"opacity\": 0.5}]}");
    scene = tmp.resolve("scene.json");
    Files.writeString(scene, "{\"projection\": \"dvr\", \"shading\": {\"diffuse\": 0.6, \"specular\": 0.1}, \"light\": [10, 20]}");
  }

  private static Scene parse(String... args) throws Exception {
    SceneOptions o = new SceneOptions();
    new CommandLine(o).parseArgs(args);
    return o.scene(conf);
  }

  private static VolumeMeta meta() {
    return TestMetas.of(new int[] {8, 8, 8}, new int[] {4, 4, 4}, new double[] {1, 1, 1});
  }

  @Test
  void flagsOverTheSceneOverTheTransferFunction() throws Exception {
    Shading tfOnly = parse("--projection", "dvr", "--tf", shadedTf.toString()).shadingFor(meta(), 0);
    assertTrue(tfOnly.shade);
    assertEquals(0.3, tfOnly.ambient);
    assertEquals(20.0, tfOnly.specularPower);
    Shading withScene = parse("--scene", scene.toString(), "--tf", shadedTf.toString()).shadingFor(meta(), 0);
    assertEquals(0.3, withScene.ambient);
    assertEquals(0.6, withScene.diffuse);
    assertEquals(0.1, withScene.specular);
    assertEquals(10.0, withScene.lightAzimuth);
    Shading withFlags = parse("--scene", scene.toString(), "--tf", shadedTf.toString(), "--diffuse", "0.9", "--ambient", "0",
        "--specular-power", "128", "--light", "-30,45").shadingFor(meta(), 0);
    assertEquals(0.0, withFlags.ambient);
    assertEquals(0.9, withFlags.diffuse);
    assertEquals(0.1, withFlags.specular, "a coefficient no flag gives keeps the scene's");
    assertEquals(128.0, withFlags.specularPower);
    assertEquals(-30.0, withFlags.lightAzimuth);
    assertEquals(45.0, withFlags.lightElevation);
    assertFalse(parse("--projection", "dvr", "--tf", shadedTf.toString(), "--no-shade").shadingFor(meta(), 0).shade,
        "--no-shade turns off the transfer function's shade");
    assertTrue(parse("--projection", "dvr", "--shade").shadingFor(meta(), 0).shade);
    Shading defaults = parse("--projection", "dvr", "--shade").shadingFor(meta(), 0);
    assertEquals(List.of(0.1, 0.7, 0.2, 10.0), List.of(defaults.ambient, defaults.diffuse, defaults.specular,
        defaults.specularPower), "vtkVolumeProperty's defaults");
    assertFalse(parse("--projection", "dvr").shadingFor(meta(), 0).shade, "off by default");
  }

  @Test
  void onAnotherProjectionTheFlagsAreIgnoredWithAWarning() throws Exception {
    Path out = tmp.resolve("mip-out");
    CliRunner.Result r = CliRunner.run(conf, "reference", volume.toString(), "--projection", "mip", "--shade", "--light",
        "10,10", "--out", out.toString()).ok();
    assertTrue(r.err.contains("volmr: warning: --shade does not apply to --projection mip and is ignored"), r.err);
    assertTrue(r.err.contains("volmr: warning: --light does not apply to --projection mip and is ignored"), r.err);
    assertNull(parse("--projection", "mip", "--light", "1,2").light(), "ignored fields are dropped");
  }

  @Test
  void everyBadValueIsOneLineNamingItsFlag() throws Exception {
    String[][] cases = {
        {"--ambient", "--ambient", "1.5"}, {"--diffuse", "--diffuse", "-0.5"}, {"--specular", "--specular", "NaN"},
        {"--specular-power", "--specular-power", "129"}, {"--light", "--light", "10"}, {"--light", "--light", "10,91"},
        {"--light", "--light", "a,b"}, {"--light", "--light", "Infinity,0"}, {"--ambient", "--ambient", "x"},
        {"--ghost", "--shade", "--interpolation", "cubic"},
        {"--preintegrate", "--shade", "--preintegrate"},
        {"--sampler", "--shade", "--sampler", "image"},
        {"--algorithm", "--shade", "--algorithm", "planecut"}};
    for (String[] c : cases) {
      Path out = tmp.resolve("out-" + String.join("", c).replaceAll("[^a-z0-9]", ""));
      String[] args = new String[c.length + 4];
      args[0] = "render";
      args[1] = volume.toString();
      args[2] = "--projection";
      args[3] = "dvr";
      System.arraycopy(c, 1, args, 4, c.length - 1);
      args[args.length - 1] = "--out=" + out;
      args = java.util.Arrays.copyOf(args, args.length);
      CliRunner.Result r = CliRunner.run(conf, args);
      String fault = ErrorForm.check(r, "render", Set.of(2), List.of(c[0]));
      assertNull(fault, String.join(" ", c) + ": " + fault);
      assertFalse(Files.exists(out), "nothing written for " + String.join(" ", c));
    }
  }
}
