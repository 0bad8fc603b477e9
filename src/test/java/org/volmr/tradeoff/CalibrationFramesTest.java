package org.volmr.tradeoff;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;

import java.util.ArrayList;
import org.junit.jupiter.api.Test;
import org.volmr.scene.SceneSpec;

/** The frames {@code --error-budget} calibrates on: five spread over the path, first and last included, and every keyframe's. */
class CalibrationFramesTest {
  static SceneSpec frames(int n) {
    SceneSpec s = new SceneSpec();
    s.width = 32;
    s.height = 32;
    s.frames = n;
    return s;
  }

  @Test
  void spreadOverThePathWithItsEndsAndKeyframes() {
    assertArrayEquals(new int[] {0}, ErrorBudget.calibrationFrames(frames(1).build()));
    assertArrayEquals(new int[] {0, 1, 2}, ErrorBudget.calibrationFrames(frames(3).build()));
    SceneSpec orbit = frames(8);
    orbit.orbit = 360;
    assertArrayEquals(new int[] {0, 2, 4, 5, 7}, ErrorBudget.calibrationFrames(orbit.build()));
    SceneSpec sweep = frames(101);
    sweep.projection = "iso";
    sweep.sweep = new SceneSpec.Sweep();
    sweep.sweep.parameter = "iso";
    sweep.sweep.from = new double[] {0.2};
    sweep.sweep.to = new double[] {0.8};
    // the sweep's extremes are its first and last frames
    assertArrayEquals(new int[] {0, 25, 50, 75, 100}, ErrorBudget.calibrationFrames(sweep.build()));
    SceneSpec keys = frames(40);
    keys.keyframes = new ArrayList<>();
    for (int f : new int[] {0, 13, 31, 39}) {
      SceneSpec.Keyframe k = new SceneSpec.Keyframe();
      k.frame = f;
      k.eye = new double[] {100 + f, 50, 20};
      keys.keyframes.add(k);
    }
    assertArrayEquals(new int[] {0, 10, 13, 20, 29, 31, 39}, ErrorBudget.calibrationFrames(keys.build()));
  }
}
