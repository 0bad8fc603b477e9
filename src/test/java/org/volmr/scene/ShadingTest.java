package org.volmr.scene;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayInputStream;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import org.junit.jupiter.api.Test;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.VolumeMeta;

/**
 * Shading and gradient opacity as files give them: the transfer function's {@code shade},
 * {@code shading} and {@code gradientOpacity}, the scene's {@code shade}, {@code shading} and
 * {@code light}, every bad value refused naming its field, and {@link Scene#shadingFor}'s order
 * (scene over transfer function over vtkVolumeProperty's defaults), ghosts and refusals.
 */
class ShadingTest {
  private static final String POINTS = "\"points\": [{\"value\": 0, \"color\": [1, 0.5, 0], \"opacity\": 0.5}]";

  private static TransferFunction tf(String extra) throws IOException {
    String json = "{" + POINTS + (extra.isEmpty() ? "" : ", " + extra) + "}";
    return TransferFunction.read(new ByteArrayInputStream(json.getBytes(StandardCharsets.UTF_8)), "tf.json");
  }

  private static Scene scene(String json) throws IOException {
    return Scene.read(new ByteArrayInputStream(json.getBytes(StandardCharsets.UTF_8)), "scene.json");
  }

  private static String refused(String extra) {
    return assertThrows(IllegalArgumentException.class, () -> tf(extra)).getMessage();
  }

  private static String refusedScene(String json) {
    return assertThrows(IllegalArgumentException.class, () -> scene(json)).getMessage();
  }

  private static VolumeMeta meta(int ghost, double[] spacing) {
    VolumeMeta m = TestMetas.of(new int[] {8, 8, 8}, new int[] {4, 4, 4}, spacing);
    m.ghost = ghost;
    m.valueRange = new double[] {-10, 30};
    return m;
  }

  @Test
  void aTransferFunctionCarriesShadingAndGradientOpacity() throws IOException {
    TransferFunction t = tf("\"shade\": true, \"shading\": {\"ambient\": 0.3, \"specularPower\": 40},"
        + " \"gradientOpacity\": [{\"magnitude\": 0, \"opacity\": 0}, {\"magnitude\": 2.5, \"opacity\": 1}]");
    assertTrue(t.shade);
    assertEquals(0.3, t.shading.ambient);
    assertNull(t.shading.diffuse);
    assertEquals(40.0, t.shading.specularPower);
    assertEquals(2, t.gradientOpacity.size());
    assertEquals(2.5, t.gradientOpacity.get(1).magnitude);
    TransferFunction c = t.copy();
    c.shading.ambient = 0.9;
    c.gradientOpacity.get(1).opacity = 0.2;
    assertEquals(0.3, t.shading.ambient, "a copy is deep");
    assertEquals(1.0, t.gradientOpacity.get(1).opacity, "a copy is deep");
    TransferFunction plain = tf("");
    assertNull(plain.shade);
    assertNull(plain.shading);
    assertNull(plain.gradientOpacity);
  }

  @Test
  void everyBadTransferFunctionValueNamesItsField() {
    assertTrue(refused("\"shading\": {\"ambient\": 1.5}").contains("tf.json: shading.ambient must lie in [0, 1], got 1.5"));
    assertTrue(refused("\"shading\": {\"diffuse\": -0.1}").contains("shading.diffuse must lie in [0, 1]"));
    assertTrue(refused("\"shading\": {\"specular\": 2}").contains("shading.specular must lie in [0, 1]"));
    assertTrue(refused("\"shading\": {\"specularPower\": 129}").contains("shading.specularPower must lie in [0, 128]"));
    assertTrue(refused("\"shading\": {\"shininess\": 3}").contains("shininess"), "an unknown field is named");
    assertTrue(refused("\"shade\": 1").contains("shade"), "shade takes true or false only");
    assertTrue(refused("\"gradientOpacity\": []").contains("gradientOpacity must hold at least one point"));
    assertTrue(refused("\"gradientOpacity\": [{\"magnitude\": 1}]").contains("gradientOpacity[0] needs both magnitude and opacity"));
    assertTrue(refused("\"gradientOpacity\": [null]").contains("gradientOpacity[0] is null"));
    assertTrue(refused("\"gradientOpacity\": [{\"magnitude\": -1, \"opacity\": 1}]").contains("gradientOpacity[0].magnitude must be >= 0"));
    assertTrue(refused("\"gradientOpacity\": [{\"magnitude\": 1, \"opacity\": 1}, {\"magnitude\": 1, \"opacity\": 0}]")
        .contains("gradientOpacity[1].magnitude 1.0 must exceed the previous point's 1.0"));
    assertTrue(refused("\"gradientOpacity\": [{\"magnitude\": 1, \"opacity\": 1.2}]").contains("gradientOpacity[0].opacity must lie in [0, 1]"));
    assertTrue(refused("\"gradientOpacity\": [{\"magnitude\": 1e400, \"opacity\": 1}]").contains("magnitude"));
  }

