package org.volmr.volume;

import java.io.EOFException;
import java.io.IOException;
import java.io.InputStream;
import java.io.PushbackInputStream;
import java.util.zip.DataFormatException;
import java.util.zip.GZIPInputStream;
import java.util.zip.Inflater;
import java.util.zip.InflaterInputStream;
import java.util.zip.ZipException;

/**
 * The voxels of a zlib (RFC 1950) or gzip (RFC 1952) stream, chosen by the stream's first two
 * bytes, decompressed as they are read and held to an exact size: the stream must give exactly
 * {@code expected} bytes and then end, so that its checksum (zlib's Adler-32, gzip's CRC32) is
 * checked; any fault is a {@link VolumeFormatException} naming the file. One buffer of 64 KiB.
 */
final class InflatedStream extends InputStream {
  private final String name;
  private final InputStream inner;
  private final long expected;
  private final String kind;
  private long delivered;
  private boolean checkedEnd;

  /**
   * @param name the file, for messages
   * @param compressed the compressed bytes (bounded by the caller); owned (closed) by this stream
   * @param expected the bytes the data must decompress to
   */
  InflatedStream(String name, InputStream compressed, long expected) throws IOException {
    this.name = name;
    this.expected = expected;
    PushbackInputStream pb = new PushbackInputStream(compressed, 2);
    byte[] magic = new byte[2];
    int n = pb.readNBytes(magic, 0, 2);
    if (n == 0) {
      pb.close();
      throw new VolumeFormatException(name, "truncated: the compressed voxel data is empty; expected " + expected
          + " bytes of voxel data once decompressed");
    }
    pb.unread(magic, 0, n);
    boolean gzip = n == 2 && (magic[0] & 0xff) == 0x1f && (magic[1] & 0xff) == 0x8b;
    kind = gzip ? "gzip" : "zlib";
    try {
      inner = gzip ? new GZIPInputStream(pb, RawReader.BUFFER_BYTES) : new InflaterInputStream(pb, new Inflater(), RawReader.BUFFER_BYTES);
    } catch (EOFException e) {
      pb.close();
      throw new VolumeFormatException(name, "truncated: the gzip voxel data ends inside its header", e);
    } catch (ZipException e) {
      pb.close();
      throw new VolumeFormatException(name, "corrupt gzip voxel data: " + e.getMessage(), e);
    }
  }

  /**
   * Inflates one zlib block of {@code compressed[0..len)} that must give exactly {@code out.length}
   * bytes (a VTK image's compressed blocks).
   *
   * @param what the block, for messages (e.g. "block 3 of 7 of array 'density'")
   */
  static void inflateBlock(String name, String what, byte[] compressed, int len, byte[] out, int outLen)
      throws VolumeFormatException {
    Inflater inf = new Inflater();
    try {
      inf.setInput(compressed, 0, len);
      int got = 0;
      while (got < outLen) {
        int k = inf.inflate(out, got, outLen - got);
        if (k == 0) {
          if (inf.finished() || inf.needsInput()) {
            break;
          }
          if (inf.needsDictionary()) {
            throw new VolumeFormatException(name, what + " is corrupt: its zlib data asks for a preset dictionary");
          }
        }
        got += k;
      }
      if (got < outLen) {
        throw new VolumeFormatException(name, what + " is corrupt: it decompresses to " + got + " bytes, expected "
            + outLen);
      }
      byte[] one = new byte[1];
      if (!inf.finished() && inf.inflate(one) > 0) {
        throw new VolumeFormatException(name, what + " is corrupt: it decompresses to more than the " + outLen
            + " bytes its header gives");
      }
      if (!inf.finished()) {
        throw new VolumeFormatException(name, what + " is corrupt: its zlib data ends before its checksum");
      }
    } catch (DataFormatException e) {
      throw new VolumeFormatException(name, what + " is corrupt: " + e.getMessage(), e);
    } finally {
      inf.end();
    }
  }

  @Override
  public int read() throws IOException {
    byte[] b = new byte[1];
    return read(b, 0, 1) < 0 ? -1 : b[0] & 0xff;
  }

  @Override
  public int read(byte[] b, int off, int len) throws IOException {
    if (len == 0) {
      return 0;
    }
    long left = expected - delivered;
    if (left <= 0) {
      checkEnd();
      return -1;
    }
    int want = (int) Math.min(len, left);
    int k;
    try {
      k = inner.read(b, off, want);
    } catch (EOFException e) {
      throw truncated(e);
    } catch (ZipException e) {
      throw new VolumeFormatException(name, "corrupt " + kind + " voxel data after " + delivered + " of " + expected
          + " bytes: " + e.getMessage(), e);
    }
    if (k < 0) {
      throw truncated(null);
    }
    delivered += k;
    if (delivered == expected) {
      checkEnd();
    }
    return k;
  }

  private VolumeFormatException truncated(Throwable cause) {
    return new VolumeFormatException(name, "truncated: the " + kind + " voxel data ends after " + delivered
        + " of the " + expected + " bytes it must decompress to", cause);
  }

  /** Once every voxel is delivered: the stream must end there, its checksum verified. */
  private void checkEnd() throws IOException {
    if (checkedEnd) {
      return;
    }
    checkedEnd = true;
    int more;
    try {
      more = inner.read();
    } catch (EOFException e) {
      throw new VolumeFormatException(name, "truncated: the " + kind + " voxel data ends before its checksum", e);
    } catch (ZipException e) {
      throw new VolumeFormatException(name, "corrupt " + kind + " voxel data (checked at its end, after " + expected
          + " bytes): " + e.getMessage(), e);
    }
    if (more >= 0) {
      throw new VolumeFormatException(name, "the " + kind + " voxel data decompresses to more than the " + expected
          + " bytes the header's sizes and type give");
    }
  }

  @Override
  public void close() throws IOException {
    inner.close();
  }

  /** At most {@code limit} bytes of {@code in} (which it closes). */
  static InputStream bounded(InputStream in, long limit) {
    return new InputStream() {
      private long left = limit;

      @Override
      public int read() throws IOException {
        if (left <= 0) {
          return -1;
        }
        int b = in.read();
        if (b >= 0) {
          left--;
        }
        return b;
      }

      @Override
      public int read(byte[] b, int off, int len) throws IOException {
        if (left <= 0) {
          return -1;
        }
        int k = in.read(b, off, (int) Math.min(len, left));
        if (k > 0) {
          left -= k;
        }
        return k;
      }

      @Override
      public void close() throws IOException {
        in.close();
      }
    };
  }
}
