package org.volmr.mapreduce;

/** What a render job did, as Hadoop counters. */
public enum RenderCounters {
  /** Brick records read from the bricks file (once per brick per job, whatever the frame count). */
  BRICKS_READ,
  /** (brick, frame) pairs skipped because the brick cannot change that frame (culling). */
  BRICK_FRAMES_CULLED,
  /** (brick, frame) records handed to mappers. */
  BRICK_FRAMES,
  /** Bricks uploaded to the OpenCL device. */
  BRICKS_UPLOADED,
  /** Lattice samples inside the bricks rendered. */
  SAMPLES_LATTICE,
  /** Samples actually evaluated (early ray termination and empty-space skipping leave out the rest). */
  SAMPLES_TAKEN,
  /** Fragments cut by mappers: one per brick, frame and tile its rays reach. */
  FRAGMENTS,
  /**
   * Records the mappers wrote: fragments, and DVR's pieces that each hold a group of one task's
   * bricks on one tile (map-side compositing, {@code volmr.map.composite-mib}).
   */
  FRAGMENTS_WRITTEN,
  /** Serialised bytes of the records the mappers wrote (before any combiner). */
  FRAGMENT_BYTES,
  /** Groups of bricks whose fragments a mapper passed on unmerged to stay within its compositing memory. */
  MAP_COMPOSITE_SHED,
  /** Milliseconds mappers spent compositing their own bricks' DVR fragments into pieces. */
  MS_MAP_COMPOSITE,
  /** Finished tiles written by reducers. */
  TILES_COMPOSITED,
  /** Milliseconds, summed over tasks, spent reading and checking bricks (record readers). */
  MS_READ,
  /** Milliseconds converting stored voxels to float values (mappers). */
  MS_CONVERT,
  /** Milliseconds uploading bricks to the device (mappers). */
  MS_UPLOAD,
  /** Milliseconds computing rays' brick-local starts and sample counts on the host (mappers). */
  MS_RAY_SETUP,
  /** Milliseconds in the OpenCL kernel, launch and read-back included (mappers). */
  MS_KERNEL,
  /** Milliseconds cutting kernel output into tile fragments (mappers). */
  MS_FRAGMENT_CUT,
  /**
   * Milliseconds the mappers' own threads waited for the device; below {@link #MS_KERNEL} by the
   * kernel time streaming hid behind their other work ({@code volmr.render.streaming.enabled}).
   */
  MS_DEVICE_WAIT,
  /** Milliseconds compositing fragments into tiles (reducers). */
  MS_COMPOSITE,
  /**
   * Map tasks whose JVM runs OpenCL without chained signal handlers ({@code libjsig} not preloaded,
   * {@link org.volmr.cl.SignalChaining}): a kernel build there may fail, or the JVM die with SIGSEGV.
   */
  TASKS_UNCHAINED_SIGNALS
}
