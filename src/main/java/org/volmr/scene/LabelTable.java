package org.volmr.scene;

import com.fasterxml.jackson.annotation.JsonInclude;
import java.io.IOException;
import java.io.InputStream;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.List;
import org.volmr.config.Echo;

/**
 * How a volume's labels ({@code import --labels}) look in DVR ({@code render --labels TABLE}): per
 * label a colour, an opacity and whether it is visible. A sample's label is the label map's
 * nearest voxel (never interpolated across labels). The rule, as Slicer colours a volume by its
 * segmentation: where the sample's label is in the table and visible, its colour is the label's and
 * its opacity the intensity transfer function's times the label's; a label in the table but hidden
 * is transparent; a label not in the table renders by the intensity transfer function alone. So
 * the transfer function still says which tissue shows (and shading works on the intensity's
 * gradient as without labels), and the table says which region it belongs to.
 *
 * <p>Files: a JSON table {@code {"labels": [{"label": 3, "name": "...", "color": [r, g, b],
 * "opacity": 1, "visible": true}, ...]}} (name optional, opacity default 1, visible default true;
 * strict as transfer-function files are), or mricron's pair: {@code NAME.lut}, 768 bytes, the 256
 * reds, then the 256 greens, then the 256 blues of labels 0..255, and {@code NAME.txt}, one label a
 * line, {@code index name [more]} separated by spaces or tabs (CRLF or LF, blank lines skipped).
 * From the pair, each label the .txt names (all of 1..255 where only the .lut is given) is visible
 * with opacity 1 in the .lut's colour; label 0 is the background, hidden, as mricron draws it.
 */
@JsonInclude(JsonInclude.Include.NON_NULL)
public final class LabelTable {
  /** Largest label a table may name (labels are stored as unsigned 16-bit numbers). */
  public static final int MAX_LABEL = 0xffff;
  /** Bytes of mricron's binary colour table. */
  public static final int LUT_BYTES = 768;

  /** One label's look. */
  @JsonInclude(JsonInclude.Include.NON_NULL)
  public static final class Entry {
    public int label;
    public String name;
    public double[] color;
    public double opacity = 1;
    public boolean visible = true;

    public Entry() {}

    public Entry(int label, String name, double[] color, double opacity, boolean visible) {
      this.label = label;
      this.name = name;
      this.color = color;
      this.opacity = opacity;
      this.visible = visible;
    }
  }

  public List<Entry> labels = new ArrayList<>();

  public LabelTable copy() {
    LabelTable t = new LabelTable();
    for (Entry e : labels) {
      t.labels.add(e == null ? null : new Entry(e.label, e.name, e.color == null ? null : e.color.clone(), e.opacity, e.visible));
    }
    return t;
  }

  /** Checks every entry; messages name {@code source} and the entry. */
  public void validate(String source) {
    if (labels == null || labels.isEmpty()) {
      throw new IllegalArgumentException(source + ": labels must hold at least one {label, color, opacity, visible}");
    }
    java.util.BitSet seen = new java.util.BitSet();
    for (int i = 0; i < labels.size(); i++) {
      Entry e = labels.get(i);
      String at = source + ": labels[" + i + "]";
      if (e == null) {
        throw new IllegalArgumentException(at + " is null, expected {label, color, opacity, visible}");
      }
      if (e.label < 0 || e.label > MAX_LABEL) {
        throw new IllegalArgumentException(at + ".label must be an integer 0.." + MAX_LABEL + ", got " + e.label);
      }
      if (seen.get(e.label)) {
        throw new IllegalArgumentException(at + ".label " + e.label + " is given twice; give each label once");
      }
      seen.set(e.label);
      if (e.color == null || e.color.length != 3) {
        throw new IllegalArgumentException(at + ".color must be [r, g, b]");
      }
      for (double c : e.color) {
        if (!(c >= 0 && c <= 1)) {
          throw new IllegalArgumentException(at + ".color components must lie in [0, 1], got " + c);
        }
      }
      if (!(e.opacity >= 0 && e.opacity <= 1)) {
        throw new IllegalArgumentException(at + ".opacity must lie in [0, 1], got " + e.opacity);
      }
    }
  }

  /** Reads and validates a JSON label table, faults naming {@code name} and the field. */
  public static LabelTable readJson(InputStream in, String name) throws IOException {
    byte[] bytes = SceneJson.readBytes(in, name);
    LabelTable t = SceneJson.parse(bytes, name, LabelTable.class);
    t.validate(name);
    return t;
  }

