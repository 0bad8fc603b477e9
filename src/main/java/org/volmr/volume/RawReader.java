package org.volmr.volume;

import java.io.BufferedInputStream;
import java.io.EOFException;
import java.io.IOException;
import java.io.InputStream;
import java.nio.file.Files;
import java.nio.file.NoSuchFileException;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.zip.ZipException;

/**
 * Reads headerless raw volumes: voxels of one {@link DType}, x fastest, then y, then z, with no
 * header, in little- or big-endian byte order. The file must hold exactly the bytes the dims
 * and dtype imply.
 *
 * <p>The package's other readers (NRRD, NIfTI) reuse its streaming source for the voxel data
 * that follows their headers.
 */
public final class RawReader {
  /** Size of the buffer between the file and the decoder. */
  static final int BUFFER_BYTES = 1 << 16;

  private RawReader() {}

  /**
   * Opens a headerless raw volume.
   *
   * @param file the raw file
   * @param dims voxel counts along x, y, z (each at least 1)
   * @param dtype stored voxel type
   * @param spacing voxel spacing along x, y, z (by {@link Spacing}'s rule), or {@code null} for 1, 1, 1
   * @param bigEndian whether multi-byte voxels are stored big-endian (they are delivered
   *     little-endian)
   * @return a source delivering the voxels in {@code dtype}, little-endian
   * @throws IllegalArgumentException for bad dims, dtype or spacing
   * @throws VolumeFormatException when the file is missing or its size does not match
   */
  public static VolumeSource open(Path file, int[] dims, DType dtype, double[] spacing, boolean bigEndian)
      throws IOException {
    String name = file.toString();
    if (dtype == null) {
      throw new IllegalArgumentException(name + ": raw volume needs a dtype");
    }
    int[] d = checkDims(name, dims);
    double[] s = spacing == null ? new double[] {1, 1, 1} : checkSpacing(name, spacing);
    long need = (long) d[0] * d[1] * d[2] * dtype.bytes();
    long have = fileSize(file);
    if (have != need) {
      throw new VolumeFormatException(name, "dims " + d[0] + "," + d[1] + "," + d[2] + " as dtype " + dtype
          + " need " + need + " bytes but the file has " + have + " bytes");
    }
    InputStream in = openFile(file);
    try {
      return new StreamSource(name, in, d, s, dtype, bigEndian, false, 1, 0);
    } catch (IOException | RuntimeException | Error e) {
      closeSuppressing(in, e);
      throw e;
    }
  }

  /** Validates voxel counts: three, each at least 1, one slice addressable by a Java array. */
  static int[] checkDims(String name, int[] dims) {
    if (dims == null || dims.length != 3) {
      throw new IllegalArgumentException(name + ": dims must be three voxel counts x,y,z, got "
          + (dims == null ? "none" : Arrays.toString(dims)));
    }
    for (int v : dims) {
      if (v < 1) {
        throw new IllegalArgumentException(name + ": dims must each be at least 1, got " + Arrays.toString(dims));
      }
    }
    return dims.clone();
  }

  /** Refuses dims whose z-slice (of {@code dtype} voxels) is more than a Java array holds. */
  static void checkSlice(String name, int[] dims, DType dtype) throws VolumeFormatException {
    long slice = (long) dims[0] * dims[1] * dtype.bytes();
    if (slice > Integer.MAX_VALUE - 8) {
      throw new VolumeFormatException(name, "one z-slice of " + dims[0] + "x" + dims[1] + " voxels is "
          + slice + " bytes, more than a Java array holds");
    }
  }

  /** Validates a given spacing by {@link Spacing}'s rule. */
  static double[] checkSpacing(String name, double[] spacing) {
    return Spacing.checkParameter(name, "spacing " + Spacing.list(spacing), spacing);
  }

  /** Size of {@code file}, or a VolumeFormatException naming it and why it cannot be read. */
  static long fileSize(Path file) throws IOException {
    try {
      if (Files.isDirectory(file)) {
        throw new VolumeFormatException(file.toString(), "is a directory, not a volume file; name the file itself"
            + " (a folder of PNG or TIFF slices imports as an image stack)");
      }
      return Files.size(file);
    } catch (java.nio.file.FileSystemException e) {
      throw unreadable(file, e);
    }
  }

  /** Opens {@code file} buffered, or a VolumeFormatException naming it and why it cannot be read. */
  static InputStream openFile(Path file) throws IOException {
    fileSize(file);
    try {
      return new BufferedInputStream(Files.newInputStream(file), BUFFER_BYTES);
    } catch (java.nio.file.FileSystemException e) {
      throw unreadable(file, e);
    }
  }

