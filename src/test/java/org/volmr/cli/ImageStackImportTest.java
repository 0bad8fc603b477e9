package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.awt.Transparency;
import java.awt.color.ColorSpace;
import java.awt.image.BufferedImage;
import java.awt.image.ComponentColorModel;
import java.awt.image.DataBuffer;
import java.awt.image.WritableRaster;
import java.io.IOException;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import javax.imageio.ImageIO;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.CsvSource;
import org.volmr.scene.SceneSpec;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.InProcessRender;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/**
 * Image stacks in: folders and globs of 8- and 16-bit greyscale PNG and TIFF slices, written here
 * by the JDK's and TwelveMonkeys' ImageIO writers, import to exactly the voxels of the same volume
 * imported from a raw file (slice k of the natural name order is z = k, image row y is y), render
 * alike, and bad stacks fail with one line naming the slice and the fault, exit 2 and no output.
 */
class ImageStackImportTest {
  static final int NX = 11;
  static final int NY = 9;
  /** More than 10 slices, so natural order (s2 < s10) differs from string order (s10 < s2). */
  static final int NZ = 12;

  @TempDir
  static Path tmp;

  static Configuration conf;

  @BeforeAll
  static void setUp() {
    conf = CliRunner.localConf(tmp);
  }

  /** A voxel value of the test volume that fills {@code bits} bits, different on every slice. */
  static int value(int x, int y, int z, int bits) {
    int v = (x * 37 + y * 101 + z * 997 + x * y * z * 13) % (1 << bits);
    return v;
  }

  /** An image of slice z: grey 8 or 16 bits, or signed 16 / float 32 (TIFF only). */
  static BufferedImage slice(int z, String kind, int width) {
    BufferedImage img;
    switch (kind) {
      case "uint8":
        img = new BufferedImage(width, NY, BufferedImage.TYPE_BYTE_GRAY);
        break;
      case "uint16":
        img = new BufferedImage(width, NY, BufferedImage.TYPE_USHORT_GRAY);
        break;
      case "int16":
      case "float32": {
        ComponentColorModel cm = new ComponentColorModel(ColorSpace.getInstance(ColorSpace.CS_GRAY), false, false,
            Transparency.OPAQUE, kind.equals("int16") ? DataBuffer.TYPE_SHORT : DataBuffer.TYPE_FLOAT);
        img = new BufferedImage(cm, cm.createCompatibleWritableRaster(width, NY), false, null);
        break;
      }
      case "rgb":
        img = new BufferedImage(width, NY, BufferedImage.TYPE_INT_RGB);
        break;
      default:
        throw new IllegalArgumentException(kind);
    }
    WritableRaster r = img.getRaster();
    for (int y = 0; y < NY; y++) {
      for (int x = 0; x < width; x++) {
        if (kind.equals("float32")) {
          r.setSample(x, y, 0, value(x, y, z, 16) / 7.0f - 1000f);
        } else if (kind.equals("int16")) {
          r.setSample(x, y, 0, value(x, y, z, 16) - 32768);
        } else {
          for (int b = 0; b < r.getNumBands(); b++) {
            r.setSample(x, y, b, value(x, y, z, kind.equals("uint16") ? 16 : 8));
          }
        }
      }
    }
    return img;
  }

  static void write(BufferedImage img, String format, Path file) throws IOException {
    if (img.getRaster().getDataBuffer().getDataType() == DataBuffer.TYPE_FLOAT) {
      // TwelveMonkeys' TIFF writer writes no float samples; the JDK's does
      javax.imageio.ImageWriter w = null;
      for (java.util.Iterator<javax.imageio.ImageWriter> it = ImageIO.getImageWritersByFormatName(format); it.hasNext();) {
        javax.imageio.ImageWriter c = it.next();
        if (c.getClass().getName().startsWith("com.sun.imageio")) {
          w = c;
        }
      }
      assertTrue(w != null, "the JDK's " + format + " writer");
      Files.deleteIfExists(file);
      try (javax.imageio.stream.ImageOutputStream out = ImageIO.createImageOutputStream(file.toFile())) {
        w.setOutput(out);
        w.write(img);
      } finally {
        w.dispose();
      }
      return;
    }
    assertTrue(ImageIO.write(img, format, file.toFile()), "an ImageIO writer for " + format);
  }

