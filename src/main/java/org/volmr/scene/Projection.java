package org.volmr.scene;

import org.volmr.config.Echo;
import java.util.Locale;

/**
 * How samples along a ray combine into a pixel. Each projection says how many channels its
 * fragments carry and whether fragments must arrive in depth order.
 */
public enum Projection {
  /** Maximum intensity projection: one float in the volume's value units; order-free. */
  MIP("mip", 1, false, "VOLMR_MIP"),
  /** Minimum intensity projection: one float in value units; order-free. */
  MINIP("minip", 1, false, "VOLMR_MINIP"),
  /** Mean of the samples along the ray: (sum, count) per pixel, so bricks add up; order-free. */
  AVERAGE("average", 2, false, "VOLMR_AVERAGE"),
  /** Ray sum (X-ray / DRR): the integral of value along the ray, value x world length; order-free. */
  SUM("sum", 1, false, "VOLMR_SUM"),
  /**
   * Slice (multi-planar reformatting): the volume resampled on one plane perpendicular to the view,
   * through the centre by default; (value, 1) where the plane meets the volume, computed by the
   * averaging kernel over exactly one sample per ray; order-free.
   */
  SLICE("slice", 2, false, "VOLMR_AVERAGE"),
  /**
   * Isosurface: the first crossing of the iso value along the ray, refined linearly between samples,
   * shaded by the central-difference gradient: (depth, shade) per pixel; the nearest hit wins,
   * so it is order-free.
   */
  ISO("iso", 2, false, "VOLMR_ISO"),
  /** Front-to-back compositing with a 1D transfer function: premultiplied RGBA; needs depth order. */
  DVR("dvr", 4, true, "VOLMR_DVR");

  private final String id;
  private final int channels;
  private final boolean ordered;
  private final String define;

  Projection(String id, int channels, boolean ordered, String define) {
    this.id = id;
    this.channels = channels;
    this.ordered = ordered;
    this.define = define;
  }

  public String id() {
    return id;
  }

  /** Floats per pixel in a fragment. */
  public int channels() {
    return channels;
  }

  /** Whether fragments of a pixel must be combined front to back. */
  public boolean ordered() {
    return ordered;
  }

  /**
   * Whether fragments combine in any order to the same bits (max, min, the one slice sample, the
   * nearest hit): these carry depth rank 0 and merge in a map-side combiner. Sums (average, ray
   * sum) are order-free only up to float rounding, so their fragments keep the brick's index as
   * rank and are added in that order; DVR needs depth order.
   */
  public boolean exactlyOrderFree() {
    return this == MIP || this == MINIP || this == SLICE || this == ISO;
  }

  /** Channels of the finished image: 3 (RGB) for DVR, 1 otherwise. */
  public int finishedChannels() {
    return this == DVR ? 3 : 1;
  }

  /** The kernel's {@code -D} flag for this blend mode. */
  public String define() {
    return define;
  }

  /**
   * Whether the projection integrates along the ray (average, ray sum, DVR), so that the samples
   * at the ends of the ray's chord through the volume are weighted by the length they stand for.
   */
  public boolean integrates() {
    return this == AVERAGE || this == SUM || this == DVR;
  }

  public static Projection parse(String s) {
    String n = s == null ? "" : s.trim().toLowerCase(Locale.ROOT);
    for (Projection p : values()) {
      if (p.id.equals(n)) {
        return p;
      }
    }
    throw new IllegalArgumentException("unknown projection " + Echo.quote(s) + ": expected mip, minip, average, sum, slice, iso or dvr");
  }

  @Override
  public String toString() {
    return id;
  }
}
