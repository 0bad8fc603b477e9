package org.volmr.scene;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.List;
import org.junit.jupiter.api.Test;
import org.volmr.render.LightModel;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.VolumeMeta;

/**
 * The scene is a value: nothing done to the spec it was built from, to arrays it hands out or to
 * specs derived from it changes it; its requirements and the rule for which fields apply are its
 * own methods. Also the light model's build options: float literals equal to the Java constants.
 */
class SceneValueTest {
  static SceneSpec lookAtDvr() {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.eye = new double[] {40, -30, 20};
    s.center = new double[] {10, 10, 10};
    s.background = new double[] {0.1, 0.2, 0.3};
    s.window = new double[] {0, 5};
    s.transferFunction = TransferFunction.defaultRamp();
    s.frames = 3;
    s.sweep = new SceneSpec.Sweep();
    s.sweep.parameter = "window";
    s.sweep.from = new double[] {0, 1};
    s.sweep.to = new double[] {2, 3};
    return s;
  }

  @Test
  void neitherItsSpecNorWhatItHandsOutChangesIt() throws Exception {
    SceneSpec spec = lookAtDvr();
    Scene scene = spec.build();
    String before = scene.toJson();
    spec.eye[0] = 999;
    spec.background[1] = 1;
    spec.window[1] = 77;
    spec.transferFunction.points.get(0).opacity = 0.5;
    spec.sweep.from[0] = -3;
    spec.outputs.clear();
    spec.projection = "mip";
    scene.eye()[0] = 999;
    scene.background()[0] = 1;
    scene.transferFunction().points.clear();
    SceneSpec derived = scene.toSpec();
    derived.center[2] = -1;
    derived.sweep.to[1] = 42;
    assertEquals(before, scene.toJson(), "the scene is unchanged");
    assertEquals(40, scene.eye()[0]);
    assertArrayEquals(new double[] {0.1, 0.2, 0.3}, scene.background());
    assertEquals(List.of("png", "pfm", "depth"), scene.outputs());
    assertThrows(UnsupportedOperationException.class, () -> scene.outputs().add("gif"));
    assertEquals("dvr", Scene.fromJson(before).projection, "it round-trips through JSON");
  }

  @Test
  void aBadSpecBuildsNothing() {
    SceneSpec s = new SceneSpec();
    s.background = null;
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, s::build);
    assertTrue(e.getMessage().contains("background"), e.getMessage());
    s.background = new double[] {0, 0, 0};
    s.keyframes = new java.util.ArrayList<>();
    s.keyframes.add(null);
    e = assertThrows(IllegalArgumentException.class, s::build);
    assertTrue(e.getMessage().contains("keyframes[0]"), e.getMessage());
  }

  @Test
  void unusedFieldsFollowOneRuleAndAreDropped() {
    SceneSpec s = lookAtDvr();
    s.projection = "mip";
    s.iso = 0.3;
    s.fov = 50;
    Scene mip = s.build();
    assertEquals(List.of("fov", "iso", "background", "transferFunction"), mip.unusedFields());
    assertTrue(mip.uses("window"), "the window maps a grey projection's PNG");
    assertFalse(mip.uses("fps"), "fps applies to outputs gif only");
    assertTrue(mip.uses("step"), "every other field is always used");
    Scene clean = mip.withoutUnused();
    assertEquals(List.of(), clean.unusedFields());
    assertArrayEquals(new double[] {0, 5}, clean.window(), "the window stays: mip uses it");
    assertNull(clean.transferFunction());
    assertArrayEquals(new double[] {0, 0, 0}, clean.background());
    assertEquals(40, clean.eye()[0], "fields that apply stay");
    assertSame(clean, clean.withoutUnused(), "nothing to drop: the same value");
    SceneSpec iso = new SceneSpec();
    iso.projection = "iso";
    iso.camera = "perspective";
    iso.fov = 50;
    iso.iso = 0.3;
    assertEquals(List.of(), iso.build().unusedFields());
  }

  static VolumeMeta withGhost(int ghost) {
    VolumeMeta m = TestMetas.of(new int[] {20, 20, 20}, new int[] {10, 10, 10}, new double[] {1, 1, 1});
    m.ghost = ghost;
    return m;
  }

  @Test
  void requirementsAreTheScenes() {
    VolumeMeta ghost1 = withGhost(1);
    SceneSpec s = new SceneSpec();
    assertEquals(1, s.build().requiredGhost());
    s.build().requireServable(ghost1);
    s.interpolation = "cubic";
    assertEquals(2, s.build().requiredGhost());
    s.projection = "iso";
    assertEquals(3, s.build().requiredGhost());
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> s.build().requireServable(ghost1));
    assertTrue(e.getMessage().contains("--ghost 3"), e.getMessage());
    s.interpolation = "trilinear";
    s.step = 1.5;
    VolumeMeta ghost2 = withGhost(2);
    e = assertThrows(IllegalArgumentException.class, () -> s.build().requireServable(ghost2));
    assertTrue(e.getMessage().contains("--step"), e.getMessage());
  }

  @Test
  void lightModelBuildOptionsAreTheJavaConstantsInFloat() {
    String d = LightModel.defines();
    double[] constants = {LightModel.AMBIENT, LightModel.DIFFUSE, LightModel.SPECULAR, LightModel.SHININESS};
    String[] names = {"ISO_AMBIENT", "ISO_DIFFUSE", "ISO_SPECULAR", "ISO_SHININESS"};
    for (int i = 0; i < 4; i++) {
      java.util.regex.Matcher m = java.util.regex.Pattern.compile("-D " + names[i] + "=([0-9.eE+-]+)f").matcher(d);
      assertTrue(m.find(), names[i] + " in " + d);
      assertEquals((float) constants[i], Float.parseFloat(m.group(1)), names[i]);
    }
    assertEquals(LightModel.AMBIENT + LightModel.DIFFUSE + LightModel.SPECULAR, LightModel.shade(1), 1e-15);
  }
}
