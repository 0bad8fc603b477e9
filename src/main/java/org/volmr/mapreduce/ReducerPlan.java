package org.volmr.mapreduce;

import java.util.Arrays;
import java.util.Base64;
import java.util.PriorityQueue;
import org.volmr.render.RenderPlan;
import org.volmr.render.TileGrid;
import org.volmr.render.TileLoads;
import org.volmr.scene.Scene;
import org.volmr.volume.VolumeMeta;

/**
 * Which reducer composites each (frame, tile) when the client assembles the frames: a balanced plan
 * made in the client from each key's expected shuffle bytes ({@link TileLoads}), the heaviest key
 * first onto the least loaded reducer (longest processing time first; ties by key and reducer
 * number, so the plan is the same on every run), and handed to the tasks in the job's
 * configuration ({@link JobKeys#REDUCER_PLAN}) as a table of {@code ceil(log2 R)} bits a key.
 * Keys expected to carry nothing, keys outside the table, and jobs whose table would exceed
 * {@link #MAX_TABLE_BYTES} are spread by a hash of (frame, tile) instead.
 *
 * <p>Why a plan: tiles at the centre of the image are behind the most bricks, so they carry the
 * most fragments; dealt round robin ({@code tile mod R}), each reducer's tiles form columns or
 * diagonals of the image, and the one through the centre carried twice the mean (the scaling
 * model, 8192^3 to 4096^2, at 64, 127, 128 and 512 reducers; docs/scaling.md).
 */
public final class ReducerPlan {
  /** The most bytes the table may take (before base64): beyond, keys are hashed. */
  public static final int MAX_TABLE_BYTES = 256 << 10;
  private static final String VERSION = "1";

  private final int reducers;
  private final int frames;
  private final int tiles;
  /** Reducer per key {@code frame * tiles + tile}, or null: every key hashed. */
  private final int[] table;

  /** Keys {@code frame * tiles + tile} dealt by {@code table} (null: all hashed). */
  ReducerPlan(int reducers, int frames, int tiles, int[] table) {
    this.reducers = reducers;
    this.frames = frames;
    this.tiles = tiles;
    this.table = table;
  }

  /** No table: every key hashed over {@code reducers}. */
  public static ReducerPlan hashed(int reducers) {
    return new ReducerPlan(reducers, 0, 0, null);
  }

  /**
   * The plan a job of {@code scene} over {@code meta} with tiles of {@code tileSize} and
   * {@code reducers} reducers uses; {@code cull} as the job's {@code volmr.render.cull.enabled}.
   */
  public static ReducerPlan forJob(Scene scene, VolumeMeta meta, int tileSize, int reducers, boolean cull) {
    int[] size = scene.imageSize(meta);
    TileGrid grid = new TileGrid(size[0], size[1], tileSize);
    long keys = (long) scene.frames * grid.tileCount();
    if (reducers <= 1 || tableBytes(keys, reducers) > MAX_TABLE_BYTES) {
      return hashed(reducers);
    }
    int channels = scene.projectionMode().channels();
    // a record: key, header, two length vints (the pixels' bytes counted by the footprint)
    long[] loads = TileLoads.of(new RenderPlan(scene, meta, cull), meta, grid, 4 * channels,
        SubImageKey.BYTES + FragmentWritable.HEADER_BYTES + 2);
    return new ReducerPlan(reducers, scene.frames, grid.tileCount(), balance(loads, grid.tileCount(), reducers));
  }

  /**
   * Deals keys with loads onto {@code reducers}: heaviest first, each to the reducer with the least
   * load so far (the lower number on a tie); keys of load 0 go where {@link #hash} sends them.
   */
  static int[] balance(long[] loads, int tiles, int reducers) {
    Integer[] order = new Integer[loads.length];
    for (int i = 0; i < order.length; i++) {
      order[i] = i;
    }
    Arrays.sort(order, (a, b) -> loads[a] != loads[b] ? Long.compare(loads[b], loads[a]) : Integer.compare(a, b));
    // (load so far, reducer): the least loaded first, the lower number on a tie
    PriorityQueue<long[]> least = new PriorityQueue<>(reducers,
        (a, b) -> a[0] != b[0] ? Long.compare(a[0], b[0]) : Long.compare(a[1], b[1]));
    for (int r = 0; r < reducers; r++) {
      least.add(new long[] {0, r});
    }
    int[] table = new int[loads.length];
    for (int key : order) {
      if (loads[key] == 0) {
        table[key] = hash(key / tiles, key % tiles, reducers);
        continue;
      }
      long[] r = least.poll();
      table[key] = (int) r[1];
      r[0] += loads[key];
      least.add(r);
    }
    return table;
  }

