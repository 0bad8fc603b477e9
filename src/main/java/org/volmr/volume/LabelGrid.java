package org.volmr.volume;

import java.io.IOException;
import java.util.Locale;

/**
 * Puts a label map on its scan's grid for {@code import --labels}, as Slicer loads a
 * segmentation with its volume: the grids must agree (dims exactly, spacing within 1e-4 relative,
 * and where both files record the patient's orientation ({@link Affine}) directions within 1e-4
 * and the first voxel's centre within a thousandth of the smallest spacing), or, where
 * {@code --labels-resample} asks, the label map is resampled by nearest neighbour onto the scan's
 * voxels through the two affines (each voxel centre taken to the patient by the scan's affine and
 * back to the label map's index space by the label map's; outside the label map: label 0). A
 * file with no affine is placed by its spacing alone, first voxel at the origin.
 */
public final class LabelGrid {
  private LabelGrid() {}

  /** {@code "181x217x181"}. */
  public static String list(int[] dims) {
    return dims[0] + "x" + dims[1] + "x" + dims[2];
  }

  /** Refuses, in one line naming the field and both values, a label map whose grid is not the scan's. */
  public static void check(VolumeSource scan, VolumeSource labels) {
    String fix = "; import a label map made on this scan's grid, or add --labels-resample to resample it by nearest "
        + "neighbour";
    if (!java.util.Arrays.equals(scan.dims(), labels.dims())) {
      throw new IllegalArgumentException(labels.name() + ": dims " + list(labels.dims()) + " differ from the scan's "
          + list(scan.dims()) + fix);
    }
    double[] a = scan.spacing();
    double[] b = labels.spacing();
    for (int i = 0; i < 3; i++) {
      if (Math.abs(a[i] - b[i]) > 1e-4 * Math.max(a[i], b[i])) {
        throw new IllegalArgumentException(labels.name() + ": spacing " + Spacing.list(b) + " differs from the scan's "
            + Spacing.list(a) + fix);
      }
    }
    Affine sa = scan.affine();
    Affine la = labels.affine();
    if (sa == null || la == null) {
      return;
    }
    for (int i = 0; i < 3; i++) {
      for (int c = 0; c < 3; c++) {
        if (Math.abs(sa.directions[i][c] - la.directions[i][c]) > 1e-4) {
          throw new IllegalArgumentException(labels.name() + ": affine directions " + java.util.Arrays.deepToString(la.directions)
              + " differ from the scan's " + java.util.Arrays.deepToString(sa.directions) + fix);
        }
      }
    }
    double tol = 1e-3 * Math.min(a[0], Math.min(a[1], a[2]));
    for (int c = 0; c < 3; c++) {
      if (Math.abs(sa.origin[c] - la.origin[c]) > tol) {
        throw new IllegalArgumentException(labels.name() + ": affine origin " + point(la.origin) + " differs from the scan's "
            + point(sa.origin) + fix);
      }
    }
  }

  private static String point(double[] p) {
    return String.format(Locale.ROOT, "(%g, %g, %g)", p[0], p[1], p[2]);
  }

  /**
   * The label map resampled onto the scan's grid by nearest neighbour (see the class comment), as
   * a uint16 source; reads {@code labels} whole (2 bytes a voxel of the label map) and refuses a
   * voxel that is no label 0..65535.
   */
  public static VolumeSource resample(VolumeSource scan, VolumeSource labels) throws IOException {
    int[] ld = labels.dims();
    long n = (long) ld[0] * ld[1] * ld[2];
    if (n > Integer.MAX_VALUE / 2) {
      throw new IllegalArgumentException(labels.name() + ": " + list(ld) + " voxels are too many to resample in memory");
    }
    DType t = labels.dtype();
    int plane = ld[0] * ld[1];
    char[] all = new char[(int) n];
    byte[] slice = new byte[(int) labels.sliceBytes()];
    for (int z = 0; z < ld[2]; z++) {
      labels.readSlices(1, slice, 0);
      for (int v = 0; v < plane; v++) {
        double x = t.get(slice, v);
        if (!(x >= 0 && x <= 0xffff && x == Math.rint(x))) {
          throw new BadContentException(labels.name(), "voxel (" + (v % ld[0]) + ", " + (v / ld[0]) + ", " + z + ") holds "
              + x + ", not a label (an integer 0..65535): a label map holds integer labels; give the segmentation, not an "
              + "intensity image");
        }
        all[z * plane + v] = (char) (int) x;
      }
    }
    int[] sd = scan.dims();
    double[] ss = scan.spacing();
    double[] ls = labels.spacing();
    Affine sa = scan.affine();
    Affine la = labels.affine();
    return new VolumeSource() {
      private int z;

      @Override
      public int[] dims() {
        return sd.clone();
      }

      @Override
      public double[] spacing() {
        return ss.clone();
      }

      @Override
      public DType dtype() {
        return DType.UINT16;
      }

      @Override
      public String name() {
        return labels.name() + " (resampled)";
      }

      @Override
      public Affine affine() {
        return sa;
      }

      @Override
      public void readSlices(int nz, byte[] dst, int offset) {
        int p = offset;
        for (int k = 0; k < nz; k++, z++) {
          for (int j = 0; j < sd[1]; j++) {
            for (int i = 0; i < sd[0]; i++) {
              double[] patient = place(sa, ss, new double[] {i, j, z});
              double[] idx = index(la, ls, patient);
              int x = (int) Math.floor(idx[0] + 0.5);
              int y = (int) Math.floor(idx[1] + 0.5);
              int w = (int) Math.floor(idx[2] + 0.5);
              int l = x < 0 || y < 0 || w < 0 || x >= ld[0] || y >= ld[1] || w >= ld[2] ? 0 : all[(w * ld[1] + y) * ld[0] + x];
              dst[p++] = (byte) l;
              dst[p++] = (byte) (l >>> 8);
            }
          }
        }
      }

      @Override
      public void close() {
      }
    };
  }

  /** Voxel index to patient millimetres through {@code a} (or spacing alone where null). */
  static double[] place(Affine a, double[] spacing, double[] ijk) {
    double[] p = new double[3];
    for (int c = 0; c < 3; c++) {
      p[c] = a == null ? 0 : a.origin[c];
      for (int ax = 0; ax < 3; ax++) {
        p[c] += ijk[ax] * spacing[ax] * (a == null ? (ax == c ? 1 : 0) : a.directions[ax][c]);
      }
    }
    return p;
  }

  /** Patient millimetres to (fractional) voxel index through {@code a} (or spacing alone where null). */
  static double[] index(Affine a, double[] spacing, double[] p) {
    double[] v = a == null ? p.clone() : new double[] {p[0] - a.origin[0], p[1] - a.origin[1], p[2] - a.origin[2]};
    double[] w = a == null ? v : a.toWorld(v);
    return new double[] {w[0] / spacing[0], w[1] / spacing[1], w[2] / spacing[2]};
  }
}
