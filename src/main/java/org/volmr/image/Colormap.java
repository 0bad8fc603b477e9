package org.volmr.image;

import java.io.BufferedReader;
import java.io.IOException;
import java.io.InputStream;
import java.io.InputStreamReader;
import java.io.UncheckedIOException;
import java.nio.charset.StandardCharsets;

/**
 * The PNG colour maps of the one-channel projections: {@code grey} (the values as they are) and
 * {@code viridis}, matplotlib's published 256-entry table (resource {@code viridis.txt}, copied
 * from matplotlib 3.11.2's {@code _cm_listed.py}), looked up like matplotlib's
 * {@code ListedColormap}: value v in [0, 1] takes entry {@code round(v * 255)}, without
 * interpolation between entries.
 */
public final class Colormap {
  /** Entries of the viridis table. */
  public static final int ENTRIES = 256;
  private static final float[][] VIRIDIS = readTable("viridis.txt");

  private Colormap() {}

  /** The viridis entry {@code i} as {r, g, b} in [0, 1]. */
  public static float[] viridisEntry(int i) {
    return VIRIDIS[i].clone();
  }

  /** RGB values (3 per pixel) of grey values in [0, 1] (clamped; NaN as 0) through viridis. */
  public static float[] viridis(float[] unit) {
    float[] rgb = new float[3 * unit.length];
    for (int i = 0; i < unit.length; i++) {
      float v = unit[i];
      // the same rounding as the grey PNG's quantisation, so grey level k and viridis entry k agree
      int k = v > 0 ? (v >= 1 ? ENTRIES - 1 : (int) Math.round((double) v * (ENTRIES - 1))) : 0;
      System.arraycopy(VIRIDIS[k], 0, rgb, 3 * i, 3);
    }
    return rgb;
  }

  private static float[][] readTable(String name) {
    float[][] t = new float[ENTRIES][];
    try (InputStream in = Colormap.class.getResourceAsStream(name)) {
      if (in == null) {
        throw new IOException(name + " is missing from the classpath");
      }
      BufferedReader r = new BufferedReader(new InputStreamReader(in, StandardCharsets.US_ASCII));
      int n = 0;
      for (String line; (line = r.readLine()) != null; ) {
        if (line.startsWith("#") || line.isBlank()) {
          continue;
        }
        String[] f = line.trim().split("\\s+");
        if (n >= ENTRIES || f.length != 3) {
          throw new IOException(name + ": expected " + ENTRIES + " lines of r g b, line " + (n + 1) + " is '" + line + "'");
        }
        t[n++] = new float[] {Float.parseFloat(f[0]), Float.parseFloat(f[1]), Float.parseFloat(f[2])};
      }
      if (n != ENTRIES) {
        throw new IOException(name + ": " + n + " entries, expected " + ENTRIES);
      }
      return t;
    } catch (IOException e) {
      throw new UncheckedIOException("colour map " + e.getMessage(), e);
    }
  }
}
