package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.attribute.PosixFilePermissions;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FSDataOutputStream;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.LocalFileSystem;
import org.apache.hadoop.fs.permission.FsPermission;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.store.InProcessChmodFileSystem;
import org.volmr.store.StoreKeys;

/**
 * The local file system that sets permissions in the process leaves files and directories with the permissions
 * Hadoop's own local file system gives them, for every mode a job uses and more; it is installed for the local runner
 * unless turned off or the user names a file system of their own.
 */
class InProcessChmodFileSystemTest {
  @TempDir
  Path tmp;

  private static org.apache.hadoop.fs.Path hpath(Path p) {
    return new org.apache.hadoop.fs.Path(p.toUri());
  }

  private static String perms(Path p) throws Exception {
    return PosixFilePermissions.toString(Files.getPosixFilePermissions(p));
  }

  @Test
  void setsTheSamePermissionsAsHadoopsLocalFileSystem() throws Exception {
    Configuration conf = new Configuration();
    LocalFileSystem hadoops = new LocalFileSystem();
    hadoops.initialize(java.net.URI.create("file:///"), conf);
    InProcessChmodFileSystem ours = new InProcessChmodFileSystem();
    ours.initialize(java.net.URI.create("file:///"), conf);
    for (short mode : new short[] {0700, 0750, 0755, 0644, 0600, 0640, 0777, 0000, 0421, 0137}) {
      FsPermission p = new FsPermission(mode);
      Path a = tmp.resolve("hadoop-" + mode);
      Path b = tmp.resolve("ours-" + mode);
      assertTrue(hadoops.mkdirs(hpath(a), p));
      assertTrue(ours.mkdirs(hpath(b), p));
      assertEquals(perms(a), perms(b), "directory " + Integer.toOctalString(mode));
      if (mode == 0750) {
        assertEquals("rwxr-x---", perms(b));
      }
      Files.setPosixFilePermissions(a, PosixFilePermissions.fromString("rwx------"));
      Files.setPosixFilePermissions(b, PosixFilePermissions.fromString("rwx------"));
      try (FSDataOutputStream o = hadoops.create(hpath(a.resolve("f")), p, true, 4096, (short) 1, 1 << 20, null)) {
        o.write(1);
      }
      try (FSDataOutputStream o = ours.create(hpath(b.resolve("f")), p, true, 4096, (short) 1, 1 << 20, null)) {
        o.write(1);
      }
      assertEquals(perms(a.resolve("f")), perms(b.resolve("f")), "file " + Integer.toOctalString(mode));
      hadoops.setPermission(hpath(a.resolve("f")), new FsPermission((short) (mode ^ 0444)));
      ours.setPermission(hpath(b.resolve("f")), new FsPermission((short) (mode ^ 0444)));
      assertEquals(perms(a.resolve("f")), perms(b.resolve("f")), "set on a file " + Integer.toOctalString(mode));
    }
    assertEquals("r-xrwx-wx", perms(tmp.resolve("ours-" + 0137).resolve("f")), "0137 ^ 0444 = 0573");
  }

  @Test
  void theModeBitsMapOneToOneAndTheStickyBitIsLeftToHadoop() {
    assertEquals("rwxr-x--x", PosixFilePermissions.toString(InProcessChmodFileSystem.posix(new FsPermission((short) 0751))));
    assertEquals("-w---xr--", PosixFilePermissions.toString(InProcessChmodFileSystem.posix(new FsPermission((short) 0214))));
    assertEquals("---------", PosixFilePermissions.toString(InProcessChmodFileSystem.posix(new FsPermission((short) 0))));
    assertNull(InProcessChmodFileSystem.posix(new FsPermission((short) 01777)));
  }

  @Test
  void installedUnlessTurnedOffOrTheUsersOwn() throws Exception {
    Configuration on = new Configuration();
    VolmrTool.localFileSystem(on);
    assertEquals(InProcessChmodFileSystem.class.getName(), on.get("fs.file.impl"));
    on.setBoolean("fs.file.impl.disable.cache", true);
    try (FileSystem fs = FileSystem.get(java.net.URI.create("file:///"), on)) {
      assertSame(InProcessChmodFileSystem.class, fs.getClass());
      assertTrue(((LocalFileSystem) fs).getRaw() instanceof org.volmr.config.PlainLocalFiles, "written as the plain one");
    }
    Configuration off = new Configuration();
    off.setBoolean(StoreKeys.IN_PROCESS_CHMOD.key(), false);
    VolmrTool.localFileSystem(off);
    assertNull(off.get("fs.file.impl"));
    Configuration bad = new Configuration();
    bad.set(StoreKeys.IN_PROCESS_CHMOD.key(), "maybe");
    org.volmr.testutil.CliRunner.Result r = org.volmr.testutil.CliRunner.run(bad, "render", tmp.toString(), "--out",
        tmp.resolve("o").toString());
    assertEquals(2, r.exit, r.describe());
    assertEquals(java.util.List.of("volmr: error: volmr.fs.in-process-chmod.enabled must be true or false, got 'maybe'"),
        r.errLines(), "one line naming the key");
    Configuration cluster = new Configuration();
    cluster.set("mapreduce.framework.name", "yarn");
    VolmrTool.localFileSystem(cluster);
    assertNull(cluster.get("fs.file.impl"), "jobs on a cluster: Hadoop's own");
    Configuration own = new Configuration();
    own.set("fs.file.impl", "org.apache.hadoop.fs.LocalFileSystem");
    VolmrTool.localFileSystem(own);
    assertEquals("org.apache.hadoop.fs.LocalFileSystem", own.get("fs.file.impl"));
  }
}
