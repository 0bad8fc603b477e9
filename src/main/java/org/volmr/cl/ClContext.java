package org.volmr.cl;

import static org.jocl.CL.CL_CONTEXT_PLATFORM;
import static org.jocl.CL.CL_DEVICE_EXTENSIONS;
import static org.jocl.CL.CL_DEVICE_NAME;
import static org.jocl.CL.CL_DEVICE_TYPE_ACCELERATOR;
import static org.jocl.CL.CL_DEVICE_TYPE_ALL;
import static org.jocl.CL.CL_DEVICE_TYPE_CPU;
import static org.jocl.CL.CL_DEVICE_TYPE_GPU;
import static org.jocl.CL.CL_PLATFORM_NAME;
import static org.jocl.CL.CL_PROGRAM_BUILD_LOG;

import java.io.IOException;
import java.io.InputStream;
import java.nio.charset.StandardCharsets;
import java.util.ArrayDeque;
import java.util.ArrayList;
import java.util.Deque;
import java.util.HashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import org.jocl.CL;
import org.jocl.CLException;
import org.jocl.Pointer;
import org.jocl.Sizeof;
import org.jocl.cl_command_queue;
import org.jocl.cl_context;
import org.jocl.cl_context_properties;
import org.jocl.cl_device_id;
import org.jocl.cl_platform_id;
import org.jocl.cl_program;

/**
 * One OpenCL device, its context and the programs built on it, cached per (kernel source, build
 * options). Owns everything it creates and releases it in {@link #close()}. Kernels are loaded
 * from the classpath ({@code org/volmr/kernels/*.cl}); a missing kernel or a failed build throws
 * {@link ClException} with the compiler log. {@link #shared} keeps one context per JVM, so the
 * local runner's tasks build each program once.
 */
public final class ClContext implements AutoCloseable {
  static {
    CL.setExceptionsEnabled(true);
  }

  private static final Map<String, ClContext> SHARED = new HashMap<>();

  private final cl_platform_id platform;
  private final cl_device_id device;
  private final cl_context context;
  private final String platformName;
  private final String deviceName;
  private final boolean fp64;
  private final boolean images;
  private final boolean littleEndian;
  private final long[] image3dMax;
  private final long maxAllocBytes;
  private final long globalMemBytes;
  private final boolean cpu;
  private final Map<String, cl_program> programs = new HashMap<>();
  private boolean closed;
  /** Where compiled programs are kept between processes; null: compiled from source each time. */
  private KernelBinaryCache binaryCache;
  private List<String> identity;
  /** Programs made from a kept binary instead of compiled ({@link #binaryCache}). */
  private int programsLoaded;

  private ClContext(cl_platform_id platform, cl_device_id device) {
    this.platform = platform;
    this.device = device;
    this.platformName = platformString(platform, CL_PLATFORM_NAME);
    this.deviceName = deviceString(device, CL_DEVICE_NAME);
    this.fp64 = deviceString(device, CL_DEVICE_EXTENSIONS).contains("cl_khr_fp64");
    int[] img = new int[1];
    CL.clGetDeviceInfo(device, CL.CL_DEVICE_IMAGE_SUPPORT, Sizeof.cl_int, Pointer.to(img), null);
    this.images = img[0] != 0;
    int[] little = new int[1];
    CL.clGetDeviceInfo(device, CL.CL_DEVICE_ENDIAN_LITTLE, Sizeof.cl_int, Pointer.to(little), null);
    this.littleEndian = little[0] != 0;
    this.image3dMax = new long[3];
    if (images) {
      int[] params = {CL.CL_DEVICE_IMAGE3D_MAX_WIDTH, CL.CL_DEVICE_IMAGE3D_MAX_HEIGHT, CL.CL_DEVICE_IMAGE3D_MAX_DEPTH};
      for (int a = 0; a < 3; a++) {
        long[] v = new long[1];
        CL.clGetDeviceInfo(device, params[a], Sizeof.size_t, Pointer.to(v), null);
        image3dMax[a] = v[0];
      }
    }
    this.maxAllocBytes = deviceLong(device, CL.CL_DEVICE_MAX_MEM_ALLOC_SIZE);
    this.globalMemBytes = deviceLong(device, CL.CL_DEVICE_GLOBAL_MEM_SIZE);
    this.cpu = (deviceLong(device, CL.CL_DEVICE_TYPE) & CL_DEVICE_TYPE_CPU) != 0;
    cl_context_properties props = new cl_context_properties();
    props.addProperty(CL_CONTEXT_PLATFORM, platform);
    try {
      this.context = CL.clCreateContext(props, 1, new cl_device_id[] {device}, null, null, null);
    } catch (CLException e) {
      throw failure(e, "creating a context");
    }
    ClObjects.created(ClObjects.Kind.CONTEXT);
    org.volmr.config.StartupTrace.mark("OpenCL context created");
  }

