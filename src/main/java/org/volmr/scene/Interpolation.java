package org.volmr.scene;

import org.volmr.config.Echo;
import java.util.Locale;

/** How a sample position is turned into a value. */
public enum Interpolation {
  /** The voxel whose centre is nearest: {@code floor(p + 0.5)} per axis, clamped to the volume. */
  NEAREST("nearest", "VOLMR_NEAREST"),
  /** Trilinear over the 8 surrounding voxel centres, clamp-to-edge at the volume's faces. */
  TRILINEAR("trilinear", "VOLMR_TRILINEAR"),
  /**
   * Tricubic Catmull-Rom over the 4x4x4 surrounding voxels (interpolating, third-order accurate),
   * clamp-to-edge; needs 2 ghost voxels.
   */
  CUBIC("cubic", "VOLMR_CUBIC");

  private final String id;
  private final String define;

  Interpolation(String id, String define) {
    this.id = id;
    this.define = define;
  }

  public String id() {
    return id;
  }

  public String define() {
    return define;
  }

  public static Interpolation parse(String s) {
    String n = s == null ? "" : s.trim().toLowerCase(Locale.ROOT);
    for (Interpolation p : values()) {
      if (p.id.equals(n)) {
        return p;
      }
    }
    throw new IllegalArgumentException("unknown interpolation " + Echo.quote(s) + ": expected nearest, trilinear or cubic");
  }

  @Override
  public String toString() {
    return id;
  }
}
