package org.volmr.render;

import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.scene.Shading;

/**
 * What a brick kernel is built for: only these features of the scene reach it.
 *
 * @param tf resolved transfer-function points (v, r, g, b, a) for DVR; null otherwise
 * @param opacityRatio step / unit distance (DVR)
 * @param ertThreshold early ray termination threshold (DVR)
 * @param sampleLength world length one sample stands for (SUM)
 * @param perRayStep each ray has its own step (perspective cameras)
 * @param isoValue isosurface value (ISO)
 * @param spacing voxel spacing (ISO gradients)
 * @param image read voxels through a 3D image and the device's sampler instead of a buffer
 * @param sumScale power of two each sample is multiplied by before average and sum add it up
 *     (see {@link Compositing#sumScale})
 * @param overflowSafe the volume's values come within a factor 4 of FLT_MAX: interpolate with the
 *     overflow-safe (slower) arithmetic ({@link #needsOverflowSafeArithmetic})
 * @param rendersPerUpload how many renders (frames) an uploaded brick serves before the next upload:
 *     the job's mappers render every frame of a brick per upload, the local path one; work done
 *     per upload to save work per render (cell ranges for packet skipping) pays only when it is large
 * @param preIntegrated DVR classifies segments between samples by pre-integration ({@link PreIntegration})
 * @param valueDomain the values samples can take (the volume's range), over which a pre-integration
 *     table is made; null unless {@code preIntegrated}
 * @param shading DVR's shading and gradient opacity ({@link Shading#NONE}: neither), which select the
 *     kernel's build ({@link Shading#shade}, {@link Shading#hasGradientOpacity}); the light and the
 *     table are set per frame ({@link BrickKernel#setShading})
 * @param labels DVR's label table ({@link org.volmr.scene.LabelTable#packed}): samples coloured by
 *     the brick's labels ({@link BrickKernel#loadLabels}); for the other projections but the
 *     isosurface, the mask of labels whose samples count ({@link org.volmr.scene.Scene#packedLabels});
 *     null renders intensities alone
 */
public record KernelSpec(Projection projection, Interpolation interpolation, double[][] tf, double opacityRatio,
    double ertThreshold, double sampleLength, boolean perRayStep, double isoValue, double[] spacing, boolean image,
    double sumScale, boolean overflowSafe, int rendersPerUpload, boolean preIntegrated, double[] valueDomain,
    Shading shading, float[] labels) {

  /** A spec without labels. */
  public KernelSpec(Projection projection, Interpolation interpolation, double[][] tf, double opacityRatio,
      double ertThreshold, double sampleLength, boolean perRayStep, double isoValue, double[] spacing, boolean image,
      double sumScale, boolean overflowSafe, int rendersPerUpload, boolean preIntegrated, double[] valueDomain,
      Shading shading) {
    this(projection, interpolation, tf, opacityRatio, ertThreshold, sampleLength, perRayStep, isoValue, spacing, image,
        sumScale, overflowSafe, rendersPerUpload, preIntegrated, valueDomain, shading, null);
  }

  /** Whether MIP, MinIP, average, sum or slice samples count only where their label is in the mask {@link #labels} holds. */
  public boolean masked() {
    return labels != null && projection != Projection.DVR && projection != Projection.ISO;
  }

  /** Whether DVR samples take their colour from the brick's labels. */
  public boolean labelled() {
    return projection == Projection.DVR && labels != null;
  }

  /** A spec without shading or gradient opacity. */
  public KernelSpec(Projection projection, Interpolation interpolation, double[][] tf, double opacityRatio,
      double ertThreshold, double sampleLength, boolean perRayStep, double isoValue, double[] spacing, boolean image,
      double sumScale, boolean overflowSafe, int rendersPerUpload, boolean preIntegrated, double[] valueDomain) {
    this(projection, interpolation, tf, opacityRatio, ertThreshold, sampleLength, perRayStep, isoValue, spacing, image,
        sumScale, overflowSafe, rendersPerUpload, preIntegrated, valueDomain, Shading.NONE);
  }

  /** Whether the kernel lights DVR samples. */
  public boolean shaded() {
    return projection == Projection.DVR && shading.shade;
  }

  /** Whether the kernel weighs DVR samples by a gradient opacity. */
  public boolean gradientOpacity() {
    return projection == Projection.DVR && shading.hasGradientOpacity();
  }

  /** A spec with post-classification (no pre-integration). */
  public KernelSpec(Projection projection, Interpolation interpolation, double[][] tf, double opacityRatio,
      double ertThreshold, double sampleLength, boolean perRayStep, double isoValue, double[] spacing, boolean image,
      double sumScale, boolean overflowSafe, int rendersPerUpload) {
    this(projection, interpolation, tf, opacityRatio, ertThreshold, sampleLength, perRayStep, isoValue, spacing, image,
        sumScale, overflowSafe, rendersPerUpload, false, null);
  }

  /**
   * Whether values as large as {@code maxAbs} need overflow-safe interpolation: above FLT_MAX / 4,
   * {@code a + (b - a) * t} can overflow for two neighbours of opposite sign.
   */
  public static boolean needsOverflowSafeArithmetic(double maxAbs) {
    return !(maxAbs <= Float.MAX_VALUE / 4.0);
  }
}
