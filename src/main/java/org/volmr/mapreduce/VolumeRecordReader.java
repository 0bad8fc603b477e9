package org.volmr.mapreduce;

import java.io.IOException;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.IntWritable;
import org.apache.hadoop.io.SequenceFile;
import org.apache.hadoop.mapreduce.InputSplit;
import org.apache.hadoop.mapreduce.RecordReader;
import org.apache.hadoop.mapreduce.TaskAttemptContext;
import org.volmr.render.BrickCulling;
import org.volmr.render.BrickRays;
import org.volmr.render.FrameGeometry;
import org.volmr.scene.Scene;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;

/**
 * Reads the bricks of a {@link BrickSplit} and hands out one (SubVolumeKey, SubVolumeValue) per
 * brick and frame: each brick is read (and its CRC32C checked) once, then offered for every frame
 * with the same value object. Key and value objects are allocated once and reused; progress counts
 * (brick, frame) records.
 */
public final class VolumeRecordReader extends RecordReader<SubVolumeKey, SubVolumeValue> {
  private SequenceFile.Reader reader;
  private Path file;
  private VolumeMeta meta;
  private Scene scene;
  private FrameGeometry[] frames;
  private int[] bricks;
  private boolean verify;
  private boolean cull;
  private TaskAttemptContext context;
  private final IntWritable fileKey = new IntWritable();
  private final SubVolumeKey key = new SubVolumeKey();
  private final SubVolumeValue value = new SubVolumeValue();
  private int brickPos = -1;
  private int frame;
  private long emitted;

  @Override
  public void initialize(InputSplit split, TaskAttemptContext ctx) throws IOException {
    if (!(split instanceof BrickSplit)) {
      throw new IOException("VolumeRecordReader needs a BrickSplit, got " + split.getClass().getName() + ": " + split);
    }
    BrickSplit bs = (BrickSplit) split;
    Configuration conf = ctx.getConfiguration();
    this.context = ctx;
    this.file = bs.getPath();
    this.bricks = bs.bricks();
    this.meta = VolumeMeta.read(conf, VolumeInputFormat.getVolumeDir(conf));
    this.scene = RenderJob.getScene(conf);
    this.verify = VolmrConfig.VERIFY_CHECKSUMS.getBoolean(conf);
    this.cull = VolmrConfig.CULL.getBoolean(conf);
    this.frames = new FrameGeometry[scene.frames];
    for (int f = 0; f < frames.length; f++) {
      frames[f] = new FrameGeometry(scene, f, meta);
    }
    this.reader = new SequenceFile.Reader(conf, SequenceFile.Reader.file(file));
  }

  @Override
  public boolean nextKeyValue() throws IOException {
    BrickInfo b;
    while (true) {
      if (brickPos >= 0 && frame + 1 < frames.length) {
        frame++;
      } else {
        brickPos++;
        if (brickPos >= bricks.length) {
          return false;
        }
        frame = 0;
        b = meta.bricks.get(bricks[brickPos]);
        if (cull && !neededInAnyFrame(b)) {
          // getSplits already leaves out bricks no frame needs; this covers splits made without a scene
          context.getCounter(RenderCounters.BRICK_FRAMES_CULLED).increment(frames.length);
          frame = frames.length - 1;
          continue;
        }
        readBrick(bricks[brickPos]);
      }
      b = meta.bricks.get(bricks[brickPos]);
      if (!cull || BrickCulling.needed(scene, meta, b, frames[frame], frame)) {
        break;
      }
      context.getCounter(RenderCounters.BRICK_FRAMES_CULLED).increment(1);
    }
    FrameGeometry g = frames[frame];
    int[] fp = BrickRays.footprint(g.camera(), FrameGeometry.ownedLo(b, meta.spacing), FrameGeometry.ownedHi(b, meta.spacing));
    key.set(frame, b.index, b.origin, b.size, b.storedOrigin, fp, g, scene.interpolationMode(), scene.zoom, scene.scale,
        scene.projectionMode());
    emitted++;
    context.getCounter(RenderCounters.BRICK_FRAMES).increment(1);
    return true;
  }

  private boolean neededInAnyFrame(BrickInfo b) {
    for (int f = 0; f < frames.length; f++) {
      if (BrickCulling.needed(scene, meta, b, frames[f], f)) {
        return true;
      }
    }
    return false;
  }

  private void readBrick(int index) throws IOException {
    BrickInfo info = meta.bricks.get(index);
    reader.seek(info.offset);
    if (!reader.next(fileKey, value)) {
      throw new VolumeFormatException(file.toString(), "brick " + index + " missing: the file ends at its offset " + info.offset);
    }
    if (fileKey.get() != index || value.brick() != index) {
      throw new VolumeFormatException(file.toString(), "offset " + info.offset + " holds brick " + fileKey.get()
          + ", volume.json says brick " + index);
    }
    int[] d = value.dims();
    if (d[0] != info.storedSize[0] || d[1] != info.storedSize[1] || d[2] != info.storedSize[2]) {
      throw new VolumeFormatException(file.toString(), "brick " + index + " is " + d[0] + "x" + d[1] + "x" + d[2]
          + ", volume.json says " + info.storedSize[0] + "x" + info.storedSize[1] + "x" + info.storedSize[2]);
    }
    if (verify) {
      long crc = value.crc32c();
      if (crc != info.crc32c) {
        throw new VolumeFormatException(file.toString(), "brick " + index + " is corrupt: CRC32C "
            + Long.toHexString(crc) + " but volume.json records " + Long.toHexString(info.crc32c));
      }
    }
    context.getCounter(RenderCounters.BRICKS_READ).increment(1);
  }

  @Override
  public SubVolumeKey getCurrentKey() {
    return key;
  }

  @Override
  public SubVolumeValue getCurrentValue() {
    return value;
  }

  @Override
  public float getProgress() {
    long total = (long) bricks.length * frames.length;
    long done = brickPos < 0 ? 0 : (long) brickPos * frames.length + frame + 1;
    return total == 0 ? 1f : Math.min(1f, done / (float) total);
  }

  @Override
  public void close() throws IOException {
    if (reader != null) {
      reader.close();
      reader = null;
    }
  }
}
