package org.volmr.cl;

import java.io.IOException;
import java.io.StringReader;
import java.io.StringWriter;
import java.nio.charset.StandardCharsets;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Base64;
import java.util.HashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.Properties;
import org.volmr.config.ConfigKey;
import org.volmr.render.KernelSpec;
import org.volmr.scene.Projection;

/**
 * The device-dependent choices {@link ClKeys#PACKET}, {@link ClKeys#WORK_GROUP_TILE},
 * {@link ClKeys#PACKET_SKIP_BLOCK}, {@link ClKeys#PACKET_SKIP_BOUND_PASS} and {@link ClKeys#PACKET_PREFETCH} leave at auto, chosen per device by {@link Calibration} the
 * first time a device is used and kept in a {@link TuningCache} per device, driver and kernel
 * source ({@link #identity}); an explicit key wins over it. Only alternatives that render the same
 * image bytes are calibrated ({@code TuningIdentityTest}, docs/design.md "Per-device tuning"): the
 * packet width of MIP, MinIP, average, sum and slice packets (DVR keeps {@link ClKeys#PACKET_CPU}:
 * with double positions its unit-thickness path is taken per packet, so its bits depend on the
 * width), the samples per cell test of packets that skip (exact either way), whether MIP and MinIP packets
 * that skip take every 8th sample first for a bound (the extreme of all samples either way), whether packets prefetch
 * the voxels of samples ahead (no value changes), and the 2D work-group
 * tile of the kernels that cast one ray per work-item (isosurfaces, cubic samples, the image
 * sampler, labels, and every kernel on a device without packets).
 *
 * <p>A job calibrates once, in its client, for the device the local runner's tasks use, and hands
 * the choice to them in the job configuration ({@link ClKeys#TUNING_CHOSEN}); a map task never
 * calibrates: without the client's choice for its device (a cluster) it takes its node's cached
 * choice, else the fixed one. A JVM resolves each device's tuning once.
 */
public final class DeviceTuning {
  /** Where a tuning came from. */
  public enum Source {
    /** Measured by this process. */
    CALIBRATED,
    /** Read from the tuning directory. */
    CACHED,
    /** The fixed choices: tuning off, or a task without a calibration for its device. */
    FIXED
  }

  /** The packet width auto takes for the calibrated projections: 8 or 16, 0 where the device takes no packets. */
  final int packet;
  /** The work-group tile auto takes for kernels of one ray per work-item: 0 (1D groups), 8 or 16. */
  final int tile;
  /** Samples per cell test of packets that skip: 4 or 8. */
  final int skipBlock;
  /** Whether packet kernels prefetch the voxels of samples ahead (CPU devices). */
  final boolean prefetch;
  /** Whether MIP and MinIP packets that skip take a bound pass of every 8th sample first (else one pass). */
  final boolean boundPass;
  final Source source;
  final String device;
  /** The day of the calibration (UTC, ISO), empty for fixed choices. */
  final String date;
  /** Milliseconds the calibration took. */
  final long millis;
  /** Each alternative's median render time, as measured (for the record; empty where not calibrated). */
  final String packetTimes;
  final String tileTimes;
  final String skipTimes;
  final String prefetchTimes;
  final String boundPassTimes;
  /** Why the choices are fixed (Source.FIXED), else empty. */
  final String reason;

  DeviceTuning(int packet, int tile, int skipBlock, boolean prefetch, boolean boundPass, Source source, String device, String date,
      long millis, String packetTimes, String tileTimes, String skipTimes, String prefetchTimes, String boundPassTimes) {
    this(packet, tile, skipBlock, prefetch, boundPass, source, device, date, millis, packetTimes, tileTimes, skipTimes, prefetchTimes,
        boundPassTimes, "");
  }

