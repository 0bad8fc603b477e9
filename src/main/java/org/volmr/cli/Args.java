package org.volmr.cli;

/** Parsing of the small value formats the commands take. */
final class Args {
  private Args() {}

  /** {@code X,Y,Z} positive integers. */
  static int[] dims(String s, String option) {
    String[] p = s.split(",");
    if (p.length != 3) {
      throw new IllegalArgumentException(option + " must be X,Y,Z, got '" + s + "'");
    }
    int[] d = new int[3];
    for (int i = 0; i < 3; i++) {
      try {
        d[i] = Integer.parseInt(p[i].trim());
      } catch (NumberFormatException e) {
        throw new IllegalArgumentException(option + " must be X,Y,Z integers, got '" + s + "'");
      }
      if (d[i] < 1) {
        throw new IllegalArgumentException(option + " components must be >= 1, got '" + s + "'");
      }
    }
    return d;
  }

  /** {@code X,Y,Z} positive finite numbers. */
  static double[] spacing(String s, String option) {
    String[] p = s.split(",");
    if (p.length != 3) {
      throw new IllegalArgumentException(option + " must be X,Y,Z, got '" + s + "'");
    }
    double[] d = new double[3];
    for (int i = 0; i < 3; i++) {
      try {
        d[i] = Double.parseDouble(p[i].trim());
      } catch (NumberFormatException e) {
        throw new IllegalArgumentException(option + " must be X,Y,Z numbers, got '" + s + "'");
      }
      if (!(d[i] > 0) || !Double.isFinite(d[i])) {
        throw new IllegalArgumentException(option + " components must be positive, got '" + s + "'");
      }
    }
    return d;
  }

  /** {@code X,Y,Z} finite numbers. */
  static double[] point(String s, String option) {
    String[] p = s.split(",");
    if (p.length != 3) {
      throw new IllegalArgumentException(option + " must be X,Y,Z, got '" + s + "'");
    }
    double[] d = new double[3];
    for (int i = 0; i < 3; i++) {
      try {
        d[i] = Double.parseDouble(p[i].trim());
      } catch (NumberFormatException e) {
        throw new IllegalArgumentException(option + " must be X,Y,Z numbers, got '" + s + "'");
      }
      if (!Double.isFinite(d[i])) {
        throw new IllegalArgumentException(option + " components must be finite, got '" + s + "'");
      }
    }
    return d;
  }

  /** {@code LO,HI} finite numbers. */
  static double[] pair(String s, String option) {
    String[] p = s.split(",");
    try {
      if (p.length == 2) {
        double lo = Double.parseDouble(p[0].trim());
        double hi = Double.parseDouble(p[1].trim());
        if (Double.isFinite(lo) && Double.isFinite(hi)) {
          return new double[] {lo, hi};
        }
      }
    } catch (NumberFormatException e) {
      // reported below
    }
    throw new IllegalArgumentException(option + " must be LO,HI numbers, got '" + s + "'");
  }

  /** {@code WxH} positive integers. */
  static int[] size(String s) {
    String[] p = s.toLowerCase(java.util.Locale.ROOT).split("x");
    if (p.length != 2) {
      throw new IllegalArgumentException("--size must be WxH, got '" + s + "'");
    }
    try {
      int w = Integer.parseInt(p[0].trim());
      int h = Integer.parseInt(p[1].trim());
      if (w < 1 || h < 1) {
        throw new IllegalArgumentException("--size must be at least 1x1, got '" + s + "'");
      }
      return new int[] {w, h};
    } catch (NumberFormatException e) {
      throw new IllegalArgumentException("--size must be WxH integers, got '" + s + "'");
    }
  }
}
