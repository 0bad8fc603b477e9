package org.volmr.volume;

import java.io.EOFException;
import java.io.IOException;
import java.io.InputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.Set;
import java.util.zip.Inflater;
import java.util.zip.InflaterInputStream;

/**
 * Reads a DICOM file (PS3.10: the 128-byte preamble, {@code DICM}, the explicit-VR little-endian
 * meta group, then the data set in its transfer syntax) up to its pixel data, whose place it
 * records so that frames are read later, one at a time ({@link DicomPixels}). Data sets in implicit
 * VR little endian, explicit VR little and big endian and deflated explicit VR little endian are
 * parsed; a file without preamble and meta group is read when it starts with a plausible element
 * of group 0008 (implicit or explicit VR, either byte order, as older files are written).
 * Sequences are parsed into their items (the functional groups of enhanced multi-frame images, a
 * DICOMDIR's records); values longer than {@link #MAX_VALUE} bytes other than pixel data are
 * skipped.
 */
final class DicomParser {
  static final String IMPLICIT_LE = "1.2.840.10008.1.2";
  static final String EXPLICIT_LE = "1.2.840.10008.1.2.1";
  static final String DEFLATED_LE = "1.2.840.10008.1.2.1.99";
  static final String EXPLICIT_BE = "1.2.840.10008.1.2.2";

  static final int TRANSFER_SYNTAX = 0x00020010;
  static final int PIXEL_DATA = 0x7FE00010;
  static final int ITEM = 0xFFFEE000;
  static final int ITEM_END = 0xFFFEE00D;
  static final int SEQUENCE_END = 0xFFFEE0DD;
  static final long UNDEFINED = 0xFFFFFFFFL;
  /** Values kept in memory: anything longer (other than pixel data) is skipped. */
  static final int MAX_VALUE = 1 << 20;
  private static final int MAX_DEPTH = 16;

  /** Sequences that implicit-VR files do not mark as such, but that are read for their items. */
  private static final Set<Integer> SEQUENCES = Set.of(0x52009229, 0x52009230, 0x00209113, 0x00209116, 0x00289110,
      0x00289145, 0x00209111, 0x00041220, 0x00189226);
  /** Explicit VRs with a 2-byte reserved field and a 4-byte length. */
  private static final Set<String> LONG_VRS = Set.of("OB", "OD", "OF", "OL", "OV", "OW", "SQ", "UC", "UN", "UR", "UT",
      "SV", "UV");

  private DicomParser() {}

  /** What a file holds: its data set and where its pixel data lie. */
  static final class Parsed {
    final Path file;
    final String transferSyntax;
    final DicomObject data;
    /** File offset where the data set (deflated, for that syntax) starts. */
    final long datasetStart;
    /** Offset of native pixel data in the (inflated) data set stream, or -1. */
    long pixelOffset = -1;
    long pixelLength;
    /** Encapsulated pixel data: (offset, length) of each fragment after the offset table; null when native. */
    List<long[]> fragments;
    /** The basic offset table's entries (relative to the first fragment's item), empty when none. */
    long[] offsetTable = new long[0];

    Parsed(Path file, String transferSyntax, DicomObject data, long datasetStart) {
      this.file = file;
      this.transferSyntax = transferSyntax;
      this.data = data;
      this.datasetStart = datasetStart;
    }

    boolean hasPixels() {
      return pixelOffset >= 0 || fragments != null;
    }

    boolean bigEndian() {
      return transferSyntax.equals(EXPLICIT_BE);
    }
  }

  /** Whether the first bytes of a file mark it as DICOM: {@code DICM} after the preamble. */
  static boolean hasMarker(byte[] head, int n) {
    return n >= 132 && head[128] == 'D' && head[129] == 'I' && head[130] == 'C' && head[131] == 'M';
  }

