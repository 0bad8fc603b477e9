package org.volmr.volume;

import org.volmr.config.Echo;
import com.fasterxml.jackson.annotation.JsonIgnore;
import com.fasterxml.jackson.annotation.JsonIgnoreProperties;
import com.fasterxml.jackson.databind.ObjectMapper;
import com.fasterxml.jackson.databind.SerializationFeature;
import java.io.IOException;
import java.io.InputStream;
import java.io.OutputStream;
import java.util.ArrayList;
import java.util.List;

/**
 * The contents of a bricked volume's {@code volume.json}: geometry, value range and one
 * {@link BrickInfo} per brick. World coordinates put voxel (i, j, k) at
 * {@code (i*sx, j*sy, k*sz)}; the volume covers {@code [-0.5, dim-0.5) * spacing} per axis; {@link #affine}
 * places that world in the patient.
 */
@JsonIgnoreProperties(ignoreUnknown = true)
public final class VolumeMeta {
  public static final String FORMAT = "volmr-bricked-1";
  public static final String META_FILE = "volume.json";
  public static final String BRICKS_FILE = "bricks.seq";
  /** The cell ranges file the importer writes ({@link #cellsFile}). */
  public static final String CELLS_FILE = "cells.bin";

  /** Unknown fields are allowed (room for later versions of the format); trailing tokens and duplicate keys are not. */
  private static final ObjectMapper JSON = StrictJson.mapper(false).enable(SerializationFeature.INDENT_OUTPUT);

  public String format = FORMAT;
  /** Where the volume was imported from. */
  public String source;
  public int[] dims;
  public double[] spacing;
  public String dtype;
  /** Smallest and largest voxel value. */
  public double[] valueRange;
  public int[] brickSize;
  public int ghost;
  public String bricksFile = BRICKS_FILE;
  /**
   * The file beside the bricks holding each brick's cell ranges ({@link CellRanges}, at
   * {@link BrickInfo#cellsOffset}); absent in volumes imported before it existed, which compute
   * them when rendering.
   */
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public String cellsFile;
  /** Voxels per cell edge of the stored cell ranges ({@link CellRanges#CELL} when written). */
  public int cellEdge;
  /**
   * Stored voxels map to values as {@code value = valueOffset + valueScale * stored}: the identity
   * unless the import requantised the source to fewer bits ({@code import --requantize}).
   * {@link #valueRange} and the bricks' min/max are in value units.
   */
  public double valueScale = 1;
  public double valueOffset;
  /**
   * The patient's orientation (RAS millimetres, {@link Affine}) read from the source; absent where
   * it is unknown, and in volumes imported before it was recorded: those render as before, in the
   * world above, and anatomical views refuse them.
   */
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public Affine affine;
  /**
   * The label map file beside the bricks ({@code labels.bin}, {@code import --labels}): one
   * record per brick at {@link BrickInfo#labelsOffset}, on the bricks' stored extent; absent in
   * volumes without labels.
   */
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public String labelsFile;
  /** Where the label map was imported from (with {@link #labelsFile}). */
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public String labelsSource;

  /**
   * The order of the bricks' records in the bricks file ({@link BrickOrder}): absent (raster, as
   * in every volume imported before it was recorded) or {@code "morton"}. A brick's index, and
   * what it names, are the same in both.
   */
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public String brickOrder;

  /** The brick indices in the order their records follow each other in the bricks file. */
  @JsonIgnore
  public int[] storageSequence() {
    return BrickOrder.sequence(brickOrder, grid().counts());
  }

  /**
   * A series' timesteps, in time order ({@code volmr import} of several volumes or of a 4-D file):
   * timestep 0 is this directory's own bricks (every field above describes it), timestep {@code t >= 1}
   * a complete volume of the same dims, type, spacing, bricking and orientation in the folder
   * {@link #timestepDir}{@code (t)} beside volume.json. Absent for a single volume, and in every
   * volume imported before series existed: such a volume is a series of one.
   */
  @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
  public List<Timestep> timesteps;

  /** Timesteps a series may hold (their folders are numbered with five digits, as frames are). */
  public static final int MAX_TIMESTEPS = 100_000;

