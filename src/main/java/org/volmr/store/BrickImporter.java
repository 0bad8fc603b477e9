package org.volmr.store;

import java.io.IOException;
import java.util.Arrays;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FSDataOutputStream;
import org.apache.hadoop.fs.FileStatus;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.io.IntWritable;
import org.apache.hadoop.io.SequenceFile;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickGrid;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.BrickOrder;
import org.volmr.volume.CellRanges;
import org.volmr.volume.DType;
import org.volmr.volume.RequantizedSource;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;
import org.volmr.volume.VoxelValues;

/**
 * Cuts a {@link VolumeSource} into bricks with ghost voxels and writes a bricked volume to a
 * directory on any Hadoop FileSystem: {@code bricks.seq} (SequenceFile of brick index to
 * {@link BrickRecord}) and, last, {@code volume.json}. The source is read once, slice by slice;
 * one layer of bricks (brick size plus twice the ghost width in z) is held in memory, and, to append the
 * records in Morton order as the bricks are cut, the bricks whose records wait for a later layer's
 * ({@link #heldBytes}, at most {@link #defaultMortonBuffer}; a grid that needs more is written layer by
 * layer and its records copied into the store's order afterwards, {@link BrickReorder}). All are
 * written under a private temporary directory beside the output and published with one rename
 * ({@link OutputDirs#claim}): on any failure, or when the JVM is shut down, the temporary directory
 * is removed and the output path is never touched, so a volume directory that exists is complete.
 */
public final class BrickImporter {
  /**
   * Ghost voxels per side that {@code volmr import} stores unless told otherwise: 2, enough for
   * every projection at its default settings (trilinear sampling needs 1, isosurfaces' gradients
   * one more) and for cubic sampling; only cubic isosurfaces ask for more, 3 (see
   * {@code Scene.requiredGhost}).
   */
  public static final int DEFAULT_GHOST = 2;

  /**
   * Fewest ghost voxels a renderable volume has: every projection samples one voxel beyond a
   * brick's owned voxels (trilinear and nearest sampling alike, {@code Scene.requiredGhost}), so
   * a volume of 0 could be rendered by no projection.
   */
  public static final int MIN_GHOST = 1;

  /** Told after each brick is written: {@code done} of {@code total} bricks (progress bars, progress lines). */
  @FunctionalInterface
  public interface Progress {
    void bricksWritten(int done, int total);
  }

  private final Configuration conf;
  private Progress progress = (done, total) -> { };
  /** The label map stored beside the voxels ({@link #withLabels}), or null. */
  private VolumeSource labels;
  /** The order of the records in the bricks file ({@link #withBrickOrder}); null: raster. */
  private String brickOrder;
  /** Voxel bytes of cut bricks a volume's import may hold to append its records in the store's order directly. */
  private long mortonBuffer = -1;
  /** Timesteps imported at once ({@link #withThreads}); 0: {@link #timestepThreads}. */
  private int threads;

  public BrickImporter(Configuration conf) {
    this.conf = conf;
  }

  /** Reports each brick written to {@code p}; returns this. */
  public BrickImporter withProgress(Progress p) {
    this.progress = java.util.Objects.requireNonNull(p, "progress");
    return this;
  }

  /**
   * Stores {@code labels}, a label map on the source's grid, beside the voxels
   * ({@link VolumeMeta#labelsFile}): every voxel must hold an integer label 0..65535 (an integer
   * type, or a float type whose values are all integers). The caller checks the grid
   * ({@link org.volmr.volume.LabelGrid}) and closes the source; returns this.
   */
  public BrickImporter withLabels(VolumeSource labels) {
    this.labels = labels;
    return this;
  }

  /**
   * Stores the bricks' records in {@code order} ({@link BrickOrder}: morton, so that a run of records, a
   * file-block split, is a compact box of bricks, or raster); returns this. Without it an importer writes
   * raster order; {@code volmr import} asks for {@link BrickOrder#DEFAULT} unless told otherwise.
   */
  public BrickImporter withBrickOrder(String order) {
    this.brickOrder = BrickOrder.RASTER.equals(BrickOrder.check(order)) ? null : order;
    return this;
  }