  private DeviceTuning(int packet, int tile, int skipBlock, boolean prefetch, boolean boundPass, Source source, String device,
      String date, long millis, String packetTimes, String tileTimes, String skipTimes, String prefetchTimes,
      String boundPassTimes, String reason) {
    this.packet = packet;
    this.tile = tile;
    this.skipBlock = skipBlock;
    this.prefetch = prefetch;
    this.boundPass = boundPass;
    this.skipTimes = skipTimes;
    this.prefetchTimes = prefetchTimes;
    this.boundPassTimes = boundPassTimes;
    this.source = source;
    this.device = device;
    this.date = date;
    this.millis = millis;
    this.packetTimes = packetTimes;
    this.tileTimes = tileTimes;
    this.reason = reason;
  }

  /**
   * The fixed choices for {@code cl}'s device ({@code why} they are used): packets of {@link ClKeys#PACKET_CPU} on CPU
   * devices, 1D work-groups, skip tests per 4 samples in one pass, no prefetch.
   */
  static DeviceTuning fixed(ClContext cl, String why) {
    return new DeviceTuning(cl.isCpu() ? ClKeys.PACKET_CPU : 0, 0, RaycastProgram.SKIP_BLOCK, false, false, Source.FIXED,
        cl.deviceName(), "", 0, "", "", "", "", "", why);
  }

  /** The same choices, from {@code s}. */
  DeviceTuning from(Source s) {
    return new DeviceTuning(packet, tile, skipBlock, prefetch, boundPass, s, device, date, millis, packetTimes, tileTimes,
        skipTimes, prefetchTimes, boundPassTimes, reason);
  }

  /** The packet width {@link ClKeys#PACKET_AUTO} takes for a kernel of {@code spec}: the calibrated one, but DVR's fixed one. */
  int autoPacket(KernelSpec spec) {
    if (spec.projection() == Projection.DVR) {
      return packet == 0 ? 0 : ClKeys.PACKET_CPU;
    }
    return packet;
  }

  /**
   * The name of {@code cl}'s entry in the tuning directory: the SHA-256 of the kernel source (after
   * its includes), the calibrated alternatives, the device's name, the platform's name and
   * {@link ClContext#compilerIdentity} (platform, driver and compiler versions), as the compiled
   * programs' cache names its entries ({@link KernelBinaryCache#key}).
   */
  static synchronized String identity(ClContext cl) {
    String known = IDENTITIES.get(cl);
    if (known != null) {
      return known;
    }
    List<String> who = new ArrayList<>();
    who.add("platform name " + cl.platformName());
    who.addAll(cl.compilerIdentity());
    String what = "device tuning: packets " + java.util.Arrays.toString(Calibration.PACKETS) + ", tiles "
        + java.util.Arrays.toString(Calibration.TILES) + ", skip blocks " + java.util.Arrays.toString(Calibration.SKIP_BLOCKS)
        + ", prefetch off/on on a brick of " + Calibration.PREFETCH_EDGE + ", bound pass off/on, brick " + Calibration.EDGE
        + ", image " + Calibration.IMAGE;
    String id = KernelBinaryCache.key(ClContext.loadKernel("raycast.cl"), what, cl.deviceName(), who);
    IDENTITIES.put(cl, id);
    return id;
  }

  /** Each context's {@link #identity}, once computed (the kernel source is read and hashed once per JVM). */
  private static final Map<ClContext, String> IDENTITIES = new java.util.WeakHashMap<>();

  /**
   * {@code conf} with the tuning keys' JVM system properties as their defaults (so a test run, or a
   * bench, can set them for every process it starts without a configuration file).
   */
  static ConfigKey.Lookup withSystemDefaults(ConfigKey.Lookup conf) {
    return k -> {
      String v = conf.get(k);
      if (v == null && (k.equals(ClKeys.TUNING.key()) || k.equals(ClKeys.TUNING_DIR.key()))) {
        v = System.getProperty(k);
      }
      return v;
    };
  }