  /** The file, what is wrong (not found, permission denied, ...) and what to do. */
  static VolumeFormatException unreadable(Path file, java.nio.file.FileSystemException e) {
    String why;
    if (e instanceof NoSuchFileException) {
      why = "file not found; check the name and the folder";
    } else if (e instanceof java.nio.file.AccessDeniedException) {
      why = "permission denied; make the file readable (chmod u+r) or run as a user who may read it";
    } else {
      String reason = e.getReason() == null ? "cannot be read" : e.getReason();
      why = "cannot be read (" + reason.toLowerCase(java.util.Locale.ROOT) + ")"
          + (reason.contains("Is a directory") ? "; name the file itself" : "; check the file");
    }
    return new VolumeFormatException(file.toString(), why, e);
  }

  /** Closes {@code c} after a failure, attaching any close failure to {@code primary}. */
  static void closeSuppressing(AutoCloseable c, Throwable primary) {
    if (c == null) {
      return;
    }
    try {
      c.close();
    } catch (Exception e) {
      primary.addSuppressed(e);
    }
  }

  /**
   * Skips exactly {@code n} bytes of {@code in}.
   *
   * @return the number of bytes skipped, less than {@code n} only where the stream ended
   */
  static long skipFully(InputStream in, long n) throws IOException {
    long done = 0;
    while (done < n) {
      long k = in.skip(n - done);
      if (k <= 0) {
        if (in.read() < 0) {
          break;
        }
        k = 1;
      }
      done += k;
    }
    return done;
  }

  /**
   * Sequential voxel data from a stream positioned at the first voxel. Converts big-endian
   * storage to little-endian and, where asked, applies {@code value * slope + inter} and
   * delivers FLOAT32.
   */
  static final class StreamSource implements VolumeSource {
    private final String name;
    private final InputStream in;
    private final int[] dims;
    private final double[] spacing;
    private final DType stored;
    private final DType delivered;
    private final boolean bigEndian;
    private final boolean scaled;
    private final double slope;
    private final double inter;
    private final int storedSliceBytes;
    private final long expectedBytes;
    private final java.util.List<String> warnings = new java.util.ArrayList<>();
    private SourceOrientation orientation;
    private Affine affine;
    private byte[] buffer;
    private long bytesRead;
    private int slicesRead;
    private boolean closed;

    /**
     * @param name file name for messages
     * @param in stream positioned at the first voxel; owned (closed) by this source
     * @param scaled whether to deliver FLOAT32 {@code stored * slope + inter}
     */
    StreamSource(String name, InputStream in, int[] dims, double[] spacing, DType stored, boolean bigEndian,
        boolean scaled, double slope, double inter) throws VolumeFormatException {
      this.name = name;
      this.in = in;
      this.dims = dims.clone();
      this.spacing = spacing.clone();
      this.stored = stored;
      this.delivered = scaled ? DType.FLOAT32 : stored;
      this.bigEndian = bigEndian && stored.bytes() > 1;
      this.scaled = scaled;
      this.slope = slope;
      this.inter = inter;
      checkSlice(name, dims, scaled && stored.bytes() < 4 ? DType.FLOAT32 : stored); // the wider of stored, delivered
      this.storedSliceBytes = dims[0] * dims[1] * stored.bytes();
      this.expectedBytes = (long) storedSliceBytes * dims[2];
    }

    @Override
    public int[] dims() {
      return dims.clone();
    }

    @Override
    public double[] spacing() {
      return spacing.clone();
    }

    @Override
    public DType dtype() {
      return delivered;
    }

    @Override
    public String name() {
      return name;
    }

    @Override
    public java.util.List<String> warnings() {
      return java.util.List.copyOf(warnings);
    }

    /** Adds the warnings a reader found in the header; returns this. */
    StreamSource warn(java.util.List<String> lines) {
      warnings.addAll(lines);
      return this;
    }

    /**
     * Records where the volume lies, as the file states it, and its {@link #affine} (the file's
     * world taken as LPS, as ITK reads MetaImage and VTK images); returns this.
     *
     * @throws BadContentException where the directions are not finite or singular
     */
    StreamSource oriented(SourceOrientation o) throws BadContentException {
      orientation = o;
      affine = o == null ? null : Affine.of(name, o.space().equals("LPS") ? "TransformMatrix and Offset" : "Direction and Origin",
          o.axes(), o.origin(), true);
      return this;
    }

    /** Records the patient's orientation (RAS); returns this. */
    StreamSource affine(Affine a) {
      affine = a;
      return this;
    }

    @Override
    public Affine affine() {
      return affine;
    }

    @Override
    public SourceOrientation orientation() {
      return orientation;
    }