  /**
   * The voxel bytes of bricks each of {@code volumes} volumes imported at once may hold to write the store's order
   * directly ({@link #heldBytes}): an eighth of the heap shared among them, at most 256 MiB each. A volume that needs
   * more is written layer by layer and its records copied into the store's order afterwards ({@link BrickReorder}).
   */
  static long defaultMortonBuffer(int volumes) {
    return Math.min(256L << 20, Runtime.getRuntime().maxMemory() / 8 / Math.max(1, volumes));
  }

  /** Lets each volume's import hold {@code bytes} of cut bricks to write the store's order directly; returns this. */
  BrickImporter withMortonBuffer(long bytes) {
    this.mortonBuffer = bytes;
    return this;
  }

  /** The buffer of each of {@code volumes} volumes imported at once: {@link #withMortonBuffer}'s, or the default. */
  private long mortonBuffer(int volumes) {
    return mortonBuffer >= 0 ? mortonBuffer : defaultMortonBuffer(volumes);
  }

  /** Imports a series' independent timesteps {@code n} at a time (1: one after the other); returns this. */
  BrickImporter withThreads(int n) {
    if (n < 1) {
      throw new IllegalArgumentException("threads " + n + ": at least 1");
    }
    this.threads = n;
    return this;
  }

  /**
   * How many of a series' {@code n} timesteps {@link #importSeries} imports at once where they are independent
   * ({@link Timesteps#independent}): one a core, at most 4, and no more than a quarter of the heap holds at
   * {@code perTimestep} bytes each (a layer of slices and the bricks cut from it).
   */
  static int timestepThreads(int n, long perTimestep) {
    long fit = Runtime.getRuntime().maxMemory() / 4 / Math.max(1, perTimestep);
    return (int) Math.max(1, Math.min(Math.min(n, 4), Math.min(Runtime.getRuntime().availableProcessors(), fit)));
  }

  /**
   * Imports {@code src} into {@code outDir}, which must not exist.
   *
   * @throws IllegalArgumentException for a bad brick size, a ghost width below {@link #MIN_GHOST} or an existing
   *     output (also one that appeared during the import)
   * @throws IOException for bad voxel data (non-finite floats, truncated source) or I/O failure
   */
  public VolumeMeta importVolume(VolumeSource src, int[] brickSize, int ghost, Path outDir) throws IOException {
    return importVolume(src, brickSize, ghost, outDir, 1, 0);
  }

  /**
   * As above for a source whose voxels map to values as {@code offset + scale * stored} (a
   * {@link RequantizedSource}); the mapping is recorded in volume.json and the value range and
   * per-brick min/max are given in value units.
   */
  public VolumeMeta importVolume(VolumeSource src, int[] brickSize, int ghost, Path outDir, double scale, double offset)
      throws IOException {
    if (ghost < MIN_GHOST) {
      throw new IllegalArgumentException("ghost width " + ghost + ": every projection samples one voxel beyond a brick's edge, so"
          + " a render needs at least " + MIN_GHOST);
    }
    if (!(scale > 0) || !Double.isFinite(scale) || !Double.isFinite(offset)) {
      throw new IllegalArgumentException("value mapping needs a positive finite scale, got " + scale + " and offset " + offset);
    }
    // the readers check their spacing where it is read, naming the field; this holds any source to the same rule
    org.volmr.volume.Spacing.checkHeader(src.name(), "spacing " + org.volmr.volume.Spacing.list(src.spacing()), src.spacing());
    int[] dims = src.dims();
    if (labels != null && !java.util.Arrays.equals(labels.dims(), dims)) {
      throw new IllegalArgumentException(labels.name() + ": dims " + org.volmr.volume.LabelGrid.list(labels.dims())
          + " differ from the scan's " + org.volmr.volume.LabelGrid.list(dims));
    }
    BrickGrid grid;
    try {
      grid = new BrickGrid(dims, brickSize, ghost);
    } catch (IllegalArgumentException e) {
      throw new IllegalArgumentException(src.name() + ": " + e.getMessage(), e);
    }
    try (OutputDirs.Claim claim = OutputDirs.claim(conf, outDir)) {
      Path work = claim.dir();
      VolumeMeta meta = writeBricks(src, grid, work.getFileSystem(conf), work, 0, grid.brickCount(), progress,
          mortonBuffer(1));
      mapValues(meta, scale, offset);
      VolumeStore.writeMeta(conf, work, meta);
      claim.publish();
      return meta;
    }
  }

