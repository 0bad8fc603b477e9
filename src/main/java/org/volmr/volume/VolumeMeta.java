package org.volmr.volume;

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
 * {@code (i*sx, j*sy, k*sz)}; the volume covers {@code [-0.5, dim-0.5) * spacing} per axis.
 */
@JsonIgnoreProperties(ignoreUnknown = true)
public final class VolumeMeta {
  public static final String FORMAT = "volmr-bricked-1";
  public static final String META_FILE = "volume.json";
  public static final String BRICKS_FILE = "bricks.seq";

  private static final ObjectMapper JSON = new ObjectMapper().enable(SerializationFeature.INDENT_OUTPUT);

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
   * Stored voxels map to values as {@code value = valueOffset + valueScale * stored}: the identity
   * unless the import requantised the source to fewer bits ({@code import --requantize}).
   * {@link #valueRange} and the bricks' min/max are in value units.
   */
  public double valueScale = 1;
  public double valueOffset;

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
      m = JSON.readValue(in, VolumeMeta.class);
    } catch (com.fasterxml.jackson.core.JacksonException e) {
      throw new VolumeFormatException(name, "malformed JSON: " + e.getOriginalMessage(), e);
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

  void validate(String file) throws VolumeFormatException {
    if (!FORMAT.equals(format)) {
      throw new VolumeFormatException(file, "format is '" + format + "', expected '" + FORMAT + "'");
    }
    if (dims == null || dims.length != 3 || spacing == null || spacing.length != 3 || brickSize == null
        || brickSize.length != 3 || valueRange == null || valueRange.length != 2) {
      throw new VolumeFormatException(file, "dims, spacing, brickSize and valueRange must be present with 3, 3, 3 and 2 values");
    }
    try {
      DType.parse(dtype);
    } catch (IllegalArgumentException e) {
      throw new VolumeFormatException(file, e.getMessage());
    }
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
    for (int i = 0; i < bricks.size(); i++) {
      if (bricks.get(i).index != i) {
        throw new VolumeFormatException(file, "brick entry " + i + " has index " + bricks.get(i).index);
      }
    }
  }
}
