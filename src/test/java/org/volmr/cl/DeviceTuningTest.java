package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayOutputStream;
import java.io.PrintStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;
import java.util.stream.Stream;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.config.ConfigKey;
import org.volmr.render.KernelSpec;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.testutil.ClAssume;

/**
 * The per-device tuning: its cache file (round trip, damage), the calibration's choice (with
 * injected timings, so nothing here depends on how fast this machine is), keys that override it,
 * the job's choice that its tasks take, and the render summary's line. One test runs a real
 * calibration, where the cache file is damaged.
 */
class DeviceTuningTest {
  @TempDir
  Path tmp;

  private static DeviceTuning tuning(int packet, int tile, DeviceTuning.Source s) {
    return tuning(packet, tile, 8, s);
  }

  private static DeviceTuning tuning(int packet, int tile, int block, DeviceTuning.Source s) {
    return tuning(packet, tile, block, true, s);
  }

  private static DeviceTuning tuning(int packet, int tile, int block, boolean prefetch, DeviceTuning.Source s) {
    return tuning(packet, tile, block, prefetch, true, s);
  }

  private static DeviceTuning tuning(int packet, int tile, int block, boolean prefetch, boolean boundPass, DeviceTuning.Source s) {
    return new DeviceTuning(packet, tile, block, prefetch, boundPass, s, "pthread-test-cpu", "2026-12-24", 1234,
        "16:2.00ms 8:1.00ms", "0:3.00ms 8:4.00ms 16:5.00ms", "4:2.00ms 8:1.50ms", "0:9.00ms 1:8.00ms", "0:5.00ms 1:4.00ms");
  }

  @Test
  void cacheRoundTrip() throws Exception {
    TuningCache cache = new TuningCache(tmp.resolve("tuning"));
    assertNull(cache.read("abc").tuning(), "nothing cached yet");
    assertNull(cache.read("abc").damage(), "a missing entry is not a damaged one");
    assertTrue(cache.write("abc", tuning(8, 16, DeviceTuning.Source.CALIBRATED)));
    TuningCache.Read r = cache.read("abc");
    assertNull(r.damage());
    DeviceTuning t = r.tuning();
    assertEquals(8, t.packet);
    assertEquals(16, t.tile);
    assertEquals(8, t.skipBlock);
    assertEquals("4:2.00ms 8:1.50ms", t.skipTimes);
    assertTrue(t.prefetch);
    assertEquals("0:9.00ms 1:8.00ms", t.prefetchTimes);
    assertEquals(true, t.boundPass, "the bound pass reads back on");
    assertEquals("0:5.00ms 1:4.00ms", t.boundPassTimes);
    assertEquals(DeviceTuning.Source.CACHED, t.source, "read back, it is a cached choice");
    TuningCache other = new TuningCache(tmp.resolve("other"));
    assertTrue(other.write("off", tuning(8, 16, 8, false, DeviceTuning.Source.CALIBRATED)));
    assertEquals(false, other.read("off").tuning().prefetch, "prefetch off reads back off");
    assertTrue(other.write("one", tuning(8, 16, 8, false, false, DeviceTuning.Source.CALIBRATED)));
    assertEquals(false, other.read("one").tuning().boundPass, "one pass reads back as one pass");
    assertEquals("pthread-test-cpu", t.device);
    assertEquals("2026-12-24", t.date);
    assertEquals(1234, t.millis);
    assertEquals("16:2.00ms 8:1.00ms", t.packetTimes);
    try (Stream<Path> files = Files.list(cache.dir())) {
      assertEquals(List.of(cache.entry("abc")), files.toList(), "one file, no temporary left behind");
    }
    assertTrue(Files.readString(cache.entry("abc")).startsWith("#" + TuningCache.FORMAT + "\n"));
    assertNull(cache.read("other").tuning(), "another device's identity finds nothing");
  }