  /**
   * Writes {@code src} as one volume (bricks, cell ranges, volume.json) into {@code dir}, a folder the
   * caller owns and publishes (the import job's task attempt folder): no claim, nothing renamed.
   */
  public VolumeMeta writeVolume(VolumeSource src, int[] brickSize, int ghost, Path dir, double scale, double offset)
      throws IOException {
    return writeVolume(src, brickSize, ghost, dir, scale, offset, 0, 1, true, progress, mortonBuffer(1));
  }

  /**
   * As above for timestep {@code t} of {@code n} (progress counts the bricks of the timesteps before it as done),
   * writing volume.json only where {@code withMeta} (the series' own is written last, and a rename on HDFS does not
   * replace a file), telling {@code told} of each brick and holding at most {@code buffer} bytes of cut bricks.
   */
  private VolumeMeta writeVolume(VolumeSource src, int[] brickSize, int ghost, Path dir, double scale, double offset, int t,
      int n, boolean withMeta, Progress told, long buffer) throws IOException {
    if (ghost < MIN_GHOST) {
      throw new IllegalArgumentException("ghost width " + ghost + ": every projection samples one voxel beyond a brick's edge, so"
          + " a render needs at least " + MIN_GHOST);
    }
    org.volmr.volume.Spacing.checkHeader(src.name(), "spacing " + org.volmr.volume.Spacing.list(src.spacing()), src.spacing());
    BrickGrid grid;
    try {
      grid = new BrickGrid(src.dims(), brickSize, ghost);
    } catch (IllegalArgumentException e) {
      throw new IllegalArgumentException(src.name() + ": " + e.getMessage(), e);
    }
    FileSystem fs = dir.getFileSystem(conf);
    if (!fs.mkdirs(dir)) {
      throw new IOException("could not create " + dir);
    }
    VolumeMeta meta = writeBricks(src, grid, fs, dir, (long) t * grid.brickCount(), (long) n * grid.brickCount(), told,
        buffer);
    mapValues(meta, scale, offset);
    if (withMeta) {
      VolumeStore.writeMeta(conf, dir, meta);
    }
    return meta;
  }

  /**
   * Makes the volumes {@link #writeVolume} wrote into {@code staged} (one folder per timestep, in time
   * order, each volume.json's {@code source} naming its file) the series in {@code work} (the claim's
   * folder, published by the caller): checks that every timestep has the first one's dims, type,
   * spacing and orientation (refused naming the file and the field), moves timestep 0's files into
   * {@code work} and timestep {@code t}'s folder to {@link VolumeMeta#timestepDir}{@code (t)}, and
   * writes volume.json with the timesteps (none for a series of one).
   *
   * @param times each timestep's time, ascending, or null for 0, 1, 2, ...
   */
  public VolumeMeta gatherSeries(Path work, java.util.List<Path> staged, double[] times) throws IOException {
    int n = staged.size();
    if (times != null && times.length != n) {
      throw new IllegalArgumentException("--time lists " + times.length + " times for " + n + " timesteps: give one time "
          + "per timestep");
    }
    VolumeMeta[] metas = new VolumeMeta[n];
    for (int t = 0; t < n; t++) {
      metas[t] = VolumeStore.readMeta(conf, staged.get(t));
      if (t > 0) {
        SeriesGeometry.check(metas[t], metas[0]);
        if (!java.util.Arrays.equals(metas[t].brickSize, metas[0].brickSize) || metas[t].ghost != metas[0].ghost
            || metas[t].valueScale != metas[0].valueScale || metas[t].valueOffset != metas[0].valueOffset) {
          throw new IllegalStateException(staged.get(t) + ": bricked or mapped unlike timestep 0");
        }
      }
    }
    FileSystem fs = work.getFileSystem(conf);
    for (FileStatus st : fs.listStatus(staged.get(0))) {
      if (!st.getPath().getName().equals(VolumeMeta.META_FILE)) {
        move(fs, st.getPath(), new Path(work, st.getPath().getName()));
      }
    }
    for (int t = 1; t < n; t++) {
      move(fs, staged.get(t), new Path(work, VolumeMeta.timestepDir(t)));
    }
    VolumeMeta top = metas[0];
    if (n > 1) {
      top.timesteps = timestepList(java.util.Arrays.asList(metas), times);
    }
    VolumeStore.writeMeta(conf, work, top);
    return top;
  }

