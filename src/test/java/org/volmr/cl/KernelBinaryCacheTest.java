package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotEquals;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.Map;
import java.util.SplittableRandom;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.scene.Scene;
import org.volmr.store.BrickImporter;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.InProcessRender;
import org.volmr.testutil.Scenes;
import org.volmr.volume.DType;

/**
 * Compiled programs kept on disk: the key changes with each input that decides the code, entries
 * round-trip, a damaged entry reads as absent, writes leave no partial file, and on the device a
 * program loaded from its kept binary renders the same bits as one compiled from source, a damaged
 * entry is compiled anew and replaced, and the cache switched off writes nothing.
 */
class KernelBinaryCacheTest {
  @TempDir
  Path tmp;

  private static final List<String> ID = List.of("platform OpenCL 3.0 PoCL 5.0", "driver 5.0", "target x86_64 znver4");

  @Test
  void keyChangesWithSourceOptionsDeviceAndDriver() {
    String k = KernelBinaryCache.key("src", "-D A", "dev", ID);
    assertEquals(k, KernelBinaryCache.key("src", "-D A", "dev", ID));
    assertEquals(64, k.length());
    assertNotEquals(k, KernelBinaryCache.key("src ", "-D A", "dev", ID));
    assertNotEquals(k, KernelBinaryCache.key("src", "-D B", "dev", ID));
    assertNotEquals(k, KernelBinaryCache.key("src", "-D A", "dev2", ID));
    assertNotEquals(k, KernelBinaryCache.key("src", "-D A", "dev", List.of("platform OpenCL 3.0 PoCL 5.0", "driver 5.1",
        "target x86_64 znver4")));
    // the parts are length-prefixed: moving text from one to the next is another key
    assertNotEquals(KernelBinaryCache.key("ab", "c", "d", ID), KernelBinaryCache.key("a", "bc", "d", ID));
  }

  @Test
  void entriesRoundTripAndDamagedOnesReadAsAbsent() throws Exception {
    KernelBinaryCache c = new KernelBinaryCache(tmp.resolve("a").resolve("b"));
    assertNull(c.read("k"), "nothing kept yet");
    byte[] bin = new byte[1000];
    new SplittableRandom(3).nextBytes(bin);
    c.write("k", bin);
    assertArrayEquals(bin, c.read("k"));
    try (Stream<Path> files = Files.list(c.dir())) {
      assertEquals(List.of(c.entry("k")), files.toList(), "one entry, no temporary file left");
    }
    byte[] stored = Files.readAllBytes(c.entry("k"));
    byte[] flipped = stored.clone();
    flipped[flipped.length - 7] ^= 1;
    Files.write(c.entry("k"), flipped);
    assertNull(c.read("k"), "a changed byte of the binary");
    Files.write(c.entry("k"), java.util.Arrays.copyOf(stored, stored.length - 1));
    assertNull(c.read("k"), "a truncated entry");
    byte[] magic = stored.clone();
    magic[0] ^= 1;
    Files.write(c.entry("k"), magic);
    assertNull(c.read("k"), "another format");
    c.write("k", bin);
    assertArrayEquals(bin, c.read("k"), "rewritten over the damaged entry");
  }

  @Test
  void anUnwritableCacheIsIgnored() throws Exception {
    Path file = tmp.resolve("file");
    Files.writeString(file, "not a directory");
    KernelBinaryCache c = new KernelBinaryCache(file.resolve("kernels"));
    c.write("k", new byte[] {1, 2, 3});
    assertNull(c.read("k"));
    assertEquals("not a directory", Files.readString(file));
  }

  @Test
  void configChoosesTheDirectoryOrNone() {
    Map<String, String> m = new java.util.HashMap<>();
    m.put(ClKeys.BINARY_CACHE_DIR.key(), tmp.toString());
    assertEquals(tmp, KernelBinaryCache.of(m::get).dir());
    m.put(ClKeys.BINARY_CACHE.key(), "false");
    assertNull(KernelBinaryCache.of(m::get));
    m.clear();
    assertTrue(KernelBinaryCache.of(m::get).dir().endsWith(Path.of("volmr", "kernels")));
  }

  /** A fresh shared context per call: its platform match ("p", "po", ...) is another key, and every platform name here has a p. */
  private static int contexts;

  private Configuration conf(Path cache, boolean on) {
    Configuration conf = new Configuration();
    String platform = "portable computing language".substring(0, 1 + contexts++ % 8);
    conf.set(ClKeys.PLATFORM.key(), platform);
    conf.set(ClKeys.BINARY_CACHE_DIR.key(), cache.toString());
    conf.setBoolean(ClKeys.BINARY_CACHE.key(), on);
    return conf;
  }

  @Test
  void aProgramFromItsKeptBinaryRendersTheSameBits() throws Exception {
    ClAssume.openClAvailable();
    org.junit.jupiter.api.Assumptions.assumeTrue(ClContext.shared("", "auto").platformName().toLowerCase().contains("p"),
        "the fresh contexts match the platform by the letter p");
    int[] dims = {12, 10, 9};
    byte[] b = new byte[4 * dims[0] * dims[1] * dims[2]];
    SplittableRandom r = new SplittableRandom(28);
    for (int i = 0; i < b.length / 4; i++) {
      DType.FLOAT32.put(b, i, r.nextDouble());
    }
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("bricks").toUri());
    new BrickImporter(new Configuration()).importVolume(new ArraySource(dims, new double[] {1, 1, 1}, DType.FLOAT32, b),
        new int[] {8, 8, 8}, 2, dir);
    Scene scene = Scenes.spec("dvr", "trilinear", "orthographic", "30,20", 0.5, 16, 12).build();
    Path cache = tmp.resolve("cache");

    float[] fromSource = InProcessRender.render(conf(cache, false), dir, scene, 0, 16);
    assertFalse(Files.exists(cache), "the cache switched off writes nothing");

    Configuration first = conf(cache, true);
    float[] compiled = InProcessRender.render(first, dir, scene, 0, 16);
    List<Path> entries;
    try (Stream<Path> files = Files.list(cache)) {
      entries = files.sorted().toList();
    }
    assertFalse(entries.isEmpty(), "the compiled programs are kept");
    assertEquals(0, shared(first).programsLoaded());

    Configuration second = conf(cache, true);
    float[] loaded = InProcessRender.render(second, dir, scene, 0, 16);
    assertEquals(entries.size(), shared(second).programsLoaded(), "every program from its kept binary");
    assertArrayEquals(fromSource, compiled);
    assertArrayEquals(fromSource, loaded);

    // a damaged entry (valid framing, a binary the device refuses) is compiled anew and replaced
    KernelBinaryCache c = new KernelBinaryCache(cache);
    String key = entries.get(0).getFileName().toString().replace(".bin", "");
    byte[] good = c.read(key);
    assertNotNull(good);
    c.write(key, "not a program".getBytes(java.nio.charset.StandardCharsets.US_ASCII));
    Configuration third = conf(cache, true);
    float[] rebuilt = InProcessRender.render(third, dir, scene, 0, 16);
    assertArrayEquals(fromSource, rebuilt);
    assertEquals(entries.size() - 1, shared(third).programsLoaded(), "the damaged one compiled, the rest loaded");
    byte[] again = c.read(key);
    assertNotNull(again, "the damaged entry replaced");
    assertEquals(good.length, again.length);
  }

  private static ClContext shared(Configuration conf) {
    return ClContext.shared(ClKeys.PLATFORM.get(conf::get), ClKeys.deviceType(conf::get));
  }
}