  /** One timestep of a series ({@link #timesteps}). */
  @JsonIgnoreProperties(ignoreUnknown = true)
  public static final class Timestep {
    /** The timestep's time (the import's {@code --time}, else its index). */
    public double time;
    /** Where it was imported from. */
    public String source;
    /** Its own smallest and largest value. */
    public double[] valueRange;
    /** Its folder beside volume.json ({@link #timestepDir}); absent for timestep 0, which is the directory itself. */
    @com.fasterxml.jackson.annotation.JsonInclude(com.fasterxml.jackson.annotation.JsonInclude.Include.NON_NULL)
    public String dir;
  }

  /** The folder of timestep {@code t >= 1} of a series, beside volume.json: {@code timestep-00001}. */
  public static String timestepDir(int t) {
    return String.format(java.util.Locale.ROOT, "timestep-%05d", t);
  }

  /** Timesteps in this volume: 1 for a single volume. */
  @JsonIgnore
  public int timestepCount() {
    return timesteps == null ? 1 : timesteps.size();
  }

  /** The smallest and largest value over every timestep (the volume's own range for a single volume). */
  @JsonIgnore
  public double[] seriesRange() {
    double[] r = valueRange.clone();
    if (timesteps != null) {
      for (Timestep t : timesteps) {
        r[0] = Math.min(r[0], t.valueRange[0]);
        r[1] = Math.max(r[1], t.valueRange[1]);
      }
    }
    return r;
  }

  /**
   * This description with another value range, sharing everything else (the bricks' list
   * included): what a frame of a series renders with where the range is the series' own.
   */
  public VolumeMeta withValueRange(double[] range) {
    VolumeMeta m = copyFields();
    m.valueRange = range.clone();
    return m;
  }

  /** A shallow copy: every field's value shared. */
  private VolumeMeta copyFields() {
    VolumeMeta m = new VolumeMeta();
    m.format = format;
    m.source = source;
    m.dims = dims;
    m.spacing = spacing;
    m.dtype = dtype;
    m.valueRange = valueRange;
    m.brickSize = brickSize;
    m.ghost = ghost;
    m.bricksFile = bricksFile;
    m.cellsFile = cellsFile;
    m.cellEdge = cellEdge;
    m.valueScale = valueScale;
    m.valueOffset = valueOffset;
    m.affine = affine;
    m.labelsFile = labelsFile;
    m.labelsSource = labelsSource;
    m.brickOrder = brickOrder;
    m.timesteps = timesteps;
    m.bricks = bricks;
    return m;
  }

  /** The file name {@code import --labels} writes ({@link #labelsFile}). */
  public static final String LABELS_FILE = "labels.bin";

  /** Whether the volume stores a label map. */
  @JsonIgnore
  public boolean hasLabels() {
    return labelsFile != null;
  }

  /** Whether stored voxels need {@link #valueScale}/{@link #valueOffset} to become values. */
  @JsonIgnore
  public boolean mapped() {
    return valueScale != 1 || valueOffset != 0;
  }

  /** Converts stored voxels (already as floats) to value units in place. */
  public void toValues(float[] v, int n) {
    if (!mapped()) {
      return;
    }
    for (int i = 0; i < n; i++) {
      v[i] = (float) (valueOffset + valueScale * v[i]);
    }
  }
  public List<BrickInfo> bricks = new ArrayList<>();

  @JsonIgnore
  public DType dataType() {
    return DType.parse(dtype);
  }

  @JsonIgnore
  public BrickGrid grid() {
    return new BrickGrid(dims, brickSize, ghost);
  }

  @JsonIgnore
  public double minSpacing() {
    return Math.min(spacing[0], Math.min(spacing[1], spacing[2]));
  }

  /**
   * Parses a volume.json and checks that it describes a complete, consistent volume.
   *
   * @param name the file, for messages
   */
  public static VolumeMeta read(InputStream in, String name) throws IOException {
    VolumeMeta m;
    try {
      m = JSON.readValue(StrictJson.readFile(in, name, StrictJson.MAX_VOLUME_JSON_BYTES), VolumeMeta.class);
    } catch (com.fasterxml.jackson.core.JacksonException e) {
      throw new VolumeFormatException(name, "malformed JSON: " + StrictJson.describe(e), e);
    }
    m.validate(name);
    return m;
  }

  /** Writes this as JSON (indented). */
  public void write(OutputStream out) throws IOException {
    JSON.writeValue(out, this);
  }