  private static void move(FileSystem fs, Path from, Path to) throws IOException {
    if (!fs.rename(from, to)) {
      throw new IOException("could not move " + from + " to " + to);
    }
  }

  /** Records the value mapping {@code offset + scale * stored} and gives the ranges in value units. */
  private static void mapValues(VolumeMeta meta, double scale, double offset) {
    if (scale != 1 || offset != 0) {
      meta.valueScale = scale;
      meta.valueOffset = offset;
      meta.valueRange = new double[] {offset + scale * meta.valueRange[0], offset + scale * meta.valueRange[1]};
      for (BrickInfo b : meta.bricks) {
        b.min = offset + scale * b.min;
        b.max = offset + scale * b.max;
      }
    }
  }

  /** The timesteps of a series, opened one at a time, in time order ({@link #importSeries}). */
  public interface Timesteps {
    /** How many. */
    int count();

    /**
     * Opens timestep {@code t}: called for 0, 1, ... in turn, the importer closing each before opening the next,
     * unless {@link #independent}, when several may be open at once, on several threads (0 opened first).
     */
    VolumeSource open(int t) throws IOException;

    /** Whether each timestep is read on its own (a file each), so that several may be opened and read at once. */
    default boolean independent() {
      return false;
    }
  }

  /**
   * Imports the timesteps of a series into {@code outDir}, which must not exist: timestep 0 as a
   * volume of its own in the directory itself, timestep {@code t} in its folder
   * ({@link VolumeMeta#timestepDir}), and volume.json's {@link VolumeMeta#timesteps} listing them
   * (a series of one is written as a single volume, without the list). Each timestep is read once,
   * slice by slice, as {@link #importVolume} reads a volume: one open at a time, or, where they are
   * {@link Timesteps#independent}, several at once ({@link SeriesWorkers}), the same bytes. Every
   * timestep must have the first one's dims, type, spacing and orientation (refused naming the
   * file and what differs); the value mapping (requantised sources) is the same for all. Nothing is
   * published unless every timestep is written.
   *
   * @param times each timestep's time, ascending, or null for 0, 1, 2, ...
   */
  public VolumeMeta importSeries(Timesteps steps, int[] brickSize, int ghost, Path outDir, double scale, double offset,
      double[] times) throws IOException {
    int n = steps.count();
    if (n < 1 || n > VolumeMeta.MAX_TIMESTEPS) {
      throw new IllegalArgumentException("a series holds 1 to " + VolumeMeta.MAX_TIMESTEPS + " timesteps, got " + n);
    }
    if (times != null && times.length != n) {
      throw new IllegalArgumentException("--time lists " + times.length + " times for " + n + " timesteps: give one time "
          + "per timestep");
    }
    if (n == 1) {
      try (VolumeSource src = steps.open(0)) {
        return importVolume(src, brickSize, ghost, outDir, scale, offset);
      }
    }
    if (labels != null) {
      throw new IllegalArgumentException(labels.name() + ": a label map is stored with a single volume, not with a series");
    }
    if (!(scale > 0) || !Double.isFinite(scale) || !Double.isFinite(offset)) {
      throw new IllegalArgumentException("value mapping needs a positive finite scale, got " + scale + " and offset " + offset);
    }
    try (OutputDirs.Claim claim = OutputDirs.claim(conf, outDir)) {
      Path work = claim.dir();
      java.util.List<VolumeMeta> metas;
      VolumeSource first = steps.open(0); // closed where timestep 0 is written
      int at = !steps.independent() ? 1 : threads > 0 ? threads : timestepThreads(n, timestepBytes(first, brickSize, ghost));
      if (at == 1) {
        metas = oneAtATime(steps, first, brickSize, ghost, work, scale, offset);
      } else {
        long buffer = mortonBuffer(at);
        metas = new SeriesWorkers(steps, first, at, progress).run((src, t, geometry, told) -> writeTimestep(src, t, n,
            geometry, brickSize, ghost, work, scale, offset, told, buffer));
      }
      VolumeMeta top = metas.get(0);
      top.timesteps = timestepList(metas, times);
      VolumeStore.writeMeta(conf, work, top);
      claim.publish();
      return top;
    }
  }

