package org.volmr.config;

/**
 * How an error message shows a bad value it was given: quoted, on one line (control characters
 * as {@code ?}) and at most {@link #MAX_CHARS} characters, so that a 10 MB argument or a file's
 * binary junk cannot flood the terminal or break the one-line error rule.
 */
public final class Echo {
  /** Characters of a bad value an error message shows. */
  public static final int MAX_CHARS = 80;

  private Echo() {}

  /** {@code 'value'}, cut to {@link #MAX_CHARS} characters with the full length said when cut. */
  public static String quote(Object value) {
    return "'" + clip(value) + "'";
  }

  /** The value on one line, cut to {@link #MAX_CHARS} characters ("... (N characters)" when cut). */
  public static String clip(Object value) {
    String s = String.valueOf(value);
    int n = Math.min(s.length(), MAX_CHARS);
    StringBuilder b = new StringBuilder(n + 32);
    for (int i = 0; i < n; i++) {
      char c = s.charAt(i);
      b.append(Character.isISOControl(c) ? '?' : c);
    }
    if (s.length() > MAX_CHARS) {
      b.append("... (").append(s.length()).append(" characters)");
    }
    return b.toString();
  }

  /**
   * A whole message on one line: line breaks and other control characters become spaces or
   * {@code ?}, and the message is cut at {@code 4 * MAX_CHARS} characters beyond its first
   * {@code 4 * MAX_CHARS}, which keeps long paths whole while a runaway value is cut.
   */
  public static String oneLine(String message) {
    String s = message == null ? "" : message;
    int limit = 8 * MAX_CHARS;
    StringBuilder b = new StringBuilder(Math.min(s.length(), limit) + 32);
    for (int i = 0; i < s.length() && i < limit; i++) {
      char c = s.charAt(i);
      b.append(c == '\n' || c == '\r' || c == '\t' ? ' ' : Character.isISOControl(c) ? '?' : c);
    }
    if (s.length() > limit) {
      b.append("... (").append(s.length()).append(" characters)");
    }
    return b.toString().strip();
  }
}