  /** The reducer of (frame, tile). */
  public int reducer(int frame, int tile) {
    if (table != null && frame >= 0 && frame < frames && tile >= 0 && tile < tiles) {
      return table[frame * tiles + tile];
    }
    return hash(frame, tile, reducers);
  }

  public int reducers() {
    return reducers;
  }

  /** Whether keys are dealt by a table (false: all hashed). */
  public boolean balanced() {
    return table != null;
  }

  /** (frame, tile) mixed (SplitMix64's finaliser) onto {@code reducers}: neighbouring tiles land far apart. */
  static int hash(int frame, int tile, int reducers) {
    long z = ((long) frame << 32 | (tile & 0xffffffffL)) + 0x9E3779B97F4A7C15L;
    z = (z ^ (z >>> 30)) * 0xBF58476D1CE4E5B9L;
    z = (z ^ (z >>> 27)) * 0x94D049BB133111EBL;
    z ^= z >>> 31;
    return (int) Math.floorMod(z, (long) reducers);
  }

  private static int bits(int reducers) {
    return Math.max(1, 32 - Integer.numberOfLeadingZeros(reducers - 1));
  }

  private static long tableBytes(long keys, int reducers) {
    return (keys * bits(reducers) + 7) / 8;
  }

  /** {@code 1;R;frames;tiles;TABLE} (TABLE base64 of the packed reducer numbers), or {@code 1;R} when hashed. */
  public String encode() {
    if (table == null) {
      return VERSION + ";" + reducers;
    }
    int bits = bits(reducers);
    byte[] packed = new byte[(int) tableBytes(table.length, reducers)];
    long bit = 0;
    for (int v : table) {
      for (int k = bits - 1; k >= 0; k--, bit++) {
        if ((v >>> k & 1) != 0) {
          packed[(int) (bit >>> 3)] |= (byte) (0x80 >>> (bit & 7));
        }
      }
    }
    return VERSION + ";" + reducers + ";" + frames + ";" + tiles + ";" + Base64.getEncoder().withoutPadding().encodeToString(packed);
  }

  /** The plan {@link #encode} wrote; a malformed value names {@link JobKeys#REDUCER_PLAN}. */
  public static ReducerPlan decode(String s) {
    String[] f = s.split(";", -1);
    try {
      if (!VERSION.equals(f[0]) || (f.length != 2 && f.length != 5)) {
        throw new IllegalArgumentException("not a version " + VERSION + " plan");
      }
      int reducers = Integer.parseInt(f[1]);
      if (reducers < 1) {
        throw new IllegalArgumentException(reducers + " reducers");
      }
      if (f.length == 2) {
        return hashed(reducers);
      }
      int frames = Integer.parseInt(f[2]);
      int tiles = Integer.parseInt(f[3]);
      byte[] packed = Base64.getDecoder().decode(f[4]);
      long keys = (long) frames * tiles;
      if (frames < 0 || tiles < 0 || packed.length != tableBytes(keys, reducers)) {
        throw new IllegalArgumentException(packed.length + " bytes for " + frames + " frames of " + tiles + " tiles");
      }
      int bits = bits(reducers);
      int[] table = new int[(int) keys];
      long bit = 0;
      for (int i = 0; i < table.length; i++) {
        int v = 0;
        for (int k = 0; k < bits; k++, bit++) {
          v = v << 1 | (packed[(int) (bit >>> 3)] >>> (7 - (bit & 7)) & 1);
        }
        if (v >= reducers) {
          throw new IllegalArgumentException("reducer " + v + " of " + reducers + " at key " + i);
        }
        table[i] = v;
      }
      return new ReducerPlan(reducers, frames, tiles, table);
    } catch (IllegalArgumentException | ArrayIndexOutOfBoundsException e) {
      throw new IllegalArgumentException(JobKeys.REDUCER_PLAN.key() + " is not a reducer plan: " + e.getMessage(), e);
    }
  }
}