    @Override
    public void readSlices(int nz, byte[] dst, int offset) throws IOException {
      if (closed) {
        throw new IOException(name + ": source is closed");
      }
      if (nz < 0 || nz > dims[2] - slicesRead) {
        throw new IllegalArgumentException(name + ": asked for " + nz + " z-slices at slice " + slicesRead
            + " of a volume with " + dims[2]);
      }
      int deliveredSlice = dims[0] * dims[1] * delivered.bytes();
      if (offset < 0 || (long) offset + (long) nz * deliveredSlice > dst.length) {
        throw new IllegalArgumentException(name + ": " + nz + " slices of " + deliveredSlice
            + " bytes do not fit at offset " + offset + " of a " + dst.length + "-byte array");
      }
      boolean direct = !scaled && !bigEndian;
      for (int k = 0; k < nz; k++) {
        int at = offset + k * deliveredSlice;
        if (direct) {
          readFully(dst, at, storedSliceBytes);
        } else {
          if (buffer == null) {
            buffer = new byte[storedSliceBytes];
          }
          readFully(buffer, 0, storedSliceBytes);
          if (bigEndian) {
            swap(buffer, storedSliceBytes, stored.bytes());
          }
          if (scaled) {
            scale(buffer, dst, at);
          } else {
            System.arraycopy(buffer, 0, dst, at, storedSliceBytes);
          }
        }
        slicesRead++;
      }
      if (slicesRead == dims[2] && in instanceof java.util.zip.InflaterInputStream) {
        verifyCompressedEnd();
      }
    }

    /**
     * Reads a compressed stream to its end once every voxel is delivered, so that gzip's CRC32 and
     * ISIZE trailer (checked by {@link java.util.zip.GZIPInputStream} only there) is verified: a
     * flipped bit in a deflate block or in the trailer fails the import instead of passing unseen;
     * and so that data longer than the header gives is refused, as for uncompressed files.
     */
    private void verifyCompressedEnd() throws IOException {
      byte[] sink = new byte[1 << 16];
      long extra = 0;
      try {
        for (int k = in.read(sink); k >= 0; k = in.read(sink)) {
          extra += k;
        }
      } catch (ZipException e) {
        throw new VolumeFormatException(name, "corrupt gzip data (checked at the end of " + expectedBytes
            + " bytes of voxel data" + (extra > 0 ? " and " + extra + " more" : "") + "): " + e.getMessage(), e);
      } catch (EOFException e) {
        throw new VolumeFormatException(name, "truncated gzip data: the stream ends before its CRC32/ISIZE trailer", e);
      }
      if (extra > 0) {
        throw new VolumeFormatException(name, "longer than its header says: the gzip data decompresses to "
            + (expectedBytes + extra) + " bytes, expected " + expectedBytes + " bytes of voxel data (the header's sizes"
            + " and type)");
      }
    }

    private void readFully(byte[] b, int off, int len) throws IOException {
      int done = 0;
      boolean ended = false;
      try {
        while (done < len) {
          int k = in.read(b, off + done, len - done);
          if (k < 0) {
            ended = true;
            break;
          }
          done += k;
        }
      } catch (ZipException e) {
        throw new VolumeFormatException(name, "corrupt gzip data after " + (bytesRead + done)
            + " bytes of voxel data: " + e.getMessage(), e);
      } catch (EOFException e) {
        // GZIPInputStream: the compressed stream ended inside a deflate block
        throw truncated(bytesRead + done, e);
      }
      if (ended) {
        throw truncated(bytesRead + done, null);
      }
      bytesRead += len;
    }

    private EOFException truncated(long found, Throwable cause) {
      EOFException e = new EOFException(name + ": truncated: expected " + expectedBytes
          + " bytes of voxel data, found " + found);
      if (cause != null) {
        e.initCause(cause);
      }
      return e;
    }

    private static void swap(byte[] b, int len, int size) {
      for (int o = 0; o < len; o += size) {
        for (int i = 0, j = size - 1; i < j; i++, j--) {
          byte t = b[o + i];
          b[o + i] = b[o + j];
          b[o + j] = t;
        }
      }
    }

    private void scale(byte[] src, byte[] dst, int at) {
      int n = dims[0] * dims[1];
      for (int i = 0; i < n; i++) {
        float v = (float) (stored.get(src, i) * slope + inter);
        int bits = Float.floatToRawIntBits(v);
        int o = at + 4 * i;
        dst[o] = (byte) bits;
        dst[o + 1] = (byte) (bits >>> 8);
        dst[o + 2] = (byte) (bits >>> 16);
        dst[o + 3] = (byte) (bits >>> 24);
      }
    }

    @Override
    public void close() throws IOException {
      if (!closed) {
        closed = true;
        in.close();
      }
    }

    @Override
    public String toString() {
      return name + " (" + dims[0] + "x" + dims[1] + "x" + dims[2] + " " + delivered + ")";
    }
  }
}
