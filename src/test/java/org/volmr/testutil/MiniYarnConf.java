package org.volmr.testutil;

import java.io.File;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.yarn.conf.YarnConfiguration;

/**
 * The one configuration the project's MiniMRYarnCluster tests start from: NOTES-hadoop's pitfalls
 * (no wait for kept logs at shutdown, no serialised application masters, fast completion polls)
 * and containers small enough that an application master, a few mappers and two reducers fit a
 * 2-core machine at once; one attempt per task and no speculation, which tests that want retries
 * or speculative attempts turn on per job.
 */
public final class MiniYarnConf {
  private MiniYarnConf() {}

  /**
   * @param tmp hadoop.tmp.dir
   * @param nodeMemoryMb memory each node manager offers
   * @param nodeVcores virtual cores each node manager offers
   */
  public static Configuration small(File tmp, int nodeMemoryMb, int nodeVcores) {
    Configuration c = new YarnConfiguration();
    c.set("hadoop.tmp.dir", tmp.getPath());
    c.setInt("yarn.nodemanager.log.retain-seconds", 0);
    c.setFloat("yarn.scheduler.capacity.maximum-am-resource-percent", 0.5f);
    c.setInt("yarn.app.mapreduce.am.scheduler.heartbeat.interval-ms", 100);
    c.setInt("mapreduce.client.completion.pollinterval", 50);
    c.setInt("yarn.nodemanager.resource.memory-mb", nodeMemoryMb);
    c.setInt("yarn.nodemanager.resource.cpu-vcores", nodeVcores);
    c.setInt("yarn.scheduler.minimum-allocation-mb", 128);
    c.setInt("yarn.scheduler.maximum-allocation-mb", 1024);
    c.setInt("yarn.app.mapreduce.am.resource.mb", 512);
    c.set("yarn.app.mapreduce.am.command-opts", "-Xmx384m");
    c.setInt("mapreduce.map.memory.mb", 512);
    c.set("mapreduce.map.java.opts", "-Xmx384m");
    c.setInt("mapreduce.reduce.memory.mb", 512);
    c.set("mapreduce.reduce.java.opts", "-Xmx384m");
    c.setInt("mapreduce.task.io.sort.mb", 32);
    c.setInt("mapreduce.map.maxattempts", 1);
    c.setInt("mapreduce.reduce.maxattempts", 1);
    c.setInt("mapreduce.am.max-attempts", 1);
    c.setBoolean("mapreduce.map.speculative", false);
    c.setBoolean("mapreduce.reduce.speculative", false);
    return c;
  }
}