  /**
   * Opens a device.
   *
   * @param platformMatch case-insensitive substring of the platform name; empty matches any
   * @param deviceType {@code auto} (first GPU, else first device), {@code gpu}, {@code cpu},
   *     {@code accelerator} or {@code all}
   * @throws ClException when no OpenCL platform or no matching device exists
   */
  public static ClContext open(String platformMatch, String deviceType) {
    org.volmr.config.StartupTrace.mark("opening OpenCL device");
    long type = deviceTypeOf(deviceType);
    SignalChaining.warnIfUnchained();
    List<cl_platform_id> platforms = platforms();
    String match = platformMatch == null ? "" : platformMatch.toLowerCase(Locale.ROOT);
    cl_platform_id firstPlatform = null;
    cl_device_id firstDevice = null;
    List<String> seen = new ArrayList<>();
    for (cl_platform_id p : platforms) {
      String name = platformString(p, CL_PLATFORM_NAME);
      seen.add(describePlatform(p, name));
      if (!name.toLowerCase(Locale.ROOT).contains(match)) {
        continue;
      }
      if ("auto".equals(deviceType)) {
        cl_device_id[] gpus = devices(p, CL_DEVICE_TYPE_GPU);
        if (gpus.length > 0) {
          return new ClContext(p, gpus[0]);
        }
      }
      cl_device_id[] ds = devices(p, type);
      if (ds.length > 0 && firstDevice == null) {
        firstPlatform = p;
        firstDevice = ds[0];
        if (!"auto".equals(deviceType)) {
          break;
        }
      }
    }
    if (firstDevice == null) {
      throw new ClException("no OpenCL device of type '" + deviceType + "' on a platform matching '" + platformMatch
          + "' (found: " + String.join("; ", seen) + "): use -D " + ClKeys.DEVICE_TYPE.key() + "=auto (any device) or a type "
          + "listed, -D " + ClKeys.PLATFORM.key() + "=NAME for another platform, or install the device's OpenCL driver (ICD)");
    }
    return new ClContext(firstPlatform, firstDevice);
  }

  /**
   * The JVM-wide context for these settings, opened on first use and held until the process ends, which frees it.
   * It is not released in a shutdown hook: hooks run while a stopped job's task threads may still build kernels from
   * its programs (SIGTERM during a render), and PoCL then crashes the JVM (SIGSEGV, exit 134) instead of letting it
   * exit with the signal's status.
   */
  public static synchronized ClContext shared(String platformMatch, String deviceType) {
    String key = platformMatch + "\u0000" + deviceType;
    ClContext c = SHARED.get(key);
    if (c == null || c.closed) {
      c = open(platformMatch, deviceType);
      SHARED.put(key, c);
    }
    return c;
  }

  /** Whether an OpenCL platform with at least one device can be opened; {@code why} gets the reason if not. */
  public static boolean available(StringBuilder why) {
    try {
      for (cl_platform_id p : platforms()) {
        if (devices(p, CL_DEVICE_TYPE_ALL).length > 0) {
          return true;
        }
      }
      if (why != null) {
        why.append("OpenCL platforms exist but have no devices");
      }
      return false;
    } catch (ClException | UnsatisfiedLinkError e) {
      if (why != null) {
        why.append(e.getMessage());
      }
      return false;
    }
  }

