package org.volmr.mapreduce;

import org.apache.hadoop.yarn.util.ResourceCalculatorProcessTree;

/**
 * The process tree of a task on Hadoop's local runner, which measures none: the runner's tasks are threads of this
 * process and have no process id of their own, so Hadoop's default tree there (/proc's, for the dead id -1) finds no
 * process and reports every figure unavailable, as this does; but its class, when first loaded, runs two
 * {@code getconf} child processes (page size, clock ticks) that this one does not. The memory and CPU counters of the
 * tasks stay unset either way. {@link RenderJob} names it in {@code mapreduce.job.process-tree.class} for local jobs
 * unless the user names a tree of their own.
 */
public final class NoProcessTree extends ResourceCalculatorProcessTree {
  /** Hadoop makes it by reflection with the task's process id (none on the local runner). */
  public NoProcessTree(String pid) {
    super(pid);
  }

  @Override
  public void updateProcessTree() {
  }

  @Override
  public String getProcessTreeDump() {
    return "";
  }

  @Override
  public boolean checkPidPgrpidForMatch() {
    return true;
  }
}
