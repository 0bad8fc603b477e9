package org.volmr.volume;

import org.volmr.config.Echo;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.util.Locale;

/**
 * Voxel storage types. Bricks keep voxels in their stored type, little-endian, x fastest, then y, then z.
 */
public enum DType {
  UINT8("uint8", 1, 0, 255),
  INT8("int8", 1, -128, 127),
  UINT16("uint16", 2, 0, 65535),
  INT16("int16", 2, -32768, 32767),
  UINT32("uint32", 4, 0, 4294967295.0),
  INT32("int32", 4, Integer.MIN_VALUE, Integer.MAX_VALUE),
  FLOAT32("float32", 4, -Float.MAX_VALUE, Float.MAX_VALUE),
  FLOAT64("float64", 8, -Double.MAX_VALUE, Double.MAX_VALUE);

  private final String id;
  private final int bytes;
  private final double min;
  private final double max;

  DType(String id, int bytes, double min, double max) {
    this.id = id;
    this.bytes = bytes;
    this.min = min;
    this.max = max;
  }

  /** Name used on the command line and in volume.json, e.g. {@code uint16}. */
  public String id() {
    return id;
  }

  public int bytes() {
    return bytes;
  }

  /** Smallest representable value. */
  public double min() {
    return min;
  }

  /** Largest representable value. */
  public double max() {
    return max;
  }

  public boolean isFloat() {
    return this == FLOAT32 || this == FLOAT64;
  }

  /**
   * Parses a dtype name.
   *
   * @throws IllegalArgumentException naming the value and the accepted ones
   */
  public static DType parse(String name) {
    String n = name == null ? "" : name.trim().toLowerCase(Locale.ROOT);
    for (DType t : values()) {
      if (t.id.equals(n)) {
        return t;
      }
    }
    throw new IllegalArgumentException("unknown dtype " + Echo.quote(name)
        + ": expected one of uint8, int8, uint16, int16, uint32, int32, float32, float64");
  }

  /** Reads voxel {@code index} (not byte offset) from little-endian {@code data}. */
  public double get(byte[] data, int index) {
    int o = index * bytes;
    switch (this) {
      case UINT8:
        return data[o] & 0xff;
      case INT8:
        return data[o];
      case UINT16:
        return (data[o] & 0xff) | ((data[o + 1] & 0xff) << 8);
      case INT16:
        return (short) ((data[o] & 0xff) | ((data[o + 1] & 0xff) << 8));
      case UINT32:
        return Integer.toUnsignedLong(int32(data, o));
      case INT32:
        return int32(data, o);
      case FLOAT32:
        return Float.intBitsToFloat(int32(data, o));
      case FLOAT64:
        return Double.longBitsToDouble((int32(data, o) & 0xffffffffL) | ((long) int32(data, o + 4) << 32));
      default:
        throw new AssertionError(this);
    }
  }

  /** Writes {@code value} (already in range) as voxel {@code index} of little-endian {@code data}. */
  public void put(byte[] data, int index, double value) {
    int o = index * bytes;
    switch (this) {
      case UINT8:
      case INT8:
        data[o] = (byte) (long) value;
        break;
      case UINT16:
      case INT16: {
        int v = (int) (long) value;
        data[o] = (byte) v;
        data[o + 1] = (byte) (v >>> 8);
        break;
      }
      case UINT32:
      case INT32:
        putInt32(data, o, (int) (long) value);
        break;
      case FLOAT32:
        putInt32(data, o, Float.floatToRawIntBits((float) value));
        break;
      case FLOAT64: {
        long b = Double.doubleToRawLongBits(value);
        putInt32(data, o, (int) b);
        putInt32(data, o + 4, (int) (b >>> 32));
        break;
      }
      default:
        throw new AssertionError(this);
    }
  }

  /** Converts {@code count} voxels starting at voxel {@code from} to float. */
  public void toFloats(byte[] data, int from, int count, float[] dst, int dstOffset) {
    if (this == FLOAT32) {
      ByteBuffer.wrap(data, from * 4, count * 4).order(ByteOrder.LITTLE_ENDIAN).asFloatBuffer()
          .get(dst, dstOffset, count);
      return;
    }
    for (int i = 0; i < count; i++) {
      dst[dstOffset + i] = (float) get(data, from + i);
    }
  }

  private static int int32(byte[] d, int o) {
    return (d[o] & 0xff) | ((d[o + 1] & 0xff) << 8) | ((d[o + 2] & 0xff) << 16) | ((d[o + 3] & 0xff) << 24);
  }

  private static void putInt32(byte[] d, int o, int v) {
    d[o] = (byte) v;
    d[o + 1] = (byte) (v >>> 8);
    d[o + 2] = (byte) (v >>> 16);
    d[o + 3] = (byte) (v >>> 24);
  }

  @Override
  public String toString() {
    return id;
  }
}
