package org.volmr.render;

import org.volmr.scene.Camera;
import org.volmr.scene.Scene;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * The sampling lattice of one frame, shared by the reference renderer and the OpenCL path.
 *
 * <p>Ray casting samples every ray at {@code t_k = base + k * dt} (t measured along the ray from
 * its origin). Plane cutting samples at the planes {@code depth_k = base + k * dt} perpendicular
 * to the view ({@code depth} measured along the view direction from the eye), i.e. at
 * {@code t_k = (base + k * dt) / c} with {@code c = dot(rayDir, viewDir)}. {@code base} is fixed per
 * frame by the whole volume: half a step past the depth of its nearest corner (not before the
 * eye). For orthographic cameras {@code c = 1}: both samplers take the very same samples, on planes
 * shared by all rays and bricks. Under perspective, ray casting samples on spheres around the eye
 * and plane cutting on planes.
 *
 * <p>A box is half-open, {@code [lo, hi)} per axis. Its lattice range along a ray is the
 * intersection of per-axis ranges computed from the face planes alone, so two bricks sharing a
 * face compute the same boundary index from the same double value, and their ranges tile the
 * volume's range exactly: each sample belongs to exactly one brick. Samples are also clipped to
 * depths {@code [near, far)} from the eye (and never behind the eye).
 *
 * <p>A jittered lattice ({@link #jittered}, a scene's {@code jitter}) moves each ray's index 0 on by
 * a fraction {@code j} in [0, 1) of a step, a hash of the ray's global pixel, the frame and the seed
 * ({@link #jitterOffset}): ray (col, row) samples at {@code t_k = (base + j * dt) + k * dt}, its own
 * lattice {@link #ray}, which every brick computes alike, so bricking changes nothing.
 */
public final class FrameGeometry {
  private final Camera camera;
  private final double[] spacing;
  private final double dt;
  private final double base;
  private final boolean planes;
  private final double near;
  private final double far;
  private final boolean single;
  /** 1 / dt where dt is a power of two (dividing by it then equals multiplying by this, bit for bit), else NaN. */
  private final double invDt;
  /** Whether each ray's lattice is offset by {@link #jitterOffset} of its pixel, {@link #jitterFrame} and {@link #jitterSeed}. */
  private final boolean jitter;
  private final int jitterFrame;
  private final long jitterSeed;

  public FrameGeometry(Scene scene, int frame, VolumeMeta meta) {
    this(scene.camera(frame, meta), meta, scene, frame, scene.worldStep(meta));
  }

  private FrameGeometry(Camera camera, VolumeMeta meta, Scene scene, int frame, double dt) {
    this(scene.jitters(), frame, scene.jitterSeed,
        camera, meta.spacing, dt, scene.projectionMode() == org.volmr.scene.Projection.SLICE
        ? camera.distance() + scene.sliceOffset(frame) : baseOf(camera, meta, dt),
        scene.planeCutting() || scene.projectionMode() == org.volmr.scene.Projection.SLICE, scene.near, scene.farDepth(),
        scene.projectionMode() == org.volmr.scene.Projection.SLICE);
  }

  /** Ray-casting lattice of {@code camera} over a volume with world step {@code dt}, unclipped. */
  public FrameGeometry(Camera camera, VolumeMeta meta, double dt) {
    this(camera, meta, dt, false, 0, Double.POSITIVE_INFINITY);
  }

  /** The lattice of {@code camera} over a volume, with world step {@code dt}. */
  public FrameGeometry(Camera camera, VolumeMeta meta, double dt, boolean planeCutting, double near, double far) {
    this(camera, meta.spacing, dt, baseOf(camera, meta, dt), planeCutting, near, far, false);
  }

  /** A ray-casting lattice, unclipped, with index 0 at parameter {@code t0}. */
  public FrameGeometry(Camera camera, double[] spacing, double dt, double t0) {
    this(camera, spacing, dt, t0, false, 0, Double.POSITIVE_INFINITY, false);
  }

  /**
   * A lattice given in full (as carried by a SubVolumeKey); {@code single} keeps only index 0 (the
   * slice plane at depth {@code base}).
   */
  public FrameGeometry(Camera camera, double[] spacing, double dt, double base, boolean planeCutting, double near, double far,
      boolean single) {
    this(false, 0, 0, camera, spacing, dt, base, planeCutting, near, far, single);
  }

  private FrameGeometry(boolean jitter, int jitterFrame, long jitterSeed, Camera camera, double[] spacing, double dt,
      double base, boolean planeCutting, double near, double far, boolean single) {
    if (!(dt > 0) || !Double.isFinite(dt)) {
      throw new IllegalArgumentException("step must be positive, got " + dt);
    }
    if (!(near >= 0) || !(far > near)) {
      throw new IllegalArgumentException("clipping needs 0 <= near < far, got near " + near + ", far " + far);
    }
    this.camera = camera;
    this.spacing = spacing.clone();
    this.dt = dt;
    this.base = base;
    this.planes = planeCutting;
    this.near = near;
    this.far = far;
    this.single = single;
    this.invDt = exactInverse(dt);
    this.jitter = jitter;
    this.jitterFrame = jitterFrame;
    this.jitterSeed = jitterSeed;
  }

  /** {@code g}'s lattice, unjittered, with index 0 at {@code base} ({@link #ray}). */
  private FrameGeometry(FrameGeometry g, double base) {
    this.camera = g.camera;
    this.spacing = g.spacing;
    this.dt = g.dt;
    this.base = base;
    this.planes = g.planes;
    this.near = g.near;
    this.far = g.far;
    this.single = g.single;
    this.invDt = g.invDt;
    this.jitter = false;
    this.jitterFrame = 0;
    this.jitterSeed = 0;
  }

  /**
   * This lattice jittered: each ray's index 0 moved on by {@link #jitterOffset}{@code (col, row,
   * frame, seed)} steps ({@link #ray}). A single plane (a slice) is never jittered.
   */
  public FrameGeometry jittered(int frame, long seed) {
    if (single) {
      throw new IllegalArgumentException("a single plane (a slice) has no lattice to jitter");
    }
    return new FrameGeometry(true, frame, seed, camera, spacing, dt, base, planes, near, far, false);
  }

  /** Whether each ray has its own lattice ({@link #ray}). */
  public boolean isJittered() {
    return jitter;
  }

  /** The frame a jittered lattice's offsets hash (0 unjittered). */
  public int jitterFrame() {
    return jitterFrame;
  }

  /** The seed a jittered lattice's offsets hash (0 unjittered). */
  public long jitterSeed() {
    return jitterSeed;
  }

  /**
   * The lattice of the ray through pixel ({@code col}, {@code row}) of the image: this one, or where
   * jittered, the same step with index 0 at {@code base + j * dt} (rounded once), {@code j =
   * jitterOffset(col, row, frame, seed)}. Its range, chord and edge weights are then those of that
   * ray's own lattice, so the end weights stay exact (they add up to the chord).
   */
  public FrameGeometry ray(int col, int row) {
    return jitter ? new FrameGeometry(this, base + jitterOffset(col, row, jitterFrame, jitterSeed) * dt) : this;
  }

  private static final long GOLDEN = 0x9E3779B97F4A7C15L;

  /** splitmix64's finaliser (Steele, Lea and Flood 2014): a bijection of the 64-bit integers that mixes every bit. */
  static long mix64(long z) {
    z = (z ^ (z >>> 30)) * 0xBF58476D1CE4E5B9L;
    z = (z ^ (z >>> 27)) * 0x94D049BB133111EBL;
    return z ^ (z >>> 31);
  }

  /**
   * The jitter of a ray, a fraction of a step in [0, 1): integer arithmetic alone (two's-complement
   * 64-bit, wrapping), then the top 53 bits as a double, exact. With {@code G = 0x9E3779B97F4A7C15}
   * and {@code mix64} splitmix64's finaliser: {@code h = mix64(seed + G)}, then for {@code v} in
   * frame, row, column (each as an unsigned 32-bit value) {@code h = mix64((h ^ v) + G)}; {@code j =
   * (h >>> 11) * 2^-53}. It depends on the global pixel, the frame and the seed alone.
   */
  public static double jitterOffset(int col, int row, int frame, long seed) {
    long h = mix64(seed + GOLDEN);
    h = mix64((h ^ (frame & 0xFFFFFFFFL)) + GOLDEN);
    h = mix64((h ^ (row & 0xFFFFFFFFL)) + GOLDEN);
    h = mix64((h ^ (col & 0xFFFFFFFFL)) + GOLDEN);
    return (h >>> 11) * 0x1p-53;
  }

  /**
   * {@code 1 / v} when {@code v} is a power of two whose inverse is a normal double, so that
   * {@code x / v == x * exactInverse(v)} for every x (both round the same exact value); else NaN.
   */
  static double exactInverse(double v) {
    if (!(v > 0) || Double.isInfinite(v) || v != Math.scalb(1.0, Math.getExponent(v))) {
      return Double.NaN;
    }
    double inv = 1 / v;
    return inv >= Double.MIN_NORMAL && !Double.isInfinite(inv) ? inv : Double.NaN;
  }

  private static double baseOf(Camera camera, VolumeMeta meta, double dt) {
    double[] lo = Scene.boxLo(meta);
    double[] hi = Scene.boxHi(meta);
    double min = Double.POSITIVE_INFINITY;
    double[] p = new double[3];
    for (int c = 0; c < 8; c++) {
      p[0] = (c & 1) == 0 ? lo[0] : hi[0];
      p[1] = (c & 2) == 0 ? lo[1] : hi[1];
      p[2] = (c & 4) == 0 ? lo[2] : hi[2];
      min = Math.min(min, camera.depth(p));
    }
    return Math.max(0, min) + 0.5 * dt;
  }

  public Camera camera() {
    return camera;
  }

  /** Step between samples (ray casting) or planes (plane cutting), world units. */
  public double dt() {
    return dt;
  }

  /** Parameter (or depth) of lattice index 0. */
  public double t0() {
    return base;
  }

  public boolean planeCutting() {
    return planes;
  }

  public double near() {
    return near;
  }

  public double far() {
    return far;
  }

  /** Whether only lattice index 0 (a slice plane) is sampled. */
  public boolean singlePlane() {
    return single;
  }

  public double[] spacing() {
    return spacing.clone();
  }

  /** {@link #cosine}, for the device's ray set-up. */
  double cosineOf(double[] d) {
    return cosine(d);
  }

  /** 1 / dt where dt is a power of two, else NaN ({@link #exactInverse}). */
  double invDt() {
    return invDt;
  }

  /** Cosine between a ray direction and the view direction (1 for orthographic rays). */
  private double cosine(double[] d) {
    double[] f = camera.dirRef();
    return d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
  }

  /** Ray parameter step between consecutive samples of a ray with direction {@code d}. */
  public double step(double[] d) {
    return planes ? dt / cosine(d) : dt;
  }

  /** Ray parameter of lattice index k on a ray with direction {@code d}. */
  public double t(double[] d, long k) {
    double t = base + k * dt;
    return planes ? t / cosine(d) : t;
  }

  /** Ray parameter of lattice index k for the camera's own direction (all rays of an orthographic camera). */
  public double t(long k) {
    return t(camera.dirRef(), k);
  }

  /** As {@link #range(double[], double[], double[], double[], long[])} along the camera's direction. */
  public boolean range(double[] o, double[] lo, double[] hi, long[] out) {
    return range(o, camera.dirRef(), lo, hi, out);
  }

  /**
   * Lattice indices {@code [out[0], out[1])} of the samples of ray (o, d) inside box
   * {@code [lo, hi)} and the clipping depths.
   *
   * @return whether the range holds at least one sample
   */
  public boolean range(double[] o, double[] d, double[] lo, double[] hi, long[] out) {
    return (cut(o, d, lo, hi, out, null) & 1) != 0;
  }

  /**
   * {@link #range(double[], double[], double[], double[], long[])} and {@link #chord} of one box in
   * one pass, sharing the face parameters {@code (lo - o) / d} and {@code (hi - o) / d}: the same
   * values, bit for bit, as the two calls give.
   *
   * @return bit 0: the range holds a sample; bit 1: the chord has positive length
   */
  public int rangeAndChord(double[] o, double[] d, double[] lo, double[] hi, long[] range, double[] chord) {
    return cut(o, d, lo, hi, range, chord);
  }

  /**
   * The part of ray (o, d) inside box {@code [lo, hi]} and the clipping depths, as ray parameters
   * {@code out[0] = tIn, out[1] = tOut} (the continuous chord whose lattice samples
   * {@link #range} counts).
   *
   * @return whether the chord has positive length
   */
  public boolean chord(double[] o, double[] d, double[] lo, double[] hi, double[] out) {
    return (cut(o, d, lo, hi, null, out) & 2) != 0;
  }

  /**
   * The cut of box {@code [lo, hi)} for the rays of one direction {@code d} (all rays of an
   * orthographic camera): {@link #rangeAndChord} with what depends only on the direction and the box
   * (its cosine, the clipping indices, each axis's orientation) computed once. The same values, bit
   * for bit; the arrays are not copied and must not change while it is used.
   */
  public BoxCut boxCut(double[] d, double[] lo, double[] hi) {
    return new BoxCut(d, lo, hi);
  }

  /** {@link #boxCut}: one box, one direction, many origins. */
  public final class BoxCut {
    private final double[] d;
    private final double[] lo;
    private final double[] hi;
    /** The direction runs toward the view (cut's cosine is positive). */
    private final boolean ahead;
    private final double scale;
    private final long k0Clip;
    private final long k1Clip;
    private final double tInClip;
    private final double tOutClip;

    private BoxCut(double[] d, double[] lo, double[] hi) {
      this.d = d;
      this.lo = lo;
      this.hi = hi;
      double c = cosine(d);
      ahead = c > 0;
      scale = planes ? c : 1;
      boolean clipNear = near > 0 || camera.isPerspective();
      long k0 = clipNear ? ceilIndex(near / c, scale) : Long.MIN_VALUE;
      long k1 = Double.isInfinite(far) ? Long.MAX_VALUE : ceilIndex(far / c, scale);
      if (single) {
        k0 = Math.max(k0, 0);
        k1 = Math.min(k1, 1);
      }
      k0Clip = k0;
      k1Clip = k1;
      tInClip = clipNear ? near / c : Double.NEGATIVE_INFINITY;
      tOutClip = far / c;
    }

    /** Whether the direction runs toward the view (else every cut is empty). */
    boolean ahead() {
      return ahead;
    }

    // what depends on the direction alone, for a device that cuts as cut does (raysetup.cl)
    double scale() {
      return scale;
    }

    double tInClip() {
      return tInClip;
    }

    double tOutClip() {
      return tOutClip;
    }

    long k0Clip() {
      return k0Clip;
    }

    long k1Clip() {
      return k1Clip;
    }

    /**
     * {@link FrameGeometry#rangeAndChord}{@code (o, d, lo, hi, range, chord)}; either array may be
     * null (not computed; without {@code chord}, bit 1 of the result is 0).
     */
    public int cut(double[] o, long[] range, double[] chord) {
      if (!ahead) {
        return 0;
      }
      long k0 = range != null ? k0Clip : Long.MIN_VALUE;
      long k1 = range != null ? k1Clip : Long.MAX_VALUE;
      double tIn = tInClip;
      double tOut = tOutClip;
      for (int a = 0; a < 3; a++) {
        double da = d[a];
        double oa = o[a];
        if (da == 0) {
          if (oa >= lo[a] && oa < hi[a]) {
            continue;
          }
          return 0;
        }
        double t1 = (lo[a] - oa) / da;
        double t2 = (hi[a] - oa) / da;
        // lo <= hi and rounding is monotone: the ray meets the lo face first where da > 0 (t1 <= t2),
        // else the hi face; so the entry and exit need no min and max (Math's, which order signed
        // zeros and NaN, cost more than the divisions here; a zero's sign cannot change a range or a weight)
        double tNear;
        double tFar;
        if (da > 0) {
          tNear = t1;
          tFar = t2;
          if (range != null) {
            k0 = Math.max(k0, ceilIndex(t1, scale));
            k1 = Math.min(k1, ceilIndex(t2, scale));
          }
        } else {
          tNear = t2;
          tFar = t1;
          if (range != null) {
            k0 = Math.max(k0, aboveIndex(t2, scale));
            k1 = Math.min(k1, aboveIndex(t1, scale));
          }
        }
        if (chord != null) {
          tIn = tNear > tIn ? tNear : tIn;
          tOut = tFar < tOut ? tFar : tOut;
        }
      }
      if (range != null) {
        range[0] = k0;
        range[1] = k1;
      }
      if (chord != null) {
        chord[0] = tIn;
        chord[1] = tOut;
        return (k1 > k0 ? 1 : 0) | (tOut > tIn ? 2 : 0);
      }
      return k1 > k0 ? 1 : 0;
    }
  }

  /**
   * Ray (o, d) against box {@code [lo, hi)} and the clipping depths, from the face parameters
   * {@code (lo - o) / d} and {@code (hi - o) / d}: the lattice range into {@code range} and the
   * continuous chord into {@code chord}, each only where its array is given (nothing is written
   * when the ray misses the box's slab on an axis it runs parallel to, or runs away from the view).
   *
   * @return bit 0: the range holds a sample; bit 1: the chord has positive length (0 without {@code chord})
   */
  private int cut(double[] o, double[] d, double[] lo, double[] hi, long[] range, double[] chord) {
    return new BoxCut(d, lo, hi).cut(o, range, chord);
  }

  /**
   * Length weights of a ray's first and last lattice samples in the box, in steps, minus the
   * interior samples' weight of 1 (so 0 means "weighted as an interior sample"). Every sample stands
   * for the segment between the midpoints to its neighbours; the first one's reaches back to the
   * chord's entry {@code tIn} and the last one's forward to its exit {@code tOut}, so the weights
   * of a ray's samples add up to the chord length exactly and ray integrals converge at order 2
   * to the integral over the box (the composite midpoint rule with its end cells cut or stretched
   * to the chord). {@code range} is the ray's lattice range in the box ({@link #range}) and
   * {@code chord} its {@link #chord}; out[0] is the extra weight of sample {@code range[0]},
   * out[1] that of sample {@code range[1] - 1} (for a ray of one sample both apply to it).
   */
  public void edgeWeights(double[] d, long[] range, double[] chord, double[] out) {
    double first;
    double last;
    if (planes) {
      double st = step(d);
      first = (t(d, range[0]) - chord[0]) / st;
      last = (chord[1] - t(d, range[1] - 1)) / st;
    } else {
      // st = dt: the division by a power of two is a multiplication
      first = steps(t(d, range[0]) - chord[0]);
      last = steps(chord[1] - t(d, range[1] - 1));
    }
    // within [0, 1] by construction (t_first >= tIn > t_first - step); clamp against rounding
    out[0] = Math.max(0, Math.min(1, first)) - 0.5;
    out[1] = Math.max(0, Math.min(1, last)) - 0.5;
  }

  /** {@code x / dt}, by a multiplication where that gives the same bits. */
  private double steps(double x) {
    return invDt == invDt ? x * invDt : x / dt;
  }

  /** Smallest k with {@code t_k >= t}. */
  private long ceilIndex(double t, double scale) {
    return ceilToLong(steps(t * scale - base));
  }

  /** Largest k with {@code t_k <= t}. */
  private long floorIndex(double t, double scale) {
    return floorToLong(steps(t * scale - base));
  }

  /**
   * {@code (long) Math.ceil(x)}, the same for every double (NaN, infinities and values past long's
   * range included), by a truncation below 2^52: the JVM's first compiler calls a library routine
   * for {@code Math.ceil}, which took a fifth of a one-frame render's ray set-up.
   */
  static long ceilToLong(double x) {
    if (!(Math.abs(x) < 0x1p52)) {
      return (long) Math.ceil(x);
    }
    long k = (long) x;
    return k < x ? k + 1 : k;
  }

  /** {@code (long) Math.floor(x)}, the same for every double, as {@link #ceilToLong}. */
  static long floorToLong(double x) {
    if (!(Math.abs(x) < 0x1p52)) {
      return (long) Math.floor(x);
    }
    long k = (long) x;
    return k > x ? k - 1 : k;
  }

  /**
   * Smallest k with {@code t_k > t}: {@link #floorIndex} + 1, saturated, so that a face parameter
   * past long's range (a ray all but parallel to the face, a direction component below about
   * 1e-18) gives the last index rather than wrapping to the first, which emptied the ray.
   */
  private long aboveIndex(double t, double scale) {
    long f = floorIndex(t, scale);
    return f == Long.MAX_VALUE ? f : f + 1;
  }

  // ---------------------------------------------------------------- the kept region (crop box, clip planes)

  /**
   * Ray (o, d) against a {@link KeptRegion}: its lattice range and chord in the kept box
   * ({@link #rangeAndChord}), then cut by each plane ({@link #clipToPlanes}). Both arrays are
   * written whenever the result is not 0.
   *
   * @return bit 0: the range holds a sample; bit 1: the chord has positive length
   */
  public int keptCut(double[] o, double[] d, KeptRegion region, long[] range, double[] chord) {
    int hit = rangeAndChord(o, d, region.loRef(), region.hiRef(), range, chord);
    return clipToPlanes(o, d, region, hit, range, chord);
  }

  /**
   * Cuts a ray's lattice range and chord in the kept box ({@code hit}: what the box's cut returned,
   * both arrays written unless it is 0) by the region's half-spaces {@code n . p <= d}. Where the
   * ray runs toward the outside of a plane ({@code n . dir > 0}) the plane's parameter
   * {@code t* = (d - n . o) / (n . dir)} ends the chord and the lattice keeps {@code t_k <= t*};
   * where toward the inside it starts the chord and the lattice keeps {@code t_k >= t*}: the plane
   * itself is kept. A ray parallel to a plane is kept or not whole, by {@code n . o <= d}. Each ray's
   * cut is computed from its own origin and direction alone, so every brick sees the same.
   */
  int clipToPlanes(double[] o, double[] d, KeptRegion region, int hit, long[] range, double[] chord) {
    if (hit == 0) {
      return 0;
    }
    double scale = planes ? cosine(d) : 1;
    for (double[] p : region.planesRef()) {
      double nd = p[0] * d[0] + p[1] * d[1] + p[2] * d[2];
      double no = p[0] * o[0] + p[1] * o[1] + p[2] * o[2];
      if (nd == 0) {
        if (no > p[3]) {
          range[1] = range[0];
          chord[1] = chord[0];
          return 0;
        }
        continue;
      }
      double ts = (p[3] - no) / nd;
      if (nd > 0) {
        range[1] = Math.min(range[1], aboveIndex(ts, scale));
        chord[1] = ts < chord[1] ? ts : chord[1];
      } else {
        range[0] = Math.max(range[0], ceilIndex(ts, scale));
        chord[0] = ts > chord[0] ? ts : chord[0];
      }
    }
    return (range[1] > range[0] ? 1 : 0) | (chord[1] > chord[0] ? 2 : 0);
  }

  // ---------------------------------------------------------------- short chords

  /**
   * Whether a ray whose cut of the volume (or of the region kept) gave {@code hit}
   * ({@link #rangeAndChord}, {@link #keptCut}) takes a short chord's sample: its chord has positive
   * length but holds no lattice sample (it is shorter than a step), and the lattice is not a single
   * slice plane. Such a ray takes one sample at its chord's midpoint ({@link #midpoint}), in the
   * brick that owns that point ({@link #owns}), weighted by the chord's length
   * ({@link #shortChordWeights}), so every chord has its integral.
   */
  public boolean shortChord(int hit) {
    return !single && (hit & 3) == 2;
  }

  /** Ray parameter of a short chord's one sample: the middle of {@code chord} ({@code [tIn, tOut]}). */
  public static double midpoint(double[] chord) {
    return chord[0] + 0.5 * (chord[1] - chord[0]);
  }

  /**
   * Whether box {@code [lo, hi)} owns the point of parameter {@code t} on ray (o, d), judged as
   * {@link #range} judges lattice samples: per axis against the face parameters, in the lattice's
   * index units ({@code (t * scale - base) / dt}), half-open on the side the lattice's ranges are.
   * Bricks sharing a face compute its parameter from the same doubles, so at most one brick of a
   * volume owns a point, and exactly one owns a point inside the volume's box.
   */
  public boolean owns(double[] o, double[] d, double[] lo, double[] hi, double t) {
    double scale = planes ? cosine(d) : 1;
    double u = steps(t * scale - base);
    for (int a = 0; a < 3; a++) {
      double da = d[a];
      double oa = o[a];
      if (da == 0) {
        if (!(oa >= lo[a] && oa < hi[a])) {
          return false;
        }
        continue;
      }
      double u1 = steps((lo[a] - oa) / da * scale - base);
      double u2 = steps((hi[a] - oa) / da * scale - base);
      if (da > 0 ? !(u1 <= u && u < u2) : !(u2 < u && u <= u1)) {
        return false;
      }
    }
    return true;
  }

  /**
   * {@link #edgeWeights} for a short chord's one sample: its weight is the chord's length in steps
   * {@code L}, split over the two ends as {@code out[0] = out[1] = L / 2 - 1/2} (so
   * {@code 1 + out[0] + out[1] = L}; as end segments, each half of the chord).
   */
  public void shortChordWeights(double[] d, double[] chord, double[] out) {
    double len = chord[1] - chord[0];
    double steps = planes ? len / step(d) : steps(len);
    out[0] = out[1] = 0.5 * steps - 0.5;
  }

  /**
   * Whether ray (o, d) takes a sample in box {@code [lo, hi)} (a brick's owned box): a lattice sample
   * inside the region {@code region} keeps (null: the volume's box {@code [vlo, vhi)}), or the
   * midpoint of a short chord there ({@link #shortChord}) that the box owns. What
   * {@link BrickRays#compute} gives a count above 0, ray by ray.
   */
  public boolean samplesIn(double[] o, double[] d, double[] lo, double[] hi, KeptRegion region, double[] vlo, double[] vhi) {
    long[] range = new long[2];
    long[] whole = new long[2];
    double[] chord = new double[2];
    int hit = region != null ? keptCut(o, d, region, whole, chord) : rangeAndChord(o, d, vlo, vhi, whole, chord);
    if (range(o, d, lo, hi, range) && (hit & 1) != 0 && Math.min(range[1], whole[1]) > Math.max(range[0], whole[0])) {
      return true;
    }
    return shortChord(hit) && owns(o, d, lo, hi, midpoint(chord));
  }

  /** World low corner of a brick's owned box: {@code (origin - 0.5) * spacing}. */
  public static double[] ownedLo(BrickInfo b, double[] spacing) {
    return new double[] {
      (b.origin[0] - 0.5) * spacing[0], (b.origin[1] - 0.5) * spacing[1], (b.origin[2] - 0.5) * spacing[2]
    };
  }

  /** World high corner of a brick's owned box: {@code (origin + size - 0.5) * spacing}. */
  public static double[] ownedHi(BrickInfo b, double[] spacing) {
    return new double[] {
      (b.origin[0] + b.size[0] - 0.5) * spacing[0],
      (b.origin[1] + b.size[1] - 0.5) * spacing[1],
      (b.origin[2] + b.size[2] - 0.5) * spacing[2]
    };
  }
}
