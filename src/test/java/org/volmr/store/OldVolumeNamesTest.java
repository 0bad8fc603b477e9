package org.volmr.store;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.local.LocalRenderer;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Volumes imported before the store layer existed name their bricks' value class
 * {@code org.volmr.mapreduce.SubVolumeValue} in bricks.seq's header. Such a file (made here by
 * rewriting a fresh import's header to the old name and shifting volume.json's offsets by the
 * longer name, and without the cell ranges file, which came later) reads and renders exactly as the
 * fresh one.
 */
class OldVolumeNamesTest {
  static final String NEW = "org.volmr.store.BrickRecord";
  static final String OLD = "org.volmr.mapreduce.SubVolumeValue";

  @TempDir
  Path tmp;

  @Test
  void aVolumeNamingTheOldValueClassRendersAsBefore() throws Exception {
    ClAssume.openClAvailable();
    Configuration conf = CliRunner.localConf(tmp);
    Path nrrd = tmp.resolve("v.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "20,18,16", "--out", nrrd.toString()).ok();
    Path fresh = tmp.resolve("fresh");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", fresh.toString()).ok();
    Path old = tmp.resolve("old");
    Files.createDirectories(old);

    byte[] seq = Files.readAllBytes(fresh.resolve(VolumeMeta.BRICKS_FILE));
    // header: "SEQ", version, key class (vint length + bytes), value class (vint length + bytes), ...
    int keyLen = seq[4];
    int at = 5 + keyLen;
    assertEquals(NEW.length(), seq[at], "value class name length");
    assertEquals(NEW, new String(seq, at + 1, NEW.length(), StandardCharsets.UTF_8));
    byte[] name = OLD.getBytes(StandardCharsets.UTF_8);
    int shift = name.length - NEW.length();
    byte[] out = new byte[seq.length + shift];
    System.arraycopy(seq, 0, out, 0, at);
    out[at] = (byte) name.length;
    System.arraycopy(name, 0, out, at + 1, name.length);
    System.arraycopy(seq, at + 1 + NEW.length(), out, at + 1 + name.length, seq.length - at - 1 - NEW.length());
    Files.write(old.resolve(VolumeMeta.BRICKS_FILE), out);

    VolumeMeta meta = VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(fresh.toUri()));
    for (BrickInfo b : meta.bricks) {
      b.offset += shift;
    }
    // nor did such volumes store cell ranges beside the bricks: renderers compute them
    meta.cellsFile = null;
    VolumeStore.writeMeta(conf, new org.apache.hadoop.fs.Path(old.toUri()), meta);
    assertTrue(new String(Files.readAllBytes(old.resolve(VolumeMeta.BRICKS_FILE)), 0, 80, StandardCharsets.ISO_8859_1)
        .contains(OLD), "the old name is in the header");

    SceneSpec s = new SceneSpec();
    s.view = "30,20";
    s.projection = "dvr";
    float[] a = new LocalRenderer(conf, new org.apache.hadoop.fs.Path(fresh.toUri())).renderFrame(s.build(), 0, 16).raw;
    float[] b = new LocalRenderer(conf, new org.apache.hadoop.fs.Path(old.toUri())).renderFrame(s.build(), 0, 16).raw;
    assertArrayEquals(a, b, "the old-named volume renders as the fresh one");
    CliRunner.run(conf, "render", old.toString(), "--projection", "mip", "--out", tmp.resolve("job").toString()).ok();
    assertTrue(Files.exists(tmp.resolve("job").resolve("_SUCCESS")), "the job reads it too");
  }
}
