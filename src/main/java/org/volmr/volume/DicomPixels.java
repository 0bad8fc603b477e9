package org.volmr.volume;

import java.awt.image.Raster;
import java.io.ByteArrayInputStream;
import java.io.IOException;
import java.io.InputStream;
import java.util.Map;
import java.util.zip.Inflater;
import java.util.zip.InflaterInputStream;
import javax.imageio.ImageIO;
import javax.imageio.ImageReader;
import javax.imageio.stream.ImageInputStream;

/**
 * Decodes one frame of a DICOM file's pixel data into stored values (BitsStored bits at HighBit,
 * sign-extended where PixelRepresentation is 1): native data in either byte order, RLE lossless
 * (PS3.5 annex G), lossless JPEG ({@link DicomJpegLossless}), and 8-bit JPEG baseline and extended
 * (processes 1, and 2 and 4 at 8 bits) through the JDK's own JPEG decoder. Other compressed syntaxes are refused when the series is opened
 * ({@link #decodable}), before anything is written.
 */
final class DicomPixels {
  static final String RLE = "1.2.840.10008.1.2.5";
  static final String JPEG_BASELINE = "1.2.840.10008.1.2.4.50";
  static final String JPEG_EXTENDED = "1.2.840.10008.1.2.4.51";
  static final String JPEG_LOSSLESS = "1.2.840.10008.1.2.4.57";
  static final String JPEG_LOSSLESS_SV1 = "1.2.840.10008.1.2.4.70";

  /** The compressed syntaxes, by UID, for messages. */
  static final Map<String, String> NAMES = Map.ofEntries(
      Map.entry(JPEG_BASELINE, "JPEG baseline"), Map.entry(JPEG_EXTENDED, "JPEG extended"),
      Map.entry(JPEG_LOSSLESS, "JPEG lossless"), Map.entry(JPEG_LOSSLESS_SV1, "JPEG lossless (first-order prediction)"),
      Map.entry("1.2.840.10008.1.2.4.80", "JPEG-LS lossless"), Map.entry("1.2.840.10008.1.2.4.81", "JPEG-LS near-lossless"),
      Map.entry("1.2.840.10008.1.2.4.90", "JPEG 2000 lossless"), Map.entry("1.2.840.10008.1.2.4.91", "JPEG 2000"),
      Map.entry("1.2.840.10008.1.2.4.100", "MPEG-2"), Map.entry("1.2.840.10008.1.2.4.102", "MPEG-4"),
      Map.entry("1.2.840.10008.1.2.4.201", "HTJ2K lossless"), Map.entry("1.2.840.10008.1.2.4.203", "HTJ2K"),
      Map.entry(RLE, "RLE lossless"));

  private DicomPixels() {}

  /**
   * Why a file's pixel data cannot be decoded, or null when they can.
   */
  static String decodable(String ts, int bitsAllocated) {
    switch (ts) {
      case DicomParser.IMPLICIT_LE:
      case DicomParser.EXPLICIT_LE:
      case DicomParser.EXPLICIT_BE:
      case DicomParser.DEFLATED_LE:
      case RLE:
        return null;
      case JPEG_LOSSLESS:
      case JPEG_LOSSLESS_SV1:
        return bitsAllocated <= 16 ? null : "transfer syntax " + NAMES.get(ts) + " (" + ts + ") with " + bitsAllocated
            + "-bit samples is not decoded (lossless JPEG holds at most 16)";
      case JPEG_BASELINE:
      case JPEG_EXTENDED:
        return bitsAllocated == 8 ? null : "transfer syntax " + NAMES.get(ts) + " (" + ts + ") with " + bitsAllocated
            + "-bit samples is not decoded (8-bit JPEG only)";
      default:
        return NAMES.containsKey(ts) ? "transfer syntax " + NAMES.get(ts) + " (" + ts + ") is not decoded"
            : "transfer syntax " + org.volmr.config.Echo.quote(ts) + " is not one VolMR knows";
    }
  }

  /** The layout of a file's frames. */
  static final class Layout {
    final int rows;
    final int cols;
    final int bitsAllocated;
    final int bitsStored;
    final int highBit;
    final boolean signed;

    Layout(int rows, int cols, int bitsAllocated, int bitsStored, int highBit, boolean signed) {
      this.rows = rows;
      this.cols = cols;
      this.bitsAllocated = bitsAllocated;
      this.bitsStored = bitsStored;
      this.highBit = highBit;
      this.signed = signed;
    }

    long frameBytes() {
      return (long) rows * cols * (bitsAllocated / 8);
    }

    /** The stored value of a sample's allocated bits. */
    long value(long raw) {
      long v = (raw >>> (highBit + 1 - bitsStored)) & ((1L << bitsStored) - 1);
      return signed && (v & (1L << (bitsStored - 1))) != 0 ? v - (1L << bitsStored) : v;
    }
  }

