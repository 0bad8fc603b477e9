package org.volmr.render;

import org.volmr.config.ConfigKey;

/** The render core's keys: the tile grid fragments are cut on, and the plan's culling decision. */
public final class RenderKeys {
  private RenderKeys() {}

  public static final ConfigKey TILE_SIZE = ConfigKey.of("volmr.render.tile-size", "64",
      "Edge of the square screen tiles fragments are cut on (pixels, 1..4096); one reduce group per (frame, tile).");
  public static final ConfigKey CULL = ConfigKey.of("volmr.input.cull.enabled", "true",
      "Skip bricks that cannot change a frame: off-screen, fully transparent (DVR), below the iso value, missed by the slice.");

  /** The tile size, checked. */
  public static int tileSize(ConfigKey.Lookup conf) {
    return TILE_SIZE.getInt(conf, 1, 4096);
  }
}
