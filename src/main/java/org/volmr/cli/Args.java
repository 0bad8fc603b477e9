package org.volmr.cli;

import org.volmr.config.Echo;
/** Parsing of the small value formats the commands take; errors name the option and the text. */
final class Args {
  private Args() {}

  /** {@code n} comma-separated finite numbers. */
  private static double[] numbers(String s, String option, int n, String form) {
    if (s.split(",").length != n) {
      throw new IllegalArgumentException(option + " must be " + form + ", got " + Echo.quote(s));
    }
    return finite(s, option, form, s);
  }

  /**
   * Comma-separated finite numbers, any count; a fault names {@code option}, its {@code form} and
   * the whole value {@code given}.
   */
  static double[] finite(String s, String option, String form, String given) {
    String[] p = s.split(",", -1);
    double[] d = new double[p.length];
    for (int i = 0; i < p.length; i++) {
      try {
        d[i] = Double.parseDouble(p[i].trim());
      } catch (NumberFormatException e) {
        throw new IllegalArgumentException(option + " must be " + form + " numbers, got " + Echo.quote(given));
      }
      if (!Double.isFinite(d[i])) {
        throw new IllegalArgumentException(option + " components must be finite, got " + Echo.quote(given));
      }
    }
    return d;
  }

  /** {@code X,Y,Z} positive integers. */
  static int[] dims(String s, String option) {
    double[] d = numbers(s, option, 3, "X,Y,Z");
    int[] out = new int[3];
    for (int i = 0; i < 3; i++) {
      if (d[i] != Math.rint(d[i]) || d[i] < 1 || d[i] > Integer.MAX_VALUE) {
        throw new IllegalArgumentException(option + " components must be integers >= 1, got " + Echo.quote(s));
      }
      out[i] = (int) d[i];
    }
    return out;
  }

  /** {@code X,Y,Z} positive finite numbers. */
  static double[] spacing(String s, String option) {
    double[] d = numbers(s, option, 3, "X,Y,Z");
    for (double v : d) {
      if (!(v > 0)) {
        throw new IllegalArgumentException(option + " components must be positive, got " + Echo.quote(s));
      }
    }
    return d;
  }

  /** {@code X,Y,Z} finite numbers. */
  static double[] point(String s, String option) {
    return numbers(s, option, 3, "X,Y,Z");
  }

  /** {@code LO,HI} finite numbers. */
  static double[] pair(String s, String option) {
    return numbers(s, option, 2, "LO,HI");
  }

  /** {@code WxH} positive integers. */
  static int[] size(String s) {
    String[] p = s.toLowerCase(java.util.Locale.ROOT).split("x");
    if (p.length != 2) {
      throw new IllegalArgumentException("--size must be WxH, got " + Echo.quote(s));
    }
    try {
      int w = Integer.parseInt(p[0].trim());
      int h = Integer.parseInt(p[1].trim());
      if (w < 1 || h < 1) {
        throw new IllegalArgumentException("--size must be at least 1x1, got " + Echo.quote(s));
      }
      return new int[] {w, h};
    } catch (NumberFormatException e) {
      throw new IllegalArgumentException("--size must be WxH integers, got " + Echo.quote(s));
    }
  }
}
