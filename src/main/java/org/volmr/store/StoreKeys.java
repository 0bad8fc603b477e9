package org.volmr.store;

import org.volmr.config.ConfigKey;
import org.volmr.config.KeyHolder;

/** The storage layer's keys. */
public final class StoreKeys implements KeyHolder {
  /** Public because the lookup that finds every layer's keys ({@link KeyHolder}) requires it; nothing makes one. */
  public StoreKeys() {}

  public static final ConfigKey VERIFY_CHECKSUMS = ConfigKey.of("volmr.input.verify-checksums.enabled", "true",
      "Check each brick's CRC32C against volume.json when it is read; a mismatch fails the render naming the brick and file.");
}