  @Test
  void everyBadSceneValueNamesItsField() {
    String dvr = "{\"projection\": \"dvr\", ";
    assertTrue(refusedScene(dvr + "\"shading\": {\"ambient\": -1}}").contains("scene.json: shading.ambient must lie in [0, 1]"));
    assertTrue(refusedScene(dvr + "\"shading\": {\"specularPower\": 200}}").contains("scene.json: shading.specularPower"));
    assertTrue(refusedScene(dvr + "\"light\": [10]}").contains("scene.json: light must be [azimuth, elevation]"));
    assertTrue(refusedScene(dvr + "\"light\": [10, 95]}").contains("elevation in [-90, 90]"));
    assertTrue(refusedScene(dvr + "\"shade\": \"yes\"}").contains("shade"));
    assertTrue(refusedScene(dvr + "\"shade\": true, \"sampler\": \"image\"}").contains("needs --sampler buffer"));
    assertTrue(refusedScene(dvr + "\"shade\": true, \"algorithm\": \"planecut\"}").contains("needs --algorithm raycast"));
    assertTrue(refusedScene(dvr + "\"shade\": true, \"transferFunction\": {" + POINTS + ", \"integration\": \"preintegrated\"}}")
        .contains("does not combine with pre-integrated classification"));
    assertTrue(refusedScene(dvr + "\"transferFunction\": {" + POINTS + ", \"integration\": \"preintegrated\", "
        + "\"gradientOpacity\": [{\"magnitude\": 0, \"opacity\": 1}]}}").contains("gradient opacity"));
  }

  @Test
  void theSceneOverridesTheTransferFunctionWhichOverridesTheDefaults() throws IOException {
    VolumeMeta m = meta(2, new double[] {1, 1, 1});
    Shading none = scene("{\"projection\": \"dvr\"}").shadingFor(m, 0);
    assertFalse(none.shade);
    assertFalse(none.needsGradient());
    assertEquals(0.1, none.ambient);
    assertEquals(0.7, none.diffuse);
    assertEquals(0.2, none.specular);
    assertEquals(10.0, none.specularPower);
    String tfShaded = "\"transferFunction\": {" + POINTS + ", \"shade\": true, \"shading\": {\"ambient\": 0.3, \"diffuse\": 0.4}}";
    Shading fromTf = scene("{\"projection\": \"dvr\", " + tfShaded + "}").shadingFor(m, 0);
    assertTrue(fromTf.shade);
    assertEquals(0.3, fromTf.ambient);
    assertEquals(0.4, fromTf.diffuse);
    assertEquals(0.2, fromTf.specular);
    Shading fromScene = scene("{\"projection\": \"dvr\", \"shade\": false, \"shading\": {\"diffuse\": 0.9, \"specular\": 0.5}, "
        + "\"light\": [30, -20], " + tfShaded + "}").shadingFor(m, 0);
    assertFalse(fromScene.shade, "the scene's shade: false turns off the transfer function's");
    assertEquals(0.3, fromScene.ambient, "a coefficient the scene leaves out comes from the transfer function");
    assertEquals(0.9, fromScene.diffuse);
    assertEquals(0.5, fromScene.specular);
    assertEquals(30.0, fromScene.lightAzimuth);
    assertEquals(-20.0, fromScene.lightElevation);
    assertSame(Shading.NONE, scene("{\"projection\": \"mip\", \"shade\": true}").shadingFor(m, 0));
    assertFalse(scene("{\"projection\": \"iso\", \"shade\": true}").needsGradient(), "shading is for DVR only");
    assertEquals(1e-3 * 30, none.flatGradient, 1e-18, "the flat threshold: 1e-3 of the largest |value| per world unit");
    assertEquals(1e-3 * 30 / 0.5, scene("{\"projection\": \"dvr\"}").shadingFor(meta(2, new double[] {2, 0.5, 1}), 0).flatGradient,
        1e-18);
  }

