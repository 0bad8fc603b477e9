package org.volmr.store;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.File;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.concurrent.TimeUnit;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Corrupt;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * Every byte of bricks.seq is checked before anything is allocated for it: a corrupt record
 * length, key length or offset fails at once naming the file and the brick (not a bare
 * EOFException after Hadoop allocated what the length said), and a byte that Hadoop's own
 * {@code .crc} catches first is reported naming the brick too.
 */
class CorruptBricksTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path good;
  static VolumeMeta meta;
  static int copies;

  @BeforeAll
  static void importOne() throws Exception {
    conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("v.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "20,18,16", "--out", nrrd.toString()).ok();
    good = tmp.resolve("good");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", good.toString()).ok();
    meta = VolumeStore.readMeta(conf, hpath(good));
  }

  static org.apache.hadoop.fs.Path hpath(Path p) {
    return new org.apache.hadoop.fs.Path(p.toUri());
  }

  static Path copy() throws Exception {
    Path c = tmp.resolve("copy-" + copies++);
    Files.createDirectories(c);
    try (java.util.stream.Stream<Path> files = Files.list(good)) {
      for (Path f : (Iterable<Path>) files::iterator) {
        Files.copy(f, c.resolve(f.getFileName()));
      }
    }
    return c;
  }

  static VolumeFormatException readFails(Path dir, int brick) throws Exception {
    try (BrickReader r = new BrickReader(conf, hpath(dir), meta)) {
      return assertThrows(VolumeFormatException.class, () -> r.read(brick));
    }
  }

  @Test
  void corruptRecordLengthNamesBrickOffsetAndGeometry() throws Exception {
    BrickInfo b = meta.bricks.get(5);
    Path dir = copy();
    Corrupt.setRecordLength(dir, meta, b, 2_147_483_000);
    String m = readFails(dir, 5).getMessage();
    int[] s = b.storedSize;
    String geometry = s[0] + "x" + s[1] + "x" + s[2] + " uint8 = " + (s[0] * s[1] * s[2]) + " bytes";
    assertTrue(m.contains(VolumeMeta.BRICKS_FILE + ": brick 5 (offset " + b.offset + ") is corrupt: record length 2147483000"), m);
    assertTrue(m.contains(geometry), m);
    // a length just one byte off is caught as well, and the neighbours still read
    Corrupt.setRecordLength(dir, meta, b, (int) (b.length - 8) + 1);
    assertTrue(readFails(dir, 5).getMessage().contains("record length"));
    try (BrickReader r = new BrickReader(conf, hpath(dir), meta)) {
      assertEquals(4, r.read(4).index());
      assertEquals(6, r.read(6).index());
    }
  }

  @Test
  void offsetsBeyondTheFileAreRefusedBeforeSeeking() throws Exception {
    VolumeMeta m = meta.copy();
    BrickInfo last = m.bricks.get(m.bricks.size() - 1);
    last.offset += 1000;
    try (BrickReader r = new BrickReader(conf, hpath(good), m)) {
      VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> r.read(last.index));
      assertTrue(e.getMessage().contains("brick " + last.index + " (offset " + last.offset + ") lies outside the file"),
          e.getMessage());
    }
  }

  @Test
  void hadoopChecksumFailureNamesTheBrick() throws Exception {
    BrickInfo b = meta.bricks.get(3);
    Path dir = copy();
    Corrupt.flipByteKeepingCrc(dir.resolve(meta.bricksFile), b.offset + b.length / 2, 0x21);
    VolumeFormatException e = readFails(dir, 3);
    assertTrue(e.getMessage().startsWith(hpath(dir.resolve(meta.bricksFile)).toString() + ": brick 3 (offset " + b.offset
        + ") is corrupt: Hadoop's checksum"), e.getMessage());
    assertFalse(e.getMessage().contains("\n"), e.getMessage());
  }

  /** A corrupt class name in the file header (found by FuzzTest): one printable line, no Java class names. */
  @Test
  void corruptHeaderIsOnePrintableLine() throws Exception {
    Path dir = copy();
    byte[] seq = Files.readAllBytes(dir.resolve(meta.bricksFile));
    int at = new String(seq, StandardCharsets.ISO_8859_1).indexOf("BrickRecord") + 5;
    Corrupt.flipByteKeepingCrc(dir.resolve(meta.bricksFile), at, 0x80);
    Files.delete(dir.resolve("." + meta.bricksFile + ".crc"));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> new BrickReader(conf, hpath(dir), meta));
    String m = e.getMessage();
    assertTrue(m.endsWith(VolumeMeta.BRICKS_FILE + ": header is corrupt (not a readable bricks file: a class name recorded"
        + " in its header is damaged); import the volume again"), m);
    assertFalse(org.volmr.testutil.ErrorForm.LIBRARY.matcher(m).find() || m.chars().anyMatch(c -> c < 0x20 || c >= 0x7f), m);
  }

  /**
   * A huge corrupt length under a small heap: the reference command (no OpenCL) in a child JVM with
   * -Xmx64m exits 1 with one line naming the brick, where an unchecked read dies of an
   * OutOfMemoryError while SequenceFile.Reader grows its buffer to the length it read.
   */
  @Test
  void hugeLengthFailsClearlyInASmallHeap() throws Exception {
    BrickInfo b = meta.bricks.get(7);
    Path dir = copy();
    Corrupt.setRecordLength(dir, meta, b, 2_000_000_000);
    Path out = tmp.resolve("ref-out");
    List<String> cmd = new ArrayList<>();
    cmd.add(System.getProperty("java.home") + File.separator + "bin" + File.separator + "java");
    cmd.add("-Xmx64m");
    cmd.add("-cp");
    cmd.add(System.getProperty("java.class.path"));
    cmd.add("org.volmr.cli.VolmrTool");
    cmd.add("-Dfs.defaultFS=file:///");
    cmd.add("reference");
    cmd.add(dir.toString());
    cmd.add("--out");
    cmd.add(out.toString());
    Path errFile = tmp.resolve("child-err.txt");
    Process p = new ProcessBuilder(cmd).redirectOutput(tmp.resolve("child-out.txt").toFile())
        .redirectError(errFile.toFile()).start();
    assertTrue(p.waitFor(120, TimeUnit.SECONDS), "child JVM finished");
    String err = Files.readString(errFile, StandardCharsets.UTF_8);
    List<String> volmrLines = err.lines().filter(l -> l.startsWith("volmr")).toList();
    assertEquals(1, p.exitValue(), err);
    assertFalse(err.contains("OutOfMemoryError") || err.contains("\tat "), err);
    assertEquals(1, volmrLines.size(), err);
    assertTrue(volmrLines.get(0).contains("brick 7 (offset " + b.offset + ") is corrupt: record length 2000000000"), err);
    assertFalse(Files.exists(out.resolve("_SUCCESS")), "no output that looks complete");
  }
}
