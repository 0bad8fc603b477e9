package org.volmr.testutil;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.io.InputStream;
import java.util.Arrays;
import java.util.TreeMap;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.LocatedFileStatus;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.fs.RemoteIterator;

/** Two render output directories compared file by file, by name and byte for byte (a faulty run against a clean one). */
public final class SameFiles {
  private SameFiles() {}

  /** Every file under {@code got} (checksum side files aside) is the file of that name under {@code want}, and none is missing. */
  public static void assertSameFiles(FileSystem fs, Path want, Path got) throws IOException {
    TreeMap<String, byte[]> a = files(fs, want);
    TreeMap<String, byte[]> b = files(fs, got);
    assertEquals(a.keySet(), b.keySet(), "files of " + got + " versus the clean run " + want);
    assertTrue(a.keySet().stream().anyMatch(n -> n.endsWith(".png")) && a.keySet().stream().anyMatch(n -> n.endsWith(".pfm")),
        "the clean run wrote a PNG and a PFM: " + a.keySet());
    for (String n : a.keySet()) {
      assertTrue(Arrays.equals(a.get(n), b.get(n)), n + " differs from the clean run's");
    }
  }

  private static TreeMap<String, byte[]> files(FileSystem fs, Path dir) throws IOException {
    TreeMap<String, byte[]> m = new TreeMap<>();
    RemoteIterator<LocatedFileStatus> it = fs.listFiles(dir, true);
    while (it.hasNext()) {
      Path p = it.next().getPath();
      String rel = dir.toUri().relativize(p.toUri()).getPath();
      if (rel.endsWith(".crc")) {
        continue;
      }
      try (InputStream in = fs.open(p)) {
        m.put(rel, in.readAllBytes());
      }
    }
    return m;
  }
}
