package org.volmr.volume;

/** One brick's entry in volume.json. Plain data for Jackson. */
public final class BrickInfo {
  public int index;
  /** Grid coordinates (i, j, k). */
  public int[] grid;
  /** First owned voxel. */
  public int[] origin;
  /** Owned voxels per axis. */
  public int[] size;
  /** First stored voxel (with ghosts). */
  public int[] storedOrigin;
  /** Stored voxels per axis (with ghosts). */
  public int[] storedSize;
  /** Smallest and largest stored value (ghosts included: what interpolation can see). */
  public double min;
  public double max;
  /** CRC32C of the stored voxel bytes (little-endian, x fastest). */
  public long crc32c;
  /** Byte offset of the brick's record in the bricks file (a position SequenceFile.Reader can seek to). */
  public long offset;
  /** Bytes up to the next record (or the end of the file). */
  public long length;
  /** Byte offset of the brick's cell ranges in {@link VolumeMeta#cellsFile} (when the volume has one). */
  public long cellsOffset;
  /** CRC32C of those cell ranges' bytes. */
  public long cellsCrc32c;
}
