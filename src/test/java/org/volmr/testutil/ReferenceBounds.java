package org.volmr.testutil;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import org.volmr.volume.VolumeMeta;

/**
 * The bounds a kernel's finished image keeps against the double-precision reference's, per
 * projection (docs/accuracy.md): nearest MIP, MinIP and slices exact; otherwise 1e-5 of the value
 * range (sums: of 20 times the largest magnitude; DVR and pre-integrated DVR: 1e-5 absolute);
 * isosurface shades within 1e-4 where the hit is unambiguous ({@code isoMargins} at least 1e-4 of
 * the range).
 */
public final class ReferenceBounds {
  private ReferenceBounds() {}

  /** Asserts {@code got} within {@code projection}'s bound of {@code expect}; {@code at} names the case. */
  public static void assertWithin(String projection, String interpolation, float[] expect, float[] got, VolumeMeta meta,
      float[] isoMargins, String at) {
    double range = meta.valueRange[1] - meta.valueRange[0];
    switch (projection) {
      case "mip":
      case "minip":
      case "slice":
        if ("nearest".equals(interpolation)) {
          assertEquals(0, Images.countDiff(expect, got), at + ": nearest differs");
        } else {
          assertTrue(Images.maxAbsDiff(expect, got) <= 1e-5 * range, at + ": error " + Images.maxAbsDiff(expect, got));
        }
        break;
      case "average":
        assertTrue(Images.maxAbsDiff(expect, got) <= 1e-5 * range, at + ": error " + Images.maxAbsDiff(expect, got));
        break;
      case "sum": {
        double scale = Math.max(Math.abs(meta.valueRange[0]), Math.abs(meta.valueRange[1])) * 20;
        assertTrue(Images.maxAbsDiff(expect, got) <= 1e-5 * scale, at + ": error " + Images.maxAbsDiff(expect, got));
        break;
      }
      case "dvr":
      case "preint":
        assertTrue(Images.maxAbsDiff(expect, got) <= 1e-5, at + ": error " + Images.maxAbsDiff(expect, got));
        break;
      case "iso":
        for (int p = 0; p < expect.length; p++) {
          if (isoMargins[p] >= 1e-4 * range) {
            assertEquals(expect[p], got[p], 1e-4, at + ": shade at pixel " + p);
          }
        }
        break;
      default:
        throw new AssertionError(projection);
    }
  }
}
