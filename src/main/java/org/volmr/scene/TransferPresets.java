package org.volmr.scene;

import com.fasterxml.jackson.core.type.TypeReference;
import java.io.IOException;
import java.io.InputStream;
import java.io.UncheckedIOException;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;

/**
 * The built-in transfer functions, by name: JSON resources under {@code org/volmr/scene/presets/}
 * in the format {@link TransferFunction#read} reads, listed with their units, source and a
 * description in {@code index.json}. All 25 of 3D Slicer's volume-rendering presets (presets.xml,
 * written by {@code scripts/slicer_presets.py}) under their names in lower case, in value units
 * ({@code "space": "value"}: Hounsfield units for CT) with Slicer's scalar opacity, colour,
 * gradient opacity, shading and opacity unit distance (one world unit; {@link Shading} resolves
 * the shading under the scene's flags and fields); and the three {@code mri-*} presets, Slicer's
 * scalar opacity and colour rescaled to fractions of the volume's value range ({@code "space":
 * "normalized"}), unshaded.
 */
public final class TransferPresets {
  private static final String DIR = "/org/volmr/scene/presets/";

  private TransferPresets() {}

  /** One entry of the index. */
  public static final class Preset {
    public String name;
    /**
     * The values' units: {@code Hounsfield} (a CT's values), {@code value} (the volume's own values,
     * as an MR scanner writes them), {@code FA} (fractional anisotropy, 0..1) or {@code normalized}
     * (0..1 of the volume's value range, the one units of {@code "space": "normalized"}).
     */
    public String units;
    /** Where the preset's numbers come from, e.g. {@code Slicer CT-Bone}. */
    public String source;
    public String description;
  }

  private static final List<Preset> ALL = readIndex();

  /** Every preset, in the order {@code volmr presets} lists them. */
  public static List<Preset> all() {
    return ALL;
  }

  /** The names of every preset, comma-separated. */
  public static String names() {
    List<String> n = new ArrayList<>();
    for (Preset p : ALL) {
      n.add(p.name);
    }
    return String.join(", ", n);
  }

  /** Whether the preset lights its samples: its transfer function's {@code shade}. */
  public static boolean shades(String name) {
    return Boolean.TRUE.equals(get(name).shade);
  }

  /** Whether {@code name} is a preset. */
  public static boolean exists(String name) {
    return ALL.stream().anyMatch(p -> p.name.equals(name));
  }

  /**
   * The preset's transfer function, checked.
   *
   * @throws IllegalArgumentException when {@code name} is no preset; the message lists them
   */
  public static TransferFunction get(String name) {
    if (!exists(name)) {
      throw new IllegalArgumentException("'" + name + "' is neither a transfer-function file nor a preset (presets: " + names()
          + ")");
    }
    try (InputStream in = open(name + ".json")) {
      return TransferFunction.read(in, "preset " + name);
    } catch (IOException e) {
      throw new UncheckedIOException("preset " + name + " cannot be read from the classpath: " + e.getMessage(), e);
    }
  }

  private static List<Preset> readIndex() {
    try (InputStream in = open("index.json")) {
      List<Preset> l = org.volmr.volume.StrictJson.mapper(true).readValue(in, new TypeReference<List<Preset>>() {});
      return Collections.unmodifiableList(l);
    } catch (IOException e) {
      throw new UncheckedIOException("the transfer-function preset index cannot be read: " + e.getMessage(), e);
    }
  }

  private static InputStream open(String file) throws IOException {
    InputStream in = TransferPresets.class.getResourceAsStream(DIR + file);
    if (in == null) {
      throw new IOException(DIR + file + " is missing from the classpath");
    }
    return in;
  }
}