  @Test
  void damagedEntriesReadAsDamagedNeverAsAChoice() throws Exception {
    TuningCache cache = new TuningCache(tmp);
    cache.write("id", tuning(16, 8, DeviceTuning.Source.CALIBRATED));
    String good = Files.readString(cache.entry("id"));
    Map<String, String> bad = new HashMap<>();
    bad.put("empty", "");
    bad.put("binary", "\u0000\u0001\u00ff garbage");
    bad.put("truncated", good.substring(0, good.indexOf("packet")));
    bad.put("packet 12", good.replaceAll("(?m)^packet=.*$", "packet=12"));
    bad.put("tile x", good.replaceAll("(?m)^tile=.*$", "tile=x"));
    bad.put("skip block 5", good.replaceAll("(?m)^skip-block=.*$", "skip-block=5"));
    bad.put("prefetch maybe", good.replaceAll("(?m)^prefetch=.*$", "prefetch=maybe"));
    bad.put("no prefetch", good.replaceAll("(?m)^prefetch=.*\n", ""));
    bad.put("bound pass maybe", good.replaceAll("(?m)^bound-pass=.*$", "bound-pass=maybe"));
    bad.put("no bound pass", good.replaceAll("(?m)^bound-pass=.*\n", ""));
    bad.put("another identity", good.replaceAll("(?m)^identity=.*$", "identity=someone-else"));
    bad.put("no format line", good.substring(good.indexOf('\n') + 1));
    for (Map.Entry<String, String> e : bad.entrySet()) {
      Files.writeString(cache.entry("id"), e.getValue(), StandardCharsets.ISO_8859_1);
      TuningCache.Read r = cache.read("id");
      assertNull(r.tuning(), e.getKey());
      assertNotNull(r.damage(), e.getKey());
      assertTrue(r.damage().contains(cache.entry("id").toString()), e.getKey() + ": names the file: " + r.damage());
    }
    Files.delete(cache.entry("id"));
    Files.createDirectory(cache.entry("id")); // unreadable as a file
    assertNotNull(cache.read("id").damage());
  }

  @Test
  void anUnwritableDirectoryOnlyCostsTheCalibration() throws Exception {
    Path file = tmp.resolve("a-file");
    Files.writeString(file, "not a directory");
    assertEquals(false, new TuningCache(file.resolve("tuning")).write("id", tuning(8, 0, DeviceTuning.Source.CALIBRATED)));
  }

  @Test
  void theCalibrationPicksTheFasterAlternative() throws Exception {
    Map<Integer, Double> seconds = Map.of(16, 0.004, 8, 0.003);
    List<Integer> calls = new ArrayList<>();
    Calibration.Choice c = Calibration.choose(new int[] {16, 8}, w -> {
      calls.add(w);
      // one slow outlier per alternative, as a loaded machine gives: the median ignores it
      return calls.size() == 4 && w == 8 ? 1.0 : seconds.get(w);
    }, 10);
    assertEquals(8, c.winner());
    assertArrayEquals(new double[] {0.004, 0.003}, c.medians(), 1e-12);
    assertEquals(2 * (1 + Calibration.MAX_REPS), calls.size(), "one untimed render each, then every round (within budget)");
    Calibration.Choice slower = Calibration.choose(new int[] {16, 8}, w -> w == 16 ? 0.001 : 0.002, 10);
    assertEquals(16, slower.winner());
    Calibration.Choice tie = Calibration.choose(new int[] {0, 8, 16}, w -> 0.002, 10);
    assertEquals(0, tie.winner(), "on a tie the first (fixed) alternative stays");
    Calibration.Choice close = Calibration.choose(new int[] {0, 8, 16}, w -> w == 0 ? 0.00204 : w == 8 ? 0.00202 : 0.002, 10);
    assertEquals(0, close.winner(), "within the margin the first (fixed) alternative stays");
    Calibration.Choice clear = Calibration.choose(new int[] {0, 8, 16}, w -> w == 0 ? 0.0022 : w == 8 ? 0.00202 : 0.002, 10);
    assertEquals(16, clear.winner(), "beyond the margin the fastest wins");
  }

  @Test
  void theCalibrationIsBoundedByItsBudget() throws Exception {
    int[] calls = {0};
    Calibration.choose(new int[] {0, 8, 16}, w -> {
      calls[0]++;
      return 0.5;
    }, 0.6);
    assertEquals(3 * (1 + Calibration.MIN_REPS), calls[0], "past the budget, the fewest rounds");
  }