  /**
   * Parses {@code file} up to its pixel data.
   *
   * @return null when the file is neither marked as DICOM nor starts like a data set
   * @throws VolumeFormatException naming the file when it is marked as DICOM but cannot be parsed
   *     (truncated, a length beyond the end, nesting too deep)
   */
  static Parsed parse(Path file) throws IOException {
    long size = RawReader.fileSize(file);
    Inflater inflater = new Inflater(true);
    try (InputStream raw = RawReader.openFile(file)) {
      Stream s = new Stream(raw, size);
      byte[] head = new byte[132];
      raw.mark(200);
      int n = s.readAtMost(head);
      String ts;
      long datasetStart;
      if (hasMarker(head, n)) {
        DicomObject meta = new DicomObject(false);
        s.explicit = true;
        s.bigEndian = false;
        // the meta group: group 0002 elements, explicit VR little endian
        while (true) {
          raw.mark(8);
          long at = s.pos;
          int g = s.peekGroup();
          if (g != 0x0002) {
            raw.reset();
            s.pos = at;
            break;
          }
          raw.reset();
          s.pos = at;
          element(s, meta, 0, false, file);
        }
        ts = meta.string(TRANSFER_SYNTAX);
        if (ts == null) {
          throw new VolumeFormatException(file.toString(), "not a readable DICOM file: its meta header names no transfer syntax "
              + "(0002,0010)");
        }
        datasetStart = s.pos;
      } else {
        raw.reset();
        s.pos = 0;
        ts = guessSyntax(head, n);
        if (ts == null) {
          return null;
        }
        datasetStart = 0;
      }
      Parsed p = new Parsed(file, ts, new DicomObject(ts.equals(EXPLICIT_BE)), datasetStart);
      if (ts.equals(DEFLATED_LE)) {
        s = new Stream(new java.io.BufferedInputStream(new InflaterInputStream(raw, inflater, 1 << 16), 1 << 16), -1);
      }
      s.explicit = !ts.equals(IMPLICIT_LE);
      s.bigEndian = ts.equals(EXPLICIT_BE);
      readDataset(s, p.data, -1, 0, p);
      return p;
    } catch (EOFException e) {
      throw new VolumeFormatException(file.toString(), "truncated DICOM file: it ends inside an element's header or value; "
          + "copy the file again from its source", e);
    } catch (java.util.zip.ZipException e) {
      throw new VolumeFormatException(file.toString(), "corrupt deflated DICOM data set (" + e.getMessage() + "); "
          + "copy the file again from its source", e);
    } finally {
      inflater.end();
    }
  }

  /**
   * The syntax of a file without the DICM marker, from its first element: group 0008 (or 0002)
   * little- or big-endian, explicit VR when two capital letters follow the tag; null otherwise.
   */
  private static String guessSyntax(byte[] b, int n) {
    if (n < 8) {
      return null;
    }
    int le = (b[0] & 0xff) | (b[1] & 0xff) << 8;
    int be = (b[0] & 0xff) << 8 | (b[1] & 0xff);
    boolean vr = Character.isUpperCase(b[4]) && Character.isUpperCase(b[5]);
    if (le == 0x0008 || le == 0x0002) {
      return vr ? EXPLICIT_LE : IMPLICIT_LE;
    }
    if (be == 0x0008 && vr) {
      return EXPLICIT_BE;
    }
    return null;
  }

  /** Reads elements into {@code into} until {@code end} (a stream position), an item end, or the file's end. */
  private static void readDataset(Stream s, DicomObject into, long end, int depth, Parsed top) throws IOException {
    while (end < 0 || s.pos < end) {
      if (end < 0 && depth == 0 && s.atEnd()) {
        return;
      }
      int r = element(s, into, depth, depth == 0, top.file);
      if (r == ITEM_END) {
        return;
      }
      if (r == PIXEL_DATA) {
        readPixels(s, top);
        afterPixels(s, top);
        return;
      }
    }
    if (end >= 0 && s.pos != end) {
      throw new VolumeFormatException(top.file.toString(), "corrupt DICOM file: an item's elements run past its length");
    }
  }

