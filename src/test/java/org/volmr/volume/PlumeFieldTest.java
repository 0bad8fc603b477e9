package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.Arrays;
import org.junit.jupiter.api.Test;
import org.volmr.volume.VolumeGenerator.Shape;

class PlumeFieldTest {
  private static final int[] DIMS = {32, 32, 32};

  /** The plume's voxels at time t, z-slice after z-slice. */
  private static double[] volume(double t) {
    int n = DIMS[0] * DIMS[1];
    double[] all = new double[n * DIMS[2]];
    double[] slice = new double[n];
    for (int z = 0; z < DIMS[2]; z++) {
      VolumeGenerator.sliceValues(Shape.PLUME, DIMS, 1, t, z, slice);
      System.arraycopy(slice, 0, all, z * n, n);
    }
    return all;
  }

  /** The value-weighted mean z index and the count of voxels above 0.1. */
  private static double[] centroidAndExtent(double[] v) {
    int n = DIMS[0] * DIMS[1];
    double sum = 0;
    double zsum = 0;
    int above = 0;
    for (int i = 0; i < v.length; i++) {
      assertTrue(v[i] >= 0 && v[i] <= 1, "value " + v[i] + " at " + i);
      sum += v[i];
      zsum += v[i] * (i / n);
      above += v[i] > 0.1 ? 1 : 0;
    }
    return new double[] {zsum / sum, above};
  }

  @Test
  void theHeadRisesAndSwellsOverTime() {
    double[] early = centroidAndExtent(volume(0));
    double[] mid = centroidAndExtent(volume(0.5));
    double[] late = centroidAndExtent(volume(1));
    assertTrue(early[0] < mid[0] && mid[0] < late[0], "centroid z " + early[0] + ", " + mid[0] + ", " + late[0]);
    // the head's radius grows 0.15 -> 0.4 and its height 0.1 -> 0.25: many more voxels lit
    assertTrue(late[1] > 4 * early[1], "voxels above 0.1: " + early[1] + " then " + late[1]);
  }

  @Test
  void everyTimestepDiffersAndTheSameTimeRepeats() {
    double[] a = volume(0.25);
    assertTrue(Arrays.equals(a, volume(0.25)));
    assertFalse(Arrays.equals(a, volume(0.26)));
  }

  @Test
  void knownValues() {
    PlumeField f = new PlumeField(0);
    // at t = 0 the head sits at (0, 0, -0.6), the ripple there is 0.8 + 0.2 sin(-4.8 pi)
    assertEquals(0.8 + 0.2 * Math.sin(8 * Math.PI * -0.6), f.value(0, 0, -0.6), 1e-12);
    // far from head and stem: nothing
    assertEquals(0, f.value(0.9, 0.9, 0.9), 1e-12);
    // the stem: 0.6 on its axis (0, 0, z) at t = 0, below the head's reach
    double z = -0.95;
    double head = Math.exp(-(z + 0.6) * (z + 0.6) / 0.01);
    assertEquals(Math.max(head, 0.6) * (0.8 + 0.2 * Math.sin(8 * Math.PI * z)), f.value(0, 0, z), 1e-12);
  }
}