  @Test
  void aChoiceNotBegunWithinTheLimitKeepsItsFixedAlternative() throws Exception {
    long past = System.nanoTime() - (long) ((Calibration.LIMIT_SECONDS + 1) * 1e9);
    int[] runs = {0};
    Calibration.Measure m = () -> {
      runs[0]++;
      return Calibration.choose(new int[] {0, 8, 16}, w -> w == 16 ? 0.001 : 0.002, 10);
    };
    Calibration.Choice late = Calibration.within(past, new int[] {0, 8, 16}, m);
    assertEquals(0, runs[0], "nothing rendered past the limit");
    assertEquals(0, late.winner());
    assertTrue(late.toString().startsWith("not measured"), late.toString());
    assertEquals(16, Calibration.within(System.nanoTime(), new int[] {0, 8, 16}, m).winner(), "within it, measured");
    assertEquals(1, runs[0]);
  }

  @Test
  void explicitKeysWinOverTheTuning() {
    ClAssume.openClAvailable();
    ClContext cl = ClContext.shared("", "auto");
    org.junit.jupiter.api.Assumptions.assumeTrue(cl.isCpu(), "packet choices are those of a CPU device; this one is " + cl.label());
    DeviceTuning t = tuning(8, 16, 8, DeviceTuning.Source.CACHED);
    KernelSpec mip = spec(Projection.MIP, Interpolation.TRILINEAR);
    KernelSpec dvr = spec(Projection.DVR, Interpolation.TRILINEAR);
    KernelSpec iso = spec(Projection.ISO, Interpolation.TRILINEAR);
    int auto = ClKeys.PACKET_AUTO;
    int tileAuto = ClKeys.TILE_AUTO;
    int blockAuto = ClKeys.SKIP_BLOCK_AUTO;
    int pf = 1; // t prefetches
    int bp = 1; // and takes MIP's bound pass first (the fixed choice, 0, skips in one pass)
    // every key auto: the tuned width and skip block; the tuned tile only where there is no packet kernel
    assertArrayEquals(new int[] {8, 0, 8, pf, bp}, kernels(cl, auto, tileAuto, blockAuto, t).choices(mip));
    assertArrayEquals(new int[] {ClKeys.PACKET_CPU, 0, 8, pf, bp}, kernels(cl, auto, tileAuto, blockAuto, t).choices(dvr),
        "DVR keeps the fixed width");
    assertArrayEquals(new int[] {8, 16, 8, pf, bp}, kernels(cl, auto, tileAuto, blockAuto, t).choices(iso));
    // the keys set
    assertArrayEquals(new int[] {16, 0, 8, pf, bp}, kernels(cl, 16, tileAuto, blockAuto, t).choices(mip));
    assertArrayEquals(new int[] {0, 16, 8, pf, bp}, kernels(cl, 0, tileAuto, blockAuto, t).choices(mip), "no packets: the tuned tile");
    assertArrayEquals(new int[] {8, 8, 8, pf, bp}, kernels(cl, auto, 8, blockAuto, t).choices(mip), "a tile set takes packets away, as always");
    assertArrayEquals(new int[] {8, 0, 8, pf, bp}, kernels(cl, auto, 0, blockAuto, t).choices(iso));
    assertArrayEquals(new int[] {8, 0, 4, pf, bp}, kernels(cl, auto, tileAuto, 4, t).choices(mip));
    // no tuning: the fixed choices (no prefetch, one pass)
    assertArrayEquals(new int[] {auto, 0, 4, 0, 0}, kernels(cl, auto, tileAuto, blockAuto, null).choices(mip));
    assertArrayEquals(new int[] {auto, 0, 4, 0, 0}, kernels(cl, auto, tileAuto, blockAuto, null).choices(iso));
    // the prefetch: the tuning's at auto, the key's where set, none without a tuning
    assertArrayEquals(new int[] {8, 0, 8, 0, bp}, kernels(cl, auto, tileAuto, blockAuto, tuning(8, 16, 8, false,
        DeviceTuning.Source.CACHED)).choices(mip));
    assertArrayEquals(new int[] {8, 0, 8, 0, bp}, kernels(cl, auto, tileAuto, blockAuto, t).prefetch(false).choices(mip));
    assertArrayEquals(new int[] {auto, 0, 4, 1, 0}, kernels(cl, auto, tileAuto, blockAuto, null).prefetch(true).choices(mip));
    // the bound pass: the tuning's at auto, the key's where set, one pass without a tuning
    assertArrayEquals(new int[] {8, 0, 8, pf, 0}, kernels(cl, auto, tileAuto, blockAuto, tuning(8, 16, 8, true, false,
        DeviceTuning.Source.CACHED)).choices(mip));
    assertArrayEquals(new int[] {8, 0, 8, pf, 0}, kernels(cl, auto, tileAuto, blockAuto, t).boundPass(false).choices(mip));
    assertArrayEquals(new int[] {auto, 0, 4, 0, 1}, kernels(cl, auto, tileAuto, blockAuto, null).boundPass(true).choices(mip));
  }

