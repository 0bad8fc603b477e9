package org.volmr.volume;

import org.volmr.config.Echo;
import java.io.IOException;
import java.nio.file.Path;
import java.util.Locale;
import java.util.SplittableRandom;

/**
 * Synthetic test volumes, generated one z-slice at a time (so a 1024^3 volume streams).
 *
 * <p>Voxel {@code i} of an axis with {@code n} voxels sits at the cell-centred normalised
 * coordinate {@code -1 + (2i + 1) / n} (see {@link #coordinate}), so every axis spans [-1, 1]
 * whatever its voxel count. Shapes give values in [0, 1], stored as {@code round(v * max)} for
 * integer types (uint8 0..255, int8 0..127, uint16 0..65535, int16 0..32767, uint32
 * 0..4294967295, int32 0..2147483647) and as {@code v} for float types. Spacing is 1, 1, 1.
 */
public final class VolumeGenerator {
  /** Marschner-Lobb frequency f_M. */
  public static final double ML_FREQUENCY = 6;
  /** Marschner-Lobb alpha. */
  public static final double ML_ALPHA = 0.25;
  /** Sphere radius in normalised coordinates: values fall linearly from 1 at the centre to 0 here. */
  public static final double SPHERE_RADIUS = 0.8;

  private VolumeGenerator() {}

  /** The generated shapes. */
  public enum Shape {
    /** Linear radial falloff: 1 at the centre, 0 from {@link #SPHERE_RADIUS} outwards. */
    SPHERE("sphere"),
    /** The Marschner-Lobb test signal, f_M = 6, alpha = 0.25. */
    MARSCHNER_LOBB("marschner-lobb"),
    /** Uniform random values in [0, 1) from {@link SplittableRandom}, fixed by the seed. */
    NOISE("noise"),
    /**
     * Thin branching tubes grown from the seed, bright (0.6 to 1 on their axes) on a zero background
     * like an angiogram, about 1 % of the voxels non-zero ({@link VesselTree}).
     */
    VESSELS("vessels"),
    /**
     * A rising, swelling, swirling plume ({@link PlumeField}) at a time in [0, 1]: the moving,
     * deforming field of the bench's time series.
     */
    PLUME("plume");

    private final String id;

    Shape(String id) {
      this.id = id;
    }

    /** Name on the command line, e.g. {@code marschner-lobb}. */
    public String id() {
      return id;
    }

    /**
     * Parses a shape name: {@code sphere}, {@code marschner-lobb}, {@code noise}, {@code vessels},
     * {@code plume} (case-insensitive).
     *
     * @throws IllegalArgumentException naming the value and the accepted ones
     */
    public static Shape parse(String name) {
      String n = name == null ? "" : name.trim().toLowerCase(Locale.ROOT);
      for (Shape s : values()) {
        if (s.id.equals(n)) {
          return s;
        }
      }
      throw new IllegalArgumentException("unknown shape " + Echo.quote(name) + ": expected sphere, marschner-lobb, noise, vessels or plume");
    }

    @Override
    public String toString() {
      return id;
    }
  }

  /** Normalised cell-centred coordinate of voxel {@code i} of {@code n}: {@code -1 + (2i + 1) / n}. */
  public static double coordinate(int i, int n) {
    return -1 + (2.0 * i + 1) / n;
  }

  /**
   * The Marschner-Lobb function on [-1, 1]^3 with f_M = 6, alpha = 0.25:
   * {@code (1 - sin(pi z / 2) + alpha (1 + cos(2 pi f_M cos(pi r / 2)))) / (2 (1 + alpha))},
   * {@code r = sqrt(x^2 + y^2)}. Values lie in [0, 1].
   */
  public static double marschnerLobb(double x, double y, double z) {
    double r = Math.sqrt(x * x + y * y);
    double rho = Math.cos(2 * Math.PI * ML_FREQUENCY * Math.cos(Math.PI * r / 2));
    return (1 - Math.sin(Math.PI * z / 2) + ML_ALPHA * (1 + rho)) / (2 * (1 + ML_ALPHA));
  }

  /** The sphere: {@code clamp(1 - |(x, y, z)| / 0.8, 0, 1)} in normalised coordinates. */
  public static double sphere(double x, double y, double z) {
    double r = Math.sqrt(x * x + y * y + z * z);
    return Math.max(0, Math.min(1, 1 - r / SPHERE_RADIUS));
  }

  /**
   * Values in [0, 1] of z-slice {@code z}, x fastest: {@code dst[y * dims[0] + x]}.
   * For {@link Shape#NOISE} they depend only on {@code seed}, {@code z} and the voxel's index in
   * the slice, for {@link Shape#VESSELS} on {@code seed}, the dims and {@code z}, so slices can be
   * made in any order; {@code seed} is unused by the other shapes.
   *
   * @param dst at least {@code dims[0] * dims[1]} long
   */
  public static void sliceValues(Shape shape, int[] dims, long seed, int z, double[] dst) {
    sliceValues(shape, dims, seed, 0, z, dst);
  }

