package org.volmr.volume;

import java.io.BufferedOutputStream;
import java.io.IOException;
import java.io.OutputStream;
import java.nio.channels.Channels;
import java.nio.channels.FileChannel;
import java.nio.charset.StandardCharsets;
import java.nio.file.AtomicMoveNotSupportedException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.StandardCopyOption;
import java.nio.file.StandardOpenOption;
import java.util.concurrent.ThreadLocalRandom;
import java.util.zip.Deflater;
import java.util.zip.GZIPOutputStream;

/**
 * Writes 3-D scalar volumes as NRRD0004 with attached data ({@code .nrrd}), little-endian, raw
 * or gzip encoded, one z-slice at a time. The file appears complete or not at all: data goes to
 * a temporary file in the same folder ({@code .NAME.RANDOM.tmp}), which is synced and then moved
 * into place.
 */
public final class NrrdWriter {
  private NrrdWriter() {}

  /** Fills z-slices of a volume being written. */
  @FunctionalInterface
  public interface SliceProducer {
    /**
     * Fills {@code dst} with z-slice {@code z}: {@code dims[0] * dims[1]} voxels, little-endian in
     * the written dtype, x fastest. Slices are asked for in order {@code 0, 1, ...}; {@code dst}
     * is the same array each time and still holds the previous slice.
     */
    void slice(int z, byte[] dst) throws IOException;
  }

  /**
   * Writes a NRRD file.
   *
   * @param file target; replaced if it exists
   * @param dims voxel counts x, y, z (each at least 1)
   * @param spacing voxel spacing x, y, z (positive, finite)
   * @param dtype voxel type of the slices {@code producer} fills
   * @param gzip gzip encoding if true, raw otherwise
   * @param producer fills each z-slice
   * @throws IllegalArgumentException for bad dims, spacing or dtype
   * @throws IOException from writing or from {@code producer}; no file is left at {@code file}
   *     (an existing one is left unchanged) and the temporary file is deleted
   */
  public static void write(Path file, int[] dims, double[] spacing, DType dtype, boolean gzip,
      SliceProducer producer) throws IOException {
    String name = file.toString();
    int[] d = RawReader.checkDims(name, dims);
    double[] s = RawReader.checkSpacing(name, spacing);
    if (dtype == null || producer == null) {
      throw new IllegalArgumentException(name + ": dtype and slice producer are required");
    }
    long sliceBytes = (long) d[0] * d[1] * dtype.bytes();
    if (sliceBytes > Integer.MAX_VALUE - 8) {
      throw new IllegalArgumentException(name + ": one z-slice of " + d[0] + "x" + d[1] + " " + dtype
          + " voxels is " + sliceBytes + " bytes, more than a Java array holds");
    }
    Path target = file.toAbsolutePath();
    // not Files.createTempFile: that makes the file owner-only, and the move would keep it so
    Path tmp = target.resolveSibling("." + target.getFileName() + "."
        + Long.toHexString(ThreadLocalRandom.current().nextLong() >>> 1) + ".tmp");
    FileChannel ch = FileChannel.open(tmp, StandardOpenOption.CREATE_NEW, StandardOpenOption.WRITE);
    try {
      try (OutputStream raw = new BufferedOutputStream(Channels.newOutputStream(ch), 1 << 16)) {
        raw.write(header(d, s, dtype, gzip).getBytes(StandardCharsets.US_ASCII));
        GZIPOutputStream gz = gzip ? new FastGzip(raw) : null;
        try (OutputStream out = gz != null ? gz : raw) {
          byte[] slice = new byte[(int) sliceBytes];
          for (int z = 0; z < d[2]; z++) {
            producer.slice(z, slice);
            out.write(slice);
          }
          if (gz != null) {
            gz.finish();
          }
          out.flush();
          ch.force(true);
        }
      }
      try {
        Files.move(tmp, target, StandardCopyOption.ATOMIC_MOVE, StandardCopyOption.REPLACE_EXISTING);
      } catch (AtomicMoveNotSupportedException e) {
        Files.move(tmp, target, StandardCopyOption.REPLACE_EXISTING);
      }
    } catch (IOException | RuntimeException | Error e) {
      try {
        Files.deleteIfExists(tmp);
      } catch (IOException suppressed) {
        e.addSuppressed(suppressed);
      }
      throw e;
    }
  }

  /** The NRRD0004 header for these parameters, ending with the blank line. */
  static String header(int[] dims, double[] spacing, DType dtype, boolean gzip) {
    StringBuilder b = new StringBuilder();
    b.append("NRRD0004\n");
    b.append("# Complete NRRD file format specification at:\n");
    b.append("# http://teem.sourceforge.net/nrrd/format.html\n");
    b.append("type: ").append(typeName(dtype)).append('\n');
    b.append("dimension: 3\n");
    b.append("sizes: ").append(dims[0]).append(' ').append(dims[1]).append(' ').append(dims[2]).append('\n');
    b.append("spacings: ").append(spacing[0]).append(' ').append(spacing[1]).append(' ').append(spacing[2])
        .append('\n');
    b.append("endian: little\n");
    b.append("encoding: ").append(gzip ? "gzip" : "raw").append('\n');
    b.append('\n');
    return b.toString();
  }

  /** Teem's canonical name of a type. */
  static String typeName(DType dtype) {
    switch (dtype) {
      case UINT8:
        return "unsigned char";
      case INT8:
        return "signed char";
      case UINT16:
        return "unsigned short";
      case INT16:
        return "short";
      case UINT32:
        return "unsigned int";
      case INT32:
        return "int";
      case FLOAT32:
        return "float";
      case FLOAT64:
        return "double";
      default:
        throw new AssertionError(dtype);
    }
  }

  /** Gzip at the fastest level: import speed matters more than a few percent of size. */
  private static final class FastGzip extends GZIPOutputStream {
    FastGzip(OutputStream out) throws IOException {
      super(out, 1 << 16);
      def.setLevel(Deflater.BEST_SPEED);
    }
  }
}
