package org.volmr.volume;

/**
 * Where a volume's voxels lie in the patient: DICOM's patient coordinate system (LPS: +x to the
 * patient's left, +y to the posterior, +z to the head; millimetres). {@code axes[a]} is the unit
 * direction of increasing index a (x, y, z) and {@code origin} the centre of voxel (0, 0, 0); voxel
 * (i, j, k) lies at {@code origin + i*spacing[0]*axes[0] + j*spacing[1]*axes[1] + k*spacing[2]*axes[2]}.
 * For DICOM, axes[0] is the row direction of ImageOrientationPatient (along a row, increasing
 * column), axes[1] its column direction and axes[2] their cross product, the slice normal, along
 * which the slices are sorted.
 */
public final class PatientGeometry {
  private final double[][] axes;
  private final double[] origin;
  private final double[] spacing;

  public PatientGeometry(double[][] axes, double[] origin, double[] spacing) {
    this.axes = new double[][] {axes[0].clone(), axes[1].clone(), axes[2].clone()};
    this.origin = origin.clone();
    this.spacing = spacing.clone();
  }

  /** The unit direction of increasing index {@code a} (0 x, 1 y, 2 z), in LPS. */
  public double[] axis(int a) {
    return axes[a].clone();
  }

  /** The centre of voxel (0, 0, 0) in LPS millimetres. */
  public double[] origin() {
    return origin.clone();
  }

  /** Voxel spacing along x, y, z in millimetres. */
  public double[] spacing() {
    return spacing.clone();
  }

  @Override
  public String toString() {
    return "origin " + java.util.Arrays.toString(origin) + " LPS, axes " + java.util.Arrays.toString(axes[0]) + " "
        + java.util.Arrays.toString(axes[1]) + " " + java.util.Arrays.toString(axes[2]) + ", spacing "
        + java.util.Arrays.toString(spacing);
  }
}