  /**
   * As {@link #sliceValues(Shape, int[], long, int, double[])}, at time {@code time} in [0, 1]
   * for {@link Shape#PLUME} (the other shapes do not move).
   */
  public static void sliceValues(Shape shape, int[] dims, long seed, double time, int z, double[] dst) {
    int nx = dims[0];
    int ny = dims[1];
    if (z < 0 || z >= dims[2]) {
      throw new IllegalArgumentException("slice " + z + " outside 0.." + (dims[2] - 1));
    }
    switch (shape) {
      case NOISE: {
        SplittableRandom r = sliceRandom(seed, z);
        for (int i = 0, n = nx * ny; i < n; i++) {
          dst[i] = r.nextDouble();
        }
        break;
      }
      case VESSELS:
        VesselTree.grow(seed).slice(dims, z, dst);
        break;
      case PLUME: {
        PlumeField field = new PlumeField(time);
        double cz = coordinate(z, dims[2]);
        for (int y = 0; y < ny; y++) {
          double cy = coordinate(y, ny);
          for (int x = 0; x < nx; x++) {
            dst[y * nx + x] = field.value(coordinate(x, nx), cy, cz);
          }
        }
        break;
      }
      case SPHERE:
      case MARSCHNER_LOBB: {
        double cz = coordinate(z, dims[2]);
        for (int y = 0; y < ny; y++) {
          double cy = coordinate(y, ny);
          for (int x = 0; x < nx; x++) {
            double cx = coordinate(x, nx);
            dst[y * nx + x] = shape == Shape.SPHERE ? sphere(cx, cy, cz) : marschnerLobb(cx, cy, cz);
          }
        }
        break;
      }
      default:
        throw new AssertionError(shape);
    }
  }

  /**
   * Value in [0, 1] of one voxel (before mapping to a dtype; {@link Shape#PLUME} at time 0). For {@link Shape#NOISE} this draws
   * the slice up to the voxel: fine for tests, use {@link #sliceValues} for whole slices.
   */
  public static double value(Shape shape, int[] dims, long seed, int x, int y, int z) {
    switch (shape) {
      case SPHERE:
        return sphere(coordinate(x, dims[0]), coordinate(y, dims[1]), coordinate(z, dims[2]));
      case MARSCHNER_LOBB:
        return marschnerLobb(coordinate(x, dims[0]), coordinate(y, dims[1]), coordinate(z, dims[2]));
      case NOISE: {
        SplittableRandom r = sliceRandom(seed, z);
        long index = (long) y * dims[0] + x;
        for (long i = 0; i < index; i++) {
          r.nextDouble();
        }
        return r.nextDouble();
      }
      case PLUME:
        return new PlumeField(0).value(coordinate(x, dims[0]), coordinate(y, dims[1]), coordinate(z, dims[2]));
      case VESSELS: {
        double[] slice = new double[dims[0] * dims[1]];
        VesselTree.grow(seed).slice(dims, z, slice);
        return slice[y * dims[0] + x];
      }
      default:
        throw new AssertionError(shape);
    }
  }

  /**
   * Maps a value in [0, 1] (clamped) to {@code dtype}: {@code round(v * max)} for integer types,
   * {@code v} for float types.
   */
  public static double toStored(double v, DType dtype) {
    double c = Math.max(0, Math.min(1, v));
    return dtype.isFloat() ? c : Math.round(c * dtype.max());
  }

  /**
   * A source generating the volume slice by slice, spacing 1, 1, 1, named e.g.
   * {@code generator:noise(seed=7)}. Slices are made ahead in batches of at most about
   * {@value #BATCH_BYTES} bytes (their values and stored bytes), the batch's slices in parallel on
   * the common fork-join pool; each slice depends only on its index, so the volume is the same
   * whatever the batch or the thread count.
   *
   * @throws IllegalArgumentException for bad dims or a null shape or dtype
   */
  public static VolumeSource source(Shape shape, int[] dims, DType dtype, long seed) {
    return source(shape, dims, dtype, seed, 0);
  }

  /**
   * As {@link #source(Shape, int[], DType, long)}, at time {@code time} in [0, 1] for
   * {@link Shape#PLUME} (named e.g. {@code generator:plume(t=0.25)}).
   *
   * @throws IllegalArgumentException for bad dims, a null shape or dtype, or a time outside [0, 1]
   */
  public static VolumeSource source(Shape shape, int[] dims, DType dtype, long seed, double time) {
    if (!(time >= 0 && time <= 1)) {
      throw new IllegalArgumentException("time " + time + " outside [0, 1]");
    }
    String name = "generator:" + shape + (shape == Shape.NOISE || shape == Shape.VESSELS ? "(seed=" + seed + ")"
        : shape == Shape.PLUME ? "(t=" + time + ")" : "");
    int[] d = RawReader.checkDims(name, dims);
    if (dtype == null) {
      throw new IllegalArgumentException(name + ": dtype is required");
    }
    long slice = (long) d[0] * d[1] * Math.max(8, dtype.bytes());
    if (slice > Integer.MAX_VALUE - 8) {
      throw new IllegalArgumentException(name + ": one z-slice of " + d[0] + "x" + d[1]
          + " voxels is too large to generate");
    }
    return new Generated(name, shape, d, dtype, seed, time);
  }