  /** Writes slices s1..sNZ.EXT of {@code kind} into a new folder. */
  static Path stack(String name, String kind, String format) throws IOException {
    Path dir = Files.createDirectories(tmp.resolve(name));
    for (int z = 0; z < NZ; z++) {
      write(slice(z, kind, NX), format, dir.resolve("s" + (z + 1) + "." + (format.equals("tiff") ? "tif" : format)));
    }
    return dir;
  }

  /** The same voxels as a headerless little-endian raw file, x fastest, then y, then z. */
  static Path raw(String name, String kind) throws IOException {
    int bytes = kind.equals("uint8") ? 1 : kind.equals("float32") ? 4 : 2;
    ByteBuffer b = ByteBuffer.allocate(NX * NY * NZ * bytes).order(ByteOrder.LITTLE_ENDIAN);
    for (int z = 0; z < NZ; z++) {
      for (int y = 0; y < NY; y++) {
        for (int x = 0; x < NX; x++) {
          switch (kind) {
            case "uint8":
              b.put((byte) value(x, y, z, 8));
              break;
            case "uint16":
              b.putShort((short) value(x, y, z, 16));
              break;
            case "int16":
              b.putShort((short) (value(x, y, z, 16) - 32768));
              break;
            default:
              b.putFloat(value(x, y, z, 16) / 7.0f - 1000f);
          }
        }
      }
    }
    Path f = tmp.resolve(name + ".raw");
    Files.write(f, b.array());
    return f;
  }

