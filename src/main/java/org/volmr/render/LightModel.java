package org.volmr.render;

/**
 * The isosurface light model, in one place: a headlight (light along the view ray), two-sided
 * Blinn-Phong, {@code ambient + diffuse * c + specular * c^shininess} with c = |cos| between the
 * gradient and the ray. The reference renderer uses these constants and the kernel gets them as
 * build options ({@link #defines()}).
 */
public final class LightModel {
  private LightModel() {}

  public static final double AMBIENT = 0.15;
  public static final double DIFFUSE = 0.65;
  public static final double SPECULAR = 0.2;
  public static final double SHININESS = 24;

  /** Shade for |cos| = c, in double. */
  public static double shade(double c) {
    return AMBIENT + DIFFUSE * c + SPECULAR * Math.pow(c, SHININESS);
  }

  /** The constants as OpenCL C build options: float literals equal to the Java constants rounded to float. */
  public static String defines() {
    return " -D ISO_AMBIENT=" + literal(AMBIENT) + " -D ISO_DIFFUSE=" + literal(DIFFUSE) + " -D ISO_SPECULAR="
        + literal(SPECULAR) + " -D ISO_SHININESS=" + literal(SHININESS);
  }

  private static String literal(double v) {
    // Float.toString is the shortest decimal that reads back as the same float, in C as in Java
    String s = Float.toString((float) v);
    return s + "f";
  }
}
