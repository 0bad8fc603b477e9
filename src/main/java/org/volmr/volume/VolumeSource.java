package org.volmr.volume;

import java.io.Closeable;
import java.io.IOException;

/**
 * A source volume read once, front to back, one z-slice after another (so gzip streams and
 * volumes larger than memory import without random access). Voxels are delivered in
 * {@link #dtype()} layout: little-endian, x fastest, then y, then z.
 */
public interface VolumeSource extends Closeable {
  /** Voxel counts along x, y, z; each at least 1. */
  int[] dims();

  /** Physical voxel spacing along x, y, z (positive, finite). */
  double[] spacing();

  /** Type of the delivered voxels (after any value scaling the format defines). */
  DType dtype();

  /** The file (or generator) this comes from, for messages. */
  String name();

  /**
   * Reads the next {@code nz} z-slices into {@code dst} starting at byte {@code offset}.
   *
   * @throws java.io.EOFException (an IOException) naming the file when the data ends early
   */
  void readSlices(int nz, byte[] dst, int offset) throws IOException;

  /**
   * Lines the user should see about how the file was read (e.g. an orientation that is not
   * applied), each naming the file; none by default.
   */
  default java.util.List<String> warnings() {
    return java.util.List.of();
  }

  /**
   * Where the volume lies as the file states it (directions and origin in the file's convention),
   * or {@code null} where the reader records none.
   */
  default SourceOrientation orientation() {
    return null;
  }

  /**
   * The patient's orientation ({@link Affine}: RAS millimetres), converted from the file's own
   * convention, or {@code null} where it is unknown; each reader says how it reads its format's.
   */
  default Affine affine() {
    return null;
  }

  /** Bytes of one z-slice. */
  default long sliceBytes() {
    int[] d = dims();
    return (long) d[0] * d[1] * dtype().bytes();
  }
}
