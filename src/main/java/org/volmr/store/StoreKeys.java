package org.volmr.store;

import org.volmr.config.ConfigKey;
import org.volmr.config.KeyHolder;

/** The storage layer's keys. */
public final class StoreKeys implements KeyHolder {
  /** Public because the lookup that finds every layer's keys ({@link KeyHolder}) requires it; nothing makes one. */
  public StoreKeys() {}

  public static final ConfigKey VERIFY_CHECKSUMS = ConfigKey.of("volmr.input.verify-checksums.enabled", "true",
      "Check each brick's CRC32C against volume.json when it is read; a mismatch fails the render naming the brick and file.");

  public static final ConfigKey IN_PROCESS_CHMOD = ConfigKey.of("volmr.fs.in-process-chmod.enabled", "true",
      "Where Hadoop's native library is missing (the standalone jar), set local files' permissions in the process "
          + "instead of Hadoop's one chmod child process per file (about 40 a render on the local runner: its staging, "
          + "job.xml, task folders, spills and output); the same permissions. Applies to jobs on the local runner unless "
          + "fs.file.impl is set; false keeps Hadoop's local file system.");
}