  @Test
  void tasksTakeTheJobsChoiceForTheirDeviceAndNeverCalibrate() {
    ClAssume.openClAvailable();
    ClContext cl = ClContext.shared("", "auto");
    String id = DeviceTuning.identity(cl);
    Map<String, String> conf = new HashMap<>();
    conf.put(ClKeys.TUNING_DIR.key(), tmp.toString());
    conf.put(ClKeys.TUNING.key(), "true");
    conf.put(ClKeys.TUNING_CHOSEN.key(), tuning(8, 16, DeviceTuning.Source.CALIBRATED).encode(id));
    DeviceTuning t = DeviceTuning.forDevice(conf::get, cl, false);
    assertEquals(8, t.packet);
    assertEquals(16, t.tile);
    assertEquals(DeviceTuning.Source.CALIBRATED, t.source);
    // another device's choice does not apply; without a cache entry a task takes the fixed choices
    conf.put(ClKeys.TUNING_CHOSEN.key(), tuning(8, 16, DeviceTuning.Source.CALIBRATED).encode("another device"));
    DeviceTuning fixed = DeviceTuning.forDevice(conf::get, cl, false);
    assertEquals(DeviceTuning.Source.FIXED, fixed.source);
    assertEquals(cl.isCpu() ? ClKeys.PACKET_CPU : 0, fixed.packet);
    assertEquals(0, fixed.tile);
    assertTrue(fixed.reason.contains(tmp.toString()), fixed.reason);
    try (Stream<Path> files = Files.list(tmp)) {
      assertEquals(0, files.count(), "a task writes nothing");
    } catch (java.io.IOException e) {
      throw new AssertionError(e);
    }
    // a cached entry is what it takes
    new TuningCache(tmp).write(id, tuning(8, 8, DeviceTuning.Source.CALIBRATED));
    DeviceTuning.forget();
    DeviceTuning cached = DeviceTuning.forDevice(conf::get, cl, false);
    assertEquals(DeviceTuning.Source.CACHED, cached.source);
    assertEquals(8, cached.tile);
    conf.put(ClKeys.TUNING.key(), "false");
    assertEquals(DeviceTuning.Source.FIXED, DeviceTuning.forDevice(conf::get, cl, true).source, "tuning off");
    DeviceTuning.forget();
  }

