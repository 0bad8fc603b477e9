package org.volmr.render;

import org.volmr.config.ConfigKey;
import org.volmr.config.KeyHolder;

/**
 * The render core's keys: the tile grid fragments are cut on, how many rays one kernel launch
 * casts, and the plan's culling decision.
 */
public final class RenderKeys implements KeyHolder {
  /** Public because the lookup that finds every layer's keys ({@link KeyHolder}) requires it; nothing makes one. */
  public RenderKeys() {}

  public static final ConfigKey TILE_SIZE = ConfigKey.of("volmr.render.tile-size", "64",
      "Edge of the square screen tiles fragments are cut on (pixels, 1..4096); one reduce group per (frame, tile).");
  /** Largest value of {@link #MAX_RAYS_PER_LAUNCH}: the most pixels a frame may have (2^28). */
  public static final int MAX_RAYS_LIMIT = BrickRays.MAX_RAYS;
  public static final ConfigKey MAX_RAYS_PER_LAUNCH = ConfigKey.of("volmr.render.max-rays-per-launch", "262144",
      "Most rays one kernel launch casts (1..268435456; the default is one 512x512 frame): a brick whose screen footprint "
          + "has more is rendered in tile-aligned chunks (bands of whole tile rows, else runs of tiles along one row; one tile "
          + "is the smallest chunk, so the bound is max(this, tile-size^2) rays). A map task's per-ray host arrays (about 70 to "
          + "230 bytes a ray over its two streaming slots, by projection and camera) and device buffers (24-88 bytes a ray) are sized by "
          + "the chunk, not by the frame; the image is the same bit for bit.");
  public static final ConfigKey STREAMING = ConfigKey.of("volmr.render.streaming.enabled", "true",
      "Stream a map task's bricks through the device as the paper's asynchronous interface: one thread casts a chunk's rays "
          + "while the task's own thread cuts the previous chunk's fragments, hands them on, sets up the next chunk's rays and "
          + "reads and converts the next brick; false renders each chunk before anything else happens. The same images bit "
          + "for bit either way; the bench's overlap column is the device time the host did not wait for.");
  public static final ConfigKey OVERLAP_BRICKS = ConfigKey.of("volmr.render.overlap-bricks", "auto",
      "When streaming, whether a map task hands its bricks to two renderers in turn, each with its own device thread and "
          + "brick on the device: a brick is uploaded, its rays set up and its first chunk started while the brick before "
          + "it still casts, so the device has the next kernel before the last one ends and a brick's upload and ray set-up "
          + "no longer wait for it. auto: where each of the task's bricks serves one frame (a one-frame render, a series' "
          + "timesteps), whose bricks each cast once, and two of the largest brick with their rays' buffers take at most "
          + "half the device's memory, volmr.cl.max-device-memory unset; an orbit's bricks, each cast for many frames, keep "
          + "one renderer (two cast 3-12 % slower there, the kernels contending for the cores); true or false: always or "
          + "never. Twice the per-ray host arrays and device buffers and two bricks on the device (each kernel within "
          + "volmr.cl.max-device-memory). The same images bit for bit.");
  public static final ConfigKey CULL = ConfigKey.of("volmr.input.cull.enabled", "true",
      "Skip bricks that cannot change a frame: off-screen, fully transparent (DVR), below the iso value, missed by the slice.");

  public static final ConfigKey MAX_SAMPLES_PER_RAY = ConfigKey.of("volmr.render.max-samples-per-ray", "1048576",
      "Most lattice samples one ray may take (1..2147483647), counted before the job starts from the longest path through "
          + "the volume and the step (RenderWork): a render asking more is refused naming the spacing, the step and the "
          + "step that fits. The default is a 64k-voxel path at 1/16 voxel; a volume imported with very anisotropic "
          + "spacing (the step counts voxels of the smallest axis) is what reaches it.");
  public static final ConfigKey MAX_SAMPLES_PER_FRAME = ConfigKey.of("volmr.render.max-samples-per-frame", "68719476736",
      "Most lattice samples one frame may take (2^36 by default: a 4096x4096 image of a 4096^3 volume along an axis at "
          + "step 1), counted before the job starts (an upper bound: rays times samples per ray, or for orthographic "
          + "views the volume's box over a pixel's area and the step); a render asking more is refused before the job "
          + "starts.");
  public static final ConfigKey MAX_SAMPLES_PER_JOB = ConfigKey.of("volmr.render.max-samples-per-job", "4398046511104",
      "Most lattice samples all frames of one render may take together (2^42 by default: about an hour and a quarter at "
          + "10^9 samples a second), counted as for max-samples-per-frame; a render asking more is refused before the "
          + "job starts.");

