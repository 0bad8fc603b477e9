package org.volmr.image;

import org.volmr.config.ConfigKey;
import org.volmr.config.KeyHolder;

/** The image writers' keys. */
public final class ImageKeys implements KeyHolder {
  /** Public because the lookup that finds every layer's keys ({@link KeyHolder}) requires it; nothing makes one. */
  public ImageKeys() {}

  public static final ConfigKey FFMPEG = ConfigKey.of("volmr.output.ffmpeg", "ffmpeg",
      "The ffmpeg program that encodes movie.mp4 (--outputs mp4): a name looked up on the PATH or a path. It must have "
          + "the H.264 encoder libx264, as Debian's ffmpeg has (scripts/setup installs it); without it a render asking "
          + "for mp4 is refused before it starts.");
}