  /** The timesteps written one after the other, {@code first} (timestep 0, open; closed here) first, into {@code work}. */
  private java.util.List<VolumeMeta> oneAtATime(Timesteps steps, VolumeSource first, int[] brickSize, int ghost, Path work,
      double scale, double offset) throws IOException {
    int n = steps.count();
    java.util.List<VolumeMeta> metas = new java.util.ArrayList<>();
    for (int t = 0; t < n; t++) {
      try (VolumeSource src = t == 0 ? first : steps.open(t)) {
        metas.add(writeTimestep(src, t, n, metas.isEmpty() ? null : metas.get(0), brickSize, ghost, work, scale, offset,
            progress, mortonBuffer(1)));
      }
    }
    return metas;
  }

  /**
   * Writes timestep {@code t} of {@code n} from {@code src} into its folder of {@code work} ({@code work} itself for
   * timestep 0), after checking it against timestep 0's geometry {@code first} (null for timestep 0 itself).
   */
  private VolumeMeta writeTimestep(VolumeSource src, int t, int n, VolumeMeta first, int[] brickSize, int ghost, Path work,
      double scale, double offset, Progress told, long buffer) throws IOException {
    if (t > 0) {
      SeriesGeometry.check(src, first.source, first);
    }
    return writeVolume(src, brickSize, ghost, t == 0 ? work : new Path(work, VolumeMeta.timestepDir(t)), scale, offset, t, n,
        t > 0, told, buffer);
  }

  /** What one timestep's import holds: its layer of slices and two of its bricks (one cut, one being cut). */
  private static long timestepBytes(VolumeSource src, int[] brickSize, int ghost) {
    int[] d = src.dims();
    long slice = (long) d[0] * d[1] * src.dtype().bytes();
    long depth = Math.min(d[2], brickSize[2] + 2L * ghost);
    long brick = (long) src.dtype().bytes() * Math.min(d[0], brickSize[0] + 2L * ghost) * Math.min(d[1], brickSize[1] + 2L * ghost)
        * depth;
    return slice * depth + 2 * brick;
  }

  /** The timesteps list of volume.json for the timesteps {@code metas} (each its own volume.json), at {@code times} or 0, 1, ... */
  private static java.util.List<VolumeMeta.Timestep> timestepList(java.util.List<VolumeMeta> metas, double[] times) {
    java.util.List<VolumeMeta.Timestep> list = new java.util.ArrayList<>();
    for (int t = 0; t < metas.size(); t++) {
      VolumeMeta.Timestep step = new VolumeMeta.Timestep();
      step.time = times == null ? t : times[t];
      step.source = metas.get(t).source;
      step.valueRange = metas.get(t).valueRange.clone();
      step.dir = t == 0 ? null : VolumeMeta.timestepDir(t);
      list.add(step);
    }
    return list;
  }

