package org.volmr.store;

import java.util.Arrays;
import org.volmr.volume.Affine;
import org.volmr.volume.BadContentException;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;

/**
 * The rule that every timestep of a series has the first one's grid: dims, voxel type, spacing and
 * orientation (and, in a store, the bricking and value mapping). A timestep that differs is refused
 * in one line naming its file and the field.
 */
final class SeriesGeometry {
  private SeriesGeometry() {}

  /** Checks a timestep's source against the series' first timestep, {@code first} (imported from {@code firstName}). */
  static void check(VolumeSource src, String firstName, VolumeMeta first) throws BadContentException {
    check(src.name(), src.dims(), src.dtype().id(), src.spacing(), src.affine(), firstName, first);
  }

  /** As above for a timestep imported on its own (by the import job) from {@code step.source}. */
  static void check(VolumeMeta step, VolumeMeta first) throws BadContentException {
    check(step.source, step.dims, step.dtype, step.spacing, step.affine, first.source, first);
  }

  private static void check(String name, int[] dims, String dtype, double[] spacing, Affine affine, String firstName,
      VolumeMeta first) throws BadContentException {
    String why = null;
    if (!Arrays.equals(dims, first.dims)) {
      why = "dims " + list(dims) + " differ from " + list(first.dims);
    } else if (!dtype.equals(first.dtype)) {
      why = "voxel type " + dtype + " differs from " + first.dtype;
    } else if (!Arrays.equals(spacing, first.spacing)) {
      why = "spacing " + list(spacing) + " differs from " + list(first.spacing);
    } else if (!sameAffine(affine, first.affine)) {
      why = "orientation " + describe(affine) + " differs from " + describe(first.affine);
    }
    if (why != null) {
      throw new BadContentException(name, why + " of the series' first timestep (" + firstName + "): every timestep "
          + "of a series needs the same dims, voxel type, spacing and orientation");
    }
  }

  /** Checks a stored timestep's volume.json ({@code file}) against the series' own ({@code top}). */
  static void check(String file, VolumeMeta top, VolumeMeta step, double[] listedRange) throws BadContentException {
    String why = null;
    if (!Arrays.equals(step.dims, top.dims)) {
      why = "dims " + list(step.dims) + " differ from " + list(top.dims);
    } else if (!step.dtype.equals(top.dtype)) {
      why = "dtype " + step.dtype + " differs from " + top.dtype;
    } else if (!Arrays.equals(step.spacing, top.spacing)) {
      why = "spacing " + list(step.spacing) + " differs from " + list(top.spacing);
    } else if (!Arrays.equals(step.brickSize, top.brickSize) || step.ghost != top.ghost) {
      why = "brickSize " + list(step.brickSize) + " and ghost " + step.ghost + " differ from " + list(top.brickSize) + " and "
          + top.ghost;
    } else if (step.valueScale != top.valueScale || step.valueOffset != top.valueOffset) {
      why = "valueScale and valueOffset differ";
    } else if (!sameAffine(step.affine, top.affine)) {
      why = "affine differs";
    } else if (step.timesteps != null || step.hasLabels()) {
      why = "a timestep holds no timesteps or labels of its own";
    } else if (!Arrays.equals(step.valueRange, listedRange)) {
      why = "valueRange differs from the one the series' volume.json lists for it";
    }
    if (why != null) {
      throw new BadContentException(file, why + " (the series' volume.json): the store was changed after its import; "
          + "import the series again");
    }
  }

  private static boolean sameAffine(Affine a, Affine b) {
    if (a == null || b == null) {
      return a == b;
    }
    return Arrays.deepEquals(a.directions, b.directions) && Arrays.equals(a.origin, b.origin);
  }

  private static String describe(Affine a) {
    return a == null ? "unknown" : a.describe();
  }

  private static String list(int[] v) {
    return v[0] + "," + v[1] + "," + v[2];
  }

  private static String list(double[] v) {
    return org.volmr.volume.Spacing.list(v);
  }
}
