package org.volmr.mapreduce;

import org.apache.hadoop.conf.Configurable;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Partitioner;

/**
 * Sends every fragment of a (frame, tile) to one reducer. When the client assembles the frames,
 * neighbouring tiles go to different reducers (round robin over frame-major tile numbers), so a
 * compact object spreads over all; when the reducers write the frames
 * ({@link JobKeys#FRAMES_IN_REDUCERS}), every tile of a frame goes to reducer {@code frame mod R}.
 */
public final class TilePartitioner extends Partitioner<SubImageKey, FragmentWritable> implements Configurable {
  private Configuration conf;
  private boolean wholeFrames;

  @Override
  public void setConf(Configuration conf) {
    this.conf = conf;
    this.wholeFrames = conf != null && RenderJob.framesInReducers(conf);
  }

  @Override
  public Configuration getConf() {
    return conf;
  }

  @Override
  public int getPartition(SubImageKey key, FragmentWritable value, int numPartitions) {
    if (wholeFrames) {
      return Math.floorMod(key.frame(), numPartitions);
    }
    long id = (long) key.frame() * 1_000_003L + key.tile();
    return (int) Math.floorMod(id, (long) numPartitions);
  }
}
