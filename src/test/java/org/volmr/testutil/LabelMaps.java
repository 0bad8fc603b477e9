package org.volmr.testutil;

import java.util.SplittableRandom;
import org.volmr.volume.DType;

/** Label maps for tests of {@code import --labels} and labelled renders. */
public final class LabelMaps {
  private LabelMaps() {}

  /**
   * A random label map (uint16 bytes): blocks of 3 to 9 voxels per axis, each of a random label
   * 0..5, so that boundaries cross every brick face of every bricking.
   */
  public static byte[] random(int[] dims, long seed) {
    SplittableRandom r = new SplittableRandom(seed);
    int[][] cuts = new int[3][];
    for (int a = 0; a < 3; a++) {
      cuts[a] = new int[dims[a]];
      int block = 0;
      for (int i = 0, next = 0; i < dims[a]; i++) {
        if (i == next) {
          block++;
          next += 3 + r.nextInt(7);
        }
        cuts[a][i] = block;
      }
    }
    int[] table = new int[4096];
    for (int i = 0; i < table.length; i++) {
      table[i] = r.nextInt(6);
    }
    byte[] b = new byte[2 * dims[0] * dims[1] * dims[2]];
    int i = 0;
    for (int z = 0; z < dims[2]; z++) {
      for (int y = 0; y < dims[1]; y++) {
        for (int x = 0; x < dims[0]; x++) {
          DType.UINT16.put(b, i++, table[(cuts[0][x] * 31 + cuts[1][y] * 17 + cuts[2][z] * 7) & 4095]);
        }
      }
    }
    return b;
  }
}