  /** Decodes frame {@code frame} of {@code frames} into {@code dst} (rows x cols stored values, row by row). */
  static void read(DicomParser.Parsed p, Layout l, int frame, int frames, double[] dst) throws IOException {
    String name = p.file.toString();
    int n = l.rows * l.cols;
    int bytes = l.bitsAllocated / 8;
    if (p.fragments == null) {
      byte[] b = new byte[(int) l.frameBytes()];
      long at = p.pixelOffset + frame * l.frameBytes();
      if (p.pixelLength < frames * l.frameBytes()) {
        throw new VolumeFormatException(name, "truncated DICOM pixel data: " + frames + " frames of " + l.cols + "x" + l.rows
            + " need " + frames * l.frameBytes() + " bytes, the file holds " + p.pixelLength);
      }
      try (InputStream in = open(p)) {
        skipFully(in, at, name);
        if (in.readNBytes(b, 0, b.length) != b.length) {
          throw new VolumeFormatException(name, "truncated DICOM pixel data; copy the file again from its source");
        }
      }
      boolean be = p.bigEndian();
      for (int i = 0; i < n; i++) {
        long raw = 0;
        for (int k = 0; k < bytes; k++) {
          int byt = b[i * bytes + (be ? k : bytes - 1 - k)] & 0xff;
          raw = raw << 8 | byt;
        }
        dst[i] = l.value(raw);
      }
      return;
    }
    byte[] data = fragments(p, frame, frames);
    if (p.transferSyntax.equals(RLE)) {
      rle(name, data, l, dst);
    } else if (p.transferSyntax.equals(JPEG_LOSSLESS) || p.transferSyntax.equals(JPEG_LOSSLESS_SV1)) {
      long[] raw = new long[n];
      DicomJpegLossless.decode(name, data, l.cols, l.rows, raw);
      for (int i = 0; i < n; i++) {
        dst[i] = l.value(raw[i]);
      }
    } else {
      jpeg(name, data, l, dst);
    }
  }

  /** The file from its start, or the inflated data set of a deflated one. */
  private static InputStream open(DicomParser.Parsed p) throws IOException {
    InputStream in = RawReader.openFile(p.file);
    if (!p.transferSyntax.equals(DicomParser.DEFLATED_LE)) {
      return in;
    }
    try {
      skipFully(in, p.datasetStart, p.file.toString());
    } catch (IOException e) {
      in.close();
      throw e;
    }
    Inflater inf = new Inflater(true);
    return new InflaterInputStream(in, inf, 1 << 16) {
      @Override
      public void close() throws IOException {
        try {
          super.close();
        } finally {
          inf.end();
        }
      }
    };
  }

  private static void skipFully(InputStream in, long n, String name) throws IOException {
    long left = n;
    while (left > 0) {
      long k = in.skip(left);
      if (k <= 0) {
        if (in.read() < 0) {
          throw new VolumeFormatException(name, "truncated DICOM pixel data; copy the file again from its source");
        }
        k = 1;
      }
      left -= k;
    }
  }

  /** The bytes of one frame of encapsulated data: its fragments, by the offset table where frames span several. */
  private static byte[] fragments(DicomParser.Parsed p, int frame, int frames) throws IOException {
    String name = p.file.toString();
    int first;
    int last;
    if (frames == 1) {
      first = 0;
      last = p.fragments.size();
    } else if (p.fragments.size() == frames) {
      first = frame;
      last = frame + 1;
    } else if (p.offsetTable.length == frames) {
      long base = p.fragments.isEmpty() ? 0 : p.fragments.get(0)[0] - 8;
      first = -1;
      last = p.fragments.size();
      for (int i = 0; i < p.fragments.size(); i++) {
        long item = p.fragments.get(i)[0] - 8 - base;
        if (item == p.offsetTable[frame]) {
          first = i;
        } else if (frame + 1 < frames && item == p.offsetTable[frame + 1]) {
          last = i;
        }
      }
      if (first < 0 || last <= first) {
        throw new VolumeFormatException(name, "corrupt DICOM file: the pixel data's offset table does not point at frame "
            + (frame + 1) + "'s fragment");
      }
    } else {
      throw new VolumeFormatException(name, "corrupt DICOM file: " + p.fragments.size() + " pixel data fragments for " + frames
          + " frames and no offset table to tell them apart");
    }
    if (first >= last) {
      throw new VolumeFormatException(name, "corrupt DICOM file: frame " + (frame + 1) + " has no pixel data fragment");
    }
    long total = 0;
    for (int i = first; i < last; i++) {
      total += p.fragments.get(i)[1];
    }
    if (total > Integer.MAX_VALUE - 8) {
      throw new VolumeFormatException(name, "a compressed frame of " + total + " bytes is more than VolMR reads");
    }
    byte[] out = new byte[(int) total];
    int at = 0;
    try (InputStream in = open(p)) {
      long pos = 0;
      for (int i = first; i < last; i++) {
        long[] f = p.fragments.get(i);
        skipFully(in, f[0] - pos, name);
        if (in.readNBytes(out, at, (int) f[1]) != f[1]) {
          throw new VolumeFormatException(name, "truncated DICOM pixel data; copy the file again from its source");
        }
        at += (int) f[1];
        pos = f[0] + f[1];
      }
    }
    return out;
  }