  /** The tuning directory {@code conf} names ({@link ClKeys#TUNING_DIR}, else beside the compiled programs' directory). */
  static TuningCache cache(ConfigKey.Lookup conf) {
    String d = ClKeys.TUNING_DIR.get(withSystemDefaults(conf)).trim();
    return new TuningCache(d.isEmpty() ? KernelBinaryCache.userCacheDir("tuning") : Path.of(d));
  }

  /** Each device's tuning once resolved in this JVM, by identity and tuning directory. */
  private static final Map<String, DeviceTuning> RESOLVED = new HashMap<>();

  /**
   * The tuning for {@code cl}'s device under {@code conf}: the job client's choice where the
   * configuration carries one for this device, else (tuning on) the cached one, else, where
   * {@code mayCalibrate}, a calibration, kept for later processes; else the fixed choices. A
   * damaged cache entry is calibrated anew after one warning line on stderr.
   */
  public static synchronized DeviceTuning forDevice(ConfigKey.Lookup conf, ClContext cl, boolean mayCalibrate) {
    ConfigKey.Lookup c = withSystemDefaults(conf);
    String chosen = ClKeys.TUNING_CHOSEN.get(c);
    if (!chosen.isEmpty()) {
      DeviceTuning t = decode(chosen, identity(cl));
      if (t != null) {
        return t;
      }
    }
    if (!ClKeys.TUNING.getBoolean(c)) {
      return fixed(cl, ClKeys.TUNING.key() + " is false");
    }
    String id = identity(cl);
    TuningCache cache = cache(c);
    String memo = id + "\u0000" + cache.dir();
    DeviceTuning known = RESOLVED.get(memo);
    if (known != null) {
      return known;
    }
    TuningCache.Read r = cache.read(id);
    if (r.tuning() != null) {
      RESOLVED.put(memo, r.tuning());
      return r.tuning();
    }
    if (!mayCalibrate) {
      return fixed(cl, "no calibration of this device in " + cache.dir() + " yet");
    }
    if (r.damage() != null) {
      System.err.println("volmr: warning: " + r.damage() + ": calibrating the device again");
    }
    DeviceTuning t;
    try {
      t = Calibration.run(cl);
    } catch (ClException | IOException e) {
      // a device that cannot render the calibration's brick fails the render itself, with its own message
      return fixed(cl, "the calibration failed: " + e.getMessage());
    } catch (InterruptedException e) {
      Thread.currentThread().interrupt();
      return fixed(cl, "calibration interrupted");
    }
    cache.write(id, t);
    RESOLVED.put(memo, t.from(Source.CACHED));
    return t;
  }

  /** The tuning the configuration names for the device of {@code conf}'s platform and device type (see {@link #forDevice}). */
  public static DeviceTuning forConfig(ConfigKey.Lookup conf, boolean mayCalibrate) {
    ClContext cl = ClContext.shared(ClKeys.PLATFORM.get(conf), ClKeys.deviceType(conf));
    cl.binaryCache(KernelBinaryCache.of(conf));
    return forDevice(conf, cl, mayCalibrate);
  }

  /** For forgetting what this JVM resolved (tests of the cache). */
  static synchronized void forget() {
    RESOLVED.clear();
  }

  Properties toProperties() {
    Properties p = new Properties();
    p.setProperty("packet", Integer.toString(packet));
    p.setProperty("tile", Integer.toString(tile));
    p.setProperty("skip-block", Integer.toString(skipBlock));
    p.setProperty("prefetch", Boolean.toString(prefetch));
    p.setProperty("bound-pass", Boolean.toString(boundPass));
    p.setProperty("device", device);
    p.setProperty("calibrated", date);
    p.setProperty("calibration-ms", Long.toString(millis));
    p.setProperty("packet-medians", packetTimes);
    p.setProperty("tile-medians", tileTimes);
    p.setProperty("skip-block-medians", skipTimes);
    p.setProperty("prefetch-medians", prefetchTimes);
    p.setProperty("bound-pass-medians", boundPassTimes);
    if (source == Source.FIXED) {
      p.setProperty("fixed", reason);
    }
    return p;
  }

