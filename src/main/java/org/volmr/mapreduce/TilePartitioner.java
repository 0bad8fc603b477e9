package org.volmr.mapreduce;

import org.apache.hadoop.mapreduce.Partitioner;

/**
 * Sends every fragment of a (frame, tile) to one reducer; neighbouring tiles go to different
 * reducers (round robin over frame-major tile numbers), so a compact object spreads over all.
 */
public final class TilePartitioner extends Partitioner<SubImageKey, FragmentWritable> {
  @Override
  public int getPartition(SubImageKey key, FragmentWritable value, int numPartitions) {
    long id = (long) key.frame() * 1_000_003L + key.tile();
    return (int) Math.floorMod(id, (long) numPartitions);
  }
}
