package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;

import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;

/** What a render sets for Hadoop's local runner, and that a user's own settings win. */
class LocalRunnerSettingsTest {
  /** The local runner keeps shuffled fragments in memory for the reduce, unless the user says otherwise. */
  @Test
  void localReducersKeepTheirInputInMemoryUnlessTheUserSetsIt() {
    Configuration c = new Configuration(false);
    c.addResource("mapred-default.xml");
    assertEquals(0f, c.getFloat(RenderJob.REDUCE_INPUT_BUFFER, -1), "Hadoop's default");
    RenderJob.localRunnerSettings(c);
    assertEquals(0.7f, c.getFloat(RenderJob.REDUCE_INPUT_BUFFER, -1));
    Configuration own = new Configuration(false);
    own.addResource("mapred-default.xml");
    own.set(RenderJob.REDUCE_INPUT_BUFFER, "0.0");
    RenderJob.localRunnerSettings(own);
    assertEquals(0f, own.getFloat(RenderJob.REDUCE_INPUT_BUFFER, -1), "the user's own setting");
  }
}
