package org.volmr.mapreduce;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.volmr.store.VolumeStore;
import org.volmr.volume.VolumeMeta;

/**
 * Which timestep of a series each frame of a job renders, and with which value range: frame
 * {@code f} renders timestep {@code first + f * step} of {@code count} frames ({@link JobKeys#TIMESTEPS});
 * unset, every frame renders timestep 0 (a single volume, or a series' first timestep). The range
 * the transfer function, window, isosurface default and PNG grey levels use is the series' whole
 * range ({@code global}, the default: a movie does not flicker) or the frame's own timestep's
 * ({@code per-timestep}; {@link JobKeys#VALUE_RANGE}). A frame of a series renders exactly as its
 * timestep would alone, given the same range.
 */
public final class SeriesFrames {
  /** The value ranges {@link #set} takes. */
  public static final String GLOBAL = "global";
  public static final String PER_TIMESTEP = "per-timestep";

  private final int first;
  private final int count;
  private final int step;
  private final boolean set;
  private final boolean perTimestep;

  private SeriesFrames(int first, int count, int step, boolean set, boolean perTimestep) {
    this.first = first;
    this.count = count;
    this.step = step;
    this.set = set;
    this.perTimestep = perTimestep;
  }

  /** Makes a job render timesteps {@code first, first + step, ...} ({@code count} of them), one frame each, over {@code range}. */
  public static void set(Configuration conf, int first, int count, int step, String range) {
    if (first < 0 || count < 1 || step < 1) {
      throw new IllegalArgumentException("timesteps from " + first + ", " + count + " of them, step " + step
          + ": expected a first timestep >= 0, a count and a step >= 1");
    }
    conf.set(JobKeys.TIMESTEPS.key(), first + ":" + count + ":" + step);
    conf.set(JobKeys.VALUE_RANGE.key(), checkRange(range));
  }

  /** {@code range} when it is {@link #GLOBAL} or {@link #PER_TIMESTEP}. */
  public static String checkRange(String range) {
    if (!GLOBAL.equals(range) && !PER_TIMESTEP.equals(range)) {
      throw new IllegalArgumentException("--value-range must be " + GLOBAL + " or " + PER_TIMESTEP + ", got "
          + org.volmr.config.Echo.quote(range));
    }
    return range;
  }

  /** What a job's configuration says. */
  public static SeriesFrames of(Configuration conf) {
    String v = JobKeys.TIMESTEPS.get(conf::get);
    boolean perTimestep = PER_TIMESTEP.equals(conf.get(JobKeys.VALUE_RANGE.key(), GLOBAL));
    if (v.isEmpty()) {
      return new SeriesFrames(0, 0, 1, false, perTimestep);
    }
    String[] p = v.split(":");
    if (p.length != 3) {
      throw new IllegalArgumentException(JobKeys.TIMESTEPS.key() + " must be FIRST:COUNT:STEP, got '" + v + "'");
    }
    try {
      return new SeriesFrames(Integer.parseInt(p[0]), Integer.parseInt(p[1]), Integer.parseInt(p[2]), true, perTimestep);
    } catch (NumberFormatException e) {
      throw new IllegalArgumentException(JobKeys.TIMESTEPS.key() + " must be FIRST:COUNT:STEP, got '" + v + "'", e);
    }
  }

  /** Whether the job renders a chosen run of timesteps (one frame each), rather than timestep 0 for every frame. */
  public boolean isSet() {
    return set;
  }

  /** Whether each frame uses its own timestep's value range ({@link #PER_TIMESTEP}). */
  public boolean perTimestep() {
    return perTimestep;
  }

  /** The timestep frame {@code frame} renders. */
  public int timestep(int frame) {
    return set ? first + frame * step : 0;
  }

  /** The timesteps the job renders, in frame order. */
  public int[] timesteps() {
    if (!set) {
      return new int[] {0};
    }
    int[] t = new int[count];
    for (int f = 0; f < count; f++) {
      t[f] = timestep(f);
    }
    return t;
  }

  /** The frames that render timestep {@code t}, of a scene of {@code frames} frames. */
  public int[] framesOf(int t, int frames) {
    if (!set) {
      return t == 0 ? java.util.stream.IntStream.range(0, frames).toArray() : new int[0];
    }
    int k = t - first;
    return k >= 0 && k % step == 0 && k / step < count ? new int[] {k / step} : new int[0];
  }

  /**
   * Checks the job against its volume, whose volume.json is {@code top}, and its scene's frame count: the timesteps
   * exist, and there is one frame per timestep.
   */
  public void check(Path dir, VolumeMeta top, int frames) {
    if (!set) {
      return;
    }
    int last = timestep(count - 1);
    if (last >= top.timestepCount()) {
      throw new IllegalArgumentException(dir + ": timestep " + last + " does not exist (the volume holds "
          + top.timestepCount() + " timestep" + (top.timestepCount() == 1 ? "" : "s") + ", 0 to " + (top.timestepCount() - 1)
          + ")");
    }
    if (frames != count) {
      throw new IllegalArgumentException("the scene has " + frames + " frames and " + count + " timesteps are chosen: a "
          + "series renders one frame per timestep");
    }
  }

  /** The value range frame {@code frame} renders with. */
  public double[] range(VolumeMeta top, int frame) {
    if (!perTimestep) {
      return top.seriesRange();
    }
    int t = timestep(frame);
    return top.timesteps == null ? top.valueRange.clone() : top.timesteps.get(t).valueRange.clone();
  }

  /** {@code top} as frame {@code frame}'s writer and reducer see it: the geometry is every timestep's, the range the frame's. */
  public VolumeMeta frameMeta(VolumeMeta top, int frame) {
    double[] r = range(top, frame);
    return java.util.Arrays.equals(r, top.valueRange) ? top : top.withValueRange(r);
  }

  /** Timestep {@code t}'s own bricks and their ranges, with the value range its frames render with. */
  public VolumeMeta timestepMeta(Configuration conf, Path dir, VolumeMeta top, int t) throws IOException {
    VolumeMeta m = VolumeStore.readTimestep(conf, dir, top, t);
    int[] frames = framesOf(t, Math.max(1, count));
    double[] r = frames.length == 0 ? m.valueRange : range(top, frames[0]);
    return java.util.Arrays.equals(r, m.valueRange) ? m : m.withValueRange(r);
  }
}
