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

/** Natural name order, what counts as a stack, and slice-at-a-time reading. */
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

  private static List<String> names(List<Path> files) {
    return files.stream().map(p -> p.getFileName().toString()).collect(Collectors.toList());
  }
}
