package org.volmr.mapreduce;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.mapreduce.Job;
import org.volmr.store.OutputDirs;

/**
 * Where Hadoop's local runner keeps a job's scratch files, private to the user who runs it. Everything lies under
 * {@code hadoop.tmp.dir}, whose default is Hadoop's {@code /tmp/hadoop-${user.name}}, or
 * {@code $TMPDIR/hadoop-${user.name}} where TMPDIR is set (a setting of the user's own is kept): the job's staging
 * ({@code mapreduce.jobtracker.staging.root.dir}, which the local runner would otherwise put in the shared
 * {@code /tmp/hadoop/mapred/staging}, where the first user's 0700 folders lock every other user out) and its local job
 * cache ({@code mapreduce.cluster.local.dir}). Each job gets a folder of its own under each, removed when it ends or
 * the JVM is shut down, so an interrupted job leaves none of them behind. (On YARN the application master cleans its own.)
 */
final class LocalDirs {
  static final String TMP = "hadoop.tmp.dir";
  static final String STAGING = "mapreduce.jobtracker.staging.root.dir";
  static final String LOCAL = "mapreduce.cluster.local.dir";

  private LocalDirs() {}

  /** {@code hadoop.tmp.dir} under {@code tmpdirEnv} (the TMPDIR environment variable) unless set by the user or a site file. */
  static void userTmp(Configuration c, String tmpdirEnv) {
    String[] from = c.getPropertySources(TMP);
    boolean hadoopsDefault = from == null || (from.length == 1 && from[0].endsWith("-default.xml"));
    if (hadoopsDefault && tmpdirEnv != null && !tmpdirEnv.isBlank()) {
      c.set(TMP, new Path(tmpdirEnv, "hadoop-${user.name}").toString());
    }
  }

  /** The folder jobs stage under: the user's setting, else {@code ${hadoop.tmp.dir}/mapred/staging} (Hadoop 2's default). */
  static String stagingRoot(Configuration c) {
    String own = c.get(STAGING);
    return own != null ? own : c.get(TMP) + "/mapred/staging";
  }

  /** Gives the local job in {@code job} private staging and job-cache folders, removed when {@code claim} closes. */
  static void forJob(Job job, OutputDirs.Claim claim) throws IOException {
    Configuration c = job.getConfiguration();
    userTmp(c, System.getenv("TMPDIR"));
    String name = "volmr-" + java.util.UUID.randomUUID();
    FileSystem local = FileSystem.getLocal(c);
    Path staging = new Path(stagingRoot(c), name);
    c.set(STAGING, staging.toString());
    claim.removeOnClose(local, staging);
    String[] dirs = c.getTrimmedStrings(LOCAL, c.get(TMP) + "/mapred/local");
    String[] mine = new String[dirs.length];
    for (int i = 0; i < dirs.length; i++) {
      Path d = new Path(dirs[i], name);
      mine[i] = d.toString();
      claim.removeOnClose(local, d);
    }
    c.setStrings(LOCAL, mine);
  }
}