  /** A deep copy. */
  public VolumeMeta copy() {
    try {
      return fromJson(toJson());
    } catch (IOException e) {
      throw new IllegalStateException("volume metadata does not round-trip through JSON", e);
    }
  }

  public String toJson() throws IOException {
    return JSON.writeValueAsString(this);
  }

  public static VolumeMeta fromJson(String json) throws IOException {
    return JSON.readValue(json, VolumeMeta.class);
  }

  private void validateTimesteps(String file) throws VolumeFormatException {
    if (timesteps == null) {
      return;
    }
    if (timesteps.isEmpty() || timesteps.size() > MAX_TIMESTEPS) {
      throw new VolumeFormatException(file, "timesteps lists " + timesteps.size() + " entries, expected 1 to " + MAX_TIMESTEPS);
    }
    for (int t = 0; t < timesteps.size(); t++) {
      Timestep s = timesteps.get(t);
      if (s == null || s.valueRange == null || s.valueRange.length != 2 || !Double.isFinite(s.valueRange[0])
          || !Double.isFinite(s.valueRange[1]) || s.valueRange[0] > s.valueRange[1]) {
        throw new VolumeFormatException(file, "timesteps[" + t + "]: expected a valueRange of two finite numbers, the smaller "
            + "first");
      }
      String want = t == 0 ? null : timestepDir(t);
      if (!java.util.Objects.equals(s.dir, want)) {
        throw new VolumeFormatException(file, "timesteps[" + t + "]: dir is " + Echo.quote(s.dir) + ", expected "
            + (want == null ? "none (timestep 0 is this directory)" : "'" + want + "'"));
      }
      if (!Double.isFinite(s.time) || (t > 0 && !(s.time > timesteps.get(t - 1).time))) {
        throw new VolumeFormatException(file, "timesteps[" + t + "]: time " + s.time + ", expected a finite time after the "
            + "previous timestep's");
      }
    }
    if (!java.util.Arrays.equals(timesteps.get(0).valueRange, valueRange)) {
      throw new VolumeFormatException(file, "timesteps[0]: valueRange differs from the volume's own valueRange");
    }
  }