  private static List<cl_platform_id> platforms() {
    int[] n = new int[1];
    try {
      CL.clGetPlatformIDs(0, null, n);
    } catch (CLException | UnsatisfiedLinkError e) {
      throw new ClException("no OpenCL platform found (" + e.getMessage()
          + "): install an OpenCL driver, e.g. 'apt-get install pocl-opencl-icd' for the CPU", e);
    }
    if (n[0] == 0) {
      throw new ClException("no OpenCL platform found: install an OpenCL driver, e.g. 'apt-get install pocl-opencl-icd'");
    }
    cl_platform_id[] ps = new cl_platform_id[n[0]];
    CL.clGetPlatformIDs(n[0], ps, null);
    return List.of(ps);
  }

  /** Whether the device is a CPU (CL_DEVICE_TYPE_CPU). */
  public boolean isCpu() {
    return cpu;
  }

  /** {@code Portable Computing Language: cpu 'pthread-haswell'}, for a message listing what exists. */
  private static String describePlatform(cl_platform_id p, String name) {
    List<String> ds = new ArrayList<>();
    for (cl_device_id d : devices(p, CL_DEVICE_TYPE_ALL)) {
      long[] type = new long[1];
      CL.clGetDeviceInfo(d, CL.CL_DEVICE_TYPE, Sizeof.cl_ulong, Pointer.to(type), null);
      String t = (type[0] & CL_DEVICE_TYPE_GPU) != 0 ? "gpu" : (type[0] & CL_DEVICE_TYPE_CPU) != 0 ? "cpu"
          : (type[0] & CL_DEVICE_TYPE_ACCELERATOR) != 0 ? "accelerator" : "other";
      ds.add(t + " '" + deviceString(d, CL_DEVICE_NAME) + "'");
    }
    return "platform '" + name + "' with " + (ds.isEmpty() ? "no devices" : String.join(", ", ds));
  }

  private static long deviceLong(cl_device_id d, int param) {
    long[] v = new long[1];
    CL.clGetDeviceInfo(d, param, Sizeof.cl_ulong, Pointer.to(v), null);
    return v[0];
  }

  private static cl_device_id[] devices(cl_platform_id p, long type) {
    int[] n = new int[1];
    try {
      CL.clGetDeviceIDs(p, type, 0, null, n);
    } catch (CLException e) {
      return new cl_device_id[0]; // CL_DEVICE_NOT_FOUND
    }
    cl_device_id[] ds = new cl_device_id[n[0]];
    if (n[0] > 0) {
      CL.clGetDeviceIDs(p, type, n[0], ds, null);
    }
    return ds;
  }

  private static long deviceTypeOf(String t) {
    switch (t == null ? "auto" : t.toLowerCase(Locale.ROOT)) {
      case "auto":
      case "all":
        return CL_DEVICE_TYPE_ALL;
      case "gpu":
        return CL_DEVICE_TYPE_GPU;
      case "cpu":
        return CL_DEVICE_TYPE_CPU;
      case "accelerator":
        return CL_DEVICE_TYPE_ACCELERATOR;
      default:
        throw new IllegalArgumentException("unknown OpenCL device type '" + t + "': expected auto, gpu, cpu, accelerator or all");
    }
  }

  private static String platformString(cl_platform_id p, int param) {
    long[] size = new long[1];
    CL.clGetPlatformInfo(p, param, 0, null, size);
    byte[] b = new byte[(int) size[0]];
    CL.clGetPlatformInfo(p, param, b.length, Pointer.to(b), null);
    return cString(b);
  }

  private static String deviceString(cl_device_id d, int param) {
    long[] size = new long[1];
    CL.clGetDeviceInfo(d, param, 0, null, size);
    byte[] b = new byte[(int) size[0]];
    CL.clGetDeviceInfo(d, param, b.length, Pointer.to(b), null);
    return cString(b);
  }

  private static String cString(byte[] b) {
    int n = b.length;
    while (n > 0 && b[n - 1] == 0) {
      n--;
    }
    return new String(b, 0, n, StandardCharsets.UTF_8).trim();
  }

  public cl_context context() {
    return context;
  }

  public cl_device_id device() {
    return device;
  }

  public String deviceName() {
    return deviceName;
  }

  public String platformName() {
    return platformName;
  }

