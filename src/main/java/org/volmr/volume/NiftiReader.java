package org.volmr.volume;

import java.io.EOFException;
import java.io.IOException;
import java.io.InputStream;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.nio.file.Path;
import java.util.zip.GZIPInputStream;
import java.util.zip.ZipException;

/**
 * Reads single-file NIfTI-1 volumes ({@code .nii}, and gzip-compressed {@code .nii.gz}: gzip is
 * recognised by its magic bytes {@code 1f 8b}, whatever the name).
 *
 * <p>The byte order comes from {@code sizeof_hdr} (348 read little- or big-endian); the magic
 * must be {@code n+1}. {@code dim[0]} must be 3, or 4 or 5 with the extra dims 1; dims are
 * {@code dim[1..3]}, spacing {@code |pixdim[1..3]|} (1 where 0, as nibabel; refused where not finite). Datatypes: 2
 * uint8, 4 int16, 8 int32, 16 float32, 64 float64, 256 int8, 512 uint16, 768 uint32. Voxels
 * start at {@code vox_offset}. Where {@code scl_slope} is non-zero, finite and the pair is not
 * the identity (slope 1, intercept 0), voxels are delivered as FLOAT32
 * {@code stored * scl_slope + scl_inter}; otherwise in the stored type. The sform or qform is
 * read into the source's {@link Affine} ({@link #affine}); voxels come in stored order, with a
 * warning where it turns or flips them. The voxel data from {@code vox_offset} must be exactly
 * what the dims and datatype give (for {@code .nii.gz}, once decompressed): shorter or longer is
 * refused.
 */
public final class NiftiReader {
  /** Bytes of the NIfTI-1 header. */
  static final int HEADER_BYTES = 348;

  private NiftiReader() {}

  /**
   * Opens a NIfTI-1 file.
   *
   * @return a source delivering the voxels little-endian, FLOAT32 where the header scales them
   * @throws VolumeFormatException naming the file and the fault: missing file, not NIfTI-1, a
   *     two-file ({@code ni1}) header, unsupported dimension or datatype, truncated data
   */
  public static VolumeSource open(Path file) throws IOException {
    FourDSource all = openTimesteps(file);
    if (all.count() > 1) {
      int[] d = all.dims();
      IOException e = new BadContentException(file.toString(), "dim[0] is 4 (dims " + d[0] + "," + d[1] + "," + d[2] + ","
          + all.count() + "): only 3-D scalar volumes are read here ('volmr import' imports a 4-D file as the timesteps "
          + "of a series)");
      RawReader.closeSuppressing(all, e);
      throw e;
    }
    return all.next();
  }

  /**
   * Opens a NIfTI-1 file as its timesteps: a 4-D file ({@code dim[0]} 4, or 5 with {@code dim[5]}
   * 1) gives {@code dim[4]} volumes of {@code dim[1..3]}, stored one after the other as the format
   * lays them out; a 3-D file is a series of one.
   */
  public static FourDSource openTimesteps(Path file) throws IOException {
    String name = file.toString();
    long fileSize = RawReader.fileSize(file);
    InputStream in = RawReader.openFile(file);
    try {
      in.mark(2);
      boolean gzip = in.read() == 0x1f && in.read() == 0x8b;
      in.reset();
      if (gzip) {
        try {
          in = new GZIPInputStream(in, RawReader.BUFFER_BYTES);
        } catch (EOFException | ZipException e) {
          throw new VolumeFormatException(name, "starts as gzip but its gzip header is damaged (" + e.getMessage()
              + "); re-compress the .nii or use the uncompressed file", e);
        }
      }
      return open(name, in, gzip ? -1 : fileSize);
    } catch (IOException | RuntimeException | Error e) {
      RawReader.closeSuppressing(in, e);
      throw e;
    }
  }

