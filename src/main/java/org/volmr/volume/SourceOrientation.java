package org.volmr.volume;

import java.util.Arrays;

/**
 * Where a source volume lies, as its file states it: for each index axis (x, y, z) its direction
 * in the file's world space, and the world position of voxel (0, 0, 0). Kept in the file's own
 * convention ({@link #space}): MetaImage's {@code TransformMatrix} and {@code Offset} are LPS, as
 * ITK reads them; a VTK image's {@code Direction} and {@code Origin} are VTK's world coordinates,
 * as given. The readers convert it, taken as LPS, into the source's {@link Affine}, the one value
 * the rest of VolMR uses.
 *
 * @param space the world convention, e.g. {@code LPS}, or {@code VTK world}
 * @param axes three direction vectors, {@code axes[i]} the world direction of index axis i, as
 *     stored (not normalised)
 * @param origin world position of the first voxel's centre
 * @param anatomical the file's own orientation code where it has one (MetaImage's
 *     {@code AnatomicalOrientation}, e.g. {@code RAI}), else {@code null}
 */
public record SourceOrientation(String space, double[][] axes, double[] origin, String anatomical) {
  public SourceOrientation {
    if (axes.length != 3 || origin.length != 3) {
      throw new IllegalArgumentException("orientation needs three axes and a 3-vector origin");
    }
    double[][] a = new double[3][];
    for (int i = 0; i < 3; i++) {
      if (axes[i].length != 3) {
        throw new IllegalArgumentException("orientation axis " + i + " is not a 3-vector");
      }
      a[i] = axes[i].clone();
    }
    axes = a;
    origin = origin.clone();
  }

  /** The identity directions at {@code origin}. */
  static double[][] identity() {
    return new double[][] {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  }

  /** A copy of axis {@code i}'s direction. */
  public double[] axis(int i) {
    return axes[i].clone();
  }

  @Override
  public double[][] axes() {
    return new double[][] {axes[0].clone(), axes[1].clone(), axes[2].clone()};
  }

  @Override
  public double[] origin() {
    return origin.clone();
  }

  @Override
  public boolean equals(Object o) {
    return o instanceof SourceOrientation s && s.space.equals(space) && Arrays.deepEquals(s.axes, axes)
        && Arrays.equals(s.origin, origin) && java.util.Objects.equals(s.anatomical, anatomical);
  }

  @Override
  public int hashCode() {
    return java.util.Objects.hash(space, Arrays.deepHashCode(axes), Arrays.hashCode(origin), anatomical);
  }

  @Override
  public String toString() {
    return space + " axes " + Arrays.deepToString(axes) + " origin " + Arrays.toString(origin)
        + (anatomical == null ? "" : " (" + anatomical + ")");
  }
}
