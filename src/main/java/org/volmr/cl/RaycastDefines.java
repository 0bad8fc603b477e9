package org.volmr.cl;

import java.util.LinkedHashMap;
import java.util.Map;

/**
 * Every {@code -D} build option the ray-casting program ({@code raycast.cl} and its pieces) reads,
 * and what it selects: the one list. {@link RaycastProgram} chooses them from the scene and the
 * configuration ({@link org.volmr.scene.Projection#define}, {@link org.volmr.scene.Interpolation#define},
 * {@link org.volmr.render.LightModel#defines}), {@link SampleLimit} adds {@code VOLMR_LIMIT};
 * RaycastDefinesTest fails when the source reads an option this does not list, when this lists
 * one the source does not read, or when the host builds with one that is not here. The ray
 * set-up ({@code raysetup.cl}) is a program of its own: {@code VOLMR_FP64} and the {@code P_}
 * layout of {@link org.volmr.render.BrickRays#deviceParamLayout}.
 */
final class RaycastDefines {
  private RaycastDefines() {}

  /** Option name (with the form of its value, if it takes one) to what it selects. */
  static final Map<String, String> OPTIONS = table(
      "VOLMR_MIP", "blend mode, exactly one of these six: maximum intensity projection",
      "VOLMR_MINIP", "blend mode: minimum intensity projection",
      "VOLMR_AVERAGE", "blend mode: the chord's mean (and a slice, which averages a slab): sum and weights per ray",
      "VOLMR_SUM", "blend mode: the ray sum, the samples' values times their length",
      "VOLMR_DVR", "blend mode: direct volume rendering, front to back over the optical depth through a transfer function",
      "VOLMR_ISO", "blend mode: the first upward crossing of the iso-value, shaded by the light model (ISO_*)",
      "VOLMR_NEAREST", "sampler, exactly one of these three: the nearest voxel",
      "VOLMR_TRILINEAR", "sampler: trilinear interpolation",
      "VOLMR_CUBIC", "sampler: Catmull-Rom cubic (2 ghost voxels)",
      "VOLMR_FP64", "positions in double (exact lattice; needs cl_khr_fp64), else float",
      "VOLMR_IMAGE", "voxels in a 3D image read with the device's sampler (nearest or linear filtering in hardware on "
          + "GPUs) instead of a buffer",
      "VOLMR_SAFE_LERP", "trilinear and cubic interpolation that cannot overflow (values within a factor 4 of FLT_MAX; "
          + "cubic overshoot saturates at +-FLT_MAX); about 40% slower, so only such volumes get it",
      "VOLMR_PER_RAY_STEP", "each ray has its own step (perspective): stepRay holds, per ray, the brick-local step and "
          + "the ratio of its length to the lattice step, which scales opacity correction and ray sums",
      "VOLMR_EDGE_WEIGHTS", "(average, sum, DVR) edge holds, per ray, the extra weight in steps of the brick's first "
          + "and last sample, so that the samples' weights add up to the chord length "
          + "(org.volmr.render.FrameGeometry.edgeWeights); with VOLMR_PREINT the entry and exit segments' lengths",
      "VOLMR_VOXEL_T=type", "voxels in their stored type (uchar, char, ushort or short: 8- and 16-bit integers whose "
          + "stored numbers are their values), converted to float as they are read",
      "VOLMR_VOXEL_BITS=bits", "with VOLMR_VOXEL_T, its bits (8 or 16): packets gather such voxels as the 32-bit words "
          + "that hold them",
      "VOLMR_VOXEL_SIGNED", "with VOLMR_VOXEL_T, the stored type is signed (char, short): the word gather sign-extends",
      "VOLMR_PREINT", "(DVR) pre-integrated classification (org.volmr.render.PreIntegration): each segment between "
          + "samples takes the transfer function's means along a linear ramp from a table (preTable: preN x preN "
          + "float4), bilinear between its nodes",
      "VOLMR_LABELS", "(DVR, post-classified, one ray per work-item) each sample's colour and opacity from the label of "
          + "its nearest stored voxel through the label table (org.volmr.scene.LabelTable): a listed label's colour, "
          + "the transfer function's opacity times the label's; unlisted labels keep the transfer function's",
      "VOLMR_MASK", "(MIP, MinIP, average, sum, slices; one ray per work-item) only samples whose nearest stored "
          + "voxel's label is in the mask (labTable's 4th component 1) count; the others are skipped",
      "VOLMR_SHADE", "(DVR, post-classified) each sample with opacity lit by two-sided Blinn-Phong on the gradient "
          + "of the interpolated field (central differences one voxel each way; org.volmr.scene.Shading): shadeCoef, "
          + "shadeLight, shadeHalf and gradSpacing",
      "VOLMR_GRADIENT_OPACITY", "(DVR, post-classified) each sample's opacity times the gradient opacity at its "
          + "gradient's magnitude (goTable: goCount magnitudes, inverse spans, opacities)",
      "VOLMR_TILED", "2D work-groups of square screen tiles instead of 1D runs of rays",
      "VOLMR_SKIP", "(MIP, MinIP, DVR; nearest or trilinear) empty-space skipping over a coarse grid of cells "
          + "(org.volmr.volume.CellRanges): a ray leaps a cell whose key says it cannot raise its maximum, lower its "
          + "minimum or add opacity, so the image is the same bit for bit",
      "VOLMR_CELL=voxels", "with VOLMR_SKIP, the cells' edge in voxels (org.volmr.volume.CellRanges.CELL)",
      "VOLMR_PACKET=W", "(MIP, MinIP, average, sum, DVR; nearest or trilinear buffer sampling; not tiled) each "
          + "work-item casts a packet of W (8 or 16) neighbouring rays in W-wide vector code, each lane computing what "
          + "the one-ray kernel computes for its ray; with VOLMR_SKIP a packet leaps blocks of 4 samples",
      "VOLMR_SKIP_BLOCK=samples", "with VOLMR_PACKET and VOLMR_SKIP, the samples of a packet's skip test (4 when absent, "
          + "or 8: the device's calibrated block, org.volmr.cl.DeviceTuning; the same bits)",
      "VOLMR_SKIP_ONE_PASS", "with VOLMR_PACKET, VOLMR_SKIP and MIP or MinIP: no first pass of every 8th sample for a "
          + "bound; blocks leap by each lane's extreme so far (the device's calibrated choice, org.volmr.cl.DeviceTuning; "
          + "the same bits)",
      "VOLMR_PREFETCH", "with VOLMR_PACKET, on CPU devices: each sample prefetches the voxels 8 samples further along "
          + "the packet's first and last rays (the device's calibrated choice, org.volmr.cl.DeviceTuning; the same bits)",
      "VOLMR_PACKET_W=pixels", "with VOLMR_PACKET, the width of a packet's block of pixels (its height: W over it)",
      "VOLMR_PACKET_TILE=pixels", "with VOLMR_PACKET, the edge of the square screen tiles the packets go by, tile by "
          + "tile, so that packets run one after another sample a compact bundle of the brick",
      "VOLMR_LIMIT", "(with VOLMR_PACKET, VOLMR_MIP) adds the sampleLimit kernel: the device's limit for a trilinear "
          + "sample (SampleLimit)",
      "ISO_AMBIENT=float", "(VOLMR_ISO) the light model's ambient term (org.volmr.render.LightModel)",
      "ISO_DIFFUSE=float", "(VOLMR_ISO) the light model's diffuse term",
      "ISO_SPECULAR=float", "(VOLMR_ISO) the light model's specular term",
      "ISO_SHININESS=float", "(VOLMR_ISO) the light model's specular exponent");

  /** The options' names alone, without the form of their values. */
  static String name(String option) {
    int eq = option.indexOf('=');
    return eq < 0 ? option : option.substring(0, eq);
  }

  private static Map<String, String> table(String... pairs) {
    Map<String, String> m = new LinkedHashMap<>();
    for (int i = 0; i < pairs.length; i += 2) {
      m.put(pairs[i], pairs[i + 1]);
    }
    return java.util.Collections.unmodifiableMap(m);
  }
}
