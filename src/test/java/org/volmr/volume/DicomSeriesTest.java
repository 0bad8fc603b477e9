package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;
import java.util.Random;
import java.util.function.Consumer;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * DICOM series: series the test writes with known geometry (shuffled names, oblique orientation,
 * a missing slice, two series, gantry tilt, MONOCHROME1, signed and rescaled pixels) and the real
 * files of the pydicom and nibabel wheels ({@link DicomTestData}).
 */
class DicomSeriesTest {
  static final int COLS = 5;
  static final int ROWS = 4;
  static final double A = Math.toRadians(30);
  /** An oblique orientation: rows turned 30 degrees in the axial plane, columns head to foot. */
  static final double[] IOP = {Math.cos(A), Math.sin(A), 0, 0, 0, -1};
  static final double[] NORMAL = DicomSeries.normal(IOP);
  static final double[] ORIGIN = {-10.5, 20.25, 3};

  @TempDir
  Path tmp;

  static int value(int x, int y, int z) {
    return x + 10 * y + 100 * z;
  }

  static double[] at(double k, double across) {
    double[] c = {IOP[3], IOP[4], IOP[5]};
    return new double[] {ORIGIN[0] + k * NORMAL[0] + across * c[0], ORIGIN[1] + k * NORMAL[1] + across * c[1],
        ORIGIN[2] + k * NORMAL[2] + across * c[2]};
  }

  /** Writes one 16-bit slice with position {@code ipp}; {@code extra} adds or overrides elements first. */
  static void slice(Path f, String uid, int seriesNumber, int instance, double[] ipp, short[] px,
      Consumer<DicomTestWriter> extra) throws IOException {
    DicomTestWriter w = new DicomTestWriter();
    w.str(0x00080016, "UI", "1.2.840.10008.5.1.4.1.1.2").str(0x00080060, "CS", "CT").str(0x0008103E, "LO", "test series")
        .str(0x0020000E, "UI", uid).str(0x00200011, "IS", "" + seriesNumber).str(0x00200013, "IS", "" + instance)
        .ds(0x00200032, ipp).ds(0x00200037, IOP).ds(0x00280030, 0.5, 0.7).us(0x00280002, 1);
    extra.accept(w);
    w.us(0x00280010, ROWS).us(0x00280011, COLS);
    w.pixels16(px);
    w.write(f, DicomParser.EXPLICIT_LE);
  }

  static short[] pixels(int z) {
    short[] px = new short[ROWS * COLS];
    for (int y = 0; y < ROWS; y++) {
      for (int x = 0; x < COLS; x++) {
        px[y * COLS + x] = (short) value(x, y, z);
      }
    }
    return px;
  }

  static Consumer<DicomTestWriter> plain() {
    return w -> w.str(0x00280004, "CS", "MONOCHROME2").us(0x00280100, 16).us(0x00280101, 16).us(0x00280102, 15)
        .us(0x00280103, 0);
  }

  /**
   * Writes {@code n} slices spaced 2.5 mm along the normal (positions {@code k} in {@code ks}), under
   * shuffled names, with InstanceNumber running against the positions.
   */
  static List<Path> series(Path dir, String uid, int number, double[] ks, double across, Consumer<DicomTestWriter> extra)
      throws IOException {
    List<Integer> names = new ArrayList<>();
    for (int i = 0; i < ks.length; i++) {
      names.add(i);
    }
    Collections.shuffle(names, new Random(7 + number));
    List<Path> files = new ArrayList<>();
    for (int i = 0; i < ks.length; i++) {
      Path f = dir.resolve("sub" + (i % 2)).resolve("IM" + uid.hashCode() % 100 + "_" + names.get(i));
      slice(f, uid, number, ks.length - i, at(2.5 * ks[i], across * ks[i]), pixels(i), extra);
      files.add(f);
    }
    return files;
  }

  static byte[] readAll(VolumeSource s) throws IOException {
    int[] d = s.dims();
    byte[] b = new byte[(int) (s.sliceBytes() * d[2])];
    for (int z = 0; z < d[2]; z++) {
      s.readSlices(1, b, (int) (z * s.sliceBytes()));
    }
    return b;
  }

