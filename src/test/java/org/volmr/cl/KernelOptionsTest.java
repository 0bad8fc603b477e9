package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import org.junit.jupiter.api.Test;
import org.volmr.render.KernelSpec;
import org.volmr.render.LightModel;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.testutil.ClAssume;

/**
 * Only what the scene requires reaches the kernel's build options: the overflow-safe lerp only for
 * trilinear buffer sampling of volumes near FLT_MAX, the light model only for isosurfaces.
 */
class KernelOptionsTest {
  static KernelSpec spec(Projection p, Interpolation i, boolean overflowSafe) {
    double[][] tf = p == Projection.DVR ? new double[][] {{0, 0, 0, 0, 0}, {1, 1, 1, 1, 0.5}} : null;
    return new KernelSpec(p, i, tf, 1, 1, 1, false, 0.5, new double[] {1, 1, 1}, false, 1, overflowSafe, 1);
  }

  @Test
  void overflowSafeArithmeticOnlyNearFltMax() {
    assertFalse(KernelSpec.needsOverflowSafeArithmetic(1e30));
    assertFalse(KernelSpec.needsOverflowSafeArithmetic(Float.MAX_VALUE / 4.0));
    assertTrue(KernelSpec.needsOverflowSafeArithmetic(Math.nextUp(Float.MAX_VALUE / 4.0)));
    assertTrue(KernelSpec.needsOverflowSafeArithmetic(3e38));
    assertTrue(KernelSpec.needsOverflowSafeArithmetic(Double.NaN), "an unknown range takes the safe path");
  }

  @Test
  void buildOptionsCarryOnlyWhatTheSpecNeeds() {
    ClAssume.openClAvailable();
    ClContext cl = ClContext.shared("", "auto");
    try (ClBrickKernel safe = new ClBrickKernel(cl, spec(Projection.MIP, Interpolation.TRILINEAR, true), true);
        ClBrickKernel fast = new ClBrickKernel(cl, spec(Projection.MIP, Interpolation.TRILINEAR, false), true);
        ClBrickKernel nearest = new ClBrickKernel(cl, spec(Projection.MIP, Interpolation.NEAREST, true), true);
        ClBrickKernel cubic = new ClBrickKernel(cl, spec(Projection.MIP, Interpolation.CUBIC, true), true);
        ClBrickKernel iso = new ClBrickKernel(cl, spec(Projection.ISO, Interpolation.TRILINEAR, false), true);
        ClBrickKernel dvr = new ClBrickKernel(cl, spec(Projection.DVR, Interpolation.TRILINEAR, false), true)) {
      assertTrue(safe.options().contains("-D VOLMR_SAFE_LERP"), safe.options());
      assertFalse(fast.options().contains("VOLMR_SAFE_LERP"), fast.options());
      assertFalse(nearest.options().contains("VOLMR_SAFE_LERP"), "nearest sampling never interpolates: " + nearest.options());
      assertTrue(cubic.options().contains("-D VOLMR_SAFE_LERP"), "cubic taps near FLT_MAX are summed safely: " + cubic.options());
      assertTrue(iso.options().contains(LightModel.defines().strip()), iso.options());
      assertFalse(dvr.options().contains("ISO_AMBIENT"), dvr.options());
      assertEquals(1, countOf(safe.options(), "-D VOLMR_MIP"));
    }
  }

  private static int countOf(String s, String part) {
    int n = 0;
    for (int i = s.indexOf(part); i >= 0; i = s.indexOf(part, i + 1)) {
      n++;
    }
    return n;
  }
}