  static VolumeMeta meta(Path dir) throws IOException {
    return VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(dir.toUri()));
  }

  /** Asserts that two bricked volumes hold the same voxels: same geometry, type and per-brick CRC32C, min, max. */
  static void assertSameVoxels(VolumeMeta want, VolumeMeta got) {
    assertArrayEquals(want.dims, got.dims);
    assertEquals(want.dtype, got.dtype);
    assertArrayEquals(want.valueRange, got.valueRange);
    assertEquals(want.bricks.size(), got.bricks.size());
    for (int i = 0; i < want.bricks.size(); i++) {
      BrickInfo a = want.bricks.get(i);
      BrickInfo b = got.bricks.get(i);
      assertEquals(a.crc32c, b.crc32c, "brick " + i + " voxels");
      assertEquals(a.min, b.min);
      assertEquals(a.max, b.max);
    }
  }

  @ParameterizedTest(name = "{0} {1}")
  @CsvSource({"png, uint8", "png, uint16", "tiff, uint8", "tiff, uint16", "tiff, int16", "tiff, float32"})
  void stackImportsTheSameVoxelsAsRaw(String format, String kind) throws Exception {
    String tag = format + "-" + kind;
    Path dir = stack("stack-" + tag, kind, format);
    Path rawFile = raw("raw-" + tag, kind);
    Path fromStack = tmp.resolve("vol-stack-" + tag);
    Path fromRaw = tmp.resolve("vol-raw-" + tag);
    CliRunner.Result r = CliRunner.run(conf, "import", dir.toString(), "--spacing", "1,1,2.5", "--brick", "5", "--out",
        fromStack.toString()).ok();
    assertTrue(r.out.contains(NX + "x" + NY + "x" + NZ + " " + kind), r.describe());
    CliRunner.run(conf, "import", rawFile.toString(), "--dims", NX + "," + NY + "," + NZ, "--dtype", kind, "--spacing", "1,1,2.5",
        "--brick", "5", "--out", fromRaw.toString()).ok();
    VolumeMeta stackMeta = meta(fromStack);
    assertArrayEquals(new double[] {1, 1, 2.5}, stackMeta.spacing);
    assertSameVoxels(meta(fromRaw), stackMeta);
  }

  @Test
  void pngAndTiffStacksRenderLikeTheRawVolume() throws Exception {
    Path png = stack("render-png", "uint16", "png");
    Path tif = stack("render-tif", "uint16", "tiff");
    Path rawFile = raw("render-raw", "uint16");
    List<Path> vols = new ArrayList<>();
    for (Path src : List.of(png, tif)) {
      Path v = tmp.resolve("render-vol-" + src.getFileName());
      CliRunner.run(conf, "import", src.toString(), "--brick", "6", "--out", v.toString()).ok();
      vols.add(v);
    }
    Path rawVol = tmp.resolve("render-vol-raw");
    CliRunner.run(conf, "import", rawFile.toString(), "--dims", NX + "," + NY + "," + NZ, "--dtype", "uint16", "--brick", "6",
        "--out", rawVol.toString()).ok();
    // the plain-Java reference renderer, through the CLI: no OpenCL needed
    float[] want = referenceImage(rawVol, "want");
    for (Path v : vols) {
      assertArrayEquals(want, referenceImage(v, v.getFileName().toString()), v.toString());
    }
    // the OpenCL path in process, where a device is present
    ClAssume.openClAvailable();
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    s.view = "30,20";
    s.width = 24;
    s.height = 24;
    float[] clWant = InProcessRender.render(conf, new org.apache.hadoop.fs.Path(rawVol.toUri()), s.build(), 0, 8);
    for (Path v : vols) {
      assertArrayEquals(clWant, InProcessRender.render(conf, new org.apache.hadoop.fs.Path(v.toUri()), s.build(), 0, 8),
          v.toString());
    }
  }

  private static float[] referenceImage(Path vol, String tag) throws Exception {
    Path out = tmp.resolve("ref-" + tag);
    CliRunner.run(conf, "reference", vol.toString(), "--projection", "mip", "--view", "30,20", "--size", "24x24", "--out",
        out.toString()).ok();
    float[] img = CliRunner.readPfm(out.resolve("frame-00000.pfm")).data;
    boolean lit = false;
    for (float v : img) {
      lit |= v > 0;
    }
    assertTrue(lit, "the reference image shows the volume");
    return img;
  }

  @Test
  void globAndShellExpandedListsPickTheSlicesInNaturalOrder() throws Exception {
    Path dir = stack("glob", "uint8", "png");
    Files.writeString(dir.resolve("notes.txt"), "not a slice");
    Path rawVol = tmp.resolve("glob-raw");
    CliRunner.run(conf, "import", raw("glob-raw", "uint8").toString(), "--dims", NX + "," + NY + "," + NZ, "--dtype", "uint8",
        "--brick", "4", "--out", rawVol.toString()).ok();
    Path viaGlob = tmp.resolve("glob-vol");
    CliRunner.run(conf, "import", dir.resolve("s*.png").toString(), "--brick", "4", "--out", viaGlob.toString()).ok();
    assertSameVoxels(meta(rawVol), meta(viaGlob));
    // as a shell passes an unquoted glob: many arguments, in string order (s1 s10 s11 s12 s2 ...)
    List<String> args = new ArrayList<>(List.of("import"));
    List<String> names = new ArrayList<>();
    for (int z = 1; z <= NZ; z++) {
      names.add(dir.resolve("s" + z + ".png").toString());
    }
    names.sort(null);
    assertTrue(names.get(1).endsWith("s10.png"), "string order differs from natural order");
    args.addAll(names);
    Path viaList = tmp.resolve("list-vol");
    args.addAll(List.of("--brick", "4", "--out", viaList.toString()));
    CliRunner.run(conf, args.toArray(new String[0])).ok();
    assertSameVoxels(meta(rawVol), meta(viaList));
  }

  @Test
  void aSignedEightBitTiffStackImportsAsInt8() throws Exception {
    Path dir = Files.createDirectories(tmp.resolve("int8-tiff"));
    for (int z = 0; z < 2; z++) {
      org.volmr.testutil.TiffBytes.write(dir.resolve("s" + z + ".tif"), 2, 2, 8, org.volmr.testutil.TiffBytes.SIGNED,
          org.volmr.testutil.TiffBytes.ints(8, -10, 5 + z, -128, 127));
    }
    Path out = tmp.resolve("int8-tiff-out");
    CliRunner.Result r = CliRunner.run(conf, "import", dir.toString(), "--brick", "4", "--out", out.toString()).ok();
    assertTrue(r.out.contains("2x2x2 int8"), r.describe());
    VolumeMeta m = meta(out);
    assertEquals("int8", m.dtype);
    assertArrayEquals(new double[] {-128, 127}, m.valueRange);
  }

  // ---- bad stacks: one line naming the slice and the fault, exit 2, no output ----

  private static String fails(Path out, String... args) throws Exception {
    List<String> all = new ArrayList<>(List.of("import"));
    all.addAll(List.of(args));
    all.addAll(List.of("--brick", "4", "--out", out.toString()));
    CliRunner.Result r = CliRunner.run(conf, all.toArray(new String[0]));
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    String line = r.errLines().get(0);
    assertTrue(line.startsWith("volmr import: error: "), line);
    assertFalse(line.contains("Exception"), line);
    assertFalse(Files.exists(out), "no output after a failure: " + r.describe());
    return line;
  }

  @Test
  void aSliceOfAnotherSizeIsNamedWithBothSizes() throws Exception {
    Path dir = stack("bad-size", "uint8", "png");
    write(slice(6, "uint8", NX - 1), "png", dir.resolve("s7.png"));
    String line = fails(tmp.resolve("bad-size-out"), dir.toString());
    assertTrue(line.contains("s7.png: slice is " + (NX - 1) + "x" + NY + " uint8 but the first slice s1.png is " + NX + "x" + NY
        + " uint8"), line);
  }

  @Test
  void aSliceOfAnotherTypeIsNamedWithBothTypes() throws Exception {
    Path dir = stack("bad-type", "uint8", "tiff");
    write(slice(3, "uint16", NX), "tiff", dir.resolve("s4.tif"));
    write(slice(9, "uint16", NX), "tiff", dir.resolve("s10.tif"));
    String line = fails(tmp.resolve("bad-type-out"), dir.toString());
    // s4, not s10: the first that differs in natural order
    assertTrue(line.contains("s4.tif: slice is " + NX + "x" + NY + " uint16 but the first slice s1.tif is " + NX + "x" + NY
        + " uint8"), line);
  }

  @Test
  void anEmptyFolderOrAPatternMatchingNothingIsRefused() throws Exception {
    Path empty = Files.createDirectories(tmp.resolve("empty"));
    String line = fails(tmp.resolve("empty-out"), empty.toString());
    assertTrue(line.contains(empty + ": no slice files in the folder"), line);
    Path pattern = empty.resolve("*.png");
    line = fails(tmp.resolve("nomatch-out"), pattern.toString());
    assertTrue(line.contains(pattern + ": no slice files match the pattern"), line);
  }

  @Test
  void aFileThatIsNoImageIsNamed() throws Exception {
    Path dir = stack("non-image", "uint8", "png");
    Files.writeString(dir.resolve("readme.txt"), "slices of a scan");
    String line = fails(tmp.resolve("non-image-out"), dir.toString());
    assertTrue(line.contains(dir.resolve("readme.txt") + ": not a PNG or TIFF image"), line);
  }

  @Test
  void colourSlicesAndRawOptionsAreRefused() throws Exception {
    Path dir = Files.createDirectories(tmp.resolve("rgb"));
    write(slice(0, "rgb", NX), "png", dir.resolve("c1.png"));
    String line = fails(tmp.resolve("rgb-out"), dir.toString());
    assertTrue(line.contains("c1.png: has 3 channels"), line);
    Path grey = stack("with-dtype", "uint8", "png");
    line = fails(tmp.resolve("with-dtype-out"), grey.toString(), "--dtype", "uint16");
    assertTrue(line.contains("--dtype applies to raw volumes only"), line);
  }
}
