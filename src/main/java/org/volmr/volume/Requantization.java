package org.volmr.volume;

/**
 * The one requantisation rule: values in [lo, hi] spread over the integer levels 0..L of a
 * {@code uint8} or {@code uint16} dtype (L = 255 or 65535). A value v is stored as the level
 * {@code round((v - lo) * L / (hi - lo))}, clamped, and read back as {@code lo + level * (hi - lo) / L}:
 * the mapping {@link VolumeMeta#valueOffset} = lo, {@link VolumeMeta#valueScale} = (hi - lo) / L
 * records. Used by {@code import --requantize} (through {@link RequantizedSource}) and by the
 * trade-off harness's precision knob, so both store the same levels.
 */
public final class Requantization {
  private final DType target;
  private final double lo;
  private final double hi;
  private final double levels;
  private final double inv;

  public Requantization(DType target, double lo, double hi) {
    if (target != DType.UINT8 && target != DType.UINT16) {
      throw new IllegalArgumentException("--requantize takes uint8 or uint16, not " + target);
    }
    if (!Double.isFinite(lo) || !Double.isFinite(hi) || !(hi >= lo)) {
      throw new IllegalArgumentException("requantising needs a finite range LO <= HI, got " + lo + ", " + hi);
    }
    if (Math.max(Math.abs(lo), Math.abs(hi)) > Float.MAX_VALUE) {
      throw new IllegalArgumentException("--range " + lo + "," + hi + " reaches beyond what float32, the type VolMR renders in, holds"
          + " (magnitudes up to " + Float.MAX_VALUE + "): give a range within it");
    }
    this.target = target;
    this.lo = lo;
    this.hi = hi;
    this.levels = target.max();
    this.inv = hi > lo ? levels / (hi - lo) : 0;
  }

  public DType target() {
    return target;
  }

  /** value = offset + scale * stored. */
  public double scale() {
    return hi > lo ? (hi - lo) / levels : 1;
  }

  public double offset() {
    return lo;
  }

  /** The stored level of a value. */
  public double level(double v) {
    return Math.max(0, Math.min(levels, Math.rint((v - lo) * inv)));
  }

  /**
   * A brick of values (stored units {@code meta}'s mapping turns into values) requantised into
   * {@code out}: the levels in the target dtype, as {@code import --requantize} would have stored them.
   */
  public void apply(Brick in, VolumeMeta meta, Brick out) {
    int n = in.voxelCount();
    float[] f = new float[n];
    in.toFloats(f);
    meta.toValues(f, n);
    byte[] b = out.reset(in.index(), target, in.dims());
    for (int i = 0; i < n; i++) {
      target.put(b, i, level(f[i]));
    }
  }

  /**
   * {@code meta} for its bricks stored in this rule's levels: the dtype, the value mapping, and
   * each brick's min and max as the values of their levels (as a requantising import records them,
   * so culling sees the values the kernels sample). The value range stays the source's, so images
   * map to grey levels and default iso values as the source's do.
   */
  public VolumeMeta mapped(VolumeMeta meta) {
    VolumeMeta m = meta.copy();
    m.dtype = target.id();
    m.valueScale = scale();
    m.valueOffset = offset();
    for (BrickInfo b : m.bricks) {
      b.min = offset() + scale() * level(b.min);
      b.max = offset() + scale() * level(b.max);
    }
    return m;
  }
}
