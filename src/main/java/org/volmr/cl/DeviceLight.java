package org.volmr.cl;

import org.volmr.scene.Camera;
import org.volmr.scene.Shading;

/**
 * Shaded DVR's light as the kernel takes it (raycast.cl's shadeCoef, shadeLight and shadeHalf, each a
 * float4): the coefficients (ambient, diffuse, specular, specular power), the unit direction towards
 * the light with the flat gradient magnitude, and the unit halfway vector, from {@link Shading} for
 * one frame's camera, rounded to float once on the host.
 */
final class DeviceLight {
  private float[] coefficients;
  private float[] light;
  private float[] halfway;

  /** Places the light for {@code cam}. */
  void set(Shading s, Camera cam) {
    double[] l = s.lightDirection(cam);
    double[] h = s.halfway(cam);
    coefficients = new float[] {(float) s.ambient, (float) s.diffuse, (float) s.specular, (float) s.specularPower};
    light = new float[] {(float) l[0], (float) l[1], (float) l[2], (float) Math.min(Float.MAX_VALUE, s.flatGradient)};
    halfway = new float[] {(float) h[0], (float) h[1], (float) h[2], 0f};
  }

  /** Whether {@link #set} was called. */
  boolean isSet() {
    return coefficients != null;
  }

  float[] coefficients() {
    return coefficients;
  }

  float[] light() {
    return light;
  }

  float[] halfway() {
    return halfway;
  }
}