  public static final ConfigKey KERNELS_AT_ONCE = ConfigKey.of("volmr.local.kernels-at-once", "3",
      "When streaming, how many of an in-process frame sequence's kernels (one per resident brick, one for the rest) may "
          + "cast at once, each from its own device thread: on PoCL the next kernel fills the cores while one starts and "
          + "ends its work-groups (a map task, whose records are one brick's frames, casts one at a time: it gained nothing "
          + "from more). 1..16. The same images bit for bit.");
  public static final ConfigKey RESIDENT_MIB = ConfigKey.of("volmr.local.resident-mib", "1024",
      "In-process renders of several frames of one scene (the bench's local runner, LocalRenderer.sequence): MiB of bricks "
          + "kept on the device from their first frame to the last, each with a kernel of its own (4 bytes a voxel and about "
          + "320 bytes a ray of its footprint counted, host and device), read, checked, converted and uploaded once as a map "
          + "task's brick is; the other bricks are read and uploaded every frame. At most half the device's global memory; 0 keeps "
          + "none. The same images bit for bit.");

  public static final ConfigKey RAY_CACHE_MIB = ConfigKey.of("volmr.render.ray-cache-mib", "128",
      "MiB (at most an eighth of the heap) in which a JVM's map tasks keep the rays they set up for a brick, frame camera "
          + "and chunk asked for more than once, for every later render that asks for the same ones: the timesteps of a "
          + "series seen by one camera set up each brick's rays once. Rays of jittered lattices, crop boxes or clip "
          + "planes, and rays set up on the device, are set up every time. 0 keeps none. The same images bit for bit.");

  /** Bytes of rays a JVM's map tasks keep ({@link #RAY_CACHE_MIB}, capped at an eighth of the heap), checked. */
  public static long rayCacheBytes(ConfigKey.Lookup conf) {
    long asked = (long) RAY_CACHE_MIB.getInt(conf, 0, 1 << 20) << 20;
    return Math.min(asked, Runtime.getRuntime().maxMemory() / 8);
  }

  /** The tile size, checked. */
  public static int tileSize(ConfigKey.Lookup conf) {
    return TILE_SIZE.getInt(conf, 1, 4096);
  }

  /** Whether bricks stream through the device ({@link #STREAMING}), checked. */
  public static boolean streaming(ConfigKey.Lookup conf) {
    return STREAMING.getBoolean(conf);
  }

  /**
   * Whether a map task's bricks alternate between two renderers ({@link #OVERLAP_BRICKS}; streaming only), checked:
   * for auto, where each brick serves {@code framesPerBrick} = 1 frame and {@code twoFit} (two bricks fit the device).
   */
  public static boolean overlapBricks(ConfigKey.Lookup conf, int framesPerBrick, boolean twoFit) {
    Boolean asked = OVERLAP_BRICKS.getAutoBoolean(conf);
    boolean on = asked == null ? framesPerBrick <= 1 && twoFit : asked;
    return streaming(conf) && on;
  }

  /** Bytes of bricks an in-process frame sequence may keep on the device ({@link #RESIDENT_MIB}), checked. */
  public static long residentBytes(ConfigKey.Lookup conf) {
    return (long) RESIDENT_MIB.getInt(conf, 0, 1 << 24) << 20;
  }

  /** How many kernels may cast at once ({@link #KERNELS_AT_ONCE}), checked. */
  public static int kernelsAtOnce(ConfigKey.Lookup conf) {
    return KERNELS_AT_ONCE.getInt(conf, 1, 16);
  }

  /** The most rays per kernel launch, checked. */
  public static int maxRaysPerLaunch(ConfigKey.Lookup conf) {
    return MAX_RAYS_PER_LAUNCH.getInt(conf, 1, MAX_RAYS_LIMIT);
  }
}