  void validate(String file) throws VolumeFormatException {
    if (!FORMAT.equals(format)) {
      throw new VolumeFormatException(file, "format is " + Echo.quote(format) + ", expected '" + FORMAT + "'");
    }
    if (dims == null || dims.length != 3 || spacing == null || spacing.length != 3 || brickSize == null
        || brickSize.length != 3 || valueRange == null || valueRange.length != 2) {
      throw new VolumeFormatException(file, "dims, spacing, brickSize and valueRange must be present with 3, 3, 3 and 2 values");
    }
    for (int a = 0; a < 3; a++) {
      if (!(spacing[a] > 0) || !Double.isFinite(spacing[a])) {
        throw new VolumeFormatException(file, "spacing[" + a + "] is " + spacing[a] + ", expected a finite positive number");
      }
    }
    if (!Double.isFinite(valueRange[0]) || !Double.isFinite(valueRange[1]) || valueRange[0] > valueRange[1]) {
      throw new VolumeFormatException(file, "valueRange is [" + valueRange[0] + ", " + valueRange[1]
          + "], expected two finite numbers, the smaller first");
    }
    if (Math.max(Math.abs(valueRange[0]), Math.abs(valueRange[1])) > Float.MAX_VALUE) {
      throw new VolumeFormatException(file, "valueRange is [" + valueRange[0] + ", " + valueRange[1]
          + "], beyond what float32, the type VolMR renders in, holds (magnitudes up to " + Float.MAX_VALUE
          + "): import the source again (the import refuses such values, naming the voxel)");
    }
    if (!(valueScale > 0) || !Double.isFinite(valueScale) || !Double.isFinite(valueOffset)) {
      throw new VolumeFormatException(file, "valueScale " + valueScale + " and valueOffset " + valueOffset
          + ": expected a finite positive scale and a finite offset");
    }
    if (affine != null) {
      affine.validate(file);
    }
    if (ghost < 0) {
      throw new VolumeFormatException(file, "ghost is " + ghost + ", expected 0 or more");
    }
    if (bricksFile == null || bricksFile.isEmpty() || bricksFile.contains("/") || bricksFile.contains("\\")
        || bricksFile.startsWith(".")) {
      throw new VolumeFormatException(file, "bricksFile is " + Echo.quote(bricksFile) + ", expected a file name beside volume.json");
    }
    if (cellsFile != null && (cellsFile.isEmpty() || cellsFile.contains("/") || cellsFile.contains("\\")
        || cellsFile.startsWith(".") || cellsFile.equals(bricksFile))) {
      throw new VolumeFormatException(file, "cellsFile is " + Echo.quote(cellsFile)
          + ", expected a file name beside volume.json other than the bricks file");
    }
    if (cellsFile != null && cellEdge <= 0) {
      throw new VolumeFormatException(file, "cellEdge is " + cellEdge + ", expected the cells' edge in voxels (cellsFile "
          + Echo.quote(cellsFile) + " is given)");
    }
    if (labelsFile != null && (labelsFile.isEmpty() || labelsFile.contains("/") || labelsFile.contains("\\")
        || labelsFile.startsWith(".") || labelsFile.equals(bricksFile) || labelsFile.equals(cellsFile))) {
      throw new VolumeFormatException(file, "labelsFile is " + Echo.quote(labelsFile)
          + ", expected a file name beside volume.json other than the bricks and cells files");
    }
    try {
      DType.parse(dtype);
    } catch (IllegalArgumentException e) {
      throw new VolumeFormatException(file, e.getMessage());
    }
    validateTimesteps(file);
    int expected;
    try {
      expected = grid().brickCount();
    } catch (IllegalArgumentException e) {
      throw new VolumeFormatException(file, e.getMessage());
    }
    if (bricks == null || bricks.size() != expected) {
      throw new VolumeFormatException(file, "expected " + expected + " bricks for dims and brick size, found "
          + (bricks == null ? 0 : bricks.size()));
    }
    try {
      BrickOrder.check(brickOrder);
    } catch (IllegalArgumentException e) {
      throw new VolumeFormatException(file, "brickOrder is " + Echo.quote(brickOrder) + ", expected '" + BrickOrder.RASTER
          + "' or '" + BrickOrder.MORTON + "'");
    }
    BrickGrid g = grid();
    for (int i = 0; i < bricks.size(); i++) {
      BrickInfo b = bricks.get(i);
      if (b == null || b.index != i) {
        throw new VolumeFormatException(file, "brick entry " + i + (b == null ? " is null" : " has index " + b.index));
      }
    }
    long end = 0;
    for (int i : storageSequence()) {
      BrickInfo b = bricks.get(i);
      if (!java.util.Arrays.equals(b.origin, g.origin(i)) || !java.util.Arrays.equals(b.size, g.size(i))
          || !java.util.Arrays.equals(b.storedOrigin, g.storedOrigin(i)) || !java.util.Arrays.equals(b.storedSize, g.storedSize(i))) {
        throw new VolumeFormatException(file, "brick " + i + ": origin, size, storedOrigin or storedSize disagree with dims, "
            + "brickSize and ghost");
      }
      if (!Double.isFinite(b.min) || !Double.isFinite(b.max) || b.min > b.max) {
        throw new VolumeFormatException(file, "brick " + i + ": min " + b.min + " and max " + b.max
            + ", expected finite numbers, min <= max");
      }
      if (b.offset < end || b.length <= 0) {
        throw new VolumeFormatException(file, "brick " + i + ": offset " + b.offset + " and length " + b.length
            + " overlap the previous record or are empty (records follow each other from offset " + end + ")");
      }
      end = b.offset + b.length;
      if (labelsFile != null && (b.labelsOffset == null || b.labelsCrc32c == null || b.labels == null)) {
        throw new VolumeFormatException(file, "brick " + i + ": labelsOffset, labelsCrc32c and labels must be present "
            + "(labelsFile " + Echo.quote(labelsFile) + " is given)");
      }
      if (labelsFile != null) {
        for (int l = 0; l < b.labels.length; l++) {
          if (b.labels[l] < 0 || b.labels[l] > 0xffff || (l > 0 && b.labels[l] <= b.labels[l - 1])) {
            throw new VolumeFormatException(file, "brick " + i + ": labels must be distinct labels 0..65535 in ascending "
                + "order, found " + b.labels[l] + " at position " + l);
          }
        }
      }
    }
  }
}