  /** Writes the bricks of {@code src}; {@code told} counts them from {@code doneBefore} of {@code total}. */
  private VolumeMeta writeBricks(VolumeSource src, BrickGrid grid, FileSystem fs, Path outDir, long doneBefore, long total,
      Progress told, long buffer) throws IOException {
    int[] dims = grid.dims();
    DType dtype = src.dtype();
    int bpv = dtype.bytes();
    long sliceBytesL = (long) dims[0] * dims[1] * bpv;
    if (sliceBytesL > Integer.MAX_VALUE) {
      throw new IllegalArgumentException(src.name() + ": one z-slice is " + sliceBytesL + " bytes, more than 2 GiB");
    }
    int sliceBytes = (int) sliceBytesL;
    int[] counts = grid.counts();
    int[] bs = grid.brickSize();
    int ghost = grid.ghost();

    VolumeMeta meta = new VolumeMeta();
    meta.source = src.name();
    meta.dims = dims;
    meta.spacing = src.spacing().clone();
    meta.affine = src.affine();
    meta.dtype = dtype.id();
    meta.brickSize = bs;
    meta.ghost = ghost;
    BrickInfo[] infos = new BrickInfo[grid.brickCount()];
    double vmin = Double.POSITIVE_INFINITY;
    double vmax = Double.NEGATIVE_INFINITY;

    // Rolling window of z-slices [winLo, winLo + window.length) read so far.
    int windowDepth = Math.min(dims[2], bs[2] + 2 * ghost);
    byte[][] window = new byte[windowDepth][];
    short[][] labelWindow = labels == null ? null : new short[windowDepth][];
    byte[] labelSlice = labels == null ? null : new byte[(int) ((long) dims[0] * dims[1] * labels.dtype().bytes())];
    FSDataOutputStream labelsOut = null;
    java.util.zip.CRC32C labelsCrc = new java.util.zip.CRC32C();
    int nextZ = 0; // next slice to read from the source
    int written = 0;
    // the records' order in the bricks file; each layer's bricks are cut in that order as the layer is complete
    int[] seq = BrickOrder.sequence(brickOrder, counts);
    int[][] layers = layerOrder(seq, counts);
    // records appended in the store's order where the bricks they wait for fit the buffer, else layer by layer
    boolean direct = heldBytes(grid, seq, bpv) <= buffer;
    byte[][] held = new byte[infos.length][];
    int appended = 0; // records appended
    int[] writtenOrder = new int[infos.length];

    Path bricksPath = new Path(outDir, VolumeMeta.BRICKS_FILE);
    Path cellsPath = new Path(outDir, VolumeMeta.CELLS_FILE);
    IntWritable key = new IntWritable();
    Brick value = new Brick();
    BrickRecord record = new BrickRecord(value);
    CellRanges cells = new CellRanges();
    java.util.zip.CRC32C cellsCrc = new java.util.zip.CRC32C();
    try (FSDataOutputStream cellsOut = fs.create(cellsPath, false);
        SequenceFile.Writer writer = bricksWriter(conf, fs, bricksPath)) {
      cellsOut.write(CellRangesFile.MAGIC);
      cellsOut.writeInt(CellRanges.CELL);
      if (labels != null) {
        labelsOut = fs.create(new Path(outDir, VolumeMeta.LABELS_FILE), false);
        labelsOut.write(LabelsFile.MAGIC);
      }
      for (int k = 0; k < counts[2]; k++) {
        int first = grid.index(0, 0, k);
        int zLo = grid.storedOrigin(first)[2];
        int zHi = zLo + grid.storedSize(first)[2];
        while (nextZ < zHi) {
          byte[] slice = window[nextZ % windowDepth];
          if (slice == null) {
            slice = new byte[sliceBytes];
            window[nextZ % windowDepth] = slice;
          }
          src.readSlices(1, slice, 0);
          checkFinite(src, dtype, slice, dims, nextZ);
          if (labels != null) {
            short[] ls = labelWindow[nextZ % windowDepth];
            if (ls == null) {
              ls = new short[dims[0] * dims[1]];
              labelWindow[nextZ % windowDepth] = ls;
            }
            labels.readSlices(1, labelSlice, 0);
            labelSlice(labels, labelSlice, ls, dims, nextZ);
          }
          nextZ++;
        }
        for (int b : layers[k]) {
          int[] ijk = grid.gridCoords(b);
          int i = ijk[0];
          int j = ijk[1];
          int[] so = grid.storedOrigin(b);
          int[] ss = grid.storedSize(b);
          byte[] data = new byte[ss[0] * ss[1] * ss[2] * bpv];
          int rowBytes = ss[0] * bpv;
          double bmin = Double.POSITIVE_INFINITY;
          double bmax = Double.NEGATIVE_INFINITY;
          for (int z = 0; z < ss[2]; z++) {
            byte[] slice = window[(so[2] + z) % windowDepth];
            for (int y = 0; y < ss[1]; y++) {
              int srcOff = (((so[1] + y) * dims[0]) + so[0]) * bpv;
              int dstOff = ((z * ss[1]) + y) * rowBytes;
              System.arraycopy(slice, srcOff, data, dstOff, rowBytes);
            }
          }
          // the cells' ranges over the stored numbers, beside the bricks: renderers read them
          // with the brick instead of computing them at each upload
          cells.computeFinite(data, dtype, ss); // the source's slices were checked finite as read
          int n = ss[0] * ss[1] * ss[2];
          if (BrickRange.fromCells(dtype)) {
            double[] mm = BrickRange.of(cells, data, dtype, n);
            bmin = mm[0];
            bmax = mm[1];
          } else {
            for (int v = 0; v < n; v++) {
              double x = dtype.get(data, v);
              if (x < bmin) {
                bmin = x;
              }
              if (x > bmax) {
                bmax = x;
              }
            }
          }
          value.set(b, dtype, ss, data, data.length);
          BrickInfo info = new BrickInfo();
          info.index = b;
          info.grid = new int[] {i, j, k};
          info.origin = grid.origin(b);
          info.size = grid.size(b);
          info.storedOrigin = so;
          info.storedSize = ss;
          info.min = bmin;
          info.max = bmax;
          info.crc32c = value.crc32c();
          infos[b] = info;
          held[b] = data;
          if (!direct) {
            appended = append(writer, key, value, record, infos, held, b, dtype, writtenOrder, appended);
          }
          while (direct && appended < seq.length && held[seq[appended]] != null) {
            appended = append(writer, key, value, record, infos, held, seq[appended], dtype, writtenOrder, appended);
          }
          byte[] cellBytes = cells.toBytes(b);
          cellsCrc.reset();
          cellsCrc.update(cellBytes, 0, cellBytes.length);
          info.cellsOffset = cellsOut.getPos();
          info.cellsCrc32c = cellsCrc.getValue();
          cellsOut.write(cellBytes);
          if (labels != null) {
            writeLabels(labelWindow, windowDepth, dims, so, ss, info, labelsOut, labelsCrc);
          }
          told.bricksWritten((int) (doneBefore + ++written), (int) Math.min(Integer.MAX_VALUE, total));
          vmin = Math.min(vmin, bmin);
          vmax = Math.max(vmax, bmax);
        }
      }
      writer.hsync();
      cellsOut.hsync();
      if (labelsOut != null) {
        labelsOut.hsync();
        labelsOut.close();
        labelsOut = null;
      }
      long end = writer.getLength();
      for (int r = 0; r < writtenOrder.length; r++) {
        long next = r + 1 < writtenOrder.length ? infos[writtenOrder[r + 1]].offset : end;
        infos[writtenOrder[r]].length = next - infos[writtenOrder[r]].offset;
      }
    } finally {
      if (labelsOut != null) {
        labelsOut.close();
      }
    }
    meta.valueRange = new double[] {vmin, vmax};
    meta.bricks = Arrays.asList(infos);
    if (brickOrder != null) {
      if (!direct) {
        BrickReorder.reorder(conf, outDir, meta, brickOrder);
      }
      meta.brickOrder = brickOrder;
    }
    meta.cellsFile = VolumeMeta.CELLS_FILE;
    meta.cellEdge = CellRanges.CELL;
    if (labels != null) {
      meta.labelsFile = VolumeMeta.LABELS_FILE;
      meta.labelsSource = labels.name();
    }
    return meta;
  }