  /** A damaged cache file: one warning line naming it, a calibration, and a good entry in its place. */
  @Test
  void aDamagedCacheIsCalibratedAgainWithOneWarning() throws Exception {
    ClAssume.openClAvailable();
    ClContext cl = ClContext.shared("", "auto");
    String id = DeviceTuning.identity(cl);
    TuningCache cache = new TuningCache(tmp);
    Files.writeString(cache.entry(id), "#" + TuningCache.FORMAT + "\npacket=banana\n");
    Map<String, String> conf = Map.of(ClKeys.TUNING_DIR.key(), tmp.toString(), ClKeys.TUNING.key(), "true");
    DeviceTuning.forget();
    ByteArrayOutputStream err = new ByteArrayOutputStream();
    PrintStream was = System.err;
    DeviceTuning t;
    double cpuSeconds;
    System.setErr(new PrintStream(err, true, StandardCharsets.UTF_8));
    com.sun.management.OperatingSystemMXBean os =
        (com.sun.management.OperatingSystemMXBean) java.lang.management.ManagementFactory.getOperatingSystemMXBean();
    long cpu0 = os.getProcessCpuTime();
    try {
      t = DeviceTuning.forDevice(conf::get, cl, true);
    } finally {
      cpuSeconds = (os.getProcessCpuTime() - cpu0) / 1e9;
      System.setErr(was);
      DeviceTuning.forget();
    }
    String lines = err.toString(StandardCharsets.UTF_8);
    assertEquals(1, lines.lines().count(), lines);
    assertTrue(lines.startsWith("volmr: warning: " + cache.entry(id)) && lines.contains("calibrating the device again"), lines);
    assertEquals(DeviceTuning.Source.CALIBRATED, t.source);
    assertTrue(cl.isCpu() ? t.packet == 8 || t.packet == 16 : t.packet == 0, t.toString());
    assertTrue(t.tile == 0 || t.tile == 8 || t.tile == 16, t.toString());
    TuningCache.Read again = cache.read(id);
    assertNull(again.damage());
    assertEquals(t.packet, again.tuning().packet);
    assertEquals(t.tile, again.tuning().tile);
    System.out.println("calibration of " + cl.deviceName() + " (" + String.format(java.util.Locale.ROOT, "%.2f", cpuSeconds)
        + " s of process CPU time): " + t + "; packets " + t.packetTimes + "; tiles " + t.tileTimes + "; skip blocks " + t.skipTimes + "; prefetch " + t.prefetchTimes + "; bound pass " + t.boundPassTimes);
  }

  @Test
  void theSummarySaysWhatWasChosenAndWhence() {
    String cached = tuning(8, 16, 8, DeviceTuning.Source.CACHED).encode("id");
    String key = ClKeys.TUNING_CHOSEN.key();
    assertEquals("tuning: packet 8 (DVR 16), work-group tile 16 where one ray per work-item, skip test per 8 samples, "
        + "MIP bound pass first, prefetch on (calibrated 2026-12-24 on pthread-test-cpu, cached)", DeviceTuning.summary(lookup(key, cached)));
    String now = tuning(16, 0, 4, false, DeviceTuning.Source.CALIBRATED).encode("id");
    assertEquals("tuning: packet 16, work-group tile 0 (1D) where one ray per work-item, skip test per 4 samples, MIP bound pass first, prefetch off "
        + "(calibrated now on pthread-test-cpu in 1.23 s, kept for later runs)", DeviceTuning.summary(lookup(key, now)));
    assertEquals("tuning: packet 16 (set by volmr.cl.packet), work-group tile 16 where one ray per work-item, skip test per 8 "
        + "samples, MIP bound pass first, prefetch on (calibrated 2026-12-24 on pthread-test-cpu, cached)",
        DeviceTuning.summary(lookup(key, cached, ClKeys.PACKET.key(), "16")));
    assertEquals("tuning: packet 0 (set by volmr.cl.packet), work-group tile 8 (set by volmr.cl.work-group.tile), skip test per "
        + "4 samples (set by volmr.cl.packet-skip.block), MIP in one pass (set by volmr.cl.packet-skip.bound-pass), "
        + "prefetch off (set by volmr.cl.packet.prefetch)",
        DeviceTuning.summary(lookup(key, cached, ClKeys.PACKET.key(), "0", ClKeys.WORK_GROUP_TILE.key(), "8",
            ClKeys.PACKET_SKIP_BLOCK.key(), "4", ClKeys.PACKET_PREFETCH.key(), "false", ClKeys.PACKET_SKIP_BOUND_PASS.key(),
            "false")));
    assertEquals("tuning: packet 0 (set by volmr.cl.packet), work-group tile 8 (set by volmr.cl.work-group.tile), skip test per "
        + "4 samples (set by volmr.cl.packet-skip.block), MIP bound pass first, prefetch on (calibrated 2026-12-24 on "
        + "pthread-test-cpu, cached)",
        DeviceTuning.summary(lookup(key, cached, ClKeys.PACKET.key(), "0", ClKeys.WORK_GROUP_TILE.key(), "8",
            ClKeys.PACKET_SKIP_BLOCK.key(), "4")), "the prefetch at auto: the tuning's");
    assertEquals("tuning: packet auto, work-group tile auto, skip test per auto samples, MIP bound pass auto, prefetch auto: "
        + "each map task's device, "
        + "from its node's calibration where one is cached, else fixed", DeviceTuning.summary(lookup()));
  }

