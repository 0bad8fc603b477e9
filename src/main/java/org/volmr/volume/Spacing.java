package org.volmr.volume;

import java.util.Locale;

/**
 * The one rule every voxel spacing meets at import, however it arrives (raw and image-stack
 * {@code --spacing}, NRRD {@code spacings} or {@code space directions}, NIfTI {@code pixdim}, the
 * generator): three finite positive numbers, each within {@link #MIN}..{@link #MAX}, the largest
 * at most {@link #MAX_RATIO} times the smallest.
 *
 * <p>Why these bounds: renderers sample each ray at a step of the smallest spacing, so a ray
 * along a coarse axis takes (largest / smallest) samples per voxel, and the OpenCL kernels hold
 * positions and steps in single precision. The most anisotropic acquisitions in use stay far
 * below the ratio bound (thick-slice clinical MR about 0.4 mm by 10 mm, 25; confocal stacks 0.05 um
 * by 2-10 um, 40-200; serial-section and block-face electron microscopy 4-10 nm by 30-1000 nm,
 * under 250). The absolute bounds keep the kernels as accurate as at spacing 1 (ExtremeVolumesTest
 * renders 1e-9 and 1e9 against the reference; at 1e-11 trilinear MIP was off by 0.16% of the
 * range) and a volume's extent, squared, inside float's range; electron microscopy in metres
 * (4e-9) passes, a map of 1e-10 m voxels is given in nm or angstroms.
 */
public final class Spacing {
  /** Largest ratio of the largest spacing to the smallest. */
  public static final double MAX_RATIO = 1e4;
  /** Smallest spacing. */
  public static final double MIN = 1e-9;
  /** Largest spacing. */
  public static final double MAX = 1e9;

  private Spacing() {}

  /**
   * What is wrong with {@code s}, or {@code null} when it meets the rule: e.g. "the z spacing is 0,
   * expected a positive finite number".
   */
  public static String fault(double[] s) {
    if (s == null || s.length != 3) {
      return "expected three spacings x,y,z, got " + (s == null ? "none" : s.length);
    }
    for (int a = 0; a < 3; a++) {
      if (!(s[a] > 0) || Double.isInfinite(s[a])) {
        return "the " + "xyz".charAt(a) + " spacing is " + num(s[a]) + ", expected a positive finite number";
      }
    }
    for (int a = 0; a < 3; a++) {
      if (s[a] < MIN || s[a] > MAX) {
        return "the " + "xyz".charAt(a) + " spacing " + num(s[a]) + " lies outside " + num(MIN) + ".." + num(MAX)
            + ", the range the renderers' single-precision arithmetic holds; give it in other units (e.g. mm or um)";
      }
    }
    double lo = Math.min(s[0], Math.min(s[1], s[2]));
    double hi = Math.max(s[0], Math.max(s[1], s[2]));
    if (hi > MAX_RATIO * lo) {
      return "the largest spacing " + num(hi) + " is " + num(hi / lo) + " times the smallest " + num(lo) + ", more than the "
          + num(MAX_RATIO) + " VolMR renders (a ray along the coarse axis would take that many samples per voxel);"
          + " check that every axis is in the same units";
    }
    return null;
  }

  /**
   * Checks a spacing given as a parameter ({@code --spacing}).
   *
   * @param name the file the spacing is for, for the message
   * @param what where the spacing came from, e.g. {@code --spacing 1,1,1e-6}
   * @return a copy of {@code s}
   * @throws IllegalArgumentException "NAME: WHAT: fault" when the rule fails
   */
  public static double[] checkParameter(String name, String what, double[] s) {
    String fault = fault(s);
    if (fault != null) {
      throw new IllegalArgumentException(name + ": " + what + ": " + fault);
    }
    return s.clone();
  }

  /**
   * Checks a spacing read from a file's header.
   *
   * @param what the header field it came from, e.g. {@code spacings 1 1 0}
   * @throws VolumeFormatException "NAME: WHAT: fault" when the rule fails
   */
  public static double[] checkHeader(String name, String what, double[] s) throws VolumeFormatException {
    String fault = fault(s);
    if (fault != null) {
      throw new BadContentException(name, what + ": " + fault);
    }
    return s.clone();
  }

  /** {@code 1,1,2.5}, or {@code none}. */
  public static String list(double[] s) {
    if (s == null) {
      return "none";
    }
    StringBuilder b = new StringBuilder();
    for (double v : s) {
      b.append(b.length() == 0 ? "" : ",").append(num(v));
    }
    return b.toString();
  }

  /** {@code 1}, {@code 0.25}, {@code 1e-6}, {@code 1e300}: six significant digits at most, exact for the common values. */
  static String num(double v) {
    if (!Double.isFinite(v)) {
      return String.valueOf(v);
    }
    if (v == 0) {
      return "0";
    }
    java.math.BigDecimal d = new java.math.BigDecimal(v).round(new java.math.MathContext(6)).stripTrailingZeros();
    double a = Math.abs(v);
    if (a >= 1e-3 && a < 1e7) {
      return d.toPlainString();
    }
    String digits = d.unscaledValue().abs().toString();
    int exp = digits.length() - 1 - d.scale();
    return (v < 0 ? "-" : "") + (digits.length() == 1 ? digits : digits.charAt(0) + "." + digits.substring(1)) + "e" + exp;
  }
}