  static double voxel(VolumeSource s, byte[] all, int x, int y, int z) {
    int[] d = s.dims();
    return s.dtype().get(all, (z * d[1] + y) * d[0] + x);
  }

  @Test
  void shuffledNamesObliqueSlicesAreOrderedAlongTheNormalWithSpacingFromPositions() throws IOException {
    // positions out of file-name and InstanceNumber order: slice i of the writer lies at k = ks[i]
    double[] ks = {3, 0, 5, 1, 4, 2};
    series(tmp, "1.2.3.1", 1, ks, 0, plain());
    try (DicomSource s = DicomSeries.open(List.of(tmp), null)) {
      assertArrayEquals(new int[] {COLS, ROWS, 6}, s.dims());
      assertArrayEquals(new double[] {0.7, 0.5, 2.5}, s.spacing(), 1e-9);
      assertEquals(DType.UINT16, s.dtype());
      byte[] all = readAll(s);
      for (int z = 0; z < 6; z++) {
        int written = -1;
        for (int i = 0; i < ks.length; i++) {
          if (ks[i] == z) {
            written = i;
          }
        }
        assertEquals(value(3, 2, written), voxel(s, all, 3, 2, z), "slice " + z);
      }
      PatientGeometry g = s.geometry();
      assertArrayEquals(new double[] {IOP[0], IOP[1], IOP[2]}, g.axis(0), 1e-9);
      assertArrayEquals(new double[] {IOP[3], IOP[4], IOP[5]}, g.axis(1), 1e-9);
      assertArrayEquals(NORMAL, g.axis(2), 1e-9);
      assertArrayEquals(ORIGIN, g.origin(), 1e-6);
      assertTrue(s.summary().contains("6 slices of 5x4, spacing 0.700000 x 0.500000 x 2.50000 mm"), s.summary());
    }
  }

  @Test
  void aMissingSliceIsRefusedNamingTheTwoSlicesAndTheGap() throws IOException {
    List<Path> f = series(tmp, "1.2.3.2", 1, new double[] {0, 1, 3, 4}, 0, plain());
    BadContentException e = assertThrows(BadContentException.class, () -> DicomSeries.open(List.of(tmp), null));
    assertTrue(e.getMessage().contains("slices " + f.get(1).getFileName() + " and " + f.get(2).getFileName() + " are 5.000 mm "
        + "apart where the series' slices are 2.500 mm apart"), e.getMessage());
  }

  @Test
  void unevenGapsWithinTheToleranceImport() throws IOException {
    // 1% of 2.5 mm is 0.025 mm: gaps of 2.49 and 2.51 pass
    series(tmp, "1.2.3.3", 1, new double[] {0, 1, 2.004 - 1e-9, 3}, 0, plain());
    try (DicomSource s = DicomSeries.open(List.of(tmp), null)) {
      assertEquals(4, s.dims()[2]);
      assertEquals(2.5, s.spacing()[2], 1e-9);
    }
  }

  @Test
  void gantryTiltIsRefusedWithItsAngle() throws IOException {
    List<Path> f = series(tmp, "1.2.3.4", 1, new double[] {0, 1, 2}, 0.5, plain());
    BadContentException e = assertThrows(BadContentException.class, () -> DicomSeries.open(List.of(tmp), null));
    // 0.5 mm across per 2.5 mm along: atan(0.2) = 11.3 degrees
    assertTrue(e.getMessage().contains("slices " + f.get(0).getFileName() + " and " + f.get(1).getFileName()
        + " are offset 11.3 degrees from the slice normal (gantry tilt)"), e.getMessage());
  }

