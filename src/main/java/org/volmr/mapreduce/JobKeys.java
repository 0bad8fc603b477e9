package org.volmr.mapreduce;

import org.volmr.config.ConfigKey;
import org.volmr.config.KeyHolder;

/** The job's keys: how bricks group into splits, and what the render command hands its tasks. */
public final class JobKeys implements KeyHolder {
  /** Public because the lookup that finds every layer's keys ({@link KeyHolder}) requires it; nothing makes one. */
  public JobKeys() {}

  public static final ConfigKey BRICKS_PER_SPLIT = ConfigKey.of("volmr.input.bricks-per-split", "0",
      "Bricks per input split; 0 cuts splits by file block: in a Morton store (import's default) whole aligned boxes of "
          + "bricks of at most a block and a quarter, in a raster store the bricks whose records start in one block. Unset, "
          + "a job of one frame "
          + "on Hadoop's local runner running one map task at a time (mapreduce.local.map.tasks.maximum 1) takes all bricks "
          + "in one split.");
  public static final ConfigKey TIMESTEPS_PER_SPLIT = ConfigKey.of("volmr.input.timesteps-per-split", "0",
      "A render over a series' timesteps (--timesteps): how many consecutive timesteps of one run of bricks an input "
          + "split holds, one frame each, so that a map task's set-up is paid once for them all. 0 chooses: on Hadoop's "
          + "local runner about 4 splits a core for each run of bricks (100 timesteps on 2 cores: 13 a split), on a "
          + "cluster as many as fit a block and a quarter and lie on one host together (as CombineFileInputFormat groups "
          + "small files). 1 gives every timestep splits of its own. The same image bits whatever the value.");
  public static final ConfigKey MAP_COMPOSITE_MIB = ConfigKey.of("volmr.map.composite-mib", "256",
      "DVR, orthographic: memory (MiB, at most a quarter of the heap) in which a map task holds the fragments of its "
          + "own whole rows and slabs of bricks until it composites them into one piece per tile before the shuffle; "
          + "beyond it the groups holding most pass their fragments through unmerged. 0 shuffles every brick's "
          + "fragments. The same image bits whatever the value.");
  public static final ConfigKey WRITE_THREADS = ConfigKey.of("volmr.output.write-threads", "0",
      "Threads that encode finished frames (PNG, PFM) after the job while the next frame's tiles are read: 0 is one per "
          + "core, at most 4; 1 writes frame by frame, streaming each in bands. Frames above 64 MiB of raw pixels are "
          + "always streamed (memory holds a few tile rows, never a frame). The same bytes either way.");
  /** A map task's budget for map-side compositing in bytes ({@link #MAP_COMPOSITE_MIB}, capped at a quarter of the heap); 0 off. */
  public static long mapCompositeBytes(ConfigKey.Lookup conf) {
    long asked = (long) MAP_COMPOSITE_MIB.getInt(conf, 0, 1 << 20) << 20;
    return Math.min(asked, Runtime.getRuntime().maxMemory() / 4);
  }

  public static final ConfigKey REDUCE_WRITE_FRAMES = ConfigKey.of("volmr.reduce.write-frames", "auto",
      "Whether the reducers write the finished frames themselves (each reducer whole frames, frame mod the reducer "
          + "count, encoded on its own threads, volmr.output.write-threads, while it composites the next) instead of "
          + "writing tiles that the client reads back and assembles after the job: auto does so when there are at "
          + "least as many frames as reducers and a frame's raw pixels fit 64 MiB (larger frames are written in bands, "
          + "volmr.reduce.write-bands); true or false. The same bytes either way.");
  public static final ConfigKey REDUCE_WRITE_BANDS = ConfigKey.of("volmr.reduce.write-bands", "auto",
      "Whether the reducers write a frame too large to be written whole by one reducer (raw pixels above 64 MiB, or "
          + "fewer frames than reducers) in bands of whole tile rows, each reducer converting, filtering and compressing "
          + "its own bands' rows into parts that the client joins into the PNG and PFM (on HDFS by the name node, "
          + "without the bytes passing through the client; elsewhere copied through one buffer), instead of the client "
          + "assembling the frame from tiles: auto does so for frames above 64 MiB of raw pixels, true for every frame "
          + "the reducers do not write whole, false never. Frames scaled up from a smaller render (2D scale) and ray sums "
          + "(whose PNG range is the frame's own) are always assembled by the client. The same pixels either way; the "
          + "PNG's bytes differ.");
  /** Set by the job: rows of tiles per band when its reducers write the frames in bands ({@link BandPlan}). */
  public static final ConfigKey BAND_ROWS = ConfigKey.internal("volmr.job.band-rows",
      "Rows of screen tiles in each band when this job's reducers write its frames in bands; unset when they do not.");
  /** Set by the job: whether its reducers write the frames ({@link #REDUCE_WRITE_FRAMES} decided). */
  public static final ConfigKey FRAMES_IN_REDUCERS = ConfigKey.internal("volmr.job.frames-in-reducers",
      "Whether this job's reducers write its frames (and its partitioner deals whole frames to them).");
  /** Set by the job: which reducer composites each (frame, tile) ({@link ReducerPlan#encode}). */
  public static final ConfigKey REDUCER_PLAN = ConfigKey.internal("volmr.job.reducer-plan",
      "Which reducer composites each (frame, tile): a table balanced on the tiles' expected shuffle bytes, or hashed.");
  public static final ConfigKey SCENE = ConfigKey.internal("volmr.scene.json",
      "The scene (projection, cameras, transfer function) as JSON, for the tasks.");
  public static final ConfigKey TIMESTEPS = ConfigKey.internal("volmr.job.timesteps",
      "The timesteps of a series the job renders, one frame each, as FIRST:COUNT:STEP (frame f renders timestep FIRST + f "
          + "STEP); unset, every frame renders timestep 0.");
  public static final ConfigKey VALUE_RANGE = ConfigKey.internal("volmr.job.value-range",
      "Which value range a series' frames use for the transfer function, window and PNG grey levels: global (every "
          + "timestep's) or per-timestep (the frame's own).");
  public static final ConfigKey VOLUME_DIR = ConfigKey.internal("volmr.volume.dir",
      "The bricked volume directory (volume.json and bricks.seq) the tasks read.");
}