  @Test
  void theTuningKeysTakeTheirDefaultFromASystemProperty() {
    String was = System.getProperty(ClKeys.TUNING.key());
    try {
      System.setProperty(ClKeys.TUNING.key(), "false");
      assertEquals(false, ClKeys.TUNING.getBoolean(DeviceTuning.withSystemDefaults(lookup())));
      assertEquals(true, ClKeys.TUNING.getBoolean(DeviceTuning.withSystemDefaults(lookup(ClKeys.TUNING.key(), "true"))),
          "the configuration wins");
    } finally {
      if (was == null) {
        System.clearProperty(ClKeys.TUNING.key());
      } else {
        System.setProperty(ClKeys.TUNING.key(), was);
      }
    }
  }

  @Test
  void badWorkGroupTilesAndSkipBlocksNameTheKey() {
    assertEquals(ClKeys.TILE_AUTO, ClKeys.workGroupTile(lookup()));
    assertEquals(8, ClKeys.workGroupTile(lookup(ClKeys.WORK_GROUP_TILE.key(), "8")));
    IllegalArgumentException e = org.junit.jupiter.api.Assertions.assertThrows(IllegalArgumentException.class,
        () -> ClKeys.workGroupTile(lookup(ClKeys.WORK_GROUP_TILE.key(), "big")));
    assertTrue(e.getMessage().contains(ClKeys.WORK_GROUP_TILE.key()), e.getMessage());
    assertEquals(ClKeys.SKIP_BLOCK_AUTO, ClKeys.packetSkipBlock(lookup()));
    assertEquals(8, ClKeys.packetSkipBlock(lookup(ClKeys.PACKET_SKIP_BLOCK.key(), "8")));
    IllegalArgumentException b = org.junit.jupiter.api.Assertions.assertThrows(IllegalArgumentException.class,
        () -> ClKeys.packetSkipBlock(lookup(ClKeys.PACKET_SKIP_BLOCK.key(), "6")));
    assertTrue(b.getMessage().contains(ClKeys.PACKET_SKIP_BLOCK.key()) && b.getMessage().contains("'6'"), b.getMessage());
    assertNull(ClKeys.packetPrefetch(lookup()), "auto by default");
    assertEquals(Boolean.TRUE, ClKeys.packetPrefetch(lookup(ClKeys.PACKET_PREFETCH.key(), "true")));
    assertEquals(Boolean.FALSE, ClKeys.packetPrefetch(lookup(ClKeys.PACKET_PREFETCH.key(), "FALSE")));
    IllegalArgumentException f = org.junit.jupiter.api.Assertions.assertThrows(IllegalArgumentException.class,
        () -> ClKeys.packetPrefetch(lookup(ClKeys.PACKET_PREFETCH.key(), "sometimes")));
    assertTrue(f.getMessage().contains(ClKeys.PACKET_PREFETCH.key()) && f.getMessage().contains("'sometimes'"), f.getMessage());
  }

  private static ConfigKey.Lookup lookup(String... kv) {
    Map<String, String> m = new HashMap<>();
    for (int i = 0; i < kv.length; i += 2) {
      m.put(kv[i], kv[i + 1]);
    }
    return m::get;
  }

  private static ClKernels kernels(ClContext cl, int packet, int tile, int block, DeviceTuning t) {
    return new ClKernels(cl, true, true, 0, tile, true, packet).tuning(t).skipBlock(block);
  }

  private static KernelSpec spec(Projection p, Interpolation i) {
    return new KernelSpec(p, i, null, 1, 1, 1, false, 0, new double[] {1, 1, 1}, false, 1, false, 1);
  }

  @Test
  void aDecodedChoiceIsTheSameChoice() {
    DeviceTuning t = tuning(8, 16, DeviceTuning.Source.CALIBRATED);
    DeviceTuning back = DeviceTuning.decode(t.encode("id"), "id");
    assertEquals(t.toString(), back.toString());
    assertNull(DeviceTuning.decode("not base64 %%%", "id"));
    assertNull(DeviceTuning.decode(t.encode("id"), "other"));
    assertSame(DeviceTuning.Source.CALIBRATED, DeviceTuning.decode(t.encode("id"), null).source);
  }
}
