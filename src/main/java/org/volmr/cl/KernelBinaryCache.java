package org.volmr.cl;

import java.io.IOException;
import java.nio.ByteBuffer;
import java.nio.charset.StandardCharsets;
import java.nio.file.AtomicMoveNotSupportedException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.nio.file.StandardCopyOption;
import java.security.MessageDigest;
import java.security.NoSuchAlgorithmException;
import java.util.Arrays;
import java.util.HexFormat;
import java.util.List;
import org.volmr.config.ConfigKey;

/**
 * Compiled kernel programs kept on disk between processes ({@link ClKeys#BINARY_CACHE}): one file
 * per program, named by the SHA-256 of everything that decides its code (the kernel source after
 * its includes, the build options, the device's name and {@link ClContext#compilerIdentity}: the
 * platform and driver versions and the compiler's target), so a new source, option, device or
 * driver misses and builds anew. An entry is the program's binary after a magic line and the
 * binary's own SHA-256; a file that is short, altered or of another format reads as absent and is
 * written again after the build from source. Entries are written under a name of their own and
 * moved into place, so a process racing another, or stopped while writing, leaves no half entry.
 * A cache that cannot be read or written only costs the build: it never fails a render.
 */
final class KernelBinaryCache {
  private static final byte[] MAGIC = "volmr kernel binary 1\n".getBytes(StandardCharsets.US_ASCII);
  private static final int DIGEST = 32;

  private final Path dir;

  KernelBinaryCache(Path dir) {
    this.dir = dir;
  }

  /**
   * The cache {@code conf} asks for: null when {@link ClKeys#BINARY_CACHE} is off, else its
   * directory ({@link ClKeys#BINARY_CACHE_DIR}, or {@code $XDG_CACHE_HOME/volmr/kernels}, else
   * {@code ~/.cache/volmr/kernels}).
   */
  static KernelBinaryCache of(ConfigKey.Lookup conf) {
    if (!ClKeys.BINARY_CACHE.getBoolean(conf)) {
      return null;
    }
    String d = ClKeys.BINARY_CACHE_DIR.get(conf).trim();
    return new KernelBinaryCache(d.isEmpty() ? userCacheDir("kernels") : Paths.get(d));
  }

  /** {@code $XDG_CACHE_HOME/volmr/NAME}, else {@code ~/.cache/volmr/NAME}: where VolMR keeps what it may rebuild. */
  static Path userCacheDir(String name) {
    String xdg = System.getenv("XDG_CACHE_HOME");
    Path base = xdg != null && !xdg.isBlank() ? Paths.get(xdg) : Paths.get(System.getProperty("user.home"), ".cache");
    return base.resolve("volmr").resolve(name);
  }

  Path dir() {
    return dir;
  }

  /** The name of the entry for {@code source} built with {@code options} by a device of this {@code identity}. */
  static String key(String source, String options, String deviceName, List<String> identity) {
    MessageDigest md = sha256();
    for (String part : List.of(source, options, deviceName, String.join("\n", identity))) {
      byte[] b = part.getBytes(StandardCharsets.UTF_8);
      md.update(ByteBuffer.allocate(8).putLong(b.length).array());
      md.update(b);
    }
    return HexFormat.of().formatHex(md.digest());
  }

  Path entry(String key) {
    return dir.resolve(key + ".bin");
  }

  /** The binary stored under {@code key}; null when there is none or the entry is damaged. */
  byte[] read(String key) {
    byte[] all;
    try {
      all = Files.readAllBytes(entry(key));
    } catch (IOException | SecurityException e) {
      return null;
    }
    int head = MAGIC.length + DIGEST;
    if (all.length <= head || !Arrays.equals(all, 0, MAGIC.length, MAGIC, 0, MAGIC.length)) {
      return null;
    }
    byte[] bin = Arrays.copyOfRange(all, head, all.length);
    if (!Arrays.equals(sha256().digest(bin), 0, DIGEST, all, MAGIC.length, head)) {
      return null;
    }
    return bin;
  }

  /** Stores {@code binary} under {@code key}, replacing what was there; a failure leaves the cache as it was. */
  void write(String key, byte[] binary) {
    Path tmp = null;
    try {
      Files.createDirectories(dir);
      tmp = Files.createTempFile(dir, key, ".tmp");
      byte[] digest = sha256().digest(binary);
      byte[] all = new byte[MAGIC.length + DIGEST + binary.length];
      System.arraycopy(MAGIC, 0, all, 0, MAGIC.length);
      System.arraycopy(digest, 0, all, MAGIC.length, DIGEST);
      System.arraycopy(binary, 0, all, MAGIC.length + DIGEST, binary.length);
      Files.write(tmp, all);
      try {
        Files.move(tmp, entry(key), StandardCopyOption.ATOMIC_MOVE, StandardCopyOption.REPLACE_EXISTING);
      } catch (AtomicMoveNotSupportedException e) {
        Files.move(tmp, entry(key), StandardCopyOption.REPLACE_EXISTING);
      }
      tmp = null;
    } catch (IOException | SecurityException e) {
      // an unwritable cache costs the next process this build, nothing else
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

  private static MessageDigest sha256() {
    try {
      return MessageDigest.getInstance("SHA-256");
    } catch (NoSuchAlgorithmException e) {
      throw new IllegalStateException("SHA-256 is missing from this Java runtime", e);
    }
  }
}
