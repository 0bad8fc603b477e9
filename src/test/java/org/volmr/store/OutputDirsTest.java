package org.volmr.store;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.stream.Collectors;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileSystem;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * Output directories are claimed as a private temporary directory and published with one rename
 * that fails, rather than nests or replaces, when the output appeared meanwhile; a claim removes
 * only what it created.
 */
class OutputDirsTest {
  @TempDir
  Path tmp;

  final Configuration conf = new Configuration();

  static org.apache.hadoop.fs.Path hpath(Path p) {
    return new org.apache.hadoop.fs.Path(p.toUri());
  }

  private List<String> names(Path dir) throws Exception {
    try (Stream<Path> s = Files.list(dir)) {
      return s.map(p -> p.getFileName().toString()).sorted().collect(Collectors.toList());
    }
  }

  @Test
  void publishMovesTheTemporaryDirectoryOntoTheOutput() throws Exception {
    Path out = tmp.resolve("out");
    try (OutputDirs.Claim c = OutputDirs.claim(conf, hpath(out))) {
      Path work = Path.of(c.dir().toUri());
      assertEquals(tmp, work.getParent(), "the temporary directory sits beside the output");
      assertTrue(work.getFileName().toString().startsWith(".out.tmp-"), work.toString());
      assertFalse(Files.exists(out), "nothing at the output before publishing");
      Files.writeString(work.resolve("a.txt"), "A", StandardCharsets.UTF_8);
      c.publish();
    }
    assertEquals(List.of("out"), names(tmp), "only the output, no temporary directory left");
    assertEquals("A", Files.readString(out.resolve("a.txt")));
  }

  @Test
  void closingWithoutPublishingRemovesOnlyWhatTheClaimMade() throws Exception {
    Path out = tmp.resolve("out");
    Path scratch = Files.createDirectory(tmp.resolve("scratch"));
    Path keep = Files.writeString(tmp.resolve("keep.txt"), "mine");
    FileSystem local = FileSystem.getLocal(conf);
    try (OutputDirs.Claim c = OutputDirs.claim(conf, hpath(out))) {
      Files.writeString(Path.of(c.dir().toUri()).resolve("half.txt"), "half");
      c.removeOnClose(local, hpath(scratch));
    }
    assertEquals(List.of("keep.txt"), names(tmp), "temporary directory and registered scratch removed, nothing else");
    assertEquals("mine", Files.readString(keep));
  }

  @Test
  void twoClaimsOnOneOutputPublishOnceAndTheLoserLeavesTheWinnersFilesAlone() throws Exception {
    Path out = tmp.resolve("out");
    OutputDirs.Claim a = OutputDirs.claim(conf, hpath(out));
    OutputDirs.Claim b = OutputDirs.claim(conf, hpath(out));
    Files.writeString(Path.of(a.dir().toUri()).resolve("frame.txt"), "A");
    Files.writeString(Path.of(b.dir().toUri()).resolve("frame.txt"), "B");
    a.publish();
    a.close();
    OutputDirs.OutputExistsException e = assertThrows(OutputDirs.OutputExistsException.class, b::publish);
    assertTrue(e.getMessage().contains(out.toString()) && e.getMessage().contains("appeared"), e.getMessage());
    b.close();
    assertEquals(List.of("out"), names(tmp), "the loser's temporary directory is gone");
    assertEquals(List.of("frame.txt"), names(out), "nothing nested inside the winner's output");
    assertEquals("A", Files.readString(out.resolve("frame.txt")), "the winner's files untouched");
  }

  @Test
  void hadoopsRenameNestsButTheExclusiveRenameRefuses() throws Exception {
    FileSystem fs = FileSystem.getLocal(conf);
    Path src = Files.createDirectory(tmp.resolve("src"));
    Files.writeString(src.resolve("x"), "x");
    Path dst = Files.createDirectory(tmp.resolve("dst"));
    Files.writeString(dst.resolve("y"), "y");
    // the trap: FileSystem.rename onto an existing directory moves the source inside it
    Path src2 = Files.createDirectory(tmp.resolve("src2"));
    Files.writeString(src2.resolve("x"), "x");
    assertTrue(fs.rename(hpath(src2), hpath(dst)), "Hadoop's rename reports success");
    assertTrue(Files.isDirectory(dst.resolve("src2")), "... having nested the source inside the target");
    // the exclusive rename fails onto a non-empty directory and onto a file, changing neither side
    assertThrows(OutputDirs.OutputExistsException.class, () -> OutputDirs.renameExclusive(fs, hpath(src), hpath(dst)));
    assertEquals(List.of("src2", "y"), names(dst));
    Path file = Files.writeString(tmp.resolve("file"), "f");
    assertThrows(OutputDirs.OutputExistsException.class, () -> OutputDirs.renameExclusive(fs, hpath(src), hpath(file)));
    assertEquals("f", Files.readString(file));
    assertEquals(List.of("x"), names(src), "the source stays where it was");
  }

