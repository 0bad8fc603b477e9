package org.volmr.store;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FSDataInputStream;
import org.apache.hadoop.fs.FSDataOutputStream;
import org.apache.hadoop.fs.FileStatus;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * A bricked volume on any Hadoop FileSystem: the only code that reads and writes
 * {@code volume.json}, and (with {@link BrickReader} and {@link BrickImporter}) {@code bricks.seq}.
 */
public final class VolumeStore {
  private VolumeStore() {}

  /** Reads {@code dir/volume.json}, checking that it describes a complete, consistent volume. */
  public static VolumeMeta readMeta(Configuration conf, Path dir) throws IOException {
    Path file = new Path(dir, VolumeMeta.META_FILE);
    FileSystem fs = file.getFileSystem(conf);
    if (!fs.exists(dir)) {
      throw new VolumeFormatException(dir.toString(), "volume directory not found");
    }
    if (!fs.exists(file)) {
      throw new VolumeFormatException(file.toString(),
          "not found: the directory is not a bricked volume (run 'volmr import' first) or its import did not finish");
    }
    try (FSDataInputStream in = fs.open(file)) {
      return VolumeMeta.read(in, file.toString());
    } catch (org.apache.hadoop.fs.ChecksumException e) {
      throw new VolumeFormatException(file.toString(), "changed after it was written: Hadoop's checksum (." + file.getName()
          + ".crc) fails at byte " + e.getPos() + " (remove the .crc file to accept an edit made by hand)", e);
    }
  }

  /**
   * The directory holding timestep {@code t} of the volume in {@code dir}: {@code dir} itself for
   * timestep 0 (and for every volume that is not a series), else its folder
   * ({@link VolumeMeta#timestepDir}).
   */
  public static Path timestepDir(Path dir, int t) {
    return t == 0 ? dir : new Path(dir, VolumeMeta.timestepDir(t));
  }

  /**
   * The description of timestep {@code t} of the volume in {@code dir}, whose volume.json is
   * {@code top}: {@code top} itself for timestep 0, else the timestep's own volume.json, checked
   * against the series' (the same dims, type, spacing, bricking, value mapping and orientation, and
   * the value range the series lists for it).
   *
   * @throws IllegalArgumentException for a timestep the volume does not hold
   */
  public static VolumeMeta readTimestep(Configuration conf, Path dir, VolumeMeta top, int t) throws IOException {
    int n = top.timestepCount();
    if (t < 0 || t >= n) {
      throw new IllegalArgumentException(dir + ": timestep " + t + " does not exist (the volume holds " + n
          + (n == 1 ? " timestep, 0)" : " timesteps, 0 to " + (n - 1) + ")"));
    }
    if (t == 0) {
      return top;
    }
    Path sub = timestepDir(dir, t);
    VolumeMeta m = readMeta(conf, sub);
    SeriesGeometry.check(new Path(sub, VolumeMeta.META_FILE).toString(), top, m, top.timesteps.get(t).valueRange);
    return m;
  }

  /** Writes {@code dir/volume.json} atomically (temporary file, then rename). */
  public static void writeMeta(Configuration conf, Path dir, VolumeMeta meta) throws IOException {
    Path file = new Path(dir, VolumeMeta.META_FILE);
    Path tmp = new Path(dir, "_" + VolumeMeta.META_FILE + ".tmp");
    FileSystem fs = file.getFileSystem(conf);
    try (FSDataOutputStream out = fs.create(tmp, true)) {
      meta.write(out);
    }
    if (!fs.rename(tmp, file)) {
      fs.delete(tmp, false);
      throw new IOException("could not rename " + tmp + " to " + file);
    }
  }