  /**
   * The tuning {@code p} holds, as read from {@code source}.
   *
   * @throws IllegalArgumentException naming the field that is missing or not one of its values
   */
  static DeviceTuning fromProperties(Properties p, Source source) {
    int packet = choice(p, "packet", 0, 8, 16);
    int tile = choice(p, "tile", Calibration.TILES);
    int block = choice(p, "skip-block", Calibration.SKIP_BLOCKS);
    boolean prefetch = choice(p, "prefetch", "false", "true").equals("true");
    boolean boundPass = choice(p, "bound-pass", "false", "true").equals("true");
    String device = field(p, "device");
    String date = field(p, "calibrated");
    long ms;
    try {
      ms = Long.parseLong(field(p, "calibration-ms"));
    } catch (NumberFormatException e) {
      throw new IllegalArgumentException("calibration-ms is not a number");
    }
    String fixed = p.getProperty("fixed");
    Source s = fixed != null ? Source.FIXED : source;
    return new DeviceTuning(packet, tile, block, prefetch, boundPass, s, device, date, ms, p.getProperty("packet-medians", ""),
        p.getProperty("tile-medians", ""), p.getProperty("skip-block-medians", ""), p.getProperty("prefetch-medians", ""),
        p.getProperty("bound-pass-medians", ""), fixed != null ? fixed : "");
  }

  private static String field(Properties p, String name) {
    String v = p.getProperty(name);
    if (v == null) {
      throw new IllegalArgumentException("no " + name);
    }
    return v;
  }

  private static String choice(Properties p, String name, String... allowed) {
    String v = field(p, name).trim();
    for (String a : allowed) {
      if (v.equals(a)) {
        return a;
      }
    }
    throw new IllegalArgumentException(name + " '" + v + "' is not one of " + java.util.Arrays.toString(allowed));
  }

  private static int choice(Properties p, String name, int... allowed) {
    String v = field(p, name).trim();
    for (int a : allowed) {
      if (v.equals(Integer.toString(a))) {
        return a;
      }
    }
    throw new IllegalArgumentException(name + " '" + v + "' is not one of " + java.util.Arrays.toString(allowed));
  }

  /** This tuning for the job configuration ({@link ClKeys#TUNING_CHOSEN}), bound to the device of {@code identity}. */
  String encode(String identity) {
    Properties p = toProperties();
    p.setProperty("identity", identity);
    p.setProperty("source", source.name());
    StringWriter w = new StringWriter();
    try {
      p.store(w, null);
    } catch (IOException e) {
      throw new IllegalStateException(e);
    }
    return Base64.getEncoder().encodeToString(w.toString().getBytes(StandardCharsets.UTF_8));
  }

  /** The tuning {@code encoded} carries (see {@link #encode}); null when it is for another device than {@code identity} (null: any) or unreadable. */
  static DeviceTuning decode(String encoded, String identity) {
    try {
      Properties p = new Properties();
      p.load(new StringReader(new String(Base64.getDecoder().decode(encoded.trim()), StandardCharsets.UTF_8)));
      if (identity != null && !identity.equals(p.getProperty("identity"))) {
        return null;
      }
      return fromProperties(p, Source.valueOf(field(p, "source")));
    } catch (IOException | IllegalArgumentException e) {
      return null;
    }
  }

  /**
   * The tuning of a job on the local runner, whose tasks share this process's device, encoded for
   * its configuration ({@link ClKeys#TUNING_CHOSEN}); calibrates where the cache has no choice for
   * the device yet. Null where OpenCL cannot be opened: the tasks report that.
   */
  public static String chooseForJob(ConfigKey.Lookup jobConf) {
    ClContext cl;
    try {
      cl = ClContext.shared(ClKeys.PLATFORM.get(jobConf), ClKeys.deviceType(jobConf));
    } catch (ClException e) {
      return null;
    }
    cl.binaryCache(KernelBinaryCache.of(jobConf));
    return forDevice(jobConf, cl, true).encode(identity(cl));
  }

