package org.volmr.volume;

import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;

/**
 * The elements of one DICOM data set (a file's, or one item of a sequence) as {@link DicomParser}
 * read them: each tag's value bytes in the file's byte order, or a sequence's items. Values are read
 * the way their tags are defined, since implicit-VR files do not say: text for strings and decimal
 * strings, 16-bit unsigned integers for the image pixel module's counts.
 */
final class DicomObject {
  private final Map<Integer, Object> elements = new LinkedHashMap<>();
  private final boolean bigEndian;

  DicomObject(boolean bigEndian) {
    this.bigEndian = bigEndian;
  }

  void put(int tag, Object value) {
    elements.put(tag, value);
  }

  boolean has(int tag) {
    return elements.containsKey(tag);
  }

  /** A string value with its padding (spaces, NULs) trimmed, or null when absent or empty. */
  String string(int tag) {
    Object v = elements.get(tag);
    if (!(v instanceof byte[])) {
      return null;
    }
    String s = new String((byte[]) v, StandardCharsets.ISO_8859_1).replace('\0', ' ').trim();
    return s.isEmpty() ? null : s;
  }

  /**
   * A multi-valued decimal string ({@code DS}, {@code IS}) as numbers, or null when absent or empty.
   *
   * @throws NumberFormatException for a value that is not a finite number
   */
  double[] numbers(int tag) {
    String s = string(tag);
    if (s == null) {
      return null;
    }
    String[] parts = s.split("\\\\", -1);
    double[] d = new double[parts.length];
    for (int i = 0; i < parts.length; i++) {
      d[i] = Double.parseDouble(parts[i].trim());
      if (!Double.isFinite(d[i])) {
        throw new NumberFormatException("not finite: " + parts[i].trim());
      }
    }
    return d;
  }

  /** A 16-bit unsigned value ({@code US}), or {@code absent} when the tag is missing or empty. */
  int uint16(int tag, int absent) {
    Object v = elements.get(tag);
    if (!(v instanceof byte[]) || ((byte[]) v).length < 2) {
      return absent;
    }
    byte[] b = (byte[]) v;
    return bigEndian ? (b[0] & 0xff) << 8 | (b[1] & 0xff) : (b[1] & 0xff) << 8 | (b[0] & 0xff);
  }

  /** The items of a sequence, or an empty list when the tag is missing or not a sequence. */
  @SuppressWarnings("unchecked")
  List<DicomObject> items(int tag) {
    Object v = elements.get(tag);
    return v instanceof List ? (List<DicomObject>) v : new ArrayList<>();
  }

  /** The first item of a sequence, or null. */
  DicomObject item(int tag) {
    List<DicomObject> l = items(tag);
    return l.isEmpty() ? null : l.get(0);
  }

  /** DICOM's tag notation, {@code (0020,0032)}. */
  static String tagName(int tag) {
    return String.format("(%04X,%04X)", tag >>> 16, tag & 0xffff);
  }
}