  @Test
  void gradientOpacityIsPiecewiseLinearAndScalesWithANormalizedWindow() throws IOException {
    VolumeMeta m = meta(2, new double[] {1, 1, 1});
    String go = "\"gradientOpacity\": [{\"magnitude\": 1, \"opacity\": 0.2}, {\"magnitude\": 3, \"opacity\": 1}]";
    Shading v = scene("{\"projection\": \"dvr\", \"transferFunction\": {" + POINTS + ", " + go + "}}").shadingFor(m, 0);
    assertTrue(v.needsGradient());
    assertFalse(v.shade);
    assertEquals(0.2, v.gradientOpacity(0));
    assertEquals(0.2, v.gradientOpacity(1));
    assertEquals(0.6, v.gradientOpacity(2), 1e-15);
    assertEquals(1.0, v.gradientOpacity(3));
    assertEquals(1.0, v.gradientOpacity(1e300));
    assertEquals(1.0, Shading.NONE.gradientOpacity(5));
    Shading n = scene("{\"projection\": \"dvr\", \"window\": [0, 10], \"transferFunction\": {\"space\": \"normalized\", "
        + POINTS + ", " + go + "}}").shadingFor(m, 0);
    assertArrayEquals(new double[] {10, 0.2}, n.gradientOpacityPoints()[0], "normalized magnitudes are fractions of the window");
    assertEquals(0.6, n.gradientOpacity(20), 1e-15);
  }

  @Test
  void shadingNeedsOneMoreGhostVoxelAndNamesGhost() throws IOException {
    assertEquals(1, scene("{\"projection\": \"dvr\"}").requiredGhost());
    assertEquals(2, scene("{\"projection\": \"dvr\", \"shade\": true}").requiredGhost());
    assertEquals(2, scene("{\"projection\": \"dvr\", \"shade\": true, \"interpolation\": \"nearest\"}").requiredGhost());
    assertEquals(3, scene("{\"projection\": \"dvr\", \"shade\": true, \"interpolation\": \"cubic\"}").requiredGhost());
    assertEquals(2, scene("{\"projection\": \"dvr\", \"transferFunction\": {" + POINTS
        + ", \"gradientOpacity\": [{\"magnitude\": 0, \"opacity\": 1}]}}").requiredGhost());
    Scene s = scene("{\"projection\": \"dvr\", \"shade\": true}");
    s.requireServable(meta(2, new double[] {1, 1, 1}));
    String msg = assertThrows(IllegalArgumentException.class, () -> s.requireServable(meta(1, new double[] {1, 1, 1})))
        .getMessage();
    assertTrue(msg.contains("shading") && msg.contains("--ghost 2"), msg);
  }

  @Test
  void shadingFieldsOfAnotherProjectionAreUnusedAndDropped() throws IOException {
    Scene s = scene("{\"projection\": \"mip\", \"shade\": true, \"shading\": {\"ambient\": 0.5}, \"light\": [1, 2]}");
    assertEquals(java.util.List.of("shade", "shading", "light"), s.unusedFields());
    Scene d = s.withoutUnused();
    assertTrue(d.unusedFields().isEmpty());
    assertNull(d.light());
    Scene back = Scene.fromJson(scene("{\"projection\": \"dvr\", \"shade\": true, \"shading\": {\"ambient\": 0.5}, "
        + "\"light\": [1, 2]}").toJson());
    assertTrue(back.shaded());
    assertArrayEquals(new double[] {1, 2}, back.light(), "the fields travel in the scene's JSON");
  }

