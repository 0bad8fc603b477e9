package org.volmr.volume;

import org.volmr.config.Echo;
import java.io.EOFException;
import java.io.IOException;
import java.io.InputStream;
import java.io.Reader;
import java.util.Locale;
import javax.xml.stream.XMLStreamConstants;
import javax.xml.stream.XMLStreamException;
import javax.xml.stream.XMLStreamReader;

/**
 * The streams {@link VtiReader} decodes a VTK image's array with, each read as the importer asks
 * for slices: zlib blocks, base64 text, ascii values, an element's text from the XML parser, and
 * the file's XML part up to {@code <AppendedData>}.
 */
final class VtiData {
  static final java.util.regex.Pattern DECIMAL = java.util.regex.Pattern.compile(
      "[-+]?(\\d+\\.?\\d*|\\.\\d+)([eE][-+]?\\d+)?");
  static final java.util.regex.Pattern INTEGER = java.util.regex.Pattern.compile("[-+]?\\d{1,19}");
  static final byte[] APPENDED = "<AppendedData".getBytes(java.nio.charset.StandardCharsets.US_ASCII);

  private VtiData() {}

  /** Zlib blocks inflated one at a time. */
  static final class Blocks extends InputStream {
    private final String name;
    private final String what;
    private final InputStream in;
    private final long[] sizes;
    private final int lastSize;
    private final byte[] compressed;
    private final byte[] block;
    private int next;
    private int pos;
    private int len;

    Blocks(String name, String what, InputStream in, long[] sizes, int blockSize, int lastSize) {
      this.name = name;
      this.what = what;
      this.in = in;
      this.sizes = sizes;
      this.lastSize = lastSize;
      long max = 0;
      for (long s : sizes) {
        max = Math.max(max, s);
      }
      this.compressed = new byte[(int) max];
      this.block = new byte[sizes.length == 1 ? lastSize : blockSize];
    }

    private boolean fill() throws IOException {
      if (next >= sizes.length) {
        return false;
      }
      int c = (int) sizes[next];
      int got = in.readNBytes(compressed, 0, c);
      String b = "block " + (next + 1) + " of " + sizes.length + " of " + what;
      if (got < c) {
        throw new VolumeFormatException(name, "truncated: " + b + " ends after " + got + " of its " + c
            + " compressed bytes");
      }
      len = next == sizes.length - 1 ? lastSize : block.length;
      InflatedStream.inflateBlock(name, b, compressed, c, block, len);
      pos = 0;
      next++;
      return true;
    }

    @Override
    public int read() throws IOException {
      byte[] one = new byte[1];
      return read(one, 0, 1) < 0 ? -1 : one[0] & 0xff;
    }

    @Override
    public int read(byte[] b, int off, int n) throws IOException {
      if (n == 0) {
        return 0;
      }
      if (pos == len && !fill()) {
        return -1;
      }
      int k = Math.min(n, len - pos);
      System.arraycopy(block, pos, b, off, k);
      pos += k;
      return k;
    }

    @Override
    public void close() throws IOException {
      in.close();
    }
  }

  /**
   * Base64 text decoded as it is read: whitespace skipped, any other character outside the
   * alphabet refused; '=' padding ends a group, and a new group may follow (VTK encodes a zlib
   * header and its blocks separately).
   */
  static final class Base64Stream extends InputStream {
    private final String name;
    private final String what;
    private final Reader text;
    private final byte[] out = new byte[3];
    private int pos;
    private int len;
    private long chars;

    Base64Stream(String name, Reader text, String what) {
      this.name = name;
      this.what = what;
      this.text = new java.io.BufferedReader(text, 1 << 16);
    }

    private static int value(int c) {
      if (c >= 'A' && c <= 'Z') {
        return c - 'A';
      }
      if (c >= 'a' && c <= 'z') {
        return c - 'a' + 26;
      }
      if (c >= '0' && c <= '9') {
        return c - '0' + 52;
      }
      return c == '+' ? 62 : c == '/' ? 63 : c == '=' ? 64 : -1;
    }