  /**
   * Appends brick {@code b}'s record ({@code held[b]}, its voxels, and {@code infos[b]}) to the bricks file as record
   * {@code r}, recording its offset, and lets go of its voxels; returns {@code r + 1}.
   */
  private static int append(SequenceFile.Writer writer, IntWritable key, Brick value, BrickRecord record, BrickInfo[] infos,
      byte[][] held, int b, DType dtype, int[] recordOrder, int r) throws IOException {
    BrickInfo info = infos[b];
    value.set(b, dtype, info.storedSize, held[b], held[b].length);
    key.set(b);
    info.offset = writer.getLength();
    writer.append(key, record);
    held[b] = null;
    recordOrder[r] = b;
    return r + 1;
  }

  /**
   * The most voxel bytes of bricks cut but not yet appended that writing {@code seq}, the store's order, directly
   * holds while the bricks are cut layer by layer ({@link #layerOrder}), each appended as soon as every record before
   * it is: none for raster order, for a grid of one layer of bricks and for one whose Morton order is its layer
   * order (2 x 2 x 2 bricks, or 1 x 1 x n); for a cube of 2^m bricks a side in Morton order, most of the bricks below
   * its middle, close to half the volume (a Morton box of the lower half needs its last layer before its first
   * record goes out).
   */
  static long heldBytes(BrickGrid grid, int[] seq, int bytesPerVoxel) {
    int[][] layers = layerOrder(seq, grid.counts());
    boolean[] cut = new boolean[seq.length];
    long held = 0;
    long most = 0;
    int next = 0;
    for (int[] layer : layers) {
      for (int b : layer) {
        cut[b] = true;
        held += storedBytes(grid, b, bytesPerVoxel);
        while (next < seq.length && cut[seq[next]]) {
          held -= storedBytes(grid, seq[next++], bytesPerVoxel);
        }
        most = Math.max(most, held);
      }
    }
    return most;
  }

