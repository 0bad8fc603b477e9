package org.volmr.mapreduce;

import org.apache.hadoop.conf.Configuration;

/**
 * Every configuration key VolMR reads, with its default and description (the README's table is
 * this list). Set them with Hadoop's generic options, e.g. {@code -D volmr.render.tile-size=32}.
 */
public enum VolmrConfig {
  TILE_SIZE("volmr.render.tile-size", "64",
      "Edge of the square screen tiles fragments are cut on (pixels); one reduce group per (frame, tile)."),
  BRICKS_PER_SPLIT("volmr.input.bricks-per-split", "0",
      "Bricks per input split; 0 groups the bricks whose records start in the same file block."),
  CULL("volmr.input.cull.enabled", "true",
      "Skip bricks that cannot change a frame: off-screen, fully transparent (DVR), below the iso value, missed by the slice."),
  VERIFY_CHECKSUMS("volmr.input.verify-checksums.enabled", "true",
      "Check each brick's CRC32C against volume.json when it is read; a mismatch fails the job naming the brick."),
  CL_PLATFORM("volmr.cl.platform", "",
      "Case-insensitive substring of the OpenCL platform name to use; empty takes any platform."),
  CL_DEVICE_TYPE("volmr.cl.device-type", "auto",
      "OpenCL device type: auto (first GPU, else first device), gpu, cpu, accelerator or all."),
  CL_FP64_POSITIONS("volmr.cl.fp64-positions.enabled", "true",
      "Compute sample positions in double on devices with cl_khr_fp64 (exact lattice); float otherwise."),
  SCENE("volmr.scene.json", "",
      "Set by the render command: the scene (projection, cameras, transfer function) as JSON."),
  VOLUME_DIR("volmr.volume.dir", "",
      "Set by the render command: the bricked volume directory (volume.json and bricks.seq).");

  private final String key;
  private final String defaultValue;
  private final String description;

  VolmrConfig(String key, String defaultValue, String description) {
    this.key = key;
    this.defaultValue = defaultValue;
    this.description = description;
  }

  public String key() {
    return key;
  }

  public String defaultValue() {
    return defaultValue;
  }

  public String description() {
    return description;
  }

  public String get(Configuration conf) {
    return conf.get(key, defaultValue);
  }

  public int getInt(Configuration conf) {
    String v = get(conf).trim();
    try {
      return Integer.parseInt(v);
    } catch (NumberFormatException e) {
      throw new IllegalArgumentException(key + " must be an integer, got '" + v + "'");
    }
  }

  public boolean getBoolean(Configuration conf) {
    String v = get(conf).trim();
    if (!"true".equalsIgnoreCase(v) && !"false".equalsIgnoreCase(v)) {
      throw new IllegalArgumentException(key + " must be true or false, got '" + v + "'");
    }
    return Boolean.parseBoolean(v);
  }

  /** Tile size, checked. */
  public static int tileSize(Configuration conf) {
    int t = TILE_SIZE.getInt(conf);
    if (t < 1 || t > 4096) {
      throw new IllegalArgumentException(TILE_SIZE.key + " must lie in 1..4096, got " + t);
    }
    return t;
  }
}
