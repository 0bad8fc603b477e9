package org.volmr.fuzz;

import java.io.ByteArrayOutputStream;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.util.zip.CRC32;
import java.util.zip.DeflaterOutputStream;

/**
 * Files the edge targets write, byte by byte as their formats define them (no library in between,
 * so each field is exactly what the case chose): NRRD and NIfTI-1 volumes of float32 or float64
 * voxels, baseline TIFF slices of 8 or 16 bits with a SampleFormat, and 1-bit greyscale PNG slices.
 */
final class EdgeInputs {
  private EdgeInputs() {}

  /** A raw little-endian NRRD of {@code v} as {@code double} or {@code float}, with extra header lines. */
  static byte[] nrrd(int[] dims, double[] v, boolean float64, String extraLines) {
    String head = "NRRD0004\ntype: " + (float64 ? "double" : "float") + "\ndimension: 3\nsizes: " + dims[0] + " " + dims[1]
        + " " + dims[2] + "\n" + extraLines + "encoding: raw\nendian: little\n\n";
    byte[] h = head.getBytes(StandardCharsets.US_ASCII);
    ByteBuffer b = ByteBuffer.allocate(h.length + v.length * (float64 ? 8 : 4)).order(ByteOrder.LITTLE_ENDIAN);
    b.put(h);
    for (double x : v) {
      if (float64) {
        b.putDouble(x);
      } else {
        b.putFloat((float) x);
      }
    }
    return b.array();
  }

  /** A NIfTI-1 single file of {@code v} as float64 (datatype 64) or float32 (16), spacing 1, vox_offset 352. */
  static byte[] nifti(int[] dims, double[] v, boolean float64) {
    int bytes = float64 ? 8 : 4;
    ByteBuffer b = ByteBuffer.allocate(352 + v.length * bytes).order(ByteOrder.LITTLE_ENDIAN);
    b.putInt(0, 348);
    short[] dim = {3, (short) dims[0], (short) dims[1], (short) dims[2], 1, 1, 1, 1};
    for (int i = 0; i < 8; i++) {
      b.putShort(40 + 2 * i, dim[i]);
      b.putFloat(76 + 4 * i, 1f);
    }
    b.putShort(70, (short) (float64 ? 64 : 16));
    b.putShort(72, (short) (8 * bytes));
    b.putFloat(108, 352f);
    b.putFloat(112, 1f);
    b.put(344, (byte) 'n').put(345, (byte) '+').put(346, (byte) '1');
    b.position(352);
    for (double x : v) {
      if (float64) {
        b.putDouble(x);
      } else {
        b.putFloat((float) x);
      }
    }
    return b.array();
  }

  /**
   * A little-endian baseline TIFF of one greyscale image, uncompressed, one strip: {@code bits} 8
   * or 16 per sample, SampleFormat 1 (unsigned) or 2 (two's complement signed), the samples taken
   * from {@code v} row by row.
   */
  static byte[] tiff(int w, int h, int bits, int sampleFormat, int[] v) {
    int data = w * h * bits / 8;
    short[][] tags = {{256, 3}, {257, 3}, {258, 3}, {259, 3}, {262, 3}, {273, 4}, {277, 3}, {278, 3}, {279, 4}, {339, 3}};
    long[] values = {w, h, bits, 1, 1, 8, 1, h, data, sampleFormat};
    int ifd = 8 + data + (data & 1);
    ByteBuffer b = ByteBuffer.allocate(ifd + 2 + 12 * tags.length + 4).order(ByteOrder.LITTLE_ENDIAN);
    b.put((byte) 'I').put((byte) 'I').putShort((short) 42).putInt(ifd);
    for (int x : v) {
      if (bits == 8) {
        b.put((byte) x);
      } else {
        b.putShort((short) x);
      }
    }
    b.position(ifd);
    b.putShort((short) tags.length);
    for (int i = 0; i < tags.length; i++) {
      b.putShort(tags[i][0]).putShort(tags[i][1]).putInt(1);
      if (tags[i][1] == 3) {
        b.putShort((short) values[i]).putShort((short) 0);
      } else {
        b.putInt((int) values[i]);
      }
    }
    b.putInt(0);
    return b.array();
  }

  /** A 1-bit greyscale PNG (colour type 0, bit depth 1, as PIL writes mode "1"): a set bit is white. */
  static byte[] png1(int w, int h, boolean[] bits) throws java.io.IOException {
    int row = (w + 7) / 8;
    byte[] raw = new byte[h * (row + 1)];
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < w; x++) {
        if (bits[y * w + x]) {
          raw[y * (row + 1) + 1 + x / 8] |= (byte) (0x80 >> (x % 8));
        }
      }
    }
    ByteArrayOutputStream z = new ByteArrayOutputStream();
    try (DeflaterOutputStream d = new DeflaterOutputStream(z)) {
      d.write(raw);
    }
    ByteArrayOutputStream out = new ByteArrayOutputStream();
    out.write(new byte[] {(byte) 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'});
    ByteBuffer ihdr = ByteBuffer.allocate(13).putInt(w).putInt(h).put((byte) 1).put((byte) 0).put((byte) 0).put((byte) 0)
        .put((byte) 0);
    chunk(out, "IHDR", ihdr.array());
    chunk(out, "IDAT", z.toByteArray());
    chunk(out, "IEND", new byte[0]);
    return out.toByteArray();
  }

  private static void chunk(ByteArrayOutputStream out, String type, byte[] data) {
    byte[] t = type.getBytes(StandardCharsets.US_ASCII);
    CRC32 crc = new CRC32();
    crc.update(t);
    crc.update(data);
    out.writeBytes(ByteBuffer.allocate(4).putInt(data.length).array());
    out.writeBytes(t);
    out.writeBytes(data);
    out.writeBytes(ByteBuffer.allocate(4).putInt((int) crc.getValue()).array());
  }
}