  @Test
  void twoSeriesInOneFolderAreListedAndNoneImportedUntilOneIsPicked() throws IOException {
    series(tmp, "1.2.3.10", 4, new double[] {0, 1, 2}, 0, plain());
    series(tmp, "1.2.3.20", 9, new double[] {0, 1, 2, 3, 4}, 0, plain());
    DicomSeries.SeveralSeries e = assertThrows(DicomSeries.SeveralSeries.class, () -> DicomSeries.open(List.of(tmp), null));
    assertTrue(e.getMessage().contains("holds 2 series; pick one with --series N or --series UID: 1) 1.2.3.10 CT 'test series', "
        + "3 slices of 5x4; 2) 1.2.3.20 CT 'test series', 5 slices of 5x4"), e.getMessage());
    try (DicomSource s = DicomSeries.open(List.of(tmp), "2")) {
      assertEquals(5, s.dims()[2]);
    }
    try (DicomSource s = DicomSeries.open(List.of(tmp), "1.2.3.10")) {
      assertEquals(3, s.dims()[2]);
    }
    IllegalArgumentException bad = assertThrows(IllegalArgumentException.class, () -> DicomSeries.open(List.of(tmp), "3"));
    assertTrue(bad.getMessage().startsWith("--series 3: no such series in " + tmp), bad.getMessage());
  }

  @Test
  void monochrome1IsInvertedWithinBitsStored() throws IOException {
    series(tmp, "1.2.3.5", 1, new double[] {0, 1}, 0, w -> w.str(0x00280004, "CS", "MONOCHROME1").us(0x00280100, 16)
        .us(0x00280101, 12).us(0x00280102, 11).us(0x00280103, 0));
    try (DicomSource s = DicomSeries.open(List.of(tmp), null)) {
      byte[] all = readAll(s);
      assertEquals(DType.UINT16, s.dtype());
      assertEquals(4095 - value(4, 3, 1), voxel(s, all, 4, 3, 1));
    }
  }

  @Test
  void signedPixelsAreSignExtendedFromBitsStored() throws IOException {
    // 12-bit signed samples with garbage in the 4 unused high bits: 0xF800 | 0x0FFF reads as -1
    DicomTestWriter w = new DicomTestWriter();
    short[] px = new short[ROWS * COLS];
    px[0] = (short) 0xAFFF;
    px[1] = (short) 0x0800;
    px[2] = (short) 0x07FF;
    w.str(0x0020000E, "UI", "1.2.3.6").ds(0x00200032, ORIGIN).ds(0x00200037, IOP).str(0x00280004, "CS", "MONOCHROME2")
        .us(0x00280010, ROWS).us(0x00280011, COLS).us(0x00280100, 16).us(0x00280101, 12).us(0x00280102, 11)
        .us(0x00280103, 1).pixels16(px);
    w.write(tmp.resolve("s.dcm"), DicomParser.EXPLICIT_LE);
    try (DicomSource s = DicomSeries.open(List.of(tmp.resolve("s.dcm")), null)) {
      byte[] all = readAll(s);
      assertEquals(DType.INT16, s.dtype());
      assertEquals(-1, voxel(s, all, 0, 0, 0));
      assertEquals(-2048, voxel(s, all, 1, 0, 0));
      assertEquals(2047, voxel(s, all, 2, 0, 0));
    }
  }

  @Test
  void rescaleGivesInt16WhereExactAndFloat32Otherwise() throws IOException {
    Path hu = tmp.resolve("hu");
    series(hu, "1.2.3.7", 1, new double[] {0, 1}, 0, w -> {
      plain().accept(w);
      w.ds(0x00281052, -1024).ds(0x00281053, 1);
    });
    try (DicomSource s = DicomSeries.open(List.of(hu), null)) {
      // 16 stored bits minus 1024 could leave int16; the values themselves (a first pass) fit
      assertEquals(DType.INT16, s.dtype());
      assertEquals(value(2, 1, 1) - 1024, voxel(s, readAll(s), 2, 1, 1));
    }
    Path frac = tmp.resolve("frac");
    series(frac, "1.2.3.8", 1, new double[] {0, 1}, 0, w -> {
      plain().accept(w);
      w.ds(0x00281052, 0.25).ds(0x00281053, 0.5);
    });
    try (DicomSource s = DicomSeries.open(List.of(frac), null)) {
      assertEquals(DType.FLOAT32, s.dtype());
      assertEquals(value(2, 1, 1) * 0.5 + 0.25, voxel(s, readAll(s), 2, 1, 1));
    }
  }

