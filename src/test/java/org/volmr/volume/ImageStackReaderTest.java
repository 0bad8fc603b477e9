package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.awt.image.BufferedImage;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.stream.Collectors;
import javax.imageio.ImageIO;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.CsvSource;
import org.volmr.testutil.TiffBytes;

/** Natural name order, what counts as a stack, slice-at-a-time reading and TIFF sample formats. */
class ImageStackReaderTest {
  @TempDir
  Path tmp;

  @Test
  void naturalOrderComparesDigitRunsByValue() {
    List<String> names = new ArrayList<>(List.of("slice10.png", "slice2.png", "slice1.png", "slice002.png", "Slice3.png",
        "slice1b.png", "slice1a.png", "a9z", "a10", "x"));
    names.sort(ImageStackReader.NATURAL_ORDER);
    assertEquals(List.of("Slice3.png", "a9z", "a10", "slice1.png", "slice1a.png", "slice1b.png", "slice002.png", "slice2.png",
        "slice10.png", "x"), names);
    // numbers longer than a long still compare by value
    assertTrue(ImageStackReader.NATURAL_ORDER.compare("s99999999999999999999", "s100000000000000000000") < 0);
  }

  @Test
  void tiffIsReadThroughTwelveMonkeys() {
    // its META-INF/services registration is found (the shaded jar keeps it: ServicesResourceTransformer)
    javax.imageio.ImageIO.scanForPlugins();
    String first = javax.imageio.ImageIO.getImageReadersByFormatName("tiff").next().getClass().getName();
    assertTrue(first.startsWith("com.twelvemonkeys.imageio.plugins.tiff."), first);
  }

  @Test
  void foldersAndGlobsAreStacksOtherNamesAreNot() throws Exception {
    assertTrue(ImageStackReader.isStack(tmp));
    assertTrue(ImageStackReader.isStack(tmp.resolve("s*.tif")));
    assertTrue(ImageStackReader.isStack(tmp.resolve("s??.png")));
    assertFalse(ImageStackReader.isStack(tmp.resolve("volume.raw")));
  }

  @Test
  void slicesAreListedInNaturalOrderSkippingHiddenFilesAndFolders() throws Exception {
    for (String n : List.of("s10.png", "s9.png", "s1.png", ".hidden.png")) {
      Files.writeString(tmp.resolve(n), "x");
    }
    Files.createDirectory(tmp.resolve("sub"));
    assertEquals(List.of("s1.png", "s9.png", "s10.png"), names(ImageStackReader.slices(tmp)));
    Files.writeString(tmp.resolve("t1.png"), "x");
    assertEquals(List.of("s1.png", "s9.png", "s10.png"), names(ImageStackReader.slices(tmp.resolve("s*.png"))));
  }

  @Test
  void readsOneSliceFilePerCallInStackOrder() throws Exception {
    for (int z = 0; z < 3; z++) {
      BufferedImage img = new BufferedImage(4, 2, BufferedImage.TYPE_USHORT_GRAY);
      for (int i = 0; i < 8; i++) {
        img.getRaster().setSample(i % 4, i / 4, 0, 1000 * z + i + 40000);
      }
      assertTrue(ImageIO.write(img, "png", tmp.resolve("z" + (z + 1) + ".png").toFile()));
    }
    try (VolumeSource src = ImageStackReader.open(tmp, new double[] {2, 2, 3})) {
      assertEquals(List.of(4, 2, 3), List.of(src.dims()[0], src.dims()[1], src.dims()[2]));
      assertEquals(DType.UINT16, src.dtype());
      byte[] b = new byte[3 * 16];
      src.readSlices(1, b, 0);
      src.readSlices(2, b, 16);
      for (int z = 0; z < 3; z++) {
        for (int i = 0; i < 8; i++) {
          assertEquals(1000 * z + i + 40000, DType.UINT16.get(b, z * 8 + i), 0, "voxel " + i + " of slice " + z);
        }
      }
    }
  }

