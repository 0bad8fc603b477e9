package org.volmr.store;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.attribute.PosixFilePermission;
import java.util.EnumSet;
import java.util.Set;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.LocalFileSystem;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.fs.RawLocalFileSystem;
import org.apache.hadoop.fs.permission.FsPermission;
import org.apache.hadoop.io.nativeio.NativeIO;

/**
 * Hadoop's local file system (checksummed, over {@link Raw}) with one difference: where Hadoop's native library is
 * missing (as in the standalone jar), Hadoop sets a file's or directory's permissions by running {@code chmod} as a
 * child process, one per file and per {@code .crc} file; this sets them in this process (java.nio) instead. A job on
 * the local runner sets them about 40 times (its staging, {@code job.xml}, the splits, the task folders, spills and
 * output), each a process start. Everything else, and every permission set, is Hadoop's own.
 * The command installs it ({@link #install}) unless {@code volmr.fs.in-process-chmod.enabled} is false; a
 * {@code fs.file.impl} of the user's own is kept. Its raw file system is {@link org.volmr.config.PlainLocalFiles}:
 * the image writers write its files directly, as they write the plain local file system's.
 */
public final class InProcessChmodFileSystem extends LocalFileSystem {
  /** Hadoop's key naming the class of the {@code file:} scheme's file system. */
  static final String IMPL = "fs.file.impl";

  public InProcessChmodFileSystem() {
    super(new Raw());
  }

  /**
   * Makes {@code conf}'s {@code file:} file system this one, unless the user or a site file names one. Call it before
   * the first file system is opened: Hadoop caches one per scheme and user for the process.
   */
  public static void install(Configuration conf) {
    if (conf.get(IMPL) == null) {
      conf.set(IMPL, InProcessChmodFileSystem.class.getName());
    }
  }

  /** Hadoop's raw local file system, setting permissions in this process. */
  static final class Raw extends RawLocalFileSystem implements org.volmr.config.PlainLocalFiles {
    @Override
    public void setPermission(Path p, FsPermission permission) throws IOException {
      Set<PosixFilePermission> perms = posix(permission);
      if (perms == null || NativeIO.isAvailable()) {
        super.setPermission(p, permission); // the sticky bit, which java.nio cannot set; Hadoop's native call
        return;
      }
      try {
        Files.setPosixFilePermissions(pathToFile(p).toPath(), perms);
      } catch (UnsupportedOperationException e) {
        super.setPermission(p, permission); // a file system without POSIX permissions
      }
    }
  }

  private static final PosixFilePermission[] BITS = {
      PosixFilePermission.OTHERS_EXECUTE, PosixFilePermission.OTHERS_WRITE, PosixFilePermission.OTHERS_READ,
      PosixFilePermission.GROUP_EXECUTE, PosixFilePermission.GROUP_WRITE, PosixFilePermission.GROUP_READ,
      PosixFilePermission.OWNER_EXECUTE, PosixFilePermission.OWNER_WRITE, PosixFilePermission.OWNER_READ};

  /** The permission bits of {@code p}, or null when it has a bit beyond {@code rwxrwxrwx} (the sticky bit). */
  public static Set<PosixFilePermission> posix(FsPermission p) {
    int mode = p.toShort();
    if ((mode & ~0777) != 0) {
      return null;
    }
    Set<PosixFilePermission> s = EnumSet.noneOf(PosixFilePermission.class);
    for (int i = 0; i < BITS.length; i++) {
      if ((mode & (1 << i)) != 0) {
        s.add(BITS[i]);
      }
    }
    return s;
  }
}
