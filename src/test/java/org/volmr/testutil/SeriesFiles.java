package org.volmr.testutil;

import java.io.IOException;
import java.io.OutputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import org.volmr.volume.DType;
import org.volmr.volume.NrrdWriter;

/**
 * Time series written by tests: a blob moving along x whose peak grows with the timestep (so each
 * timestep has its own value range, and empty corners whose bricks the transfer function culls), as
 * separate NRRD files or as one 4-D NRRD.
 */
public final class SeriesFiles {
  private SeriesFiles() {}

  /** The blob's float32 value at voxel (x, y, z) of timestep {@code t}: 0 away from it, up to {@code 10 (t + 1)} at its centre. */
  public static float value(int[] dims, int t, int x, int y, int z) {
    double cx = (dims[0] - 1) * (0.3 + 0.2 * t);
    double cy = (dims[1] - 1) * 0.4;
    double cz = (dims[2] - 1) * 0.5;
    double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz)) / (0.09 * dims[0] * dims[0]);
    return r2 >= 1 ? 0f : (float) (10 * (t + 1) * (1 - r2));
  }

  /** Timestep {@code t}'s voxels, little-endian float32, x fastest. */
  public static byte[] voxels(int[] dims, int t) {
    byte[] b = new byte[dims[0] * dims[1] * dims[2] * 4];
    int i = 0;
    for (int z = 0; z < dims[2]; z++) {
      for (int y = 0; y < dims[1]; y++) {
        for (int x = 0; x < dims[0]; x++) {
          DType.FLOAT32.put(b, i++, value(dims, t, x, y, z));
        }
      }
    }
    return b;
  }

  /** Writes timestep {@code t} as a float32 NRRD. */
  public static void nrrd(Path file, int[] dims, int t) throws IOException {
    byte[] all = voxels(dims, t);
    int slice = dims[0] * dims[1] * 4;
    NrrdWriter.write(file, dims, new double[] {1, 1, 1}, DType.FLOAT32, false,
        (z, dst) -> System.arraycopy(all, z * slice, dst, 0, slice));
  }

  /** Writes {@code count} timesteps as one 4-D float32 NRRD (time the last axis, its direction none). */
  public static void nrrd4d(Path file, int[] dims, int count) throws IOException {
    try (OutputStream out = Files.newOutputStream(file)) {
      out.write(("NRRD0004\ntype: float\ndimension: 4\nspace: right-anterior-superior\nsizes: " + dims[0] + " " + dims[1]
          + " " + dims[2] + " " + count + "\nspace directions: (1,0,0) (0,1,0) (0,0,1) none\nkinds: domain domain domain "
          + "list\nendian: little\nencoding: raw\nspace origin: (0,0,0)\n\n").getBytes(StandardCharsets.US_ASCII));
      for (int t = 0; t < count; t++) {
        out.write(voxels(dims, t));
      }
    }
  }
}
