package org.volmr.volume;

/**
 * A decoder of lossless JPEG (ITU-T T.81 annex H: process 14, Huffman-coded differences of one of
 * the seven predictors, optional point transform and restart intervals) for one greyscale
 * component of 2 to 16 bits: DICOM's JPEG lossless syntaxes 1.2.840.10008.1.2.4.57 and .70, which
 * the JDK's JPEG decoder does not read.
 */
final class DicomJpegLossless {
  private final String name;
  private final byte[] d;
  private int pos;
  private final int[][] huffval = new int[4][];
  private final int[][] maxcode = new int[4][];
  private final int[][] valptr = new int[4][];
  private final int[][] mincode = new int[4][];
  private int bitBuf;
  private int bitCount;
  private boolean marker;

  private DicomJpegLossless(String name, byte[] d) {
    this.name = name;
    this.d = d;
  }

  /** Decodes {@code data} into {@code out} (width x height samples, row by row), checking the size. */
  static void decode(String name, byte[] data, int width, int height, long[] out) throws VolumeFormatException {
    try {
      new DicomJpegLossless(name, data).run(width, height, out);
    } catch (ArrayIndexOutOfBoundsException e) {
      throw new VolumeFormatException(name, "corrupt lossless JPEG pixel data: they end early; copy the file again from "
          + "its source");
    }
  }

  private VolumeFormatException bad(String why) {
    return new VolumeFormatException(name, "corrupt lossless JPEG pixel data: " + why + "; copy the file again from its "
        + "source");
  }

  private int u8() {
    return d[pos++] & 0xff;
  }

  private int u16() {
    return u8() << 8 | u8();
  }

  private void run(int width, int height, long[] out) throws VolumeFormatException {
    if (u16() != 0xFFD8) {
      throw bad("no start-of-image marker");
    }
    int precision = 0;
    int w = 0;
    int h = 0;
    int restart = 0;
    while (true) {
      int m = u16();
      while (m == 0xFFFF) { // fill bytes
        m = 0xFF00 | u8();
      }
      int len = u16();
      int end = pos + len - 2;
      if (m == 0xFFC4) {
        while (pos < end) {
          int tc = u8();
          int th = tc & 0x0f;
          if (th > 3) {
            throw bad("a Huffman table numbered " + th);
          }
          table(th);
        }
      } else if (m == 0xFFC3) {
        precision = u8();
        h = u16();
        w = u16();
        int nf = u8();
        if (nf != 1) {
          throw bad(nf + " components where a greyscale image has 1");
        }
        if (precision < 2 || precision > 16) {
          throw bad("a precision of " + precision + " bits");
        }
      } else if (m == 0xFFDD) {
        restart = u16();
      } else if (m == 0xFFDA) {
        int ns = u8();
        if (ns != 1) {
          throw bad(ns + " components in the scan");
        }
        u8();
        int table = u8() >> 4;
        int predictor = u8();
        u8();
        int pt = u8() & 0x0f;
        pos = end;
        if (precision == 0) {
          throw bad("a scan before the lossless frame header");
        }
        if (w != width || h != height) {
          throw bad("an image of " + w + "x" + h + " where the header says " + width + "x" + height);
        }
        if (table > 3 || huffval[table] == null) {
          throw bad("a scan that uses an undefined Huffman table");
        }
        if (predictor < 1 || predictor > 7) {
          throw bad("predictor " + predictor);
        }
        scan(w, h, precision, predictor, pt, table, restart, out);
        return;
      } else if ((m & 0xFFF0) == 0xFFC0 && m != 0xFFC4 && m != 0xFFC8 && m != 0xFFCC) {
        throw bad(String.format("a frame of JPEG process %X, not lossless", m & 0x0f));
      } else if ((m & 0xFF00) != 0xFF00) {
        throw bad("no marker where one belongs");
      }
      pos = end;
    }
  }

