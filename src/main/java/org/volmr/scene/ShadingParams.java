package org.volmr.scene;

import com.fasterxml.jackson.annotation.JsonInclude;

/**
 * The light coefficients as a scene or transfer-function file gives them, field {@code shading}:
 * {@code {"ambient": A, "diffuse": D, "specular": S, "specularPower": P}}, each optional (null: taken
 * from the next source in {@link Shading}'s order, finally vtkVolumeProperty's defaults). Ambient,
 * diffuse and specular lie in [0, 1], the specular power in [0, 128], as vtkVolumeProperty clamps them.
 */
@JsonInclude(JsonInclude.Include.NON_NULL)
public final class ShadingParams {
  public Double ambient;
  public Double diffuse;
  public Double specular;
  public Double specularPower;

  /** The largest specular power (vtkVolumeProperty's). */
  public static final double MAX_SPECULAR_POWER = 128;

  public ShadingParams copy() {
    ShadingParams c = new ShadingParams();
    c.ambient = ambient;
    c.diffuse = diffuse;
    c.specular = specular;
    c.specularPower = specularPower;
    return c;
  }

  /** Checks every field given; messages name each as {@code prefix.field} (e.g. {@code shading.ambient}). */
  public void validate(String prefix) {
    checkCoefficient(prefix + ".ambient", ambient);
    checkCoefficient(prefix + ".diffuse", diffuse);
    checkCoefficient(prefix + ".specular", specular);
    checkPower(prefix + ".specularPower", specularPower);
  }

  /** An ambient, diffuse or specular coefficient: null or in [0, 1]; the message names {@code name}. */
  public static void checkCoefficient(String name, Double v) {
    if (v != null && !(v >= 0 && v <= 1)) {
      throw new IllegalArgumentException(name + " must lie in [0, 1], got " + v);
    }
  }

  /** A specular power: null or in [0, {@link #MAX_SPECULAR_POWER}]; the message names {@code name}. */
  public static void checkPower(String name, Double v) {
    if (v != null && !(v >= 0 && v <= MAX_SPECULAR_POWER)) {
      throw new IllegalArgumentException(name + " must lie in [0, " + (int) MAX_SPECULAR_POWER + "], got " + v);
    }
  }
}
