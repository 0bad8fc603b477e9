package org.volmr.scene;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import org.junit.jupiter.api.Test;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.VolumeMeta;

/** Scene JSON round trip, field validation, and per-frame views and cameras. */
class SceneTest {

  private static SceneSpec full() {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = "nearest";
    s.step = 0.3125;
    s.width = 123;
    s.height = 45;
    s.view = "33.5,-12.25";
    s.frames = 7;
    s.orbit = 270;
    s.zoom = 1.75;
    s.ertThreshold = 0.95;
    s.background = new double[] {0.1, 0.2, 0.3};
    TransferFunction tf = new TransferFunction();
    tf.space = "normalized";
    tf.unitDistance = 2.5;
    tf.points.add(new TransferFunction.Point(0, 0, 0.5, 1, 0));
    tf.points.add(new TransferFunction.Point(0.4, 1, 0.25, 0, 0.125));
    tf.points.add(new TransferFunction.Point(1, 1, 1, 1, 0.75));
    s.transferFunction = tf;
    return s;
  }

  @Test
  void jsonRoundTripKeepsEveryField() throws IOException {
    SceneSpec s = full();
    SceneSpec b = s.copy();
    assertEquals("dvr", b.projection);
    assertSame(Projection.DVR, b.build().projectionMode());
    assertEquals("nearest", b.interpolation);
    assertSame(Interpolation.NEAREST, b.build().interpolationMode());
    assertEquals(0.3125, b.step);
    assertEquals(123, b.width);
    assertEquals(45, b.height);
    assertEquals("33.5,-12.25", b.view);
    assertEquals(7, b.frames);
    assertEquals(270, b.orbit);
    assertEquals(1.75, b.zoom);
    assertEquals(0.95, b.ertThreshold);
    assertArrayEquals(new double[] {0.1, 0.2, 0.3}, b.background);
    TransferFunction tf = b.transferFunction;
    assertEquals("normalized", tf.space);
    assertEquals(2.5, tf.unitDistance);
    assertEquals(3, tf.points.size());
    for (int i = 0; i < 3; i++) {
      TransferFunction.Point p = s.transferFunction.points.get(i);
      TransferFunction.Point q = tf.points.get(i);
      assertEquals(p.value, q.value);
      assertArrayEquals(p.color, q.color);
      assertEquals(p.opacity, q.opacity);
    }
    assertEquals(s.toJson(), b.toJson(), "a second trip changes nothing");
  }

  @Test
  void cropAndClipPlanesRoundTripAndAreDeepCopies() throws IOException {
    SceneSpec s = new SceneSpec();
    s.crop = new double[][] {{1.5, 10}, {0, 7.25}, {-2, 3}};
    s.clipPlanes = new double[][] {{1, 0, 0, 4.5}, {0.2, -1, 3, -7}};
    Scene sc = Scene.fromJson(s.toJson());
    assertTrue(sc.cuts());
    assertArrayEquals(s.crop[1], sc.crop()[1]);
    assertEquals(2, sc.clipPlanes().length);
    assertArrayEquals(s.clipPlanes[1], sc.clipPlanes()[1]);
    SceneSpec c = s.copy();
    c.crop[0][0] = 99;
    c.clipPlanes[0][3] = 99;
    assertEquals(1.5, s.crop[0][0], "copy() copies the crop's pairs");
    assertEquals(4.5, s.clipPlanes[0][3], "copy() copies each plane");
    sc.crop()[0][0] = 99;
    sc.clipPlanes()[0][3] = 99;
    assertEquals(1.5, sc.crop()[0][0], "the scene hands out copies");
    assertEquals(4.5, sc.clipPlanes()[0][3], "the scene hands out copies");
    assertFalse(new SceneSpec().build().cuts(), "no crop, no planes: the whole volume");
    assertFalse(new SceneSpec().toJson().contains("crop"), "an unset crop is left out of the JSON");
  }