  /**
   * What decides the bits this device computes, one line each: the platform's version (for PoCL
   * its release and LLVM version), the driver's version, and the target its compiler emits code
   * for (PoCL's device version names the LLVM triple and CPU; other devices add their name). Two
   * devices with equal lines compile the same kernels with the same options to the same code.
   */
  public java.util.List<String> compilerIdentity() {
    String version = deviceString(device, CL.CL_DEVICE_VERSION);
    String target = version.contains("HSTR:") ? version : version + " " + deviceName;
    return java.util.List.of("platform " + platformString(platform, CL.CL_PLATFORM_VERSION),
        "driver " + deviceString(device, CL.CL_DRIVER_VERSION), "target " + target);
  }

  /** The build options of every program built on this context so far, sorted. */
  public synchronized java.util.SortedSet<String> builtOptions() {
    java.util.SortedSet<String> s = new java.util.TreeSet<>();
    for (String key : programs.keySet()) {
      s.add(key.substring(key.indexOf('\u0000') + 1));
    }
    return s;
  }

  /** Whether the device supports double precision ({@code cl_khr_fp64}). */
  public boolean supportsFp64() {
    return fp64;
  }

  /** Whether the device is little-endian (stored voxels, little-endian in bricks.seq, upload as they are). */
  public boolean littleEndian() {
    return littleEndian;
  }

  /** Whether the device supports images (and so hardware sampling). */
  public boolean supportsImages() {
    return images;
  }

  /** {@code OpenCL device 'pthread-haswell' (Portable Computing Language)}, the start of each device message. */
  public String label() {
    return "OpenCL device '" + deviceName + "' (" + platformName + ")";
  }

  /** The largest single buffer the device allocates ({@code CL_DEVICE_MAX_MEM_ALLOC_SIZE}, bytes). */
  public long maxAllocBytes() {
    return maxAllocBytes;
  }

  /** The device's global memory ({@code CL_DEVICE_GLOBAL_MEM_SIZE}, bytes). */
  public long globalMemBytes() {
    return globalMemBytes;
  }

  /** Whether an OpenCL status means the device (or the host on its behalf) ran out of memory. */
  static boolean outOfMemory(int status) {
    // not CL_INVALID_BUFFER_SIZE: a buffer beyond CL_DEVICE_MAX_MEM_ALLOC_SIZE is refused before the call
    return status == CL.CL_MEM_OBJECT_ALLOCATION_FAILURE || status == CL.CL_OUT_OF_RESOURCES || status == CL.CL_OUT_OF_HOST_MEMORY;
  }

  /**
   * The one-line exception for an OpenCL call that failed while {@code doing} (e.g. "uploading
   * brick 7"): out of memory with its remedy, else the call's status.
   */
  ClException failure(CLException e, String doing) {
    if (outOfMemory(e.getStatus())) {
      return new ClException(label() + " ran out of memory " + doing + " (" + CL.stringFor_errorCode(e.getStatus()) + "): "
          + memoryRemedy(), e);
    }
    return new ClException(label() + " failed " + doing + ": " + firstLine(e.getMessage()), e);
  }

  /** What to change when the device's memory does not hold a brick and its rays. */
  String memoryRemedy() {
    return "import with a smaller --brick or cast fewer rays per launch (-D " + org.volmr.render.RenderKeys.MAX_RAYS_PER_LAUNCH.key()
        + ")" + (cpu ? "" : ", or render on the CPU (-D "
        + ClKeys.DEVICE_TYPE.key() + "=cpu)");
  }

  static String firstLine(String s) {
    return s == null ? "" : s.strip().lines().findFirst().orElse("");
  }

  /** {@code 512 B}, {@code 3.9 KiB}, {@code 1.2 GiB}. */
  static String bytes(long n) {
    String[] units = {"B", "KiB", "MiB", "GiB", "TiB"};
    double v = n;
    int u = 0;
    while (v >= 1024 && u < units.length - 1) {
      v /= 1024;
      u++;
    }
    return (u == 0 || v == Math.rint(v) ? String.valueOf((long) v) : String.format(Locale.ROOT, "%.1f", v)) + " " + units[u];
  }

  /** Largest 3D image per axis (0 without image support). */
  public long[] image3dMax() {
    return image3dMax.clone();
  }

