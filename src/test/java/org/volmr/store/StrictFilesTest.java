package org.volmr.store;

import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import com.fasterxml.jackson.databind.node.ObjectNode;
import java.io.ByteArrayInputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.function.Consumer;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.StrictJson;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * Data that parses but is wrong is refused naming the field: volume.json fields (finite, ordered,
 * positive, consistent with the brick grid and with each other's records), and every JSON file
 * VolMR reads refuses trailing tokens and duplicate keys; transfer functions refuse unknown fields
 * as scene files do.
 */
class StrictFilesTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static String good;

  @BeforeAll
  static void importOne() throws Exception {
    conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("v.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "12,10,9", "--out", nrrd.toString()).ok();
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "5", "--out", tmp.resolve("v").toString()).ok();
    good = Files.readString(tmp.resolve("v").resolve(VolumeMeta.META_FILE));
  }

  static VolumeFormatException refused(Consumer<ObjectNode> edit) throws Exception {
    ObjectNode n = (ObjectNode) StrictJson.mapper(false).readTree(good);
    edit.accept(n);
    byte[] json = StrictJson.mapper(false).writeValueAsBytes(n);
    return assertThrows(VolumeFormatException.class, () -> VolumeMeta.read(new ByteArrayInputStream(json), "volume.json"));
  }

  @Test
  void volumeJsonFieldsAreChecked() throws Exception {
    VolumeMeta.read(new ByteArrayInputStream(good.getBytes(StandardCharsets.UTF_8)), "volume.json");
    String[][] cases = {{"valueRange", "[\"NaN\", 1]", "valueRange"}, {"valueRange", "[5, 1]", "valueRange"},
        {"valueScale", "0", "valueScale"}, {"valueScale", "-2", "valueScale"}, {"valueOffset", "\"Infinity\"", "valueOffset"},
        {"spacing", "[1, 0, 1]", "spacing[1]"}, {"spacing", "[1, 1, -1]", "spacing[2]"}, {"ghost", "-1", "ghost"},
        {"bricksFile", "\"../elsewhere.seq\"", "bricksFile"}};
    for (String[] c : cases) {
      VolumeFormatException e = refused(n -> {
        try {
          n.set(c[0], StrictJson.mapper(false).readTree(c[1]));
        } catch (Exception x) {
          throw new AssertionError(x);
        }
      });
      assertTrue(e.getMessage().contains(c[2]), c[0] + "=" + c[1] + ": " + e.getMessage());
    }
    VolumeFormatException e = refused(n -> ((ObjectNode) n.withArray("bricks").get(3)).put("offset", 1));
    assertTrue(e.getMessage().contains("brick 3") && e.getMessage().contains("offset"), e.getMessage());
    e = refused(n -> ((ObjectNode) n.withArray("bricks").get(2)).put("min", 9).put("max", 1));
    assertTrue(e.getMessage().contains("brick 2") && e.getMessage().contains("min"), e.getMessage());
    e = refused(n -> ((ObjectNode) n.withArray("bricks").get(1)).putArray("storedSize").add(1).add(1).add(1));
    assertTrue(e.getMessage().contains("brick 1") && e.getMessage().contains("storedSize"), e.getMessage());
  }

  @Test
  void trailingTokensAndDuplicateKeysAreRefusedEverywhere() throws Exception {
    byte[] trailing = (good + " {}").getBytes(StandardCharsets.UTF_8);
    VolumeFormatException v = assertThrows(VolumeFormatException.class,
        () -> VolumeMeta.read(new ByteArrayInputStream(trailing), "volume.json"));
    assertTrue(v.getMessage().contains("volume.json"), v.getMessage());
    byte[] dup = good.replaceFirst("\\{", "{\"ghost\": 1, ").getBytes(StandardCharsets.UTF_8);
    v = assertThrows(VolumeFormatException.class, () -> VolumeMeta.read(new ByteArrayInputStream(dup), "volume.json"));
    assertTrue(v.getMessage().endsWith("field 'ghost' is given twice"), v.getMessage());

    Exception s = assertThrows(Exception.class,
        () -> SceneSpec.read(new ByteArrayInputStream("{\"frames\": 2, \"frames\": 3}".getBytes(StandardCharsets.UTF_8)), "s.json"));
    assertTrue(s.getMessage().contains("s.json") && s.getMessage().endsWith("field 'frames' is given twice"), s.getMessage());
    Exception t = assertThrows(Exception.class,
        () -> SceneSpec.read(new ByteArrayInputStream("{\"frames\": 2} x".getBytes(StandardCharsets.UTF_8)), "s.json"));
    assertTrue(t.getMessage().contains("s.json"), t.getMessage());
    IllegalArgumentException n = assertThrows(IllegalArgumentException.class,
        () -> SceneSpec.read(new ByteArrayInputStream("null".getBytes(StandardCharsets.UTF_8)), "s.json"));
    assertTrue(n.getMessage().contains("s.json") && n.getMessage().contains("null"), n.getMessage());
  }

  @Test
  void transferFunctionsRefuseUnknownFieldsAndTooManyPoints() throws Exception {
    String typo = "{\"unitDistanse\": 2, \"points\": [{\"value\": 0, \"color\": [0, 0, 0], \"opacity\": 0.5}]}";
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> TransferFunction.read(new ByteArrayInputStream(typo.getBytes(StandardCharsets.UTF_8)), "tf.json"));
    assertTrue(e.getMessage().contains("tf.json") && e.getMessage().contains("unitDistanse"), e.getMessage());
    String inScene = "{\"projection\": \"dvr\", \"transferFunction\": " + typo + "}";
    e = assertThrows(IllegalArgumentException.class,
        () -> SceneSpec.read(new ByteArrayInputStream(inScene.getBytes(StandardCharsets.UTF_8)), "s.json"));
    assertTrue(e.getMessage().contains("unitDistanse"), "a scene file's transfer function is as strict: " + e.getMessage());
    TransferFunction many = new TransferFunction();
    for (int i = 0; i <= TransferFunction.MAX_POINTS; i++) {
      many.points.add(new TransferFunction.Point(i, 0, 0, 0, 0));
    }
    e = assertThrows(IllegalArgumentException.class, () -> many.validate("tf.json"));
    assertTrue(e.getMessage().contains(Integer.toString(TransferFunction.MAX_POINTS + 1)), e.getMessage());
  }
}