  /**
   * One line for the render summary: the packet width and work-group tile the kernels take on the
   * job's device, and whence (set by a key, calibrated, cached or fixed); for a job whose client made
   * no choice (a cluster), that each task takes its own device's.
   */
  public static String summary(ConfigKey.Lookup jobConf) {
    String chosen = ClKeys.TUNING_CHOSEN.get(jobConf);
    DeviceTuning t = chosen.isEmpty() ? null : decode(chosen, null);
    int packetKey = ClKeys.packet(jobConf);
    int tileKey = ClKeys.workGroupTile(jobConf);
    int blockKey = ClKeys.packetSkipBlock(jobConf);
    Boolean prefetchKey = ClKeys.packetPrefetch(jobConf);
    Boolean boundKey = ClKeys.packetSkipBoundPass(jobConf);
    boolean anyAuto = packetKey == ClKeys.PACKET_AUTO || tileKey == ClKeys.TILE_AUTO || blockKey == ClKeys.SKIP_BLOCK_AUTO
        || prefetchKey == null || boundKey == null;
    List<String> parts = new ArrayList<>();
    parts.add(packetKey != ClKeys.PACKET_AUTO ? "packet " + packetKey + " (set by " + ClKeys.PACKET.key() + ")"
        : t == null ? "packet auto" : "packet " + t.packet + (t.packet != 0 && t.packet != ClKeys.PACKET_CPU ? " (DVR " + ClKeys.PACKET_CPU + ")" : ""));
    parts.add(tileKey != ClKeys.TILE_AUTO ? "work-group tile " + tileKey + " (set by " + ClKeys.WORK_GROUP_TILE.key() + ")"
        : t == null ? "work-group tile auto" : "work-group tile " + t.tile + (t.tile == 0 ? " (1D)" : "") + " where one ray per work-item");
    parts.add(blockKey != ClKeys.SKIP_BLOCK_AUTO ? "skip test per " + blockKey + " samples (set by " + ClKeys.PACKET_SKIP_BLOCK.key() + ")"
        : t == null ? "skip test per auto samples" : "skip test per " + t.skipBlock + " samples");
    parts.add(boundKey != null ? boundPassWords(boundKey) + " (set by " + ClKeys.PACKET_SKIP_BOUND_PASS.key() + ")"
        : t == null ? "MIP bound pass auto" : boundPassWords(t.boundPass));
    parts.add(prefetchKey != null ? "prefetch " + (prefetchKey ? "on" : "off") + " (set by " + ClKeys.PACKET_PREFETCH.key() + ")"
        : t == null ? "prefetch auto" : "prefetch " + (t.prefetch ? "on" : "off"));
    String s = "tuning: " + String.join(", ", parts);
    if (!anyAuto) {
      return s;
    }
    return s + (t == null ? ": each map task's device, from its node's calibration where one is cached, else fixed"
        : " (" + t.whence() + ")");
  }

  /** How MIP and MinIP packets skip, in the summary's words. */
  private static String boundPassWords(boolean on) {
    return on ? "MIP bound pass first" : "MIP in one pass";
  }

  /** Whence the choices came, for the summary. */
  String whence() {
    switch (source) {
      case CALIBRATED:
        return String.format(Locale.ROOT, "calibrated now on %s in %.2f s, kept for later runs", device, millis / 1e3);
      case CACHED:
        return "calibrated " + date + " on " + device + ", cached";
      default:
        return "fixed: " + reason;
    }
  }

  @Override
  public String toString() {
    return "packet " + packet + ", work-group tile " + tile + ", skip test per " + skipBlock + " samples, "
        + boundPassWords(boundPass) + ", prefetch " + (prefetch ? "on" : "off") + " (" + whence() + ")";
  }
}