  /** The bricks file's status, after checking that its length is the one volume.json records. */
  public static FileStatus bricksFile(Configuration conf, Path dir, VolumeMeta meta) throws IOException {
    Path file = new Path(dir, meta.bricksFile);
    FileSystem fs = file.getFileSystem(conf);
    FileStatus st;
    try {
      st = fs.getFileStatus(file);
    } catch (java.io.FileNotFoundException e) {
      throw new VolumeFormatException(file.toString(), "bricks file not found (volume.json lists " + meta.bricks.size() + " bricks)");
    }
    int[] seq = meta.storageSequence();
    BrickInfo last = meta.bricks.get(seq[seq.length - 1]);
    if (last.offset + last.length != st.getLen()) {
      throw new VolumeFormatException(file.toString(), "is " + st.getLen() + " bytes, volume.json expects "
          + (last.offset + last.length) + " (truncated or replaced)");
    }
    return st;
  }

  /** Reads the owned voxels of every brick of a bricked volume into one volume in memory (value units). */
  public static Volume readVolume(Configuration conf, Path dir) throws IOException {
    return readVolume(conf, dir, readMeta(conf, dir));
  }

  /** As {@link #readVolume(Configuration, Path)} with the directory's volume.json already read. */
  public static Volume readVolume(Configuration conf, Path dir, VolumeMeta meta) throws IOException {
    long n = (long) meta.dims[0] * meta.dims[1] * meta.dims[2];
    if (n > Integer.MAX_VALUE - 8) {
      throw new IllegalArgumentException(dir + ": " + n + " voxels do not fit in one Java array");
    }
    bricksFile(conf, dir, meta);
    int[] d = meta.dims;
    float[] out = new float[(int) n];
    float[] buf = new float[0];
    try (BrickReader reader = new BrickReader(conf, dir, meta)) {
      for (BrickInfo info : meta.bricks) {
        Brick value = reader.read(info.index);
        if (buf.length < value.voxelCount()) {
          buf = new float[value.voxelCount()];
        }
        value.toFloats(buf);
        meta.toValues(buf, value.voxelCount());
        int[] ss = info.storedSize;
        for (int z = 0; z < info.size[2]; z++) {
          for (int y = 0; y < info.size[1]; y++) {
            int lz = info.origin[2] - info.storedOrigin[2] + z;
            int ly = info.origin[1] - info.storedOrigin[1] + y;
            int lx = info.origin[0] - info.storedOrigin[0];
            int src = lx + ss[0] * (ly + ss[1] * lz);
            int dst = info.origin[0] + d[0] * ((info.origin[1] + y) + d[1] * (info.origin[2] + z));
            System.arraycopy(buf, src, out, dst, info.size[0]);
          }
        }
      }
    }
    return new Volume(d, meta.spacing, out);
  }

  /**
   * The volume's label map, whole (owned voxels, x fastest, unsigned 16-bit: read a label as
   * {@code l & 0xffff}), or null where the volume has none.
   */
  public static short[] readLabels(Configuration conf, Path dir, VolumeMeta meta) throws IOException {
    if (!meta.hasLabels()) {
      return null;
    }
    long n = (long) meta.dims[0] * meta.dims[1] * meta.dims[2];
    if (n > Integer.MAX_VALUE - 8) {
      throw new IllegalArgumentException(dir + ": " + n + " voxels do not fit in one Java array");
    }
    int[] d = meta.dims;
    short[] out = new short[(int) n];
    try (BrickReader reader = new BrickReader(conf, dir, meta)) {
      for (BrickInfo info : meta.bricks) {
        short[] l = reader.read(info.index).labels();
        int[] ss = info.storedSize;
        for (int z = 0; z < info.size[2]; z++) {
          for (int y = 0; y < info.size[1]; y++) {
            int lz = info.origin[2] - info.storedOrigin[2] + z;
            int ly = info.origin[1] - info.storedOrigin[1] + y;
            int lx = info.origin[0] - info.storedOrigin[0];
            int src = lx + ss[0] * (ly + ss[1] * lz);
            int dst = info.origin[0] + d[0] * ((info.origin[1] + y) + d[1] * (info.origin[2] + z));
            System.arraycopy(l, src, out, dst, info.size[0]);
          }
        }
      }
    }
    return out;
  }
}
