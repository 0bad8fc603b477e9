package org.volmr.store;

import org.volmr.config.ConfigKey;

/** The storage layer's keys. */
public final class StoreKeys {
  private StoreKeys() {}

  public static final ConfigKey VERIFY_CHECKSUMS = ConfigKey.of("volmr.input.verify-checksums.enabled", "true",
      "Check each brick's CRC32C against volume.json when it is read; a mismatch fails the render naming the brick and file.");
}
