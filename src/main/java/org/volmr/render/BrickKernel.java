package org.volmr.render;

/**
 * The device side of a brick render: what the render core asks of an OpenCL (or any other)
 * implementation, after the shape of VTK's abstract volume mapper over its OpenGL subclass. A
 * kernel is made for one {@link KernelSpec} (only the scene's features), takes one brick at a time
 * in value units, and renders a brick's rays ({@link BrickRays}) into per-ray raw pixels
 * ({@link Compositing}'s layout) and per-ray sample counts. It owns its device objects and releases
 * them in {@link #close}.
 */
public interface BrickKernel extends AutoCloseable {
  /** Makes kernels; one factory per device and settings. */
  @FunctionalInterface
  interface Factory {
    BrickKernel create(KernelSpec spec);
  }

  /** Uploads a brick's stored voxels in value units (x fastest, ghosts included) of {@code dims}. */
  void load(float[] voxels, int[] dims);

  /** As {@link #load(float[], int[])} for brick {@code brick} of the volume, which failures name. */
  default void load(float[] voxels, int[] dims, int brick) {
    load(voxels, dims);
  }

  /**
   * As {@link #load(float[], int[], int)}, with the brick's cell ranges in value units as the
   * importer stored them ({@link org.volmr.volume.Brick#cells()}), for kernels that skip empty
   * space to take instead of computing them; null: none stored.
   */
  default void load(float[] voxels, int[] dims, int brick, org.volmr.volume.CellRanges cells) {
    load(voxels, dims, brick);
  }

  /**
   * Whether {@link #loadStored} takes voxels of {@code type} as stored (their values are the
   * stored numbers: the volume has no value mapping), so that the device holds them in 1 or 2
   * bytes instead of a float's 4 and the host converts nothing.
   */
  default boolean acceptsStored(org.volmr.volume.DType type) {
    return false;
  }

  /**
   * Uploads brick {@code brick}'s voxels in their stored type (little-endian, x fastest, ghosts
   * included); see {@link #acceptsStored}.
   */
  default void loadStored(byte[] data, org.volmr.volume.DType type, int[] dims, int brick) {
    throw new UnsupportedOperationException(describe() + " takes voxels as floats only");
  }

  /** As {@link #loadStored(byte[], org.volmr.volume.DType, int[], int)}, with the brick's stored cell ranges (or null). */
  default void loadStored(byte[] data, org.volmr.volume.DType type, int[] dims, int brick,
      org.volmr.volume.CellRanges cells) {
    loadStored(data, type, dims, brick);
  }

  /**
   * Uploads the loaded brick's labels ({@link org.volmr.volume.Brick#labels}: one per stored voxel,
   * unsigned 16-bit), which a kernel whose spec has labels ({@link KernelSpec#labelled}) needs after
   * each load.
   */
  default void loadLabels(short[] labels, int[] dims) {
    throw new UnsupportedOperationException(describe() + " does not render labels");
  }

  /**
   * Whether {@link #render} takes rays whose per-ray arrays were left to the device
   * ({@link BrickRays#setUpOnDevice}): it then sets them up there and gives the rays their counts
   * back ({@link BrickRays#deviceCounts}). Rays set up on the host it takes either way.
   */
  default boolean setsUpRays() {
    return false;
  }

  /** Renders the rays of the loaded brick: {@code out} gets the projection's channels per ray, {@code taken} the samples taken. */
  void render(BrickRays rays, float[] out, int[] taken);

  /** Isosurface value for the following renders (sweeps change it per frame). */
  void setIsoValue(double iso);

  /** DVR transfer function points (v, r, g, b, a) for the following renders. */
  void setTransferFunction(double[][] points);

  /**
   * DVR shading and gradient opacity for the following renders: the coefficients, the gradient
   * opacity's table and the light placed for camera {@code cam} (the frame's); a kernel whose spec
   * has either ({@link KernelSpec#shaded}, {@link KernelSpec#gradientOpacity}) renders only after it.
   */
  default void setShading(org.volmr.scene.Shading shading, org.volmr.scene.Camera cam) {
    if (shading.needsGradient()) {
      throw new UnsupportedOperationException(describe() + " does not shade");
    }
  }

  /** What the kernel was built for (the device and its build options), for status lines. */
  String describe();

  @Override
  void close();
}