  /**
   * Writes a generated volume as NRRD (see {@link NrrdWriter}), spacing 1, 1, 1.
   *
   * @throws IllegalArgumentException for bad dims or a null shape or dtype
   */
  public static void writeNrrd(Shape shape, int[] dims, DType dtype, long seed, boolean gzip, Path out)
      throws IOException {
    writeNrrd(shape, dims, dtype, seed, 0, gzip, out);
  }

  /** As {@link #writeNrrd(Shape, int[], DType, long, boolean, Path)}, at time {@code time} in [0, 1]. */
  public static void writeNrrd(Shape shape, int[] dims, DType dtype, long seed, double time, boolean gzip, Path out)
      throws IOException {
    try (VolumeSource src = source(shape, dims, dtype, seed, time)) {
      NrrdWriter.write(out, dims, src.spacing(), dtype, gzip, (z, dst) -> src.readSlices(1, dst, 0));
    }
  }

  private static SplittableRandom sliceRandom(long seed, int z) {
    return new SplittableRandom(mix64(mix64(seed) + z));
  }

  /** SplitMix64 mixing of {@code v}: distinct slices get unrelated seeds. */
  private static long mix64(long v) {
    long z = v * 0x9e3779b97f4a7c15L;
    z = (z ^ (z >>> 30)) * 0xbf58476d1ce4e5b9L;
    z = (z ^ (z >>> 27)) * 0x94d049bb133111ebL;
    return z ^ (z >>> 31);
  }

  /** About the most memory a generator's batch of slices made ahead takes (values and stored bytes). */
  static final long BATCH_BYTES = 64L << 20;

  /** The generator as a source. */
  private static final class Generated implements VolumeSource {
    private final String name;
    private final Shape shape;
    private final int[] dims;
    private final DType dtype;
    private final long seed;
    private final double time;
    /** Slices made ahead: {@code batchCount} of them from slice {@code batchStart}, stored bytes. */
    private final byte[] batch;
    private final int batchSlices;
    private final int sliceLength;
    private int batchStart;
    private int batchCount;
    private int next;

    Generated(String name, Shape shape, int[] dims, DType dtype, long seed, double time) {
      this.name = name;
      this.time = time;
      this.shape = shape;
      this.dims = dims;
      this.dtype = dtype;
      this.seed = seed;
      this.sliceLength = dims[0] * dims[1] * dtype.bytes();
      long perSlice = (long) dims[0] * dims[1] * (Double.BYTES + dtype.bytes());
      int threads = java.util.concurrent.ForkJoinPool.getCommonPoolParallelism() + 1;
      this.batchSlices = (int) Math.max(1, Math.min(Math.min(dims[2], 4L * threads), BATCH_BYTES / perSlice));
      this.batch = new byte[batchSlices * sliceLength];
    }

    /** Makes slices {@code from}.. (as many as the batch holds, to the volume's end), in parallel. */
    private void makeBatch(int from) {
      int count = Math.min(batchSlices, dims[2] - from);
      int pixels = dims[0] * dims[1];
      java.util.stream.IntStream.range(0, count).parallel().forEach(k -> {
        double[] values = new double[pixels];
        sliceValues(shape, dims, seed, time, from + k, values);
        int first = k * pixels; // the slice's first voxel in the batch
        for (int i = 0; i < pixels; i++) {
          dtype.put(batch, first + i, toStored(values[i], dtype));
        }
      });
      batchStart = from;
      batchCount = count;
    }

    @Override
    public int[] dims() {
      return dims.clone();
    }

    @Override
    public double[] spacing() {
      return new double[] {1, 1, 1};
    }

    @Override
    public DType dtype() {
      return dtype;
    }

    @Override
    public String name() {
      return name;
    }

    @Override
    public void readSlices(int nz, byte[] dst, int offset) {
      if (nz < 0 || nz > dims[2] - next) {
        throw new IllegalArgumentException(name + ": asked for " + nz + " z-slices at slice " + next
            + " of a volume with " + dims[2]);
      }
      if (offset < 0 || (long) offset + (long) nz * sliceLength > dst.length) {
        throw new IllegalArgumentException(name + ": " + nz + " slices of " + sliceLength
            + " bytes do not fit at offset " + offset + " of a " + dst.length + "-byte array");
      }
      for (int k = 0; k < nz; k++) {
        if (next < batchStart || next >= batchStart + batchCount) {
          makeBatch(next);
        }
        System.arraycopy(batch, (next - batchStart) * sliceLength, dst, offset + k * sliceLength, sliceLength);
        next++;
      }
    }

    @Override
    public void close() {
      // nothing held
    }
  }
}