  @Test
  void anExistingOutputIsABadParameterNamingIt() throws Exception {
    Path out = Files.createDirectory(tmp.resolve("there"));
    OutputDirs.OutputExistsException e = assertThrows(OutputDirs.OutputExistsException.class,
        () -> OutputDirs.claim(conf, hpath(out)));
    assertTrue(e.getMessage().contains(out.toString()) && e.getMessage().contains("already exists"), e.getMessage());
    assertEquals(List.of("there"), names(tmp), "no temporary directory made");
  }

  @Test
  void anOutputUnderARegularFileIsABadParameterNamingTheFile() throws Exception {
    Path file = Files.writeString(tmp.resolve("plain.txt"), "not a directory");
    Path out = file.resolve("sub").resolve("out");
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> OutputDirs.claim(conf, hpath(out)));
    assertTrue(e.getMessage().contains(file.toString()) && e.getMessage().contains("is a file"), e.getMessage());
    assertEquals("not a directory", Files.readString(file));
  }

  @Test
  void aDanglingLinkAsOutputIsRefusedBeforeAnyWorkNamingTheLink() throws Exception {
    Path link = Files.createSymbolicLink(tmp.resolve("out"), tmp.resolve("gone"));
    for (org.junit.jupiter.api.function.Executable call : List.<org.junit.jupiter.api.function.Executable>of(
        () -> OutputDirs.check(conf, hpath(link)), () -> OutputDirs.claim(conf, hpath(link)))) {
      IllegalArgumentException e = assertThrows(IllegalArgumentException.class, call);
      assertTrue(e.getMessage().contains(link + " is a symbolic link to " + tmp.resolve("gone") + ", which does not exist"),
          e.getMessage());
    }
    Path parentLink = Files.createSymbolicLink(tmp.resolve("parent"), tmp.resolve("also-gone"));
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> OutputDirs.check(conf, hpath(parentLink.resolve("sub").resolve("out"))));
    assertTrue(e.getMessage().contains(parentLink + " is a symbolic link"), e.getMessage());
    assertEquals(List.of("out", "parent"), names(tmp), "no temporary directory made");
  }

  @Test
  void aNameHoldingAColonIsRefusedInOneLineWithoutTheParsersWords() throws Exception {
    for (String out : new String[] {"out-12:30", tmp.resolve("run-12:30").toString(), tmp + "/a:b/out"}) {
      IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> OutputDirs.check(conf, out));
      assertTrue(e.getMessage().startsWith("output directory '" + out + "': a name holding ':' cannot be written"), e.getMessage());
      assertTrue(e.getMessage().contains(out.replace(':', '-')), e.getMessage());
      assertFalse(e.getMessage().contains("URI"), e.getMessage());
    }
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> OutputDirs.check(conf, "nosuchfs:/out"));
    assertTrue(e.getMessage().contains("no file system serves 'nosuchfs:'"), e.getMessage());
    assertEquals(List.of(), names(tmp));
  }

  @Test
  void aParentThisUserCannotWriteIsRefusedNamingIt() throws Exception {
    org.junit.jupiter.api.Assumptions.assumeFalse("root".equals(System.getProperty("user.name")),
        "permissions do not bind root");
    Path ro = Files.createDirectory(tmp.resolve("ro"));
    Files.setPosixFilePermissions(ro, java.nio.file.attribute.PosixFilePermissions.fromString("r-xr-xr-x"));
    try {
      IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
          () -> OutputDirs.check(conf, hpath(ro.resolve("new").resolve("out"))));
      assertTrue(e.getMessage().contains(ro + " is not writable by this user"), e.getMessage());
    } finally {
      Files.setPosixFilePermissions(ro, java.nio.file.attribute.PosixFilePermissions.fromString("rwxr-xr-x"));
    }
  }

  @Test
  void publishingAfterTheClaimClosedFails() throws Exception {
    Path out = tmp.resolve("out");
    OutputDirs.Claim c = OutputDirs.claim(conf, hpath(out));
    c.close();
    assertThrows(java.io.IOException.class, c::publish);
    assertFalse(Files.exists(out));
  }

  @Test
  void faultsAreRecognisedThroughCauses() {
    Throwable oom = new RuntimeException("wrapped", new OutOfMemoryError("Java heap space"));
    String line = Faults.describe("map task for bricks 12-15", oom, "use --scale", "free space");
    assertTrue(line.startsWith("map task for bricks 12-15 ran out of memory (heap ") && line.contains("): Java heap space; use --scale"),
        line);
    Throwable disk = org.apache.hadoop.fs.FsErrors.diskFull();
    assertEquals("import ran out of disk space: No space left on device; free space",
        Faults.describe("import", disk, "more heap", "free space"));
    assertEquals(null, Faults.describe("x", new java.io.IOException("bad header"), "a", "b"), "other faults keep their own message");
    assertEquals("1 GiB", Faults.bytes(1L << 30));
    assertEquals("1.5 GiB", Faults.bytes(3L << 29));
  }
}
