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
 * in the format {@link TransferFunction#read} reads, listed with their units and a description in
 * {@code index.json}. CT presets are in Hounsfield units ({@code "space": "value"}), MRI presets in
 * fractions of the volume's value range ({@code "space": "normalized"}); the values follow 3D
 * Slicer's volume-rendering presets. A preset may carry shading and a gradient opacity as any
 * transfer-function file does ({@link TransferFunction#shade}, {@link TransferFunction#shading},
 * {@link TransferFunction#gradientOpacity}; {@link Shading} resolves them under the scene's flags and fields).
 */
public final class TransferPresets {
  private static final String DIR = "/org/volmr/scene/presets/";

  private TransferPresets() {}

  /** One entry of the index. */
  public static final class Preset {
    public String name;
    /** {@code Hounsfield} (value units of a CT volume) or {@code normalized} (0..1 of the value range). */
    public String units;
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