  @Test
  void aSliceWithAnotherSizeIsRefusedNamingIt() throws IOException {
    List<Path> f = series(tmp, "1.2.3.9", 1, new double[] {0, 1, 2}, 0, plain());
    DicomTestWriter w = new DicomTestWriter();
    w.str(0x0020000E, "UI", "1.2.3.9").ds(0x00200032, at(7.5, 0)).ds(0x00200037, IOP);
    plain().accept(w);
    w.us(0x00280010, ROWS + 1).us(0x00280011, COLS).pixels16(new short[(ROWS + 1) * COLS]);
    w.write(tmp.resolve("zz-odd"), DicomParser.EXPLICIT_LE);
    BadContentException e = assertThrows(BadContentException.class, () -> DicomSeries.open(List.of(tmp), null));
    assertTrue(e.getMessage().contains("zz-odd: is 5x5") && e.getMessage().contains("must agree"), e.getMessage());
    assertFalse(f.isEmpty());
  }

  @Test
  void jpegBaselineGreyscaleDecodesAsTheJdkDecodesIt() throws IOException {
    int w = 24;
    int h = 16;
    java.awt.image.BufferedImage img = new java.awt.image.BufferedImage(w, h, java.awt.image.BufferedImage.TYPE_BYTE_GRAY);
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < w; x++) {
        img.getRaster().setSample(x, y, 0, (x * 10 + y * 3) % 256);
      }
    }
    java.io.ByteArrayOutputStream jpg = new java.io.ByteArrayOutputStream();
    assertTrue(javax.imageio.ImageIO.write(img, "jpeg", jpg));
    java.awt.image.Raster back = javax.imageio.ImageIO.read(new java.io.ByteArrayInputStream(jpg.toByteArray())).getRaster();
    Path f = tmp.resolve("jpeg.dcm");
    new DicomTestWriter().str(0x0020000E, "UI", "1.2.3.11").str(0x00280004, "CS", "MONOCHROME2").us(0x00280010, h)
        .us(0x00280011, w).us(0x00280100, 8).us(0x00280101, 8).us(0x00280102, 7).us(0x00280103, 0)
        .encapsulated(jpg.toByteArray()).write(f, DicomPixels.JPEG_BASELINE);
    try (DicomSource s = DicomSeries.open(List.of(f), null)) {
      assertEquals(DType.UINT8, s.dtype());
      byte[] all = readAll(s);
      int differ = 0;
      for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++) {
          assertEquals(back.getSample(x, y, 0), voxel(s, all, x, y, 0), x + "," + y);
          differ += back.getSample(x, y, 0) != (x * 10 + y * 3) % 256 ? 1 : 0;
        }
      }
      assertTrue(differ > 0, "lossy JPEG: the check compares with the decoder, not the written values");
    }
  }

  @Test
  void enhancedMultiFrameFramesAreSortedByTheirPerFramePositionsWithPerFrameRescale() throws IOException {
    // frame f lies at k = ks[f] along the normal, with intercept 10 * f; shared orientation and spacing
    double[] ks = {2, 0, 3, 1};
    List<DicomTestWriter> perFrame = new ArrayList<>();
    short[] px = new short[ks.length * ROWS * COLS];
    for (int f = 0; f < ks.length; f++) {
      perFrame.add(new DicomTestWriter(true).seq(0x00209113, List.of(new DicomTestWriter(true).ds(0x00200032, at(1.25 * ks[f], 0))))
          .seq(0x00289145, List.of(new DicomTestWriter(true).ds(0x00281052, 10 * f).ds(0x00281053, 1))));
      System.arraycopy(pixels(f), 0, px, f * ROWS * COLS, ROWS * COLS);
    }
    DicomTestWriter shared = new DicomTestWriter(true).seq(0x00209116, List.of(new DicomTestWriter(true).ds(0x00200037, IOP)))
        .seq(0x00289110, List.of(new DicomTestWriter(true).ds(0x00280030, 0.5, 0.7)));
    DicomTestWriter w = new DicomTestWriter(true); // implicit VR: the sequences are known by their tags
    w.str(0x00080060, "CS", "MR").str(0x0020000E, "UI", "1.2.3.12").str(0x00280004, "CS", "MONOCHROME2")
        .str(0x00280008, "IS", "" + ks.length).us(0x00280010, ROWS).us(0x00280011, COLS).us(0x00280100, 16)
        .us(0x00280101, 16).us(0x00280102, 15).us(0x00280103, 0).seq(0x52009229, List.of(shared))
        .seq(0x52009230, perFrame).pixels16(px);
    Path f = tmp.resolve("enhanced.dcm");
    w.write(f, DicomParser.IMPLICIT_LE);
    try (DicomSource s = DicomSeries.open(List.of(f), null)) {
      assertArrayEquals(new int[] {COLS, ROWS, 4}, s.dims());
      assertArrayEquals(new double[] {0.7, 0.5, 1.25}, s.spacing(), 1e-6); // decimal strings of 10 digits
      assertEquals(DType.INT16, s.dtype());
      byte[] all = readAll(s);
      int[] frameAt = {1, 3, 0, 2}; // the frame whose k is z
      for (int z = 0; z < 4; z++) {
        assertEquals(value(1, 2, frameAt[z]) + 10 * frameAt[z], voxel(s, all, 1, 2, z), "z " + z);
      }
      assertArrayEquals(ORIGIN, s.geometry().origin(), 1e-6);
    }
  }

  @Test
  void moreFramesThanThePixelDataHoldIsBadDataFoundBeforeAnySliceIsMade() throws IOException {
    Path f = tmp.resolve("frames.dcm");
    DicomTestWriter w = new DicomTestWriter().str(0x0020000E, "UI", "1.2.3.14").ds(0x00200032, ORIGIN).ds(0x00200037, IOP)
        .str(0x00180088, "DS", "1").str(0x00280008, "IS", "100000000");
    plain().accept(w);
    w.us(0x00280010, ROWS).us(0x00280011, COLS).pixels16(pixels(0)).write(f, DicomParser.EXPLICIT_LE);
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> DicomSeries.open(List.of(f), null));
    assertFalse(e instanceof BadContentException);
    assertTrue(e.getMessage().contains("NumberOfFrames is 100000000 but the pixel data hold 40 bytes, 4000000000 needed"),
        e.getMessage());
  }

  @Test
  void volumeSourcesOpensADicomFolder() throws IOException {
    series(tmp, "1.2.3.13", 1, new double[] {0, 1, 2}, 0, plain());
    try (VolumeSource s = VolumeSources.open(tmp, null, null, null)) {
      assertTrue(s instanceof DicomSource);
      assertArrayEquals(new int[] {COLS, ROWS, 3}, s.dims());
    }
  }

  @Test
  void rtDoseFramesArePlacedByTheGridFrameOffsetVectorAlikeInEverySyntax() throws IOException {
    byte[] base = null;
    for (String n : new String[] {"rtdose.dcm", "rtdose_expb.dcm", "rtdose_rle.dcm"}) {
      try (DicomSource s = DicomSeries.open(List.of(DicomTestData.pydicom(n)), null)) {
        assertArrayEquals(new int[] {10, 10, 15}, s.dims(), n);
        assertArrayEquals(new double[] {10, 10, 5}, s.spacing(), 1e-9, n);
        assertEquals(DType.UINT32, s.dtype(), n);
        byte[] all = readAll(s);
        if (base == null) {
          base = all;
          assertEquals(978000, voxel(s, all, 5, 5, 0)); // pydicom: pixel_array[0, 5, 5]
        } else {
          // 32-bit samples: four RLE segments per frame, one fragment per frame; big-endian words
          assertArrayEquals(base, all, n);
        }
      }
    }
  }

  // ---- real files: the pydicom and nibabel wheels ----

  @Test
  void mrSmallDecodesAlikeInEveryUncompressedSyntaxAndRle() throws IOException {
    byte[] base = null;
    for (String n : new String[] {"MR_small.dcm", "MR_small_implicit.dcm", "MR_small_bigendian.dcm", "MR_small_expb.dcm",
        "MR_small_RLE.dcm"}) {
      try (DicomSource s = DicomSeries.open(List.of(DicomTestData.pydicom(n)), null)) {
        assertArrayEquals(new int[] {64, 64, 1}, s.dims(), n);
        assertEquals(DType.INT16, s.dtype(), n);
        byte[] all = readAll(s);
        // pydicom's pixel_array[32, 32] and [5, 50] (row, column)
        assertEquals(182, voxel(s, all, 32, 32, 0), n);
        assertEquals(555, voxel(s, all, 50, 5, 0), n);
        if (base == null) {
          base = all;
        } else {
          assertArrayEquals(base, all, n);
        }
      }
    }
  }

  @Test
  void ctSmallIsInHounsfieldUnitsAsInt16() throws IOException {
    try (DicomSource s = DicomSeries.open(List.of(DicomTestData.pydicom("CT_small.dcm")), null)) {
      assertEquals(DType.INT16, s.dtype());
      assertArrayEquals(new double[] {0.661468, 0.661468, 5}, s.spacing(), 1e-6);
      byte[] all = readAll(s);
      // pydicom: pixel_array[64, 64] = 1928 and [10, 100] = 1227, RescaleIntercept -1024
      assertEquals(1928 - 1024, voxel(s, all, 64, 64, 0));
      assertEquals(1227 - 1024, voxel(s, all, 100, 10, 0));
      assertArrayEquals(new double[] {-158.135803, -179.035797, -75.699997}, s.geometry().origin(), 1e-6);
    }
  }

  @Test
  void deflatedFileDecodes() throws IOException {
    try (DicomSource s = DicomSeries.open(List.of(DicomTestData.pydicom("image_dfl.dcm")), null)) {
      assertEquals(DType.UINT8, s.dtype());
      byte[] all = readAll(s);
      assertEquals(65, voxel(s, all, 256, 256, 0));
      assertEquals(70, voxel(s, all, 300, 100, 0));
      long sum = 0;
      for (byte b : all) {
        sum += b & 0xff;
      }
      assertEquals(33322688, sum); // pydicom's pixel_array.sum()
    }
  }

  /** The sum of a decoded volume's values and of their squares modulo 1000000007. */
  static long[] sums(VolumeSource s, byte[] all) {
    long sum = 0;
    long squares = 0;
    int n = all.length / s.dtype().bytes();
    for (int i = 0; i < n; i++) {
      long v = (long) s.dtype().get(all, i);
      sum += v;
      squares = (squares + v * v) % 1_000_000_007L;
    }
    return new long[] {sum, squares};
  }

  @Test
  void losslessJpegDecodesAsLibjpegDoes() throws IOException {
    // pydicom-data's 16-bit NM image and 8-bit ultrasound image in JPEG lossless (process 14, first-order
    // prediction); the sums are those of pydicom's pixel_array decoded by libjpeg (pylibjpeg-libjpeg 2.5.0)
    try (DicomSource s = DicomSeries.open(List.of(DicomTestData.pydicomData("JPEG-LL.dcm")), null)) {
      assertArrayEquals(new int[] {256, 1024, 1}, s.dims());
      assertEquals(DType.INT16, s.dtype());
      byte[] all = readAll(s);
      assertEquals(227, voxel(s, all, 140, 420, 0));
      assertArrayEquals(new long[] {3596452, 175760492}, sums(s, all));
    }
    try (DicomSource s = DicomSeries.open(List.of(DicomTestData.pydicomData("JPGLosslessP14SV1_1s_1f_8b.dcm")), null)) {
      assertEquals(DType.UINT8, s.dtype());
      assertArrayEquals(new int[] {1024, 768, 1}, s.dims());
      assertArrayEquals(new long[] {13572107, 521342842}, sums(s, readAll(s)));
    }
  }

  @Test
  void corruptLosslessJpegDataAreBadDataNeverAnotherFault() throws IOException {
    byte[] good = Files.readAllBytes(DicomTestData.pydicomData("JPEG-LL.dcm"));
    Random r = new Random(20261224);
    int refused = 0;
    for (int c = 0; c < 60; c++) {
      byte[] b = c % 3 == 0 ? java.util.Arrays.copyOf(good, good.length - 1 - r.nextInt(good.length / 2)) : good.clone();
      if (c % 3 != 0) {
        for (int k = 0; k < 1 + r.nextInt(8); k++) {
          // bytes of the compressed stream, past the header
          b[good.length - 1 - r.nextInt(good.length - 2000)] = (byte) r.nextInt(256);
        }
      }
      Path f = tmp.resolve("ll-" + c + ".dcm");
      Files.write(f, b);
      try (DicomSource s = DicomSeries.open(List.of(f), null)) {
        readAll(s);
      } catch (VolumeFormatException e) {
        assertTrue(e.getMessage().startsWith(f.toString()), e.getMessage());
        refused++;
      }
    }
    assertTrue(refused > 0, "no mutation was caught");
  }

  @Test
  void anEnhancedImageWithoutFramePositionsIsRefusedNamingIt() {
    // pydicom-data's emri_small: 10 MR frames with neither per-frame nor shared plane positions
    Path f = DicomTestData.pydicomData("emri_small.dcm");
    BadContentException e = assertThrows(BadContentException.class, () -> DicomSeries.open(List.of(f), null));
    assertTrue(e.getMessage().startsWith(f + ": has no ImagePositionPatient (0020,0032)"), e.getMessage());
  }

  @Test
  void compressedSyntaxesNotDecodedAreRefusedNamingTheSyntax() {
    String[][] cases = {{"MR_small_jpeg_ls_lossless.dcm", "JPEG-LS lossless (1.2.840.10008.1.2.4.80)"},
        {"MR_small_jp2klossless.dcm", "JPEG 2000 lossless (1.2.840.10008.1.2.4.90)"},
        {"JPEG-lossy.dcm", "JPEG extended (1.2.840.10008.1.2.4.51) with 16-bit samples"}};
    for (String[] c : cases) {
      Path f = DicomTestData.pydicom(c[0]);
      BadContentException e = assertThrows(BadContentException.class, () -> DicomSeries.open(List.of(f), null));
      assertTrue(e.getMessage().startsWith(f + ": transfer syntax " + c[1] + " is not decoded"), e.getMessage());
    }
  }

  @Test
  void bytesInsertedIntoThePixelDataAreBadDataWhileTrailingPaddingReads(@TempDir Path tmp) throws IOException {
    Path f = tmp.resolve("one.dcm");
    slice(f, "1.2.3.77", 1, 1, at(0, 0), pixels(0), plain());
    byte[] b = java.nio.file.Files.readAllBytes(f);
    int pixels = b.length - 2 * ROWS * COLS;
    // 12 bytes inserted inside the pixel data: the element's length is unchanged, so the data shift and 12 bytes trail
    int mid = pixels + ROWS * COLS;
    byte[] ins = new byte[b.length + 12];
    System.arraycopy(b, 0, ins, 0, mid);
    java.util.Arrays.fill(ins, mid, mid + 12, (byte) 0x41);
    System.arraycopy(b, mid, ins, mid + 12, b.length - mid);
    Path bad = tmp.resolve("inserted.dcm");
    java.nio.file.Files.write(bad, ins);
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> DicomSeries.open(List.of(bad), null));
    assertFalse(e instanceof BadContentException, "bad data, exit 1");
    assertTrue(e.getMessage().startsWith(bad + ": "), e.getMessage());
    // trailing padding (FFFC,FFFC), an element after the pixel data, reads as the file without it
    byte[] pad = {(byte) 0xFC, (byte) 0xFF, (byte) 0xFC, (byte) 0xFF, 'O', 'B', 0, 0, 4, 0, 0, 0, 0, 0, 0, 0};
    byte[] padded = java.util.Arrays.copyOf(b, b.length + pad.length);
    System.arraycopy(pad, 0, padded, b.length, pad.length);
    Path ok = tmp.resolve("padded.dcm");
    java.nio.file.Files.write(ok, padded);
    try (VolumeSource a = DicomSeries.open(List.of(f), null); VolumeSource c = DicomSeries.open(List.of(ok), null)) {
      assertArrayEquals(readAll(a), readAll(c));
    }
  }

  @Test
  void aTruncatedFileIsBadData() {
    Path f = DicomTestData.pydicom("MR_truncated.dcm");
    VolumeFormatException e = assertThrows(VolumeFormatException.class, () -> DicomSeries.open(List.of(f), null));
    assertFalse(e instanceof BadContentException);
    assertTrue(e.getMessage().startsWith(f + ": truncated DICOM file: the pixel data needs 8192 bytes"), e.getMessage());
  }

  @Test
  void colourAndNonImageObjectsAreSkippedAndCounted() throws IOException {
    for (String n : new String[] {"MR_small.dcm", "test-SR.dcm", "waveform_ecg.dcm", "SC_rgb_small_odd.dcm"}) {
      Files.copy(DicomTestData.pydicom(n), tmp.resolve(n));
    }
    Files.writeString(tmp.resolve("notes.txt"), "not DICOM");
    try (DicomSource s = DicomSeries.open(List.of(tmp), null)) {
      assertArrayEquals(new int[] {64, 64, 1}, s.dims());
      assertTrue(s.summary().endsWith("skipped 1 colour image, 2 non-image objects (reports, waveforms, presentation states, "
          + "segmentations), 1 file that is not DICOM"), s.summary());
    }
  }

  @Test
  void dicomdirListsItsSeriesAndImportsThePickedCtSeries() throws IOException {
    Path dir = DicomTestData.pydicom("dicomdirtests/DICOMDIR");
    DicomSeries.SeveralSeries e = assertThrows(DicomSeries.SeveralSeries.class, () -> DicomSeries.open(List.of(dir), null));
    assertEquals(13, e.lines().size());
    assertTrue(e.lines().contains("12) 1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.6 CT 'SmartScore - Gated 0.5 sec', "
        + "5 slices of 16x16"), e.lines().toString());
    try (DicomSource s = DicomSeries.open(List.of(dir), "1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.6")) {
      assertArrayEquals(new int[] {16, 16, 5}, s.dims());
      assertArrayEquals(new double[] {0.488281, 0.488281, 2.5}, s.spacing(), 1e-6);
      assertEquals(DType.INT16, s.dtype());
    }
  }

  @Test
  void siemensSlicesFromNibabelImportWithTheirSpacing() throws IOException {
    Path a = DicomTestData.nibabel("tests/data/0.dcm");
    Path b = DicomTestData.nibabel("tests/data/1.dcm");
    try (DicomSource s = DicomSeries.open(List.of(b, a), null)) {
      assertArrayEquals(new int[] {256, 256, 2}, s.dims());
      assertEquals(3 * 0.999986, s.spacing()[2], 1e-4); // 3 mm in z along a normal 0.3 degrees off it
      assertArrayEquals(new double[] {-805.0, -825.019119, -75.097641}, s.geometry().origin(), 1e-6);
    }
  }

  @Test
  void enhancedMrFramesArePlacedByTheirPerFrameFunctionalGroups() throws IOException {
    Path gz = DicomTestData.nibabel("nicom/tests/data/philips_mprage.dcm.gz");
    Path f = tmp.resolve("philips.dcm");
    try (var in = new java.util.zip.GZIPInputStream(Files.newInputStream(gz))) {
      Files.copy(in, f);
    }
    try (DicomSource s = DicomSeries.open(List.of(f), null)) {
      assertArrayEquals(new int[] {256, 256, 176}, s.dims());
      assertEquals(1.0, s.spacing()[2], 1e-3);
      assertEquals(DType.FLOAT32, s.dtype()); // RescaleSlope 2.1079... per frame
      // row and column cosines of the frames give a normal along -x; frame 1 lies 1 mm along it from frame 0
      double[] n = s.geometry().axis(2);
      assertTrue(n[0] < -0.99, java.util.Arrays.toString(n));
      assertArrayEquals(new double[] {92.7090416119899, -125.12766968458, 136.495256863534}, s.geometry().origin(), 1e-9);
    }
  }

  @Test
  void realMonochrome1ComputedRadiographIsInvertedThenRescaled() throws IOException {
    try (DicomSource s = DicomSeries.open(List.of(DicomTestData.pydicom("dicomdirtests/77654033/CR1/6154")), null)) {
      assertEquals(DType.FLOAT32, s.dtype());
      // stored 2515 of 12 bits at row 8, column 8; slope 0.684, intercept 200
      assertEquals((float) ((4095 - 2515) * 0.684 + 200), voxel(s, readAll(s), 8, 8, 0), 1e-3);
    }
  }
}