  /** A new command queue; the caller releases it. */
  @SuppressWarnings("deprecation")
  public cl_command_queue newQueue() {
    checkOpen();
    cl_command_queue q;
    try {
      q = CL.clCreateCommandQueue(context, device, 0, null);
    } catch (CLException e) {
      throw failure(e, "creating a command queue");
    }
    ClObjects.created(ClObjects.Kind.QUEUE);
    return q;
  }

  /** Releases a queue made by {@link #newQueue}. */
  static void releaseQueue(cl_command_queue q) {
    CL.clReleaseCommandQueue(q);
    ClObjects.released(ClObjects.Kind.QUEUE);
  }

  /**
   * The program built from classpath kernel {@code name} (e.g. {@code raycast.cl}) with
   * {@code options}, built once per option set and owned by this context.
   */
  public synchronized cl_program program(String name, String options) {
    checkOpen();
    String key = name + "\u0000" + options;
    cl_program p = programs.get(key);
    if (p != null) {
      return p;
    }
    org.volmr.config.StartupTrace.mark("building " + name + " " + options);
    String src = loadKernel(name);
    int loaded = programsLoaded;
    p = binaryCache == null ? null : loadCached(src, options);
    if (p == null) {
      p = build(name, src, options);
      if (binaryCache != null) {
        keep(p, src, options);
      }
    }
    org.volmr.config.StartupTrace.mark(loaded == programsLoaded ? "compiled" : "loaded from the binary cache");
    programs.put(key, p);
    return p;
  }

  /**
   * Keeps the programs built from now on in {@code cache} and takes them from there where it has them
   * (null: compiles every program from source); programs built already stay as they are.
   */
  synchronized void binaryCache(KernelBinaryCache cache) {
    this.binaryCache = cache;
  }

  /** How many programs this context made from a kept binary rather than compiling them. */
  synchronized int programsLoaded() {
    return programsLoaded;
  }

  private String cacheKey(String src, String options) {
    if (identity == null) {
      identity = compilerIdentity();
    }
    return KernelBinaryCache.key(src, options, deviceName, identity);
  }

  /** The program from its kept binary; null when none is kept or the device refuses it (then it is compiled and kept anew). */
  private cl_program loadCached(String src, String options) {
    byte[] bin = binaryCache.read(cacheKey(src, options));
    if (bin == null) {
      return null;
    }
    cl_program p;
    try {
      p = CL.clCreateProgramWithBinary(context, 1, new cl_device_id[] {device}, new long[] {bin.length}, new byte[][] {bin},
          new int[1], null);
    } catch (CLException e) {
      return null;
    }
    ClObjects.created(ClObjects.Kind.PROGRAM);
    try {
      CL.clBuildProgram(p, 1, new cl_device_id[] {device}, options, null, null);
    } catch (CLException e) {
      releaseProgram(p);
      return null;
    }
    programsLoaded++;
    return p;
  }

  /** Writes the binary of {@code p}, built from {@code src} with {@code options}, into the cache. */
  private void keep(cl_program p, String src, String options) {
    byte[] bin;
    try {
      long[] size = new long[1];
      CL.clGetProgramInfo(p, CL.CL_PROGRAM_BINARY_SIZES, Sizeof.size_t, Pointer.to(size), null);
      if (size[0] <= 0 || size[0] > Integer.MAX_VALUE) {
        return;
      }
      bin = new byte[(int) size[0]];
      CL.clGetProgramInfo(p, CL.CL_PROGRAM_BINARIES, Sizeof.POINTER, Pointer.to(Pointer.to(bin)), null);
    } catch (CLException e) {
      return; // a device that gives no binary compiles each time
    }
    binaryCache.write(cacheKey(src, options), bin);
  }

