package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.HashMap;
import java.util.Map;
import org.junit.jupiter.api.Test;

/**
 * {@link RenderKeys#OVERLAP_BRICKS}: auto overlaps a task's bricks where each serves one frame (a one-frame render,
 * a series' timesteps) and keeps one renderer where bricks serve many (an orbit); true and false say so always;
 * nothing overlaps without streaming; a bad value names the key.
 */
class OverlapBricksKeyTest {
  private static boolean overlap(String value, String streaming, int frames) {
    Map<String, String> m = new HashMap<>();
    if (value != null) {
      m.put(RenderKeys.OVERLAP_BRICKS.key(), value);
    }
    if (streaming != null) {
      m.put(RenderKeys.STREAMING.key(), streaming);
    }
    return RenderKeys.overlapBricks(m::get, frames, true);
  }

  @Test
  void autoOverlapsOnlyBricksThatServeOneFrame() {
    assertTrue(overlap(null, null, 1), "the default, one frame a brick");
    assertTrue(overlap("auto", null, 1));
    assertFalse(overlap(null, null, 2), "the default, two frames a brick");
    assertFalse(overlap("AUTO", null, 36), "an orbit's bricks");
  }

  @Test
  void autoKeepsOneRendererWhereTwoBricksDoNotFit() {
    assertFalse(RenderKeys.overlapBricks(Map.<String, String>of()::get, 1, false));
    assertTrue(RenderKeys.overlapBricks(Map.of(RenderKeys.OVERLAP_BRICKS.key(), "true")::get, 1, false), "true holds");
  }

  @Test
  void trueAndFalseHoldWhateverTheFrames() {
    assertTrue(overlap("true", null, 36));
    assertTrue(overlap(" true ", null, 1));
    assertFalse(overlap("false", null, 1));
    assertFalse(overlap("false", null, 36));
  }

  @Test
  void withoutStreamingNothingOverlaps() {
    assertFalse(overlap("true", "false", 1));
    assertFalse(overlap(null, "false", 1));
  }

  @Test
  void aBadValueNamesTheKey() {
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> overlap("yes", null, 1));
    assertEquals("volmr.render.overlap-bricks must be auto, true or false, got 'yes'", e.getMessage());
  }
}