  /**
   * TIFF slices written byte by byte: the SampleFormat tag decides how the stored bits read, as in
   * libtiff (absent: unsigned). The bytes F6 FF.. read -10 when signed and 246, 65526, 4294967286
   * when unsigned.
   */
  @ParameterizedTest(name = "{0} bits, SampleFormat {1}")
  @CsvSource({"8, 2, int8, -10, 127, -128", "8, 1, uint8, 246, 127, 128", "8, 0, uint8, 246, 127, 128",
      "16, 2, int16, -10, 32767, -32768", "16, 1, uint16, 65526, 32767, 32768",
      "32, 2, int32, -10, 2147483647, -2147483648", "32, 1, uint32, 4294967286, 2147483647, 2147483648"})
  void tiffSampleFormatSaysHowTheBitsRead(int bits, int sampleFormat, String dtype, long a, long b, long c) throws Exception {
    Path f = tmp.resolve("s" + bits + "-" + sampleFormat + ".tif");
    TiffBytes.write(f, 2, 2, bits, sampleFormat, TiffBytes.ints(bits, -10, 127, 0, 0));
    Files.write(f, patchLast(Files.readAllBytes(f), bits, -10, (1L << (bits - 1)) - 1, 0, 1L << (bits - 1)));
    try (VolumeSource src = ImageStackReader.open(f.toString(), List.of(f), null)) {
      assertEquals(DType.parse(dtype), src.dtype());
      byte[] v = new byte[4 * bits / 8];
      src.readSlices(1, v, 0);
      assertEquals(a, (long) src.dtype().get(v, 0));
      assertEquals(b, (long) src.dtype().get(v, 1));
      assertEquals(0, (long) src.dtype().get(v, 2));
      assertEquals(c, (long) src.dtype().get(v, 3));
    }
  }

  @Test
  void tiffFloatSamplesReadAsFloat32IncludingHalfFloats() throws Exception {
    Path f = tmp.resolve("f32.tif");
    java.nio.ByteBuffer b = java.nio.ByteBuffer.allocate(16).order(java.nio.ByteOrder.LITTLE_ENDIAN);
    b.putFloat(-2.5f).putFloat(1e-3f).putFloat(3e38f).putFloat(0f);
    TiffBytes.write(f, 2, 2, 32, TiffBytes.FLOAT, b.array());
    Path h = tmp.resolve("f16.tif");
    // IEEE half: -2.5 is C100, 1.5 is 3E00, 65504 (the largest) is 7BFF
    TiffBytes.write(h, 2, 2, 16, TiffBytes.FLOAT, TiffBytes.ints(16, 0xC100, 0x3E00, 0x7BFF, 0));
    float[][] want = {{-2.5f, 1e-3f, 3e38f, 0f}, {-2.5f, 1.5f, 65504f, 0f}};
    Path[] files = {f, h};
    for (int k = 0; k < 2; k++) {
      try (VolumeSource src = ImageStackReader.open(files[k].toString(), List.of(files[k]), null)) {
        assertEquals(DType.FLOAT32, src.dtype());
        byte[] v = new byte[16];
        src.readSlices(1, v, 0);
        for (int i = 0; i < 4; i++) {
          assertEquals(want[k][i], (float) DType.FLOAT32.get(v, i), files[k] + " sample " + i);
        }
      }
    }
  }

  @ParameterizedTest(name = "{0} bits, SampleFormat {1}")
  @CsvSource({"8, 3, sample format and bit depth", "64, 3, convert it to 32-bit float", "8, 4, samples of format",
      "1, 1, 1-bit samples (a bilevel image)", "4, 1, 4-bit samples (packed greyscale)"})
  void tiffLayoutsWithoutAVoxelTypeAreRefusedSayingWhy(int bits, int sampleFormat, String why) throws Exception {
    Path f = tmp.resolve("bad" + bits + "-" + sampleFormat + ".tif");
    TiffBytes.write(f, 8, 2, bits, sampleFormat, new byte[Math.max(2, 16 * bits / 8)]);
    IllegalArgumentException e = org.junit.jupiter.api.Assertions.assertThrows(IllegalArgumentException.class,
        () -> ImageStackReader.open(f.toString(), List.of(f), null).close());
    assertTrue(e.getMessage().startsWith(f + ": ") && e.getMessage().contains(why), e.getMessage());
    assertFalse(e.getMessage().contains("palette"), e.getMessage());
  }

  @Test
  void aOneBitPngIsNotCalledAPalette() throws Exception {
    BufferedImage img = new BufferedImage(8, 2, BufferedImage.TYPE_BYTE_BINARY);
    img.getRaster().setSample(1, 1, 0, 1);
    Path f = tmp.resolve("bilevel.png");
    assertTrue(ImageIO.write(img, "png", f.toFile()));
    IllegalArgumentException e = org.junit.jupiter.api.Assertions.assertThrows(IllegalArgumentException.class,
        () -> ImageStackReader.open(f.toString(), List.of(f), null).close());
    assertTrue(e.getMessage().contains("1-bit samples") && e.getMessage().contains("convert it to 8-bit greyscale"),
        e.getMessage());
    assertFalse(e.getMessage().contains("palette"), e.getMessage());
  }

  /** Replaces the last four samples of a TIFF written by {@link TiffBytes} with {@code v}. */
  private static byte[] patchLast(byte[] tiff, int bits, long... v) {
    byte[] s = TiffBytes.ints(bits, v);
    System.arraycopy(s, 0, tiff, tiff.length - s.length, s.length);
    return tiff;
  }

  private static List<String> names(List<Path> files) {
    return files.stream().map(p -> p.getFileName().toString()).collect(Collectors.toList());
  }
}