  /**
   * Builds {@code src} (named {@code name} in messages) with {@code options}; the caller owns the
   * program. A failed build throws {@link ClException} whose message is one line with the build
   * log's first error line, and whose {@link ClException#buildLog} is the whole log.
   */
  cl_program build(String name, String src, String options) {
    checkOpen();
    cl_program p = CL.clCreateProgramWithSource(context, 1, new String[] {src}, null, null);
    ClObjects.created(ClObjects.Kind.PROGRAM);
    try {
      CL.clBuildProgram(p, 1, new cl_device_id[] {device}, options, null, null);
    } catch (CLException e) {
      String log = buildLog(p);
      releaseProgram(p);
      String status = CL.stringFor_errorCode(e.getStatus());
      String first = firstErrorLine(log);
      throw new ClException("building kernel " + name + " with '" + options + "' failed on " + label() + " (" + status + ")"
          + (first.isEmpty() ? ", no build log" : ": " + first + " (build log: " + log.lines().count() + " line(s))"), log, e);
    }
    return p;
  }

  /** The first line of a compiler log that reports an error; else its first non-blank line; "" for an empty log. */
  static String firstErrorLine(String log) {
    String first = "";
    for (String line : log.lines().map(String::strip).toArray(String[]::new)) {
      if (line.isEmpty()) {
        continue;
      }
      if (first.isEmpty()) {
        first = line;
      }
      if (line.toLowerCase(Locale.ROOT).contains("error")) {
        return line;
      }
    }
    return first;
  }

  static void releaseProgram(cl_program p) {
    CL.clReleaseProgram(p);
    ClObjects.released(ClObjects.Kind.PROGRAM);
  }

  private String buildLog(cl_program p) {
    try {
      long[] size = new long[1];
      CL.clGetProgramBuildInfo(p, device, CL_PROGRAM_BUILD_LOG, 0, null, size);
      byte[] b = new byte[(int) size[0]];
      CL.clGetProgramBuildInfo(p, device, CL_PROGRAM_BUILD_LOG, b.length, Pointer.to(b), null);
      return cString(b);
    } catch (CLException e) {
      return "(no build log: " + e.getMessage() + ")";
    }
  }

  /** A line that includes another piece of kernel source, by its name under {@code org/volmr/kernels/}. */
  private static final Pattern INCLUDE = Pattern.compile("\\s*#\\s*include\\s+\"([^\"]+)\"\\s*");

  /**
   * Reads kernel source {@code org/volmr/kernels/NAME} from the classpath, each line
   * {@code #include "PIECE"} replaced by that piece's source (read the same way, in place, so the
   * compiler gets one text and no include path); a missing piece fails naming it and its includer.
   */
  public static String loadKernel(String name) {
    return loadKernel(name, null, new ArrayDeque<>());
  }

  private static String loadKernel(String name, String includer, Deque<String> open) {
    if (open.contains(name)) {
      throw new ClException("kernel org/volmr/kernels/" + name + " includes itself (through " + String.join(", ", open) + ")");
    }
    String path = "org/volmr/kernels/" + name;
    String src;
    try (InputStream in = ClContext.class.getClassLoader().getResourceAsStream(path)) {
      if (in == null) {
        throw new ClException("kernel " + path + (includer == null ? "" : " (included by " + includer + ")")
            + " not found on the classpath (is the jar complete?)");
      }
      src = new String(in.readAllBytes(), StandardCharsets.UTF_8);
    } catch (IOException e) {
      throw new ClException("kernel " + path + " could not be read: " + e.getMessage(), e);
    }
    if (!src.contains("#include")) {
      return src;
    }
    open.push(name);
    StringBuilder out = new StringBuilder(src.length());
    for (String line : src.split("\n", -1)) {
      Matcher m = INCLUDE.matcher(line);
      if (m.matches()) {
        out.append(loadKernel(m.group(1), name, open));
      } else {
        out.append(line).append('\n');
      }
    }
    open.pop();
    // split's last part follows the final newline
    out.setLength(out.length() - 1);
    return out.toString();
  }

  private void checkOpen() {
    if (closed) {
      throw new IllegalStateException("OpenCL context for " + deviceName + " is closed");
    }
  }

  @Override
  public synchronized void close() {
    if (closed) {
      return;
    }
    closed = true;
    for (cl_program p : programs.values()) {
      releaseProgram(p);
    }
    programs.clear();
    CL.clReleaseContext(context);
    ClObjects.released(ClObjects.Kind.CONTEXT);
  }

  @Override
  public String toString() {
    return deviceName + " (" + platformName + ")";
  }
}
