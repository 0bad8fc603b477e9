package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.regex.Matcher;
import java.util.regex.Pattern;
import org.junit.jupiter.api.Test;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.VolumeMeta;

/**
 * A render's work is bounded before it starts: samples per ray, per frame and per job from the
 * volume's dims and spacing, the step and the image size; a step longer than every ray's path and a
 * volume too small or too large in world units are refused; each message names the spacing or the
 * step and a remedy that works.
 */
class RenderWorkTest {
  static final RenderWork.Limits DEFAULTS = RenderWork.Limits.of(k -> null);

  static VolumeMeta cube(int n, double... spacing) {
    return TestMetas.of(new int[] {n, n, n}, new int[] {16, 16, 16}, spacing);
  }

  static Scene scene(String view, double step) {
    SceneSpec s = new SceneSpec();
    s.view = view;
    s.step = step;
    return s.build();
  }

  static String refused(Scene s, VolumeMeta m, RenderWork.Limits limits) {
    return assertThrows(IllegalArgumentException.class, () -> RenderWork.require(s, m, limits)).getMessage();
  }

  @Test
  void theDefaultsAreTheKeysDefaults() {
    assertEquals(1L << 20, DEFAULTS.perRay);
    assertEquals(1L << 36, DEFAULTS.perFrame);
    assertEquals(1L << 42, DEFAULTS.perJob);
    RenderWork.Limits set = RenderWork.Limits.of(k -> k.equals("volmr.render.max-samples-per-frame") ? "5000" : null);
    assertEquals(5000, set.perFrame);
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> RenderWork.Limits.of(k -> k.equals("volmr.render.max-samples-per-ray") ? "0" : null));
    assertTrue(e.getMessage().startsWith("volmr.render.max-samples-per-ray must lie in 1..2147483647"), e.getMessage());
  }

  @Test
  void anisotropicSpacingIsRefusedNamingTheSpacingAndAStepThatFits() {
    // 32^3 at spacing 1,1,1e-6 viewed along x: 64 million samples a ray at step 0.5 (it ran past 120 s)
    VolumeMeta m = cube(32, 1, 1, 1e-6);
    String line = refused(scene("+x", 0.5), m, DEFAULTS);
    assertTrue(line.startsWith("64000001 samples along one ray (a path of 32 world units at a step of 0.5 voxels of the "
        + "smallest spacing, 1e-6), more than volmr.render.max-samples-per-ray allows (1048576): use a larger --step (at "
        + "least "), line);
    assertTrue(line.endsWith("or import the volume again with less anisotropic --spacing (it has 1,1,1e-6; the step "
        + "counts voxels of the smallest)"), line);
    Matcher fit = Pattern.compile("at least ([0-9.e+-]+)\\)").matcher(line);
    assertTrue(fit.find(), line);
    double step = Double.parseDouble(fit.group(1)) * 1.01;
    double samples = RenderWork.require(scene("+x", step), m, DEFAULTS);
    assertTrue(samples <= 32 * 32 * DEFAULTS.perRay, "the step the message names renders: " + samples);
    // 1e-9 too (it failed only inside the job, "32000000000 samples along one ray")
    assertTrue(refused(scene("+x", 0.5), cube(32, 1, 1, 1e-9), DEFAULTS).startsWith("64000000000 samples along one ray"));
    // along z the path is short: the same volume renders
    RenderWork.require(scene("+z", 0.5), m, DEFAULTS);
  }

  @Test
  void theBoundIsTheLatticeOfAnAxisView() {
    // +z over 20x10x6 voxels of spacing 1: 20x10 rays of at most floor(6 / 0.5) + 1 samples
    VolumeMeta m = TestMetas.of(new int[] {20, 10, 6}, new int[] {8, 8, 8}, new double[] {1, 1, 1});
    assertEquals(20 * 10 * 13, RenderWork.require(scene("+z", 0.5), m, DEFAULTS));
    SceneSpec s = new SceneSpec();
    s.frames = 4;
    s.orbit = 360;
    s.view = "+x";
    // four frames turned a quarter each, every one 10x6 rays (the size of +x): between one sample a ray and the diagonal's
    double job = RenderWork.require(s.build(), m, DEFAULTS);
    assertTrue(job >= 4 * 10 * 6 && job <= 4 * 10 * 6 * (Math.floor(Math.sqrt(20 * 20 + 10 * 10 + 6 * 6) / 0.5) + 1), "" + job);
    // a slice takes one sample a ray, whatever the step
    s = new SceneSpec();
    s.projection = "slice";
    s.step = 1000;
    assertEquals(20 * 10, RenderWork.require(s.build(), m, DEFAULTS));
  }

  @Test
  void framesAndJobsHaveTheirOwnBounds() {
    VolumeMeta m = cube(32, 1, 1, 1);
    // 32x32 rays of 65 samples
    assertEquals(32 * 32 * 65, RenderWork.require(scene("+z", 0.5), m, DEFAULTS));
    String line = refused(scene("+z", 0.5), m, new RenderWork.Limits(1 << 20, 50_000, 1L << 42));
    assertEquals("up to 66560 samples in one frame (32x32 rays of up to 65 samples at a step of 0.5 voxels), more than "
        + "volmr.render.max-samples-per-frame allows (50000): use a larger --step, a smaller --size or a larger --scale",
        line);
    SceneSpec s = new SceneSpec();
    s.frames = 10;
    line = refused(s.build(), m, new RenderWork.Limits(1 << 20, 1L << 36, 500_000));
    assertTrue(line.startsWith("up to 665600 samples over 10 frames, more than volmr.render.max-samples-per-job allows "
        + "(500000): use fewer --frames"), line);
  }

  @Test
  void aStepLongerThanEveryRayIsRefused() {
    VolumeMeta m = cube(32, 1, 1, 1);
    // twice the depth: no ray took a sample and the image was blank, with exit 0
    String line = refused(scene("+z", 64), m, DEFAULTS);
    assertEquals("--step 64 voxels (64 world units) is longer than every ray's path through the volume (at most 32 world "
        + "units), so no ray would take more than one sample (its chord's midpoint): use a --step of at most 32", line);
    RenderWork.require(scene("+z", 32), m, DEFAULTS);
    // an oblique view's rays are longer: the bound is the longest path along the view
    RenderWork.require(scene("45,0", 40), m, DEFAULTS);
    assertTrue(refused(scene("45,0", 46), m, DEFAULTS).contains("at most 45.3 world units"));
  }

  @Test
  void aValueFromAFileIsNamedByTheFileAndField() throws Exception {
    VolumeMeta m = cube(32, 1, 1, 1);
    // a scene file's step was named as the option --step (found by the fuzzer)
    Scene file = Scene.read(new java.io.ByteArrayInputStream("{\"step\": 64, \"near\": 1e300}".getBytes(
        java.nio.charset.StandardCharsets.UTF_8)), "s.json");
    String line = refused(file, m, DEFAULTS);
    assertTrue(line.startsWith("s.json: field near: 1e300 and --far (none) clip away the whole volume"), line);
    SceneSpec near = file.toSpec();
    near.near = 0;
    Scene stepOnly = near.build().withOrigins(file.origins());
    assertEquals("s.json: field step: 64 voxels (64 world units) is longer than every ray's path through the volume (at "
        + "most 32 world units), so no ray would take more than one sample (its chord's midpoint): use a step (s.json: field "
        + "step) of at most 32", refused(stepOnly, m, DEFAULTS));
    // a flag over the file's field: the flag
    assertTrue(refused(near.build().withOrigins(java.util.Map.of("step", "--step")), m, DEFAULTS)
        .startsWith("--step 64 voxels"));
    // a key camera's eye far away, or so far that its distance overflows: the file and the key
    SceneSpec keys = new SceneSpec();
    keys.frames = 3;
    keys.keyframes = java.util.List.of(key(0, 1e11), key(2, 40));
    java.util.Map<String, String> fromKeys = java.util.Map.of("keyframes", "k.json: keyframes");
    line = refused(keys.build().withOrigins(fromKeys), m, DEFAULTS);
    assertTrue(line.startsWith("k.json: keyframes[0]: the eye in frame 0 is 1e11 world units from the point looked at"),
        line);
    assertTrue(line.endsWith("move the eye closer (an orthographic view looks the same from any distance; --zoom "
        + "magnifies)"), line);
    keys.keyframes = java.util.List.of(key(0, 40), key(2, -1e308));
    line = refused(keys.build().withOrigins(fromKeys), m, DEFAULTS);
    assertTrue(line.startsWith("k.json: keyframes[0] to [1]: eye and center lie farther apart than a distance holds"),
        line);
  }

  static SceneSpec.Keyframe key(int frame, double x) {
    SceneSpec.Keyframe k = new SceneSpec.Keyframe();
    k.frame = frame;
    k.eye = new double[] {x, 30, 20};
    return k;
  }

  @Test
  void clippingOrASliceThatMissesTheVolumeIsRefused() {
    VolumeMeta m = cube(32, 1, 1, 1);
    SceneSpec s = new SceneSpec();
    s.near = 1e300;
    String line = refused(s.build(), m, DEFAULTS);
    assertTrue(line.startsWith("--near 1e300 and --far (none) clip away the whole volume, whose depths from the eye lie "
        + "in ["), line);
    s.near = 0;
    s.far = 0.5;
    assertTrue(refused(s.build(), m, DEFAULTS).startsWith("--near 0 and --far 0.5 clip away the whole volume"));
    s.far = null;
    s.projection = "slice";
    s.slice = 40;
    assertEquals("--slice 40 puts the plane outside the volume, so the image would be blank: give an offset from the centre "
        + "between -16 and 16", refused(s.build(), m, DEFAULTS));
    s.slice = 15.5;
    RenderWork.require(s.build(), m, DEFAULTS);
    // a sweep may pass beyond the volume: only its frames' own planes are the user's to choose
    s.frames = 3;
    s.sweep = new SceneSpec.Sweep();
    s.sweep.parameter = "slice";
    s.sweep.from = new double[] {-40};
    s.sweep.to = new double[] {40};
    RenderWork.require(s.build(), m, DEFAULTS);
  }

  @Test
  void aVolumeTooSmallOrTooLargeInWorldUnitsIsRefused() {
    // spacing 1e300 rendered blank with exit 0: the cameras' squared distances overflow
    String line = refused(scene("+x", 0.5), cube(32, 1e300, 1e300, 1e300), DEFAULTS);
    assertEquals("the volume's spacing 1e300,1e300,1e300 makes it 3.2e301 world units across, more than the 1e150 the "
        + "cameras' arithmetic holds: import it again with the spacing in larger units (a smaller --spacing)", line);
    line = refused(scene("+x", 0.5), cube(32, 1e-300, 1e-300, 1e-300), DEFAULTS);
    assertTrue(line.startsWith("the volume's spacing 1e-300,1e-300,1e-300 is below 1e-9 world units"), line);
    // an eye far away: its rays start there, and their sample positions round to its distance
    SceneSpec s = new SceneSpec();
    s.eye = new double[] {1e20, 0, 0};
    line = refused(s.build(), cube(32, 1, 1, 1), DEFAULTS);
    assertTrue(line.startsWith("the eye is 1e20 world units from the point looked at, more than the 2^32 voxels "
        + "(4294967296 world units) within which rays keep their sample positions: move --eye closer"), line);
    s.eye = new double[] {1e9, 0, 0};
    s.camera = "perspective";
    RenderWork.require(s.build(), cube(32, 1, 1, 1), DEFAULTS);
    // the largest and smallest allowed render
    RenderWork.require(scene("+x", 0.5), cube(32, 1e148, 1e148, 1e148), DEFAULTS);
    RenderWork.require(scene("+x", 0.5), cube(32, 1e-9, 1e-9, 1e-9), DEFAULTS);
  }
}
