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
  /** Byte offset of the brick's labels in {@link VolumeMeta#labelsFile}; absent in volumes without labels. */
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public Long labelsOffset;
  /** CRC32C of those labels' bytes (little-endian uint16, x fastest). */
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public Long labelsCrc32c;
  /**
   * The distinct labels among the brick's stored voxels (ghosts included: what a sample in the
   * brick can see), ascending; renders that show only some labels skip a brick holding none of them.
   */
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public int[] labels;
}
