package org.volmr.testutil;

import java.io.IOException;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.file.Files;
import java.nio.file.Path;

/**
 * Writes a one-channel, uncompressed, one-strip greyscale TIFF byte by byte, so that a test knows
 * every tag and sample it holds (BitsPerSample, SampleFormat) instead of trusting an encoder.
 */
public final class TiffBytes {
  private TiffBytes() {}

  /** SampleFormat 1: unsigned integer; 2: signed integer (two's complement); 3: IEEE float; 0 leaves the tag out. */
  public static final int UNSIGNED = 1;
  public static final int SIGNED = 2;
  public static final int FLOAT = 3;

  /**
   * Writes {@code file}: {@code width} x {@code height} samples of {@code bits} bits, little-endian, given as the
   * sample bytes {@code samples} (row by row, x fastest), with SampleFormat {@code sampleFormat} (0: no tag).
   */
  public static void write(Path file, int width, int height, int bits, int sampleFormat, byte[] samples) throws IOException {
    int entries = sampleFormat == 0 ? 8 : 9;
    int ifd = 8;
    int ifdBytes = 2 + 12 * entries + 4;
    int data = ifd + ifdBytes;
    ByteBuffer b = ByteBuffer.allocate(data + samples.length).order(ByteOrder.LITTLE_ENDIAN);
    b.put((byte) 'I').put((byte) 'I').putShort((short) 42).putInt(ifd);
    b.putShort((short) entries);
    entry(b, 256, 4, width); // ImageWidth, LONG
    entry(b, 257, 4, height); // ImageLength
    entry(b, 258, 3, bits); // BitsPerSample, SHORT
    entry(b, 259, 3, 1); // Compression: none
    entry(b, 262, 3, 1); // PhotometricInterpretation: BlackIsZero
    entry(b, 273, 4, data); // StripOffsets
    entry(b, 278, 4, height); // RowsPerStrip
    entry(b, 279, 4, samples.length); // StripByteCounts
    if (sampleFormat != 0) {
      entry(b, 339, 3, sampleFormat); // SampleFormat
    }
    b.putInt(0); // no next IFD
    b.put(samples);
    Files.write(file, b.array());
  }

  private static void entry(ByteBuffer b, int tag, int type, int value) {
    b.putShort((short) tag).putShort((short) type).putInt(1);
    if (type == 3) {
      b.putShort((short) value).putShort((short) 0);
    } else {
      b.putInt(value);
    }
  }

  /** The little-endian bytes of {@code values} as {@code bits}-bit integers (8, 16, 32). */
  public static byte[] ints(int bits, long... values) {
    ByteBuffer b = ByteBuffer.allocate(values.length * bits / 8).order(ByteOrder.LITTLE_ENDIAN);
    for (long v : values) {
      if (bits == 8) {
        b.put((byte) v);
      } else if (bits == 16) {
        b.putShort((short) v);
      } else {
        b.putInt((int) v);
      }
    }
    return b.array();
  }
}