    /** Decodes the next group of four characters; false at the end of the text. */
    private boolean group() throws IOException {
      int[] v = new int[4];
      int n = 0;
      while (n < 4) {
        int c = text.read();
        if (c < 0) {
          if (n == 0) {
            return false;
          }
          throw new VolumeFormatException(name, "truncated: the base64 data of " + what + " ends inside a group of four"
              + " characters");
        }
        chars++;
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t') {
          continue;
        }
        int x = value(c);
        if (x < 0 || (x == 64 && n < 2) || (n == 3 && v[2] == 64 && x != 64)) {
          throw new VolumeFormatException(name, "the base64 data of " + what + " holds " + (x < 0 ? "the character "
              + Echo.quote(c < 32 || c > 126 ? String.format("\\u%04x", c) : String.valueOf((char) c)) : "misplaced '='")
              + " at its character " + chars);
        }
        v[n++] = x;
      }
      int pad = v[3] == 64 ? (v[2] == 64 ? 2 : 1) : 0;
      int bits = (v[0] << 18) | (v[1] << 12) | ((v[2] & 63) << 6) | (v[3] & 63);
      out[0] = (byte) (bits >>> 16);
      out[1] = (byte) (bits >>> 8);
      out[2] = (byte) bits;
      len = 3 - pad;
      pos = 0;
      return true;
    }

    @Override
    public int read() throws IOException {
      while (pos == len) {
        if (!group()) {
          return -1;
        }
      }
      return out[pos++] & 0xff;
    }

    @Override
    public int read(byte[] b, int off, int n) throws IOException {
      int done = 0;
      while (done < n) {
        int c = read();
        if (c < 0) {
          return done == 0 ? -1 : done;
        }
        b[off + done++] = (byte) c;
      }
      return done;
    }

