package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.HashMap;
import java.util.Map;
import org.junit.jupiter.api.Test;
import org.volmr.cl.ClKeys;
import org.volmr.render.RenderKeys;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * {@link RenderMapper#twoBricksFit}: where the bricks' overlap is automatic, a second renderer is made only when two of
 * the largest brick (as floats) and their rays' device buffers take at most half the device's memory, and never when
 * the user caps each kernel's device memory.
 */
class TwoBricksFitTest {
  private static VolumeMeta withBricks(int... edges) {
    VolumeMeta m = new VolumeMeta();
    for (int e : edges) {
      BrickInfo b = new BrickInfo();
      b.storedSize = new int[] {e, e, e};
      m.bricks.add(b);
    }
    return m;
  }

  @Test
  void theLargestBrickDecides() {
    Map<String, String> conf = new HashMap<>();
    conf.put(RenderKeys.MAX_RAYS_PER_LAUNCH.key(), "1024");
    conf.put(RenderKeys.TILE_SIZE.key(), "16");
    // one renderer: the 68^3 brick as floats and two slots of 1024 rays of 88 bytes; two of them within half the device
    long one = 4L * 68 * 68 * 68 + 2L * 88 * 1024;
    assertTrue(RenderMapper.twoBricksFit(conf::get, 4 * one, withBricks(20, 68, 30)));
    assertFalse(RenderMapper.twoBricksFit(conf::get, 4 * one - 1, withBricks(20, 68, 30)), "a byte short");
    assertTrue(RenderMapper.twoBricksFit(conf::get, 4 * one - 1, withBricks(20, 67, 30)), "a smaller largest brick");
  }

  @Test
  void theRaysCountAsTheLargerOfALaunchAndATile() {
    Map<String, String> conf = new HashMap<>();
    conf.put(RenderKeys.MAX_RAYS_PER_LAUNCH.key(), "1024");
    conf.put(RenderKeys.TILE_SIZE.key(), "64"); // 4096 rays a tile
    long one = 4L * 8 * 8 * 8 + 2L * 88 * 4096;
    assertTrue(RenderMapper.twoBricksFit(conf::get, 4 * one, withBricks(8)));
    assertFalse(RenderMapper.twoBricksFit(conf::get, 4 * one - 1, withBricks(8)));
  }

  @Test
  void aCapOnEachKernelKeepsOneRendererAndAnUnknownDeviceFits() {
    Map<String, String> capped = Map.of(ClKeys.MAX_DEVICE_MEMORY.key(), "536870912");
    assertFalse(RenderMapper.twoBricksFit(capped::get, 1L << 40, withBricks(8)));
    assertTrue(RenderMapper.twoBricksFit(Map.<String, String>of()::get, 0, withBricks(512)), "the device did not say");
  }
}