  private void table(int th) throws VolumeFormatException {
    int[] counts = new int[17];
    int total = 0;
    for (int i = 1; i <= 16; i++) {
      counts[i] = u8();
      total += counts[i];
    }
    if (total > 256) {
      throw bad("a Huffman table of " + total + " codes");
    }
    int[] vals = new int[total];
    for (int i = 0; i < total; i++) {
      vals[i] = u8();
    }
    int[] max = new int[18];
    int[] ptr = new int[17];
    int[] min = new int[17];
    int code = 0;
    int k = 0;
    for (int i = 1; i <= 16; i++) {
      if (counts[i] == 0) {
        max[i] = -1;
      } else {
        ptr[i] = k;
        min[i] = code;
        code += counts[i];
        k += counts[i];
        max[i] = code - 1;
      }
      code <<= 1;
    }
    max[17] = Integer.MAX_VALUE;
    huffval[th] = vals;
    maxcode[th] = max;
    valptr[th] = ptr;
    mincode[th] = min;
  }

  private int bit() throws VolumeFormatException {
    if (bitCount == 0) {
      if (marker) {
        bitBuf = 0; // past a marker the data read as zeros (T.81 F.2.2.5)
      } else {
        int b = u8();
        if (b == 0xFF) {
          int next = d[pos] & 0xff;
          if (next == 0) {
            pos++;
          } else {
            marker = true;
            pos--;
            b = 0;
          }
        }
        bitBuf = b;
      }
      bitCount = 8;
    }
    bitCount--;
    return (bitBuf >> bitCount) & 1;
  }

  private int huffman(int t) throws VolumeFormatException {
    int code = bit();
    int i = 1;
    int[] max = maxcode[t];
    while (code > max[i]) {
      code = code << 1 | bit();
      i++;
      if (i > 16) {
        throw bad("a Huffman code no table defines");
      }
    }
    int j = valptr[t][i] + code - mincode[t][i];
    if (j < 0 || j >= huffval[t].length) {
      throw bad("a Huffman code no table defines");
    }
    return huffval[t][j];
  }

  private int difference(int t) throws VolumeFormatException {
    int s = huffman(t);
    if (s == 0) {
      return 0;
    }
    if (s == 16) {
      return 32768;
    }
    if (s > 16) {
      throw bad("a difference of " + s + " bits");
    }
    int v = 0;
    for (int i = 0; i < s; i++) {
      v = v << 1 | bit();
    }
    return v < 1 << (s - 1) ? v - (1 << s) + 1 : v;
  }

  private void scan(int w, int h, int precision, int predictor, int pt, int table, int restart, long[] out)
      throws VolumeFormatException {
    int[] prev = new int[w];
    int[] cur = new int[w];
    int initial = 1 << (precision - pt - 1);
    int sinceRestart = 0;
    boolean firstLine = true;
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < w; x++) {
        if (restart > 0 && sinceRestart == restart) {
          restartMarker();
          sinceRestart = 0;
          firstLine = true;
          if (x != 0) {
            throw bad("a restart interval that does not end a row");
          }
        }
        int p;
        if (firstLine && x == 0) {
          p = initial;
        } else if (firstLine) {
          p = cur[x - 1];
        } else if (x == 0) {
          p = prev[0];
        } else {
          int ra = cur[x - 1];
          int rb = prev[x];
          int rc = prev[x - 1];
          switch (predictor) {
            case 1:
              p = ra;
              break;
            case 2:
              p = rb;
              break;
            case 3:
              p = rc;
              break;
            case 4:
              p = ra + rb - rc;
              break;
            case 5:
              p = ra + ((rb - rc) >> 1);
              break;
            case 6:
              p = rb + ((ra - rc) >> 1);
              break;
            default:
              p = (ra + rb) >> 1;
              break;
          }
        }
        cur[x] = (p + difference(table)) & 0xffff;
        out[y * w + x] = (long) cur[x] << pt;
        sinceRestart++;
      }
      int[] t = prev;
      prev = cur;
      cur = t;
      firstLine = false;
    }
  }

  private void restartMarker() throws VolumeFormatException {
    bitCount = 0;
    marker = false;
    if (pos + 1 >= d.length || (d[pos] & 0xff) != 0xFF || ((d[pos + 1] & 0xff) & 0xF8) != 0xD0) {
      throw bad("a restart marker missing where the restart interval ends");
    }
    pos += 2;
  }
}