  /**
   * Reads the header from {@code in} and returns a source positioned at the first voxel.
   *
   * @param fileSize bytes of the uncompressed file, or -1 when compressed (checked while reading)
   */
  private static FourDSource open(String name, InputStream in, long fileSize) throws IOException {
    byte[] h = new byte[HEADER_BYTES];
    int got = readAtMost(name, in, h);
    if (got < 4) {
      throw new VolumeFormatException(name, "not a NIfTI-1 file: " + got + " bytes, expected a "
          + HEADER_BYTES + "-byte header");
    }
    ByteBuffer b = ByteBuffer.wrap(h).order(ByteOrder.LITTLE_ENDIAN);
    int sizeofHdr = b.getInt(0);
    if (sizeofHdr != HEADER_BYTES) {
      b.order(ByteOrder.BIG_ENDIAN);
      if (b.getInt(0) != HEADER_BYTES) {
        if (sizeofHdr == 540 || b.getInt(0) == 540) {
          throw new BadContentException(name, "NIfTI-2 (sizeof_hdr 540) is not supported: expected NIfTI-1");
        }
        throw new BadContentException(name, "not a NIfTI-1 file: sizeof_hdr is " + sizeofHdr
            + ", expected " + HEADER_BYTES);
      }
    }
    if (got < HEADER_BYTES) {
      throw new VolumeFormatException(name, "truncated: header is " + got + " bytes, expected " + HEADER_BYTES);
    }
    String magic = new String(h, 344, 4, StandardCharsets.ISO_8859_1);
    if (magic.equals("ni1\0")) {
      throw new BadContentException(name, "magic is 'ni1': a two-file NIfTI-1 header (.hdr/.img);"
          + " expected a single-file 'n+1' .nii");
    }
    if (!magic.equals("n+1\0")) {
      throw new BadContentException(name, "not a single-file NIfTI-1: magic is '"
          + magic.replaceAll("[^\\x20-\\x7e]", "?") + "', expected 'n+1'");
    }
    short[] dim = new short[8];
    for (int i = 0; i < 8; i++) {
      dim[i] = b.getShort(40 + 2 * i);
    }
    int rank = dim[0];
    boolean scalar = rank == 3 || ((rank == 4 || rank == 5) && dim[4] >= 1 && (rank == 4 || dim[5] == 1));
    if (!scalar) {
      StringBuilder dims = new StringBuilder();
      for (int i = 1; i <= Math.min(Math.max(rank, 0), 7); i++) {
        dims.append(i > 1 ? "," : "").append(dim[i]);
      }
      throw new BadContentException(name, "dim[0] is " + rank + " (dims " + dims
          + "): only 3-D scalar volumes and their time series are supported (dim[0] 3, 4, or 5 with dim[5] 1)");
    }
    int timesteps = rank == 3 ? 1 : dim[4];
    int[] dims = {dim[1], dim[2], dim[3]};
    if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1) {
      throw new BadContentException(name, "dims " + dims[0] + "," + dims[1] + "," + dims[2]
          + ": expected each at least 1");
    }
    short datatype = b.getShort(70);
    DType stored = dtype(name, datatype);
    java.util.List<String> warnings = new java.util.ArrayList<>();
    double[] spacing = spacing(name, b, warnings);
    float voxOffset = b.getFloat(108);
    if (!(voxOffset >= HEADER_BYTES) || voxOffset != Math.rint(voxOffset) || voxOffset > 1e15f) {
      throw new BadContentException(name, "vox_offset is " + voxOffset
          + ": expected a whole number of bytes, at least " + HEADER_BYTES);
    }
    long offset = (long) voxOffset;
    double slope = b.getFloat(112);
    double inter = b.getFloat(116);
    if (!Double.isFinite(inter)) {
      inter = 0;
    }
    boolean scaled = slope != 0 && Double.isFinite(slope) && (slope != 1 || inter != 0);
    long expected = (long) dims[0] * dims[1] * dims[2] * stored.bytes() * timesteps;
    if (fileSize >= 0 && fileSize - offset < expected) {
      throw new VolumeFormatException(name, "truncated: expected " + expected + " bytes of voxel data from byte "
          + offset + ", found " + Math.max(0, fileSize - offset));
    }
    if (fileSize >= 0 && fileSize - offset > expected) {
      throw new VolumeFormatException(name, "longer than its header says: expected " + expected
          + " bytes of voxel data (dims and datatype) from byte " + offset + ", found " + (fileSize - offset));
    }
    long skip = offset - HEADER_BYTES;
    long skipped;
    try {
      skipped = RawReader.skipFully(in, skip);
    } catch (EOFException e) {
      skipped = -1;
    }
    if (skipped != skip) {
      throw new VolumeFormatException(name, "truncated: data ends before vox_offset " + offset
          + "; expected " + expected + " bytes of voxel data, found 0");
    }
    Affine affine = affine(name, b, dims, spacing);
    int[] all = {dims[0], dims[1], Math.multiplyExact(dims[2], timesteps)};
    return new FourDSource(new RawReader.StreamSource(name, in, all, spacing, stored, b.order() == ByteOrder.BIG_ENDIAN,
        scaled, slope, inter).warn(warnings).affine(affine), dims, timesteps);
  }

  /**
   * The patient's orientation as nibabel's {@code get_best_affine} reads it: the sform when
   * {@code sform_code > 0}; else the qform when {@code qform_code > 0} (quaternion b, c, d with
   * {@code a = sqrt(1 - b^2 - c^2 - d^2)}, 0 where rounding makes that negative; {@code qfac}
   * {@code pixdim[0]} -1 flips z, any other value counts as 1; qoffset the origin); else
   * nibabel's default for neither: LAS (x flipped, as Analyze), centred on the volume.
   */
  static Affine affine(String name, ByteBuffer b, int[] dims, double[] spacing) throws BadContentException {
    double[][] axes = new double[3][3];
    double[] origin = new double[3];
    if (b.getShort(254) > 0) {
      for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) {
          axes[c][r] = b.getFloat(280 + 16 * r + 4 * c);
        }
        origin[r] = b.getFloat(280 + 16 * r + 12);
      }
      return Affine.of(name, "sform (srow_x, srow_y, srow_z)", axes, origin, false);
    }
    if (b.getShort(252) > 0) {
      double qb = b.getFloat(256);
      double qc = b.getFloat(260);
      double qd = b.getFloat(264);
      double a2 = 1 - (qb * qb + qc * qc + qd * qd);
      if (a2 < -1e-6 || !Double.isFinite(a2)) {
        throw new BadContentException(name, "qform quaternion b, c, d " + qb + ", " + qc + ", " + qd
            + " is longer than 1 (or not finite); expected the unit quaternion's last three parts");
      }
      double qa = a2 > 0 ? Math.sqrt(a2) : 0;
      double qfac = b.getFloat(76) < 0 ? -1 : 1;
      double[][] r = {
          {qa * qa + qb * qb - qc * qc - qd * qd, 2 * (qb * qc - qa * qd), 2 * (qb * qd + qa * qc)},
          {2 * (qb * qc + qa * qd), qa * qa + qc * qc - qb * qb - qd * qd, 2 * (qc * qd - qa * qb)},
          {2 * (qb * qd - qa * qc), 2 * (qc * qd + qa * qb), qa * qa + qd * qd - qc * qc - qb * qb}};
      for (int i = 0; i < 3; i++) {
        for (int c = 0; c < 3; c++) {
          axes[i][c] = r[c][i] * (i == 2 ? qfac : 1);
        }
        origin[i] = b.getFloat(268 + 4 * i);
      }
      return Affine.of(name, "qform (quatern_b, quatern_c, quatern_d, qoffset)", axes, origin, false);
    }
    for (int i = 0; i < 3; i++) {
      axes[i][i] = i == 0 ? -1 : 1;
      origin[i] = (i == 0 ? 1 : -1) * (dims[i] - 1) / 2.0 * spacing[i];
    }
    return Affine.of(name, "pixdim", axes, origin, false);
  }

  /**
   * The spacing {@code pixdim[1..3]} as nibabel reads it: a negative value reads its magnitude
   * and 0 reads 1, each with a warning; a value that is not finite is refused; the result meets
   * {@link Spacing}'s rule. A qform or sform that turns or flips the axes adds the warning that
   * world views render stored order ({@link Affine#STORED_ORDER}).
   */
  private static double[] spacing(String name, ByteBuffer b, java.util.List<String> warnings) throws VolumeFormatException {
    double[] spacing = new double[3];
    String what = "pixdim[1..3] " + Spacing.num(b.getFloat(80)) + "," + Spacing.num(b.getFloat(84)) + ","
        + Spacing.num(b.getFloat(88));
    for (int i = 0; i < 3; i++) {
      double p = b.getFloat(76 + 4 * (i + 1));
      if (p == 0) {
        warnings.add(name + ": pixdim[" + (i + 1) + "] is 0 (no spacing given for the " + "xyz".charAt(i) + " axis); 1 is used");
        p = 1;
      } else if (p < 0) {
        warnings.add(name + ": pixdim[" + (i + 1) + "] is negative; its magnitude " + Spacing.num(-p) + " is used");
        p = -p;
      }
      spacing[i] = p;
    }
    Spacing.checkHeader(name, what, spacing);
    if (oriented(b)) {
      warnings.add(name + ": its " + (b.getShort(254) > 0 ? "sform" : "qform") + " turns or flips the axes; " + Affine.STORED_ORDER
          + ", spaced by pixdim");
    }
    return spacing;
  }

  /**
   * Whether the header's sform (when {@code sform_code > 0}) or else qform (when
   * {@code qform_code > 0}) maps the voxel axes other than onto positive x, y, z.
   */
  private static boolean oriented(ByteBuffer b) {
    if (b.getShort(254) > 0) {
      for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) {
          float v = b.getFloat(280 + 16 * r + 4 * c);
          if (r == c ? !(v > 0) : v != 0) {
            return true;
          }
        }
      }
      return false;
    }
    if (b.getShort(252) > 0) {
      // quaternion b, c, d (a is implied): the identity rotation has them 0; qfac (pixdim[0]) -1 flips z
      return b.getFloat(256) != 0 || b.getFloat(260) != 0 || b.getFloat(264) != 0 || b.getFloat(76) < 0;
    }
    return false;
  }

  /** Maps a NIfTI-1 datatype code to a DType. */
  static DType dtype(String name, int code) throws VolumeFormatException {
    switch (code) {
      case 2:
        return DType.UINT8;
      case 4:
        return DType.INT16;
      case 8:
        return DType.INT32;
      case 16:
        return DType.FLOAT32;
      case 64:
        return DType.FLOAT64;
      case 256:
        return DType.INT8;
      case 512:
        return DType.UINT16;
      case 768:
        return DType.UINT32;
      default:
        throw new BadContentException(name, "unsupported NIfTI datatype " + code
            + ": expected a scalar type (2 uint8, 4 int16, 8 int32, 16 float32, 64 float64, 256 int8,"
            + " 512 uint16, 768 uint32)");
    }
  }

  /** Reads up to {@code dst.length} bytes; fewer only where the stream ends. */
  private static int readAtMost(String name, InputStream in, byte[] dst) throws IOException {
    int done = 0;
    try {
      while (done < dst.length) {
        int k = in.read(dst, done, dst.length - done);
        if (k < 0) {
          break;
        }
        done += k;
      }
    } catch (EOFException e) {
      // a gzip stream cut inside its compressed data: what was decoded so far counts
      return done;
    } catch (ZipException e) {
      throw new VolumeFormatException(name, "corrupt gzip data in the header: " + e.getMessage(), e);
    }
    return done;
  }
}