  @Test
  void defaultsRoundTripAndFillMissingFields() throws IOException {
    Scene d = Scene.fromJson(new SceneSpec().toJson());
    assertEquals("mip", d.projection);
    assertEquals("trilinear", d.interpolation);
    assertEquals(0.5, d.step);
    assertEquals("+z", d.view);
    assertEquals(1, d.frames);
    assertNull(d.transferFunction());
    assertFalse(new SceneSpec().toJson().contains("transferFunction"), "null fields are left out");
    // a misspelt field is an error naming it, not silently ignored
    Exception unknown = assertThrows(Exception.class, () -> Scene.read(new java.io.ByteArrayInputStream(
        "{\"projection\": \"dvr\", \"stepp\": 3}".getBytes(java.nio.charset.StandardCharsets.UTF_8)), "s.json"));
    assertTrue(unknown.getMessage().contains("s.json") && unknown.getMessage().contains("stepp"), unknown.getMessage());
    Scene m = Scene.fromJson("{\"projection\": \"dvr\"}");
    assertEquals(0.999, m.ertThreshold);
    assertEquals(1.0, m.zoom);
    assertEquals(TransferFunction.defaultRamp().points.size(), m.transferFunctionOrDefault().points.size());
  }

  private static void assertRefused(String json, String field) {
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> Scene.fromJson(json), json);
    assertTrue(e.getMessage().contains(field), "'" + e.getMessage() + "' names " + field);
  }

  @Test
  void invalidFieldsAreNamed() {
    assertRefused("{\"projection\": \"xray\"}", "projection");
    assertRefused("{\"interpolation\": \"quintic\"}", "interpolation");
    assertRefused("{\"view\": \"sideways\"}", "view");
    assertRefused("{\"camera\": \"fisheye\"}", "camera");
    assertRefused("{\"algorithm\": \"splat\"}", "algorithm");
    assertRefused("{\"camera\": \"perspective\", \"fov\": 180}", "fov");
    assertRefused("{\"center\": [1, 2, 3]}", "eye");
    assertRefused("{\"near\": 5, \"far\": 2}", "far");
    assertRefused("{\"scale\": 0.5}", "scale");
    assertRefused("{\"pngBits\": 12}", "pngBits");
    assertRefused("{\"sweep\": {\"parameter\": \"fov\", \"from\": [1], \"to\": [2]}}", "sweep.parameter");
    assertRefused("{\"keyframes\": [{\"frame\": 0}]}", "keyframes[0].eye");
    assertRefused("{\"keyframes\": []}", "keyframes is empty: give at least one key camera");
    assertRefused("{\"step\": 0}", "step");
    assertRefused("{\"step\": -1}", "step");
    assertRefused("{\"width\": 10, \"height\": 0}", "size");
    assertRefused("{\"width\": -1, \"height\": -1}", "size");
    assertRefused("{\"width\": 100000, \"height\": 100000}", "size");
    assertRefused("{\"frames\": 0}", "frames");
    assertRefused("{\"zoom\": 0}", "zoom");
    assertRefused("{\"zoom\": -2}", "zoom");
    assertRefused("{\"zoom\": 1e-320}", "zoom must lie in [1.0E-6, 1000000.0], got 1.0E-320");
    assertRefused("{\"zoom\": 1e7}", "zoom must lie in");
    assertRefused("{\"ertThreshold\": 0}", "ertThreshold");
    assertRefused("{\"ertThreshold\": 1.5}", "ertThreshold");
    assertRefused("{\"background\": [1, 2]}", "background");
    assertRefused("{\"background\": null}", "background");
    assertRefused("{\"projection\": \"dvr\", \"transferFunction\": {\"points\": ["
        + "{\"value\": 0, \"color\": [0, 0, 0], \"opacity\": 0},"
        + "{\"value\": 1, \"color\": [0, 0, 0], \"opacity\": 2}]}}", "transferFunction: points[1].opacity");
  }

  @Test
  void malformedJsonIsABadParameterNamingTheLineAndTheField() {
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> Scene.fromJson("{\"frames\": "));
    assertEquals("scene: line 1, column 12: the file ends before the JSON value is complete", e.getMessage());
    e = assertThrows(IllegalArgumentException.class, () -> Scene.fromJson("{\"frames\": \"many\"}"));
    assertEquals("scene: line 1, column 12: field 'frames': expected an integer, found a string", e.getMessage());
  }

  /** The message a scene file {@code json} is refused with (it names the file). */
  private static String fileRefused(String json) {
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> Scene.read(
        new java.io.ByteArrayInputStream(json.getBytes(java.nio.charset.StandardCharsets.UTF_8)), "s.json"), json);
    assertTrue(e.getMessage().startsWith("s.json: "), e.getMessage());
    for (String internal : new String[] {"`", "Jackson", "jackson", "Feature", "Cannot deserialize", "org.volmr", "token",
        "Exception", "java."}) {
      assertFalse(e.getMessage().contains(internal), "no reader internals (" + internal + "): " + e.getMessage());
    }
    return e.getMessage();
  }

  @Test
  void everyValueHasItsFieldsTypeNothingConverted() throws IOException {
    // integers are integers: a fraction is refused naming the field and the value (12.7 once became 12)
    assertEquals("s.json: line 1, column 11: field 'width': '12.7' is not an integer",
        fileRefused("{\"width\": 12.7, \"height\": 9}"));
    assertTrue(fileRefused("{\"keyframes\": [{\"frame\": 2.5, \"eye\": [0, 0, 9]}]}")
        .endsWith("field 'keyframes[0].frame': '2.5' is not an integer"));
    assertTrue(fileRefused("{\"fps\": 1.5}").endsWith("field 'fps': '1.5' is not an integer"));
    assertTrue(fileRefused("{\"frames\": 1e20}").endsWith("field 'frames': '1e20' is beyond the integers a field holds "
        + "(-2147483648 to 2147483647)"));
    Scene whole = Scene.read(new java.io.ByteArrayInputStream("{\"width\": 12.0, \"height\": 1e1}".getBytes(
        java.nio.charset.StandardCharsets.UTF_8)), "s.json");
    assertEquals(12, whole.width, "a number with no fraction is that integer");
    assertEquals(10, whole.height);
    // numbers are finite numbers: NaN and Infinity are no JSON, and 1e400 is beyond a double
    assertTrue(fileRefused("{\"zoom\": NaN}").endsWith("field 'zoom': NaN and Infinity are not JSON numbers: give a "
        + "finite number"));
    assertTrue(fileRefused("{\"orbit\": -Infinity}").contains("field 'orbit': NaN and Infinity"));
    assertTrue(fileRefused("{\"sweep\": {\"parameter\": \"iso\", \"from\": [1e400], \"to\": [2]}}")
        .endsWith("field 'sweep.from[0]': '1e400' is beyond the largest number a field holds (about 1.8e308)"));
    assertTrue(fileRefused("{\"iso\": 1e999}").contains("field 'iso': '1e999' is beyond"));
    // no conversions between kinds: strings, booleans, numbers and arrays are each what the field takes
    assertTrue(fileRefused("{\"frames\": \"5\"}").endsWith("field 'frames': expected an integer, found a string"));
    assertTrue(fileRefused("{\"step\": \"0.5\"}").endsWith("field 'step': expected a number, found a string"));
    assertTrue(fileRefused("{\"transparent\": 1}").endsWith("field 'transparent': expected true or false, found an integer"));
    assertTrue(fileRefused("{\"projection\": 5}").endsWith("field 'projection': expected a string, found an integer"));
    assertTrue(fileRefused("{\"eye\": 3}").endsWith("field 'eye': expected an array of numbers, found an integer"));
    assertTrue(fileRefused("{\"eye\": [1, null, 3]}").endsWith("field 'eye[1]': expected a number, found null"));
    assertTrue(fileRefused("{\"width\": null, \"height\": 4}").endsWith("field 'width': expected an integer, found null"));
    assertTrue(fileRefused("{\"sweep\": [1]}").endsWith("field 'sweep': expected an object, found an array"));
    // syntax, in plain words
    assertEquals("s.json: line 1, column 1: expected an object, found an array", fileRefused("[1, 2]"));
    assertTrue(fileRefused("{\"frames\": 2, \"frames\": 3}").endsWith("field 'frames' is given twice"));
    assertTrue(fileRefused("{\"frames\": 2} {}").endsWith("more follows the end of the JSON value, where a file holds "
        + "one value"));
    assertTrue(fileRefused("{\"frames\": 2 // two\n}").endsWith("comments are not JSON"));
    assertTrue(fileRefused("{\"frames\": +2}").endsWith("field 'frames': Unexpected character ('+') in numeric value: JSON "
        + "spec does not allow numbers to have plus signs"));
    assertEquals("s.json: the file is empty, where a JSON value is expected", fileRefused(""));
    String unknown = fileRefused("{\"stepp\": 3}");
    assertTrue(unknown.startsWith("s.json: line 1, column 12: unknown field 'stepp' (known here: algorithm, background, "),
        unknown);
    assertTrue(unknown.contains(", step, "), unknown);
    assertTrue(fileRefused("null").endsWith("holds null, expected a JSON object"));
  }

  @Test
  void anEyeBeyondADistanceIsNamedAsSuch() {
    SceneSpec s = new SceneSpec();
    s.eye = new double[] {1e300, 0, 0};
    VolumeMeta m = TestMetas.of(new int[] {8, 8, 8}, new int[] {8, 8, 8}, new double[] {1, 1, 1});
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> s.build().camera(0, m));
    assertTrue(e.getMessage().startsWith("--eye: eye and center lie farther apart than a distance holds"), e.getMessage());
  }

  @Test
  void sweepsAreFiniteAndWindowsOrdered() {
    assertRefused("{\"frames\": 3, \"sweep\": {\"parameter\": \"window\", \"from\": [0, 1], \"to\": [5, 2]}}",
        "sweep of window: from and to must each be [lo, hi] with lo < hi");
    SceneSpec s = new SceneSpec();
    s.projection = "iso";
    s.frames = 3;
    s.sweep = new SceneSpec.Sweep();
    s.sweep.parameter = "iso";
    s.sweep.from = new double[] {Double.NaN};
    s.sweep.to = new double[] {1};
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, s::build);
    assertTrue(e.getMessage().startsWith("sweep.from and sweep.to must be finite"), e.getMessage());
    // a span beyond a double (from -1.5e308 to 1.5e308) still sweeps through finite values
    s.sweep.from = new double[] {-1.5e308};
    s.sweep.to = new double[] {1.5e308};
    Scene sc = s.build();
    VolumeMeta m = TestMetas.of(new int[] {8, 8, 8}, new int[] {8, 8, 8}, new double[] {1, 1, 1});
    assertEquals(-1.5e308, sc.isoValue(m, 0));
    assertEquals(0, sc.isoValue(m, 1));
    assertEquals(1.5e308, sc.isoValue(m, 2));
    s.sweep.from = new double[] {0.25};
    s.sweep.to = new double[] {0.75};
    assertEquals(0.5, s.build().isoValue(m, 1), "an ordinary sweep as before");
  }

  @Test
  void framesOrbitTheView() {
    SceneSpec s = new SceneSpec();
    s.view = "10,20";
    s.frames = 4;
    s.orbit = 360;
    double[] azimuths = {10, 100, 190, 280};
    for (int f = 0; f < 4; f++) {
      assertEquals(azimuths[f], s.build().view(f).azimuth(), 1e-12, "frame " + f);
      assertEquals(20, s.build().view(f).elevation());
    }
    s.frames = 1;
    assertEquals(10, s.build().view(0).azimuth(), "one frame is the view itself");
  }

  @Test
  void camerasAndStepsFollowTheVolume() {
    VolumeMeta m = TestMetas.of(new int[] {20, 10, 6}, new int[] {8, 8, 8}, new double[] {0.5, 2, 1.5});
    SceneSpec s = new SceneSpec();
    s.view = "+x";
    assertArrayEquals(new int[] {10, 6}, s.build().imageSize(m), "axis view: the voxel counts along right and up");
    Camera c = s.build().camera(0, m);
    assertEquals(10 * 2, c.width(), 1e-12);
    assertEquals(6 * 1.5, c.height(), 1e-12);
    s.width = 64;
    s.height = 32;
    assertArrayEquals(new int[] {64, 32}, s.build().imageSize(m));
    s.step = 0.25;
    assertEquals(0.125, s.build().worldStep(m), "steps are in voxels of the smallest spacing");
    assertArrayEquals(new double[] {-0.25, -1, -0.75}, Scene.boxLo(m));
    assertArrayEquals(new double[] {9.75, 19, 8.25}, Scene.boxHi(m));
  }
}
