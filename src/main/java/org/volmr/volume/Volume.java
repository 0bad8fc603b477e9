package org.volmr.volume;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.IntWritable;
import org.apache.hadoop.io.SequenceFile;
import org.volmr.mapreduce.SubVolumeValue;

/**
 * A whole volume in memory as floats (exact for every dtype up to 24-bit integers and float32),
 * x fastest. Used by the reference renderer and tests; the job itself never holds a whole volume.
 */
public final class Volume {
  private final int[] dims;
  private final double[] spacing;
  private final float[] data;

  public Volume(int[] dims, double[] spacing, float[] data) {
    long n = (long) dims[0] * dims[1] * dims[2];
    if (data.length != n) {
      throw new IllegalArgumentException("volume data has " + data.length + " values, dims need " + n);
    }
    this.dims = dims.clone();
    this.spacing = spacing.clone();
    this.data = data;
  }

  public int[] dims() {
    return dims.clone();
  }

  public int dim(int axis) {
    return dims[axis];
  }

  public double[] spacing() {
    return spacing.clone();
  }

  public float[] data() {
    return data;
  }

  public float get(int x, int y, int z) {
    return data[x + dims[0] * (y + dims[1] * z)];
  }

  /** Reads the owned voxels of every brick of a bricked volume, verifying each brick's CRC32C. */
  public static Volume readBricked(Configuration conf, Path dir) throws IOException {
    return readBricked(conf, dir, VolumeMeta.read(conf, dir));
  }

  /** As {@link #readBricked(Configuration, Path)} with the directory's volume.json already read. */
  public static Volume readBricked(Configuration conf, Path dir, VolumeMeta meta) throws IOException {
    long n = (long) meta.dims[0] * meta.dims[1] * meta.dims[2];
    if (n > Integer.MAX_VALUE - 8) {
      throw new IllegalArgumentException(dir + ": " + n + " voxels do not fit in one Java array");
    }
    int[] d = meta.dims;
    float[] out = new float[(int) n];
    Path file = new Path(dir, meta.bricksFile);
    IntWritable key = new IntWritable();
    SubVolumeValue value = new SubVolumeValue();
    float[] buf = new float[0];
    int seen = 0;
    try (SequenceFile.Reader reader = new SequenceFile.Reader(conf, SequenceFile.Reader.file(file))) {
      while (reader.next(key, value)) {
        BrickInfo info = meta.bricks.get(value.brick());
        long crc = value.crc32c();
        if (crc != info.crc32c) {
          throw new VolumeFormatException(file.toString(), "brick " + info.index + " is corrupt: CRC32C "
              + Long.toHexString(crc) + " but volume.json records " + Long.toHexString(info.crc32c));
        }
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
        seen++;
      }
    }
    if (seen != meta.bricks.size()) {
      throw new VolumeFormatException(file.toString(), "holds " + seen + " bricks, volume.json lists " + meta.bricks.size());
    }
    return new Volume(d, meta.spacing, out);
  }
}