  /** RLE lossless: a 64-byte header of segment offsets, one PackBits segment per byte of a sample, most significant first. */
  private static void rle(String name, byte[] d, Layout l, double[] dst) throws VolumeFormatException {
    int bytes = l.bitsAllocated / 8;
    int n = l.rows * l.cols;
    if (d.length < 64) {
      throw new VolumeFormatException(name, "corrupt RLE pixel data: a frame of " + d.length + " bytes has no 64-byte header");
    }
    int segments = int32(d, 0);
    if (segments != bytes) {
      throw new VolumeFormatException(name, "corrupt RLE pixel data: " + segments + " segments where " + l.bitsAllocated
          + "-bit samples need " + bytes);
    }
    long[] raw = new long[n];
    for (int s = 0; s < segments; s++) {
      int start = int32(d, 4 + 4 * s);
      int end = s + 1 < segments ? int32(d, 8 + 4 * s) : d.length;
      if (start < 64 || end > d.length || end < start) {
        throw new VolumeFormatException(name, "corrupt RLE pixel data: segment " + (s + 1) + " lies outside the frame");
      }
      int o = 0;
      int i = start;
      while (o < n && i < end) {
        int c = d[i++];
        if (c >= 0) {
          for (int k = 0; k <= c && o < n; k++) {
            if (i >= end) {
              throw new VolumeFormatException(name, "corrupt RLE pixel data: segment " + (s + 1) + " ends inside a literal run");
            }
            raw[o] = raw[o] << 8 | (d[i++] & 0xff);
            o++;
          }
        } else if (c != -128) {
          if (i >= end) {
            throw new VolumeFormatException(name, "corrupt RLE pixel data: segment " + (s + 1) + " ends inside a repeat run");
          }
          int v = d[i++] & 0xff;
          for (int k = 0; k < 1 - c && o < n; k++) {
            raw[o] = raw[o] << 8 | v;
            o++;
          }
        }
      }
      if (o < n) {
        throw new VolumeFormatException(name, "corrupt RLE pixel data: segment " + (s + 1) + " decodes " + o + " of " + n
            + " samples");
      }
    }
    for (int i = 0; i < n; i++) {
      dst[i] = l.value(raw[i]);
    }
  }

  private static void jpeg(String name, byte[] d, Layout l, double[] dst) throws IOException {
    Raster r;
    try (ImageInputStream in = ImageIO.createImageInputStream(new ByteArrayInputStream(d))) {
      java.util.Iterator<ImageReader> it = ImageIO.getImageReadersByFormatName("jpeg");
      if (!it.hasNext()) {
        throw new VolumeFormatException(name, "no JPEG decoder in this Java runtime");
      }
      ImageReader reader = it.next();
      try {
        reader.setInput(in, true, true);
        r = reader.readRaster(0, null);
      } catch (IOException e) {
        throw new VolumeFormatException(name, "corrupt JPEG pixel data (" + e.getMessage() + "); copy the file again from "
            + "its source", e);
      } catch (RuntimeException e) {
        throw new VolumeFormatException(name, "corrupt JPEG pixel data: the decoder could not read them; copy the file again "
            + "from its source", e);
      } finally {
        reader.dispose();
      }
    }
    if (r.getWidth() != l.cols || r.getHeight() != l.rows || r.getNumBands() != 1) {
      throw new VolumeFormatException(name, "JPEG pixel data are " + r.getWidth() + "x" + r.getHeight() + " with "
          + r.getNumBands() + " channels but the header says " + l.cols + "x" + l.rows + " greyscale");
    }
    int[] row = new int[l.cols];
    for (int y = 0; y < l.rows; y++) {
      r.getSamples(r.getMinX(), r.getMinY() + y, l.cols, 1, 0, row);
      for (int x = 0; x < l.cols; x++) {
        dst[y * l.cols + x] = l.value(row[x]);
      }
    }
  }

  private static int int32(byte[] d, int o) {
    return (d[o] & 0xff) | (d[o + 1] & 0xff) << 8 | (d[o + 2] & 0xff) << 16 | (d[o + 3] & 0xff) << 24;
  }
}