    @Override
    public void close() throws IOException {
      text.close();
    }
  }

  /** Numbers of an ascii DataArray as little-endian voxels, exactly {@code count} of them. */
  static final class AsciiValues extends InputStream {
    private final String name;
    private final String what;
    private final Reader text;
    private final DType dtype;
    private final long count;
    private final byte[] one;
    private final StringBuilder token = new StringBuilder();
    private long done;
    private int pos;

    AsciiValues(String name, String what, Reader text, DType dtype, long count) {
      this.name = name;
      this.what = what;
      this.text = new java.io.BufferedReader(text, 1 << 16);
      this.dtype = dtype;
      this.count = count;
      this.one = new byte[dtype.bytes()];
      this.pos = one.length;
    }

    private String nextToken() throws IOException {
      token.setLength(0);
      int c;
      while ((c = text.read()) >= 0) {
        if (Character.isWhitespace(c)) {
          if (token.length() > 0) {
            break;
          }
        } else {
          if (token.length() > 64) {
            throw new VolumeFormatException(name, what + " holds a value longer than 64 characters after " + done
                + " values: not a number");
          }
          token.append((char) c);
        }
      }
      return token.length() == 0 ? null : token.toString();
    }

    private void value() throws IOException {
      String t = nextToken();
      if (t == null) {
        throw new EOFException(name + ": truncated: " + what + " holds " + done + " values, expected " + count);
      }
      double v;
      if (dtype.isFloat()) {
        String l = t.toLowerCase(Locale.ROOT);
        if (l.equals("nan") || l.equals("-nan")) {
          v = Double.NaN;
        } else if (l.equals("inf") || l.equals("+inf") || l.equals("infinity")) {
          v = Double.POSITIVE_INFINITY;
        } else if (l.equals("-inf") || l.equals("-infinity")) {
          v = Double.NEGATIVE_INFINITY;
        } else if (DECIMAL.matcher(t).matches()) {
          v = Double.parseDouble(t);
        } else {
          throw bad(t);
        }
      } else {
        if (!INTEGER.matcher(t).matches()) {
          throw bad(t);
        }
        v = Long.parseLong(t);
        if (v < dtype.min() || v > dtype.max()) {
          throw new VolumeFormatException(name, what + " value " + (done + 1) + " is " + t + ", outside " + dtype
              + "'s range");
        }
      }
      dtype.put(one, 0, v);
      done++;
      pos = 0;
      if (done == count && nextToken() != null) {
        throw new VolumeFormatException(name, what + " holds more than the " + count + " values its extent gives");
      }
    }

    private VolumeFormatException bad(String t) {
      return new VolumeFormatException(name, what + " value " + (done + 1) + " is " + Echo.quote(Echo.clip(t))
          + ": expected " + (dtype.isFloat() ? "a number" : "an integer") + " for type " + dtype);
    }

    @Override
    public int read() throws IOException {
      if (pos == one.length) {
        if (done == count) {
          return -1;
        }
        value();
      }
      return one[pos++] & 0xff;
    }

    @Override
    public int read(byte[] b, int off, int n) throws IOException {
      int k = 0;
      while (k < n) {
        int c = read();
        if (c < 0) {
          return k == 0 ? -1 : k;
        }
        b[off + k++] = (byte) c;
      }
      return k;
    }

    @Override
    public void close() throws IOException {
      text.close();
    }
  }

  /** The file's bytes up to and including the {@code <AppendedData ...>} start tag (all of them if none); {@link #end}: their count. */
  static final class XmlPart extends InputStream {
    private final InputStream in;
    private int matched;
    private boolean inTag;
    private boolean ended;
    long end;

    XmlPart(InputStream in) {
      this.in = in;
    }

    @Override
    public int read() throws IOException {
      if (ended) {
        return -1;
      }
      int b = in.read();
      if (b < 0) {
        ended = true;
        return -1;
      }
      end++;
      if (inTag) {
        if (b == '>') {
          ended = true;
        }
      } else if (b == APPENDED[matched]) {
        matched++;
        if (matched == APPENDED.length) {
          inTag = true;
        }
      } else {
        matched = b == APPENDED[0] ? 1 : 0;
      }
      return b;
    }

    @Override
    public int read(byte[] b, int off, int n) throws IOException {
      if (n == 0) {
        return 0;
      }
      int k = 0;
      while (k < n) {
        int c = read();
        if (c < 0) {
          break;
        }
        b[off + k++] = (byte) c;
        if (k >= 8192) {
          break;
        }
      }
      return k == 0 ? -1 : k;
    }
  }

  /** The text of the {@code ordinal}-th DataArray of a file, read by a second pass of the parser. */
  static final class ElementText extends Reader {
    private final String name;
    private final XMLStreamReader x;
    private final InputStream in;
    private char[] chars;
    private int pos;
    private int end;
    private boolean done;

    private ElementText(String name, XMLStreamReader x, InputStream in) {
      this.name = name;
      this.x = x;
      this.in = in;
    }

    static Reader at(String name, InputStream in, int ordinal) throws IOException {
      XMLStreamReader x = VtiReader.xml(name, new XmlPart(in));
      int seen = 0;
      try {
        while (x.hasNext()) {
          if (x.next() == XMLStreamConstants.START_ELEMENT && x.getLocalName().equals("DataArray") && seen++ == ordinal) {
            return new ElementText(name, x, in);
          }
        }
      } catch (XMLStreamException e) {
        throw VtiReader.notXml(name, e);
      }
      throw new VolumeFormatException(name, "changed while it was read: its data array is gone");
    }

    @Override
    public int read(char[] b, int off, int n) throws IOException {
      if (n == 0) {
        return 0;
      }
      while (pos == end) {
        if (done) {
          return -1;
        }
        try {
          int ev = x.next();
          if (ev == XMLStreamConstants.CHARACTERS || ev == XMLStreamConstants.CDATA || ev == XMLStreamConstants.SPACE) {
            chars = x.getTextCharacters();
            pos = x.getTextStart();
            end = pos + x.getTextLength();
          } else if (ev == XMLStreamConstants.END_ELEMENT || ev == XMLStreamConstants.END_DOCUMENT) {
            done = true;
          } else if (ev == XMLStreamConstants.START_ELEMENT) {
            throw new VolumeFormatException(name, "a <DataArray> holds an element <" + Echo.clip(x.getLocalName())
                + ">, expected its values only");
          }
        } catch (XMLStreamException e) {
          throw VtiReader.notXml(name, e);
        }
      }
      int k = Math.min(n, end - pos);
      System.arraycopy(chars, pos, b, off, k);
      pos += k;
      return k;
    }

    @Override
    public void close() throws IOException {
      try {
        x.close();
      } catch (XMLStreamException e) {
        // the file is closed below either way
      } finally {
        in.close();
      }
    }
  }
}
