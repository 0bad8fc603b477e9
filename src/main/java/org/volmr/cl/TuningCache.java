package org.volmr.cl;

import java.io.IOException;
import java.io.StringReader;
import java.io.StringWriter;
import java.nio.charset.StandardCharsets;
import java.nio.file.AtomicMoveNotSupportedException;
import java.nio.file.Files;
import java.nio.file.NoSuchFileException;
import java.nio.file.Path;
import java.nio.file.StandardCopyOption;
import java.util.Properties;

/**
 * The devices' calibrated choices kept on disk ({@link ClKeys#TUNING_DIR}): one properties file per
 * device, named by {@link DeviceTuning#identity} (the platform, device, driver and kernel source),
 * beside the compiled programs' directory. Written under a name of its own and moved into place, so
 * a reader never sees half a file; a file that cannot be read or parsed reads as damaged (the caller
 * calibrates again and says so in one line), and a directory that cannot be written only costs the
 * next process its calibration.
 */
final class TuningCache {
  /** The first line of every entry; another first line is another format. */
  static final String FORMAT = "volmr device tuning 1";

  private final Path dir;

  TuningCache(Path dir) {
    this.dir = dir;
  }

  Path dir() {
    return dir;
  }

  Path entry(String identity) {
    return dir.resolve(identity + ".properties");
  }

  /** What reading an entry found: its tuning, or none, or why the file is damaged. */
  record Read(DeviceTuning tuning, String damage) {}

  /** The tuning stored for {@code identity}: null tuning and damage when there is no entry; damage names what is wrong with one. */
  Read read(String identity) {
    Path f = entry(identity);
    String text;
    try {
      text = Files.readString(f, StandardCharsets.UTF_8);
    } catch (NoSuchFileException e) {
      return new Read(null, null);
    } catch (IOException | SecurityException e) {
      return new Read(null, f + " cannot be read (" + e.getMessage() + ")");
    }
    if (!text.startsWith("#" + FORMAT + "\n")) {
      return new Read(null, f + " is not a device tuning file of this version");
    }
    Properties p = new Properties();
    try {
      p.load(new StringReader(text));
      if (!identity.equals(p.getProperty("identity"))) {
        return new Read(null, f + " holds another device's tuning");
      }
      return new Read(DeviceTuning.fromProperties(p, DeviceTuning.Source.CACHED), null);
    } catch (IOException | IllegalArgumentException e) {
      return new Read(null, f + " is damaged (" + e.getMessage() + ")");
    }
  }

  /** Stores {@code t} for {@code identity}, replacing what was there; false (and the cache as it was) where it cannot be written. */
  boolean write(String identity, DeviceTuning t) {
    Path tmp = null;
    try {
      Files.createDirectories(dir);
      tmp = Files.createTempFile(dir, identity, ".tmp");
      Properties p = t.toProperties();
      p.setProperty("identity", identity);
      StringWriter w = new StringWriter();
      p.store(w, FORMAT);
      // Properties.store writes its comment, then a date line: the format line comes first
      Files.writeString(tmp, w.toString(), StandardCharsets.UTF_8);
      try {
        Files.move(tmp, entry(identity), StandardCopyOption.ATOMIC_MOVE, StandardCopyOption.REPLACE_EXISTING);
      } catch (AtomicMoveNotSupportedException e) {
        Files.move(tmp, entry(identity), StandardCopyOption.REPLACE_EXISTING);
      }
      tmp = null;
      return true;
    } catch (IOException | SecurityException e) {
      return false;
    } finally {
      if (tmp != null) {
        try {
          Files.deleteIfExists(tmp);
        } catch (IOException | SecurityException e) {
          // left behind: a name no reader looks up
        }
      }
    }
  }
}
