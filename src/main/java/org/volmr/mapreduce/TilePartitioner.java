package org.volmr.mapreduce;

import org.apache.hadoop.conf.Configurable;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Partitioner;

/**
 * Sends every fragment of a (frame, tile) to one reducer. When the client assembles the frames,
 * the job's {@link ReducerPlan} ({@link JobKeys#REDUCER_PLAN}, balanced on the tiles' expected
 * shuffle bytes) says which; without one, (frame, tile) is hashed. When the reducers write the
 * frames ({@link JobKeys#FRAMES_IN_REDUCERS}), every tile of a frame goes to reducer {@code frame mod R}.
 */
public final class TilePartitioner extends Partitioner<SubImageKey, FragmentWritable> implements Configurable {
  private Configuration conf;
  private boolean wholeFrames;
  private ReducerPlan plan;

  @Override
  public void setConf(Configuration conf) {
    this.conf = conf;
    this.wholeFrames = conf != null && RenderJob.framesInReducers(conf);
    String table = conf == null ? null : conf.get(JobKeys.REDUCER_PLAN.key());
    this.plan = table == null || wholeFrames ? null : ReducerPlan.decode(table);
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
    if (plan != null && plan.reducers() == numPartitions) {
      return plan.reducer(key.frame(), key.tile());
    }
    return ReducerPlan.hash(key.frame(), key.tile(), numPartitions);
  }
}