  private static long storedBytes(BrickGrid grid, int b, int bytesPerVoxel) {
    int[] ss = grid.storedSize(b);
    return (long) ss[0] * ss[1] * ss[2] * bytesPerVoxel;
  }

  /**
   * The bricks of each layer {@code k} (the bricks the import can write once the source's slices
   * reach that layer's end) in the order {@code seq} gives them: raster order is written as it is,
   * Morton order layer by layer, which is already the store's order when the grid has one layer.
   */
  static int[][] layerOrder(int[] seq, int[] counts) {
    int perLayer = counts[0] * counts[1];
    int[][] layers = new int[counts[2]][perLayer];
    int[] filled = new int[counts[2]];
    for (int b : seq) {
      int k = b / perLayer;
      layers[k][filled[k]++] = b;
    }
    return layers;
  }

  /** A writer of a bricks file at {@code path}: brick index to {@link BrickRecord}, uncompressed. */
  static SequenceFile.Writer bricksWriter(Configuration conf, FileSystem fs, Path path) throws IOException {
    return SequenceFile.createWriter(conf,
        SequenceFile.Writer.file(path),
        SequenceFile.Writer.keyClass(IntWritable.class),
        SequenceFile.Writer.valueClass(BrickRecord.class),
        SequenceFile.Writer.compression(SequenceFile.CompressionType.NONE),
        // the conf's block size, even when a cached FileSystem instance was made with another one
        SequenceFile.Writer.blockSize(conf.getLongBytes("dfs.blocksize", fs.getDefaultBlockSize(path))));
  }

  /** Converts one z-slice of the label source to labels, refusing a voxel that is no label 0..65535. */
  private static void labelSlice(VolumeSource labels, byte[] raw, short[] out, int[] dims, int z) throws IOException {
    DType t = labels.dtype();
    for (int v = 0, n = dims[0] * dims[1]; v < n; v++) {
      double x = t.get(raw, v);
      if (!(x >= 0 && x <= 0xffff && x == Math.rint(x))) {
        throw new org.volmr.volume.BadContentException(labels.name(), "voxel (" + (v % dims[0]) + ", " + (v / dims[0])
            + ", " + z + ") holds " + x + ", not a label (an integer 0..65535): a label map holds integer labels; give "
            + "the segmentation, not an intensity image");
      }
      out[v] = (short) (int) x;
    }
  }

  /** Writes brick {@code info}'s labels (its stored extent) to the label file, recording offset, CRC32C and label set. */
  private static void writeLabels(short[][] window, int depth, int[] dims, int[] so, int[] ss, BrickInfo info,
      FSDataOutputStream out, java.util.zip.CRC32C crc) throws IOException {
    byte[] bytes = new byte[ss[0] * ss[1] * ss[2] * 2];
    java.util.BitSet seen = new java.util.BitSet();
    int p = 0;
    for (int z = 0; z < ss[2]; z++) {
      short[] slice = window[(so[2] + z) % depth];
      for (int y = 0; y < ss[1]; y++) {
        int row = (so[1] + y) * dims[0] + so[0];
        for (int x = 0; x < ss[0]; x++) {
          int l = slice[row + x] & 0xffff;
          seen.set(l);
          bytes[p++] = (byte) l;
          bytes[p++] = (byte) (l >>> 8);
        }
      }
    }
    crc.reset();
    crc.update(bytes, 0, bytes.length);
    info.labelsOffset = out.getPos();
    info.labelsCrc32c = crc.getValue();
    info.labels = seen.stream().toArray();
    out.write(bytes);
  }

  /** VolMR's policy for float voxels ({@link VoxelValues}): refused at import, naming the first bad voxel. */
  private static void checkFinite(VolumeSource src, DType dtype, byte[] slice, int[] dims, int z) throws IOException {
    VoxelValues.checkSlice(src.name(), dtype, slice, dims[0] * dims[1], dims[0], z);
  }
}