  /**
   * mricron's pair: {@code lut} (768 bytes, planar R, G, B of labels 0..255) and {@code txt} (the
   * names, or null for labels 1..255 unnamed); faults name the file and the line.
   */
  public static LabelTable mricron(byte[] lut, String lutName, byte[] txt, String txtName) {
    if (lut.length != LUT_BYTES) {
      throw new IllegalArgumentException(lutName + ": is " + lut.length + " bytes, expected mricron's colour table of "
          + LUT_BYTES + " (256 reds, 256 greens, 256 blues)");
    }
    java.util.TreeMap<Integer, String> names = new java.util.TreeMap<>();
    if (txt == null) {
      for (int l = 1; l < 256; l++) {
        names.put(l, null);
      }
    } else {
      String[] lines = new String(txt, StandardCharsets.UTF_8).split("\r?\n", -1);
      for (int i = 0; i < lines.length; i++) {
        String line = lines[i].strip();
        if (line.isEmpty()) {
          continue;
        }
        String[] f = line.split("[ \t]+", 3);
        String at = txtName + ": line " + (i + 1);
        int l;
        try {
          l = Integer.parseInt(f[0]);
        } catch (NumberFormatException e) {
          throw new IllegalArgumentException(at + " starts with " + Echo.quote(f[0]) + ", expected a label number "
              + "(lines are: index name ...)", e);
        }
        if (l < 0 || l > 255) {
          throw new IllegalArgumentException(at + ": label " + l + " lies outside the colour table's 0..255");
        }
        if (f.length < 2) {
          throw new IllegalArgumentException(at + ": label " + l + " has no name (lines are: index name ...)");
        }
        if (names.containsKey(l)) {
          throw new IllegalArgumentException(at + ": label " + l + " is named twice");
        }
        names.put(l, f[1]);
      }
      if (names.isEmpty()) {
        throw new IllegalArgumentException(txtName + ": names no label (lines are: index name ...)");
      }
    }
    LabelTable t = new LabelTable();
    t.labels.add(new Entry(0, names.get(0), color(lut, 0), 0, false));
    for (var e : names.entrySet()) {
      if (e.getKey() != 0) {
        t.labels.add(new Entry(e.getKey(), e.getValue(), color(lut, e.getKey()), 1, true));
      }
    }
    return t;
  }

  private static double[] color(byte[] lut, int l) {
    return new double[] {(lut[l] & 0xff) / 255.0, (lut[256 + l] & 0xff) / 255.0, (lut[512 + l] & 0xff) / 255.0};
  }

  /**
   * The table for the renderers: per label 0..largest named, {@code r, g, b, k} where {@code k}
   * multiplies the transfer function's opacity (0 hidden) and is -1 for a label not in the table
   * (the transfer function alone).
   */
  public float[] packed() {
    int max = 0;
    for (Entry e : labels) {
      max = Math.max(max, e.label);
    }
    float[] p = new float[4 * (max + 1)];
    for (int l = 0; l <= max; l++) {
      p[4 * l + 3] = -1;
    }
    for (Entry e : labels) {
      p[4 * e.label] = (float) e.color[0];
      p[4 * e.label + 1] = (float) e.color[1];
      p[4 * e.label + 2] = (float) e.color[2];
      p[4 * e.label + 3] = e.visible ? (float) e.opacity : 0f;
    }
    return p;
  }

  /** Refuses a label set that is empty or names a label outside 0..65535; null passes. */
  public static void checkSet(int[] set, String field) {
    if (set == null) {
      return;
    }
    if (set.length == 0) {
      throw new IllegalArgumentException(field + " must name at least one label");
    }
    for (int l : set) {
      if (l < 0 || l > MAX_LABEL) {
        throw new IllegalArgumentException(field + " names label " + l + ", expected integers 0.." + MAX_LABEL);
      }
    }
  }

  /** The distinct labels of {@code set}, ascending. */
  public static int[] sortedSet(int[] set) {
    return java.util.Arrays.stream(set).distinct().sorted().toArray();
  }

  /** Whether the ascending label lists {@code a} and {@code b} share a label. */
  public static boolean intersects(int[] a, int[] b) {
    for (int i = 0, j = 0; i < a.length && j < b.length;) {
      if (a[i] == b[j]) {
        return true;
      }
      if (a[i] < b[j]) {
        i++;
      } else {
        j++;
      }
    }
    return false;
  }

  /** A label set as the kernels take it: 4 floats per label 0..largest, the 4th 1 in the set, 0 outside. */
  public static float[] packedSet(int[] set) {
    int max = 0;
    for (int l : set) {
      max = Math.max(max, l);
    }
    float[] p = new float[4 * (max + 1)];
    for (int l : set) {
      p[4 * l + 3] = 1;
    }
    return p;
  }

  /** Whether {@code label} is in the set {@code packed} ({@link #packedSet}) holds. */
  public static boolean inSet(float[] packed, int label) {
    return 4 * label < packed.length && packed[4 * label + 3] > 0;
  }

  /**
   * One sample's colour and opacity from the transfer function's {@code rgba} and its label
   * {@code label} (the class comment's rule), in place; {@code packed} is {@link #packed()}.
   */
  public static void apply(float[] packed, int label, double[] rgba) {
    if (4 * label >= packed.length || packed[4 * label + 3] < 0) {
      return;
    }
    rgba[0] = packed[4 * label];
    rgba[1] = packed[4 * label + 1];
    rgba[2] = packed[4 * label + 2];
    rgba[3] *= packed[4 * label + 3];
  }
}