  /**
   * Reads one element into {@code into}; returns its tag (the caller acts on {@link #ITEM_END} and,
   * at the top level, {@link #PIXEL_DATA}, whose header only has been read: its length is in the
   * stream's {@code lastLength}).
   */
  private static int element(Stream s, DicomObject into, int depth, boolean top, Path file) throws IOException {
    if (depth > MAX_DEPTH) {
      throw new VolumeFormatException(file.toString(), "corrupt DICOM file: sequences nested more than " + MAX_DEPTH + " deep");
    }
    int group = s.u16();
    int elem = s.u16();
    int tag = group << 16 | elem;
    long len;
    String vr = null;
    if (group == 0xFFFE) {
      len = s.u32();
    } else if (s.explicit) {
      byte[] v = new byte[2];
      s.readFully(v);
      vr = new String(v, StandardCharsets.US_ASCII);
      if (LONG_VRS.contains(vr)) {
        s.u16();
        len = s.u32();
      } else if (Character.isUpperCase(v[0]) && Character.isUpperCase(v[1])) {
        len = s.u16();
      } else {
        throw new VolumeFormatException(file.toString(), "corrupt DICOM file: element " + DicomObject.tagName(tag)
            + " has no value representation where its explicit-VR transfer syntax needs one");
      }
    } else {
      len = s.u32();
    }
    if (tag == ITEM_END || tag == SEQUENCE_END) {
      return tag;
    }
    if (tag == PIXEL_DATA && top) {
      s.lastLength = len;
      return tag;
    }
    boolean sequence = "SQ".equals(vr) || (vr == null && SEQUENCES.contains(tag))
        || (len == UNDEFINED && ("UN".equals(vr) || vr == null));
    if (sequence) {
      boolean explicit = s.explicit;
      if ("UN".equals(vr)) {
        s.explicit = false; // an undefined-length UN is an implicit-VR little-endian sequence (PS3.5 6.2.2)
      }
      into.put(tag, readSequence(s, len, depth + 1, file));
      s.explicit = explicit;
      return tag;
    }
    if (len == UNDEFINED) {
      throw new VolumeFormatException(file.toString(), "corrupt DICOM file: element " + DicomObject.tagName(tag)
          + " has an undefined length but is not a sequence");
    }
    s.checkRemaining(len, file, tag);
    if (len <= MAX_VALUE) {
      byte[] v = new byte[(int) len];
      s.readFully(v);
      into.put(tag, v);
    } else {
      s.skip(len);
    }
    return tag;
  }

  private static List<DicomObject> readSequence(Stream s, long len, int depth, Path file) throws IOException {
    List<DicomObject> items = new ArrayList<>();
    long end = len == UNDEFINED ? -1 : s.pos + len;
    if (end >= 0) {
      s.checkRemaining(len, file, 0);
    }
    while (end < 0 || s.pos < end) {
      int tag = s.u16() << 16 | s.u16();
      long itemLen = s.u32();
      if (tag == SEQUENCE_END) {
        if (end >= 0) {
          throw new VolumeFormatException(file.toString(), "corrupt DICOM file: a sequence delimiter inside a sequence of "
              + "defined length");
        }
        return items;
      }
      if (tag != ITEM) {
        throw new VolumeFormatException(file.toString(), "corrupt DICOM file: expected a sequence item, found "
            + DicomObject.tagName(tag));
      }
      DicomObject item = new DicomObject(s.bigEndian);
      if (itemLen == UNDEFINED) {
        readItem(s, item, depth, file);
      } else {
        s.checkRemaining(itemLen, file, 0);
        long itemEnd = s.pos + itemLen;
        while (s.pos < itemEnd) {
          if (element(s, item, depth, false, file) == ITEM_END) {
            break;
          }
        }
        if (s.pos != itemEnd) {
          throw new VolumeFormatException(file.toString(), "corrupt DICOM file: a sequence item's elements run past its length");
        }
      }
      items.add(item);
    }
    if (s.pos != end) {
      throw new VolumeFormatException(file.toString(), "corrupt DICOM file: a sequence's items run past its length");
    }
    return items;
  }

  private static void readItem(Stream s, DicomObject item, int depth, Path file) throws IOException {
    while (true) {
      int r = element(s, item, depth, false, file);
      if (r == ITEM_END) {
        return;
      }
      if (r == SEQUENCE_END) {
        throw new VolumeFormatException(file.toString(), "corrupt DICOM file: a sequence ends inside an item");
      }
    }
  }

  /**
   * What follows the pixel data (trailing padding, digital signatures) is not needed, but it must be
   * elements in ascending tag order, each within the file: bytes inserted into native pixel data
   * (whose length the element's header gives) would otherwise leave the data shifted and the file's
   * tail unread, a different image from a file that reads cleanly.
   */
  private static void afterPixels(Stream s, Parsed p) throws IOException {
    if (p.fragments == null) {
      s.skip(p.pixelLength);
    }
    DicomObject tail = new DicomObject(s.bigEndian);
    int last = PIXEL_DATA;
    while (!s.atEnd()) {
      long at = s.pos;
      int tag = element(s, tail, 0, false, p.file);
      if (Integer.compareUnsigned(tag, last) <= 0 || tag == ITEM || tag == ITEM_END || tag == SEQUENCE_END) {
        throw new VolumeFormatException(p.file.toString(), "corrupt DICOM file: the bytes at offset " + at
            + ", after the pixel data, are not a DICOM element (" + DicomObject.tagName(tag)
            + " after " + DicomObject.tagName(last) + "); copy the file again from its source");
      }
      last = tag;
    }
  }

