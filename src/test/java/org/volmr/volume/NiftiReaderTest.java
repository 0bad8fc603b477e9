package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.List;
import java.util.zip.GZIPOutputStream;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

class NiftiReaderTest {
  private static final Path CH2BETTER = Path.of("/usr/share/mricron/templates/ch2better.nii.gz");

  @TempDir
  Path dir;

  /** The fields of a NIfTI-1 header these tests vary. */
  private static final class Header {
    ByteOrder order = ByteOrder.LITTLE_ENDIAN;
    int sizeofHdr = 348;
    short[] dim = {3, 1, 1, 1, 1, 1, 1, 1};
    short datatype = 2;
    float[] pixdim = {1, 1, 1, 1, 0, 0, 0, 0};
    float voxOffset = 352;
    float slope = 0;
    float inter = 0;
    String magic = "n+1\0";
    short qformCode = 0;
    short sformCode = 0;
    /** quatern_b, c, d. */
    float[] quatern = {0, 0, 0};
    /** srow_x, srow_y, srow_z, row by row. */
    float[] srow = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};

    Header dims(int... d) {
      dim[0] = (short) d.length;
      for (int i = 0; i < d.length; i++) {
        dim[i + 1] = (short) d[i];
      }
      return this;
    }

    /** Header, zero padding up to vox_offset, then {@code data}. */
    byte[] file(byte[] data) {
      int off = (int) voxOffset;
      ByteBuffer b = ByteBuffer.allocate(Math.max(off, 348) + data.length).order(order);
      b.putInt(0, sizeofHdr);
      for (int i = 0; i < 8; i++) {
        b.putShort(40 + 2 * i, dim[i]);
      }
      b.putShort(70, datatype);
      b.putShort(72, (short) 0);
      for (int i = 0; i < 8; i++) {
        b.putFloat(76 + 4 * i, pixdim[i]);
      }
      b.putFloat(108, voxOffset);
      b.putFloat(112, slope);
      b.putFloat(116, inter);
      b.putShort(252, qformCode);
      b.putShort(254, sformCode);
      for (int i = 0; i < 3; i++) {
        b.putFloat(256 + 4 * i, quatern[i]);
      }
      for (int i = 0; i < 12; i++) {
        b.putFloat(280 + 4 * i, srow[i]);
      }
      byte[] m = magic.getBytes(StandardCharsets.ISO_8859_1);
      for (int i = 0; i < 4; i++) {
        b.put(344 + i, m[i]);
      }
      b.position(Math.max(off, 348));
      b.put(data);
      return b.array();
    }
  }

  private static byte[] shorts(ByteOrder order, int... v) {
    ByteBuffer b = ByteBuffer.allocate(2 * v.length).order(order);
    for (int x : v) {
      b.putShort((short) x);
    }
    return b.array();
  }

  private static byte[] floats(ByteOrder order, float... v) {
    ByteBuffer b = ByteBuffer.allocate(4 * v.length).order(order);
    for (float x : v) {
      b.putFloat(x);
    }
    return b.array();
  }

  private static byte[] gzip(byte[] data) throws IOException {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    try (GZIPOutputStream z = new GZIPOutputStream(b)) {
      z.write(data);
    }
    return b.toByteArray();
  }

  private Path file(String name, byte[] content) throws IOException {
    Path p = dir.resolve(name);
    Files.write(p, content);
    return p;
  }

  private static double[] values(VolumeSource src) throws IOException {
    byte[] all = VolumeFiles.readAll(src);
    double[] v = new double[all.length / src.dtype().bytes()];
    for (int i = 0; i < v.length; i++) {
      v[i] = src.dtype().get(all, i);
    }
    return v;
  }

  @Test
  void scaledInt16IsDeliveredAsFloat32() throws IOException {
    int[] stored = {0, 1, -1, 32767, -32768, 1000, 5, -7};
    Header h = new Header().dims(2, 2, 2);
    h.datatype = 4;
    h.slope = 2;
    h.inter = -10;
    Path f = file("s.nii", h.file(shorts(ByteOrder.LITTLE_ENDIAN, stored)));
    try (VolumeSource src = NiftiReader.open(f)) {
      assertSame(DType.FLOAT32, src.dtype());
      assertEquals(2 * 2 * 4, src.sliceBytes());
      double[] v = values(src);
      for (int i = 0; i < stored.length; i++) {
        assertEquals(stored[i] * 2.0 - 10, v[i], 0, "voxel " + i);
      }
    }
  }

  @Test
  void identityScalingKeepsTheStoredType() throws IOException {
    Header h = new Header().dims(3, 1, 1);
    h.datatype = 4;
    h.slope = 1;
    h.inter = 0;
    Path f = file("id.nii", h.file(shorts(ByteOrder.LITTLE_ENDIAN, -3, 4, 32767)));
    try (VolumeSource src = NiftiReader.open(f)) {
      assertSame(DType.INT16, src.dtype());
      assertArrayEquals(new double[] {-3, 4, 32767}, values(src));
    }
  }

  @Test
  void interceptAloneScales() throws IOException {
    Header h = new Header().dims(2, 1, 1);
    h.slope = 1;
    h.inter = 0.5f;
    Path f = file("in.nii", h.file(new byte[] {(byte) 200, 3}));
    try (VolumeSource src = NiftiReader.open(f)) {
      assertSame(DType.FLOAT32, src.dtype());
      assertArrayEquals(new double[] {200.5, 3.5}, values(src));
    }
  }

  @Test
  void plainFloat32WithPixdimSpacing() throws IOException {
    float[] v = {1.5f, -2f, 3.25f, 1e-20f, 7, 8};
    Header h = new Header().dims(3, 2, 1);
    h.datatype = 16;
    h.pixdim = new float[] {-1, 0.5f, -2f, 0, 9, 0, 0, 0};
    Path f = file("f.nii", h.file(floats(ByteOrder.LITTLE_ENDIAN, v)));
    try (VolumeSource src = NiftiReader.open(f)) {
      assertSame(DType.FLOAT32, src.dtype());
      assertArrayEquals(new int[] {3, 2, 1}, src.dims());
      assertArrayEquals(new double[] {0.5, 2, 1}, src.spacing());
      assertArrayEquals(floats(ByteOrder.LITTLE_ENDIAN, v), VolumeFiles.readAll(src));
      // as nibabel: a negative pixdim reads its magnitude, 0 reads 1, each said
      assertEquals(List.of(f + ": pixdim[2] is negative; its magnitude 2 is used",
          f + ": pixdim[3] is 0 (no spacing given for the z axis); 1 is used"), src.warnings());
    }
  }

  @Test
  void pixdimThatIsNotFiniteOrTooAnisotropicIsRefused() throws IOException {
    float[][] bad = {{1, 1, Float.POSITIVE_INFINITY, 1}, {1, Float.NaN, 1, 1}, {1, 1, 1, 1e-6f}, {1, 1e-13f, 1e-13f, 1e-13f}};
    String[] why = {"the y spacing is Infinity", "the x spacing is NaN", "1000000 times the smallest", "lies outside 1e-9..1e9"};
    for (int k = 0; k < bad.length; k++) {
      Header h = new Header();
      h.pixdim = new float[] {bad[k][0], bad[k][1], bad[k][2], bad[k][3], 0, 0, 0, 0};
      Path f = file("bad-pixdim" + k + ".nii", h.file(new byte[1]));
      VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NiftiReader.open(f));
      assertTrue(e.getMessage().startsWith(f + ": pixdim[1..3] ") && e.getMessage().contains(why[k]), e.getMessage());
    }
  }

  @Test
  void anObliqueOrFlippedQformOrSformIsSaidNotApplied() throws IOException {
    Header aligned = new Header();
    aligned.sformCode = 1;
    aligned.srow = new float[] {2, 0, 0, -10, 0, 2, 0, -10, 0, 0, 3, 5};
    aligned.qformCode = 1;
    Header oblique = new Header();
    oblique.sformCode = 2;
    oblique.srow = new float[] {0.9f, 0.1f, 0, 0, -0.1f, 0.9f, 0, 0, 0, 0, 1, 0};
    Header flipped = new Header();
    flipped.sformCode = 1;
    flipped.srow = new float[] {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    Header rotatedQ = new Header();
    rotatedQ.qformCode = 1;
    rotatedQ.quatern = new float[] {0, 0, 0.2f};
    Header qfac = new Header();
    qfac.qformCode = 1;
    qfac.pixdim = new float[] {-1, 1, 1, 1, 0, 0, 0, 0};
    Header[] hs = {aligned, oblique, flipped, rotatedQ, qfac};
    String[] want = {null, "sform", "sform", "qform", "qform"};
    for (int k = 0; k < hs.length; k++) {
      Path f = file("orient" + k + ".nii", hs[k].file(new byte[1]));
      try (VolumeSource src = NiftiReader.open(f)) {
        if (want[k] == null) {
          assertEquals(List.of(), src.warnings());
        } else {
          assertEquals(List.of(f + ": its " + want[k] + " turns or flips the axes; " + Affine.STORED_ORDER
              + ", spaced by pixdim"), src.warnings(), "case " + k);
        }
      }
    }
  }

  @Test
  void gzipIsRecognisedByItsMagicWhateverTheName() throws IOException {
    Header h = new Header().dims(2, 2, 1);
    h.datatype = 512;
    byte[] plain = h.file(shorts(ByteOrder.LITTLE_ENDIAN, 65535 & 0xffff, 1, 40000, 2));
    for (String name : new String[] {"g.nii.gz", "g-but-named.nii"}) {
      Path f = file(name, gzip(plain));
      try (VolumeSource src = NiftiReader.open(f)) {
        assertSame(DType.UINT16, src.dtype());
        assertArrayEquals(new double[] {65535, 1, 40000, 2}, values(src), name);
      }
    }
  }

  /** A gzip trailer whose CRC32 or ISIZE does not match, or a flipped bit in the deflate data, is refused naming the file. */
  @Test
  void corruptGzipIsRefusedNotImported() throws IOException {
    Header h = new Header().dims(16, 16, 16);
    h.datatype = 512;
    int[] v = new int[16 * 16 * 16];
    for (int i = 0; i < v.length; i++) {
      v[i] = (int) (i * 2654435761L % 65536);
    }
    byte[] good = gzip(h.file(shorts(ByteOrder.LITTLE_ENDIAN, v)));
    try (VolumeSource src = NiftiReader.open(file("good.nii.gz", good))) {
      assertEquals(v.length, values(src).length, "the intact file reads");
    }
    // trailer: CRC32 (little-endian, 8th to 5th byte from the end), then ISIZE (last 4 bytes)
    for (int at : new int[] {good.length - 8, good.length - 2, good.length / 2}) {
      byte[] bad = good.clone();
      bad[at] ^= 0x10;
      Path f = file("bad-" + at + ".nii.gz", bad);
      IOException e = assertThrows(IOException.class, () -> {
        try (VolumeSource src = NiftiReader.open(f)) {
          values(src);
        }
      }, "byte " + at + " of " + good.length);
      assertTrue(e.getMessage().contains(f.toString()) && e.getMessage().contains("gzip"), e.getMessage());
    }
  }

  @Test
  void bigEndianHeaderAndData() throws IOException {
    Header h = new Header().dims(2, 1, 2);
    h.order = ByteOrder.BIG_ENDIAN;
    h.datatype = 4;
    h.pixdim = new float[] {1, 0.75f, 1.25f, 2.5f, 0, 0, 0, 0};
    Path f = file("be.nii", h.file(shorts(ByteOrder.BIG_ENDIAN, 258, -2, 32767, -32768)));
    try (VolumeSource src = NiftiReader.open(f)) {
      assertSame(DType.INT16, src.dtype());
      assertArrayEquals(new int[] {2, 1, 2}, src.dims());
      assertArrayEquals(new double[] {0.75, 1.25, 2.5}, src.spacing());
      assertArrayEquals(shorts(ByteOrder.LITTLE_ENDIAN, 258, -2, 32767, -32768), VolumeFiles.readAll(src));
    }
  }

  @Test
  void bigEndianScaledFloat64() throws IOException {
    Header h = new Header().dims(2, 1, 1);
    h.order = ByteOrder.BIG_ENDIAN;
    h.datatype = 64;
    h.slope = 0.5f;
    h.inter = 1;
    ByteBuffer d = ByteBuffer.allocate(16).order(ByteOrder.BIG_ENDIAN).putDouble(3).putDouble(-4);
    Path f = file("bed.nii", h.file(d.array()));
    try (VolumeSource src = NiftiReader.open(f)) {
      assertSame(DType.FLOAT32, src.dtype());
      assertArrayEquals(new double[] {2.5, -1}, values(src));
    }
  }

  @Test
  void voxOffsetSkipsExtensions() throws IOException {
    Header h = new Header().dims(3, 1, 1);
    h.voxOffset = 400;
    byte[] content = h.file(new byte[] {7, 8, 9});
    Arrays.fill(content, 348, 400, (byte) 0x55);
    Path f = file("ext.nii", content);
    try (VolumeSource src = NiftiReader.open(f)) {
      assertArrayEquals(new byte[] {7, 8, 9}, VolumeFiles.readAll(src));
    }
  }

  @Test
  void acceptsFourAndFiveDimensionsOnlyWithSingletonExtras() throws IOException {
    Header h = new Header().dims(2, 1, 1, 1);
    Path f = file("d4.nii", h.file(new byte[] {1, 2}));
    try (VolumeSource src = NiftiReader.open(f)) {
      assertArrayEquals(new int[] {2, 1, 1}, src.dims());
    }
    Header t = new Header().dims(2, 1, 1, 3);
    Path g = file("t.nii", t.file(new byte[6]));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NiftiReader.open(g));
    assertTrue(e.getMessage().startsWith(g + ": dim[0] is 4 (dims 2,1,1,3)"), e.getMessage());
  }

  @Test
  void fourDimensionsAreTimestepsInFileOrder() throws IOException {
    Header t = new Header().dims(2, 1, 1, 3);
    Path g = file("t4.nii", t.file(new byte[] {1, 2, 3, 4, 5, 6}));
    try (FourDSource all = NiftiReader.openTimesteps(g)) {
      assertEquals(3, all.count());
      for (int i = 0; i < 3; i++) {
        try (VolumeSource s = all.next()) {
          assertArrayEquals(new int[] {2, 1, 1}, s.dims());
          assertEquals(g + ", timestep " + i, s.name());
          assertArrayEquals(new byte[] {(byte) (2 * i + 1), (byte) (2 * i + 2)}, VolumeFiles.readAll(s));
        }
      }
    }
    // one byte short of the third timestep: refused before any voxel is read
    Path shorter = file("t4s.nii", t.file(new byte[] {1, 2, 3, 4, 5}));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NiftiReader.openTimesteps(shorter));
    assertTrue(e.getMessage().contains("truncated: expected 6 bytes"), e.getMessage());
  }

  @Test
  void unsupportedDatatypeIsNamed() throws IOException {
    Header h = new Header().dims(1, 1, 1);
    h.datatype = 128;
    Path f = file("rgb.nii", h.file(new byte[3]));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NiftiReader.open(f));
    assertTrue(e.getMessage().startsWith(f + ": unsupported NIfTI datatype 128"), e.getMessage());
    h.datatype = 32;
    Path g = file("cplx.nii", h.file(new byte[8]));
    e = assertThrows(VolumeFormatException.class, () -> NiftiReader.open(g));
    assertTrue(e.getMessage().contains("unsupported NIfTI datatype 32"), e.getMessage());
  }

  @Test
  void badSizeofHdrAndMagic() throws IOException {
    Header h = new Header().dims(1, 1, 1);
    h.sizeofHdr = 1234;
    Path f = file("bad.nii", h.file(new byte[1]));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NiftiReader.open(f));
    assertEquals(f + ": not a NIfTI-1 file: sizeof_hdr is 1234, expected 348", e.getMessage());

    Header p = new Header().dims(1, 1, 1);
    p.magic = "ni1\0";
    Path g = file("pair.nii", p.file(new byte[1]));
    e = assertThrows(VolumeFormatException.class, () -> NiftiReader.open(g));
    assertTrue(e.getMessage().contains("'ni1'"), e.getMessage());
  }

  @Test
  void truncatedFilesNameTheFileAndTheCounts() throws IOException {
    Header h = new Header().dims(4, 4, 4);
    h.datatype = 4;
    byte[] full = h.file(new byte[128]);
    Path f = file("t.nii", Arrays.copyOf(full, full.length - 28));
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NiftiReader.open(f));
    assertEquals(f + ": truncated: expected 128 bytes of voxel data from byte 352, found 100", e.getMessage());

    Path g = file("t.nii.gz", gzip(Arrays.copyOf(full, full.length - 28)));
    try (VolumeSource src = NiftiReader.open(g)) {
      byte[] dst = new byte[128];
      src.readSlices(3, dst, 0);
      IOException e2 = assertThrows(IOException.class, () -> src.readSlices(1, dst, 96));
      assertEquals(g + ": truncated: expected 128 bytes of voxel data, found 100", e2.getMessage());
    }
  }

  /**
   * Voxel data longer than the dims and datatype give is refused (exit 1), naming the file, the size
   * the header gives and the size found: a byte inserted into the data would otherwise shift every
   * later voxel unseen (nibabel reads the first bytes and ignores the rest).
   */
  @Test
  void dataLongerThanTheHeaderSaysIsRefused() throws IOException {
    Header h = new Header().dims(4, 4, 4);
    h.datatype = 4;
    byte[] longer = h.file(new byte[129]);
    Path f = file("l.nii", longer);
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> NiftiReader.open(f));
    assertEquals(f + ": longer than its header says: expected 128 bytes of voxel data (dims and datatype) from byte 352,"
        + " found 129", e.getMessage());
    assertTrue(!(e instanceof BadContentException), "bad data, exit 1");

    Path g = file("l.nii.gz", gzip(longer));
    IOException e2 = assertThrows(IOException.class, () -> {
      try (VolumeSource src = NiftiReader.open(g)) {
        values(src);
      }
    });
    assertEquals(g + ": longer than its header says: the gzip data decompresses to 129 bytes, expected 128 bytes of"
        + " voxel data (the header's sizes and type)", e2.getMessage());
  }

  @Test
  void missingFileIsNamed() {
    Path f = dir.resolve("none.nii.gz");
    IOException e = assertThrows(IOException.class, () -> NiftiReader.open(f));
    assertTrue(e.getMessage().contains(f.toString()), e.getMessage());
  }

  @Test
  void readsTheMricronTemplate() throws IOException {
    Assumptions.assumeTrue(Files.exists(CH2BETTER), "mricron-data not installed");
    try (VolumeSource src = NiftiReader.open(CH2BETTER)) {
      assertArrayEquals(new int[] {301, 370, 316}, src.dims());
      assertSame(DType.UINT8, src.dtype());
      assertArrayEquals(new double[] {0.5, 0.5, 0.5}, src.spacing(), 1e-6);
      byte[] slice = new byte[(int) src.sliceBytes()];
      int min = 255;
      int max = 0;
      long sum = 0;
      for (int z = 0; z < 316; z++) {
        src.readSlices(1, slice, 0);
        for (byte b : slice) {
          int v = b & 0xff;
          min = Math.min(min, v);
          max = Math.max(max, v);
          sum += v;
        }
      }
      assertTrue(max > min + 100, "min " + min + " max " + max);
      assertTrue(sum > 0);
      assertThrows(IllegalArgumentException.class, () -> src.readSlices(1, slice, 0));
    }
  }
}