  @Test
  void theLightTurnsWithTheView() {
    Camera cam = new Camera(new double[] {0, 0, 1}, new double[] {1, 0, 0}, new double[] {0, -1, 0}, new double[3], 10, 10,
        10, 10, 5);
    Shading head = Shading.NONE;
    assertArrayEquals(new double[] {0, 0, -1}, head.lightDirection(cam), 1e-15, "the headlight points back at the eye");
    assertArrayEquals(new double[] {0, 0, -1}, head.halfway(cam), 1e-15);
    Shading right = new Shading(true, 0.1, 0.7, 0.2, 10, 90, 0, 0, null);
    assertArrayEquals(new double[] {1, 0, 0}, right.lightDirection(cam), 1e-15, "azimuth 90: the view's right");
    Shading up = new Shading(true, 0.1, 0.7, 0.2, 10, 0, 90, 0, null);
    assertArrayEquals(new double[] {0, -1, 0}, up.lightDirection(cam), 1e-15, "elevation 90: the view's up");
  }

  @Test
  void lightingIsTwoSidedBlinnPhongAndAFlatGradientIsAmbientPlusDiffuse() {
    Shading s = new Shading(true, 0.1, 0.7, 0.2, 10, 0, 0, 1e-3, null);
    double[] l = {0, 0, -1};
    double[] h = {0, 0, -1};
    double[] facing = {0.5, 0.25, 0};
    s.light(facing, new double[] {0, 0, -4}, l, h);
    assertArrayEquals(new double[] {0.5 * 0.8 + 0.2, 0.25 * 0.8 + 0.2, 0.2}, facing, 1e-15, "facing the light: all terms");
    double[] away = {0.5, 0.25, 0};
    s.light(away, new double[] {0, 0, 4}, l, h);
    assertArrayEquals(new double[] {0.5 * 0.8 + 0.2, 0.25 * 0.8 + 0.2, 0.2}, away, 1e-15, "the back side is lit alike");
    double[] flat = {0.5, 0.25, 1};
    s.light(flat, new double[3], l, h);
    assertArrayEquals(new double[] {0.4, 0.2, 0.8}, flat, 1e-15, "no gradient: ambient + diffuse, no specular");
    double[] fading = {0.5, 0.25, 1};
    s.light(fading, new double[] {0.5e-3, 0, 0}, l, h);
    assertArrayEquals(new double[] {0.5 * 0.45, 0.25 * 0.45, 0.45}, fading, 1e-15,
        "half the flat magnitude, across the light: half lit (0), half flat (0.7)");
    double[] grazing = {0.5, 0.25, 0};
    s.light(grazing, new double[] {1, 0, 0}, l, h);
    assertArrayEquals(new double[] {0.05, 0.025, 0}, grazing, 1e-15, "a normal across the light: ambient only");
    double[] bright = {1, 1, 1};
    new Shading(true, 1, 1, 1, 1, 0, 0, 0, null).light(bright, new double[] {0, 0, -1}, l, h);
    assertArrayEquals(new double[] {1, 1, 1}, bright, 0, "clamped to 1");
    double[] side = {1, 1, 1};
    double c = Math.cos(Math.toRadians(60));
    s.light(side, new double[] {0, Math.sin(Math.toRadians(60)), -c}, l, h);
    double want = 0.1 + 0.7 * c + 0.2 * Math.pow(c, 10);
    assertArrayEquals(new double[] {want, want, want}, side, 1e-15, "n.l = n.h = cos 60 deg with the headlight");
    double[] lit = {1, 1, 1};
    double[] l2 = {0, 1, 0};
    double[] h2 = {0, Math.sqrt(0.5), -Math.sqrt(0.5)};
    s.light(lit, new double[] {0, -2, 0}, l2, h2);
    double want2 = 0.1 + 0.7 + 0.2 * Math.pow(Math.sqrt(0.5), 10);
    assertArrayEquals(new double[] {want2, want2, want2}, lit, 1e-15, "a light from the side: n.l = 1, n.h = cos 45 deg");
  }
}