  /** Records where the pixel data lie: one native block, or the fragments of encapsulated data. */
  private static void readPixels(Stream s, Parsed p) throws IOException {
    long len = s.lastLength;
    if (len != UNDEFINED) {
      s.checkRemaining(len, p.file, PIXEL_DATA);
      p.pixelOffset = s.pos;
      p.pixelLength = len;
      return;
    }
    List<long[]> fragments = new ArrayList<>();
    boolean first = true;
    while (true) {
      int tag = s.u16() << 16 | s.u16();
      long itemLen = s.u32();
      if (tag == SEQUENCE_END) {
        break;
      }
      if (tag != ITEM || itemLen == UNDEFINED) {
        throw new VolumeFormatException(p.file.toString(), "corrupt DICOM file: encapsulated pixel data hold "
            + DicomObject.tagName(tag) + " where a fragment item belongs");
      }
      s.checkRemaining(itemLen, p.file, PIXEL_DATA);
      if (first) {
        if (itemLen % 4 != 0 || itemLen > MAX_VALUE) {
          throw new VolumeFormatException(p.file.toString(), "corrupt DICOM file: the pixel data's offset table is "
              + itemLen + " bytes, not a whole number of 4-byte entries");
        }
        byte[] t = new byte[(int) itemLen];
        s.readFully(t);
        p.offsetTable = new long[t.length / 4];
        for (int i = 0; i < p.offsetTable.length; i++) {
          p.offsetTable[i] = (t[4 * i] & 0xffL) | (t[4 * i + 1] & 0xffL) << 8 | (t[4 * i + 2] & 0xffL) << 16
              | (t[4 * i + 3] & 0xffL) << 24;
        }
        first = false;
      } else {
        fragments.add(new long[] {s.pos, itemLen});
        s.skip(itemLen);
      }
    }
    p.fragments = fragments;
  }

  /** A byte stream that knows its position and, where the file is not deflated, how many bytes are left. */
  static final class Stream {
    private final InputStream in;
    private final long size;
    long pos;
    boolean explicit;
    boolean bigEndian;
    long lastLength;

    Stream(InputStream in, long size) {
      this.in = in;
      this.size = size;
    }

    int readAtMost(byte[] b) throws IOException {
      int n = 0;
      while (n < b.length) {
        int r = in.read(b, n, b.length - n);
        if (r < 0) {
          break;
        }
        n += r;
      }
      pos += n;
      return n;
    }

    void readFully(byte[] b) throws IOException {
      if (readAtMost(b) != b.length) {
        throw new EOFException();
      }
    }

    boolean atEnd() throws IOException {
      in.mark(1);
      int r = in.read();
      in.reset();
      return r < 0;
    }

    /** The group of the next element (little-endian), without consuming it (the caller resets); -1 at the end. */
    int peekGroup() throws IOException {
      int a = in.read();
      int b = in.read();
      return a < 0 || b < 0 ? -1 : a | b << 8;
    }

    int u16() throws IOException {
      int a = in.read();
      int b = in.read();
      if (b < 0) {
        throw new EOFException();
      }
      pos += 2;
      return bigEndian ? a << 8 | b : a | b << 8;
    }

    long u32() throws IOException {
      long a = u16();
      long b = u16();
      return bigEndian ? a << 16 | b : a | b << 16;
    }

    void skip(long n) throws IOException {
      long left = n;
      while (left > 0) {
        long k = in.skip(left);
        if (k <= 0) {
          if (in.read() < 0) {
            throw new EOFException();
          }
          k = 1;
        }
        left -= k;
      }
      pos += n;
    }

    /** Refuses a length that runs past the end of an uncompressed file. */
    void checkRemaining(long len, Path file, int tag) throws VolumeFormatException {
      if (size >= 0 && len > size - pos) {
        throw new VolumeFormatException(file.toString(), "truncated DICOM file: " + (tag == PIXEL_DATA ? "the pixel data"
            : tag == 0 ? "a sequence" : "element " + DicomObject.tagName(tag)) + " needs " + len + " bytes but only "
            + Math.max(0, size - pos) + " are left; copy the file again from its source");
      }
    }
  }
}
