package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.ObjectMapper;
import java.awt.image.BufferedImage;
import java.io.InputStream;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.Map;
import javax.imageio.ImageIO;
import javax.imageio.ImageReader;
import javax.imageio.metadata.IIOMetadataNode;
import javax.imageio.stream.ImageInputStream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.config.Version;
import org.volmr.image.ImageKeys;
import org.volmr.image.ImageWriters;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferPresets;
import org.volmr.store.BrickImporter;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.ErrorForm;
import org.volmr.testutil.FakeTools;
import org.volmr.testutil.Movies;
import org.volmr.volume.DType;

/**
 * A user's first hour through the command line: transfer-function presets, window/level and the
 * viridis colour map, and the outputs people share (movie.gif, sheet.png, movie.mp4, PNG text chunks).
 */
class PresetsAndSharingTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  /** Marschner-Lobb, float values 0..1. */
  static String ml;
  /** A CT-like volume in Hounsfield units: a ball of bone (1000 HU) in air (-1000 HU), 2 ghost voxels (shading's gradient). */
  static String ct;
  /** The same voxels with 1 ghost voxel. */
  static String ct1;

  @BeforeAll
  static void volumes() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    String nrrd = tmp.resolve("ml.nrrd").toString();
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "24,22,20", "--dtype", "float32", "--out", nrrd)
        .ok();
    ml = tmp.resolve("ml").toString();
    CliRunner.run(conf, "import", nrrd, "--brick", "12", "--out", ml).ok();
    int n = 20;
    byte[] b = new byte[4 * n * n * n];
    for (int z = 0; z < n; z++) {
      for (int y = 0; y < n; y++) {
        for (int x = 0; x < n; x++) {
          double r = Math.sqrt((x - 9.5) * (x - 9.5) + (y - 9.5) * (y - 9.5) + (z - 9.5) * (z - 9.5));
          DType.FLOAT32.put(b, (z * n + y) * n + x, r < 6 ? 1000 : -1000);
        }
      }
    }
    ct = tmp.resolve("ct").toString();
    ct1 = tmp.resolve("ct1").toString();
    for (int ghost = 1; ghost <= 2; ghost++) {
      new BrickImporter(new Configuration()).importVolume(new ArraySource(new int[] {n, n, n}, new double[] {1, 1, 1},
          DType.FLOAT32, b), new int[] {10, 10, 10}, ghost, new org.apache.hadoop.fs.Path((ghost == 1 ? ct1 : ct)));
    }
  }

  private static CliRunner.Result render(String vol, String name, String... flags) throws Exception {
    List<String> a = new ArrayList<>(List.of("render", vol, "--out", tmp.resolve(name).toString()));
    a.addAll(List.of(flags));
    return CliRunner.run(conf, a.toArray(new String[0]));
  }

  private static BufferedImage png(String name, int frame) throws Exception {
    return ImageIO.read(tmp.resolve(name).resolve(String.format("frame-%05d.png", frame)).toFile());
  }

  private static int[] pixels(BufferedImage img) {
    return img.getRaster().getPixels(0, 0, img.getWidth(), img.getHeight(), (int[]) null);
  }

  @Test
  void presetsCommandListsEveryPresetWithWhetherItShadesItsSourceAndDescription() throws Exception {
    CliRunner.Result r = CliRunner.run(conf, "presets").ok();
    List<String> lines = r.out.lines().toList();
    assertEquals(TransferPresets.all().size() + 1, lines.size(), r.out);
    assertEquals(List.of("name", "units", "shade", "source", "description"), List.of(lines.get(0).trim().split("\\s+")),
        "the header");
    int shaded = 0;
    for (int i = 1; i < lines.size(); i++) {
      TransferPresets.Preset p = TransferPresets.all().get(i - 1);
      String l = lines.get(i);
      String shade = Boolean.TRUE.equals(TransferPresets.get(p.name).shade) ? "yes" : "no";
      shaded += shade.equals("yes") ? 1 : 0;
      assertTrue(l.matches(java.util.regex.Pattern.quote(p.name) + " +" + p.units + " +" + shade + " +"
          + java.util.regex.Pattern.quote(p.source) + " +" + java.util.regex.Pattern.quote(p.description)), l);
      // the columns line up under the header
      assertEquals(lines.get(0).indexOf("shade"), l.indexOf(" " + shade + " ") + 1, l);
      assertEquals(lines.get(0).indexOf("source"), l.indexOf(p.source), l);
    }
    assertEquals(19, shaded, "19 of Slicer's 25 presets have shade 1, the mri-* none");
    assertTrue(lines.stream().anyMatch(l -> l.startsWith("ct-bone ") && l.contains(" yes ") && l.contains("Slicer CT-Bone")),
        r.out);
  }

  @Test
  void everyPresetRendersAndCtBoneShowsTheBoneButNotTheAir() throws Exception {
    for (TransferPresets.Preset p : TransferPresets.all()) {
      String vol = p.name.startsWith("ct-") ? ct : ml;
      render(vol, "tf-" + p.name, "--projection", "dvr", "--tf", p.name, "--view", "30,20", "--size", "24x24",
          "--transparent", "--outputs", "png").ok();
      BufferedImage img = png("tf-" + p.name, 0);
      assertEquals(4, img.getRaster().getNumBands(), p.name);
      Scene s = Scene.fromJson(ImageWriters.readPngText(Files.newInputStream(tmp.resolve("tf-" + p.name)
          .resolve("frame-00000.png"))).get("volmr.scene"));
      assertEquals(TransferPresets.get(p.name).points.size(), s.transferFunction().points.size(), p.name + " in the scene");
    }
    BufferedImage bone = png("tf-ct-bone", 0);
    assertTrue(bone.getRaster().getSample(12, 12, 3) > 200, "the ball of bone is opaque: " + bone.getRaster().getSample(12, 12, 3));
    assertEquals(0, bone.getRaster().getSample(1, 1, 3), "air around it is transparent");
  }

  /** The shading a render resolved, from its PNG's scene. */
  private static org.volmr.scene.Shading shading(String name, String vol) throws Exception {
    Scene s = Scene.fromJson(ImageWriters.readPngText(Files.newInputStream(tmp.resolve(name).resolve("frame-00000.png")))
        .get("volmr.scene"));
    return s.shadingFor(org.volmr.store.VolumeStore.readMeta(new Configuration(), new org.apache.hadoop.fs.Path(vol)), 0);
  }

  @Test
  void aPresetsShadingAppliesAndFlagsOverrideIt() throws Exception {
    render(ct, "sh-bone", "--projection", "dvr", "--tf", "ct-bone", "--size", "8x8", "--outputs", "png").ok();
    org.volmr.scene.Shading bone = shading("sh-bone", ct);
    assertTrue(bone.shade, "Slicer's CT-Bone shades");
    assertArrayEquals(new double[] {0.1, 0.9, 0.2, 10}, new double[] {bone.ambient, bone.diffuse, bone.specular,
        bone.specularPower}, "CT-Bone's ambient, diffuse, specular and power");
    // CT-Bone's gradient opacity is 1 at every magnitude: it weighs nothing, so the renderers take none
    assertNull(bone.gradientOpacityPoints(), "CT-Bone's gradient opacity (1 at 0 and at 255) weighs nothing");
    render(ct, "sh-flags", "--projection", "dvr", "--tf", "ct-bone", "--ambient", "0.4", "--specular-power", "20",
        "--size", "8x8", "--outputs", "png").ok();
    org.volmr.scene.Shading flags = shading("sh-flags", ct);
    assertArrayEquals(new double[] {0.4, 0.9, 0.2, 20}, new double[] {flags.ambient, flags.diffuse, flags.specular,
        flags.specularPower}, "the flags given win, the preset keeps the others");
    render(ct, "sh-off", "--projection", "dvr", "--tf", "ct-bone", "--no-shade", "--size", "8x8", "--outputs", "png").ok();
    assertFalse(shading("sh-off", ct).shade, "--no-shade turns the preset's shading off");
    // the ball of bone lit by the headlight: brightest where it faces the eye, darker towards its rim;
    // unlit, the same opacity (CT-Bone's gradient opacity is 1) and a flat colour
    render(ct, "sh-lit", "--projection", "dvr", "--tf", "ct-bone", "--view", "30,20", "--size", "24x24", "--transparent",
        "--outputs", "png").ok();
    BufferedImage lit = png("sh-lit", 0);
    render(ct, "tf-ct-bone-flat", "--projection", "dvr", "--tf", "ct-bone", "--no-shade", "--view", "30,20", "--size",
        "24x24", "--transparent", "--outputs", "png").ok();
    BufferedImage flat = png("tf-ct-bone-flat", 0);
    int[] litAlpha = lit.getAlphaRaster().getPixels(0, 0, 24, 24, (int[]) null);
    assertArrayEquals(flat.getAlphaRaster().getPixels(0, 0, 24, 24, (int[]) null), litAlpha, "shading leaves opacity alone");
    // row 12 crosses the ball from x = 8 to 15 (measured: lit green 94 at the rim, 225 at the centre; unlit 198..212)
    int centre = Math.min(lit.getRaster().getSample(11, 12, 1), lit.getRaster().getSample(12, 12, 1));
    int rim = Math.max(lit.getRaster().getSample(8, 12, 1), lit.getRaster().getSample(15, 12, 1));
    assertTrue(lit.getRaster().getSample(8, 12, 3) > 200 && lit.getRaster().getSample(15, 12, 3) > 200, "the rim is on the ball");
    assertTrue(centre - rim > 60, "lit: centre " + centre + " brighter than the rim " + rim);
    for (int x = 8; x <= 15; x++) {
      assertEquals(205, flat.getRaster().getSample(x, 12, 1), 15, "unlit: a flat colour at x " + x);
    }
    render(ct, "sh-on", "--projection", "dvr", "--tf", "ct-soft-tissue", "--shade", "--size", "8x8", "--outputs", "png")
        .ok();
    org.volmr.scene.Shading soft = shading("sh-on", ct);
    assertTrue(soft.shade, "--shade lights Slicer's unshaded CT-Soft-Tissue");
    assertEquals(0.2, soft.ambient, 0, "with its own ambient");
    // a volume with one ghost voxel: the shaded preset's gradient needs two
    CliRunner.Result thin = render(ct1, "sh-thin", "--projection", "dvr", "--tf", "ct-bone", "--size", "8x8");
    assertEquals(2, thin.exit, thin.describe());
    assertEquals(1, thin.errLines().size(), thin.err);
    assertTrue(thin.err.contains("--ghost 2"), thin.err);
    assertFalse(Files.exists(tmp.resolve("sh-thin")), "nothing written");
  }

  @Test
  void anExistingFileWinsOverAPresetAndAnUnknownNameListsThePresets() throws Exception {
    CliRunner.Result bad = render(ml, "tf-bad", "--projection", "dvr", "--tf", "ct-bonez");
    assertEquals(2, bad.exit, bad.describe());
    assertEquals(1, bad.errLines().size(), bad.err);
    assertTrue(bad.err.contains("ct-bonez") && bad.err.contains(TransferPresets.names()), bad.err);
    assertFalse(Files.exists(tmp.resolve("tf-bad")), "nothing written");
    // a file named like a preset is read as the file
    Path local = tmp.resolve("ct-bone");
    Files.writeString(local, "{\"space\": \"normalized\", \"points\": [{\"value\": 0, \"color\": [1, 0, 0], \"opacity\": 1}]}");
    render(ml, "tf-file", "--projection", "dvr", "--tf", local.toString(), "--size", "8x8", "--outputs", "png").ok();
    assertEquals(0xff0000, png("tf-file", 0).getRGB(4, 4) & 0xffffff, "the file's opaque red, not the preset");
  }

  @Test
  void levelAndWidthSpellTheWindowOfAGreyProjection() throws Exception {
    render(ml, "win", "--projection", "mip", "--window", "0.25,0.75", "--outputs", "png,pfm").ok();
    render(ml, "lw", "--projection", "mip", "--level", "0.5", "--width", "0.5", "--outputs", "png").ok();
    render(ml, "plain", "--projection", "mip", "--outputs", "png").ok();
    int[] win = pixels(png("win", 0));
    assertArrayEquals(win, pixels(png("lw", 0)), "--level 0.5 --width 0.5 is --window 0.25,0.75");
    float[] pfm = CliRunner.readPfm(tmp.resolve("win").resolve("frame-00000.pfm")).data;
    for (int i = 0; i < pfm.length; i++) {
      double unit = Math.max(0, Math.min(1, (pfm[i] - 0.25) / 0.5));
      assertEquals(Math.round(unit * 255), win[i], 1, "pixel " + i + " maps the window to black..white");
    }
    assertFalse(java.util.Arrays.equals(win, pixels(png("plain", 0))), "the window changes the grey mapping");
    for (String[] flags : new String[][] {{"--window", "0,1", "--level", "0.5", "--width", "1"}, {"--level", "0.5"},
        {"--width", "1"}, {"--level", "0.5", "--width", "0"}}) {
      List<String> a = new ArrayList<>(List.of("--projection", "mip"));
      a.addAll(List.of(flags));
      CliRunner.Result r = render(ml, "lw-bad", a.toArray(new String[0]));
      assertEquals(2, r.exit, String.join(" ", flags) + ": " + r.describe());
      assertEquals(1, r.errLines().size(), r.err);
      assertTrue(r.err.contains("--level") || r.err.contains("--width"), r.err);
      assertFalse(Files.exists(tmp.resolve("lw-bad")));
    }
  }

  @Test
  void viridisColoursTheGreyProjectionsAndGreyLeavesThePixelsAsTheyWere() throws Exception {
    render(ml, "grey-default", "--projection", "mip", "--outputs", "png").ok();
    render(ml, "grey", "--projection", "mip", "--colormap", "grey", "--outputs", "png").ok();
    assertArrayEquals(pixels(png("grey-default", 0)), pixels(png("grey", 0)), "grey is today's mapping");
    render(ml, "vir", "--projection", "mip", "--colormap", "viridis", "--outputs", "png").ok();
    BufferedImage v = png("vir", 0);
    assertEquals(3, v.getRaster().getNumBands(), "viridis PNGs are RGB");
    int[] grey = pixels(png("grey", 0));
    for (int i = 0; i < grey.length; i += 7) {
      float[] e = org.volmr.image.Colormap.viridisEntry(grey[i]);
      int want = (int) ((Math.round((double) e[0] * 255) << 16) | (Math.round((double) e[1] * 255) << 8)
          | Math.round((double) e[2] * 255));
      assertEquals(want, v.getRGB(i % v.getWidth(), i / v.getWidth()) & 0xffffff, "pixel " + i + " of grey " + grey[i]);
    }
    // a window above every value maps all to viridis' first colour, one below to its last
    render(ml, "vir-lo", "--projection", "mip", "--colormap", "viridis", "--window", "5,6", "--outputs", "png").ok();
    render(ml, "vir-hi", "--projection", "mip", "--colormap", "viridis", "--window", "-6,-5", "--outputs", "png").ok();
    assertEquals(0x440154, png("vir-lo", 0).getRGB(3, 3) & 0xffffff);
    assertEquals(0xfde725, png("vir-hi", 0).getRGB(3, 3) & 0xffffff);
    CliRunner.Result bad = render(ml, "vir-bad", "--projection", "mip", "--colormap", "jet");
    assertEquals(2, bad.exit, bad.describe());
    assertTrue(bad.err.contains("colormap") && bad.err.contains("viridis"), bad.err);
  }

  @Test
  void gifAndSheetHoldEveryFrameInOrderAndPngsCarryTheScene() throws Exception {
    int n = 5;
    render(ml, "share", "--projection", "mip", "--view", "30,20", "--orbit", "180", "--frames", Integer.toString(n), "--size",
        "30x20", "--outputs", "png,gif,sheet", "--fps", "20").ok();
    Path out = tmp.resolve("share");
    assertTrue(Files.exists(out.resolve("_SUCCESS")));
    assertFalse(Files.exists(out.resolve("frame-00000.pfm")), "only what was asked for");
    List<int[]> frames = new ArrayList<>();
    ObjectMapper json = new ObjectMapper();
    for (int f = 0; f < n; f++) {
      BufferedImage img = png("share", f);
      assertEquals(1, img.getRaster().getNumBands(), "grey frames");
      frames.add(pixels(img));
      Map<String, String> text;
      try (InputStream in = Files.newInputStream(out.resolve(String.format("frame-%05d.png", f)))) {
        text = ImageWriters.readPngText(in);
      }
      assertEquals(Version.NAME, text.get("Software"));
      Scene s = Scene.fromJson(text.get("volmr.scene"));
      assertEquals(n, s.frames);
      assertEquals(180, s.orbit);
      JsonNode fr = json.readTree(text.get("volmr.frame"));
      assertEquals(f, fr.get("frame").asInt());
      assertEquals(n, fr.get("frames").asInt());
      assertEquals(3, fr.get("camera").get("dir").size());
    }
    assertFalse(java.util.Arrays.equals(frames.get(0), frames.get(2)), "the orbit turns the view");
    // the scene chunk is a scene file: rendering it again gives the same frames
    Path again = tmp.resolve("share-scene.json");
    try (InputStream in = Files.newInputStream(out.resolve("frame-00003.png"))) {
      Files.writeString(again, ImageWriters.readPngText(in).get("volmr.scene"));
    }
    render(ml, "share-again", "--scene", again.toString(), "--outputs", "png").ok();
    for (int f = 0; f < n; f++) {
      assertArrayEquals(frames.get(f), pixels(png("share-again", f)), "frame " + f + " from the scene chunk");
    }
    try (ImageInputStream in = ImageIO.createImageInputStream(out.resolve("movie.gif").toFile())) {
      ImageReader r = ImageIO.getImageReadersByFormatName("gif").next();
      r.setInput(in);
      assertEquals(n, r.getNumImages(true));
      for (int f = 0; f < n; f++) {
        int[] g = r.read(f).getRGB(0, 0, 30, 20, null, 0, 30);
        for (int k = 0; k < n; k++) {
          double d = meanDiff(g, frames.get(k));
          if (k == f) {
            assertTrue(d < 2, "GIF frame " + f + " is frame " + f + ": mean difference " + d);
          } else if (!java.util.Arrays.equals(frames.get(k), frames.get(f))) {
            assertTrue(d > meanDiff(g, frames.get(f)), "GIF frame " + f + " is closer to its own frame than to " + k);
          }
        }
        IIOMetadataNode root = (IIOMetadataNode) r.getImageMetadata(f).getAsTree("javax_imageio_gif_image_1.0");
        assertEquals("5", ((IIOMetadataNode) root.getElementsByTagName("GraphicControlExtension").item(0))
            .getAttribute("delayTime"), "20 fps: 5 hundredths of a second");
      }
      r.dispose();
    }
    BufferedImage sheet = ImageIO.read(out.resolve("sheet.png").toFile());
    assertEquals(3 * 30, sheet.getWidth(), "5 frames: 3 columns of unscaled 30x20 frames");
    assertEquals(2 * 20, sheet.getHeight(), "2 rows");
    for (int f = 0; f < n; f++) {
      int x = (f % 3) * 30;
      int y = (f / 3) * 20;
      assertEquals(frames.get(f)[19 * 30 + 29] * 0x010101, sheet.getRGB(x + 29, y + 19) & 0xffffff, "cell " + f);
    }
  }

  @Test
  void referenceWritesTheSharedOutputsToo() throws Exception {
    Path out = tmp.resolve("ref-share");
    CliRunner.run(conf, "reference", ml, "--projection", "mip", "--frames", "2", "--orbit", "90", "--size", "16x12",
        "--outputs", "png,gif,sheet", "--out", out.toString()).ok();
    try (ImageInputStream in = ImageIO.createImageInputStream(out.resolve("movie.gif").toFile())) {
      ImageReader r = ImageIO.getImageReadersByFormatName("gif").next();
      r.setInput(in);
      assertEquals(2, r.getNumImages(true));
      r.dispose();
    }
    BufferedImage sheet = ImageIO.read(out.resolve("sheet.png").toFile());
    assertEquals(2 * 16, sheet.getWidth(), "2 frames: 2 columns");
    assertEquals(12, sheet.getHeight(), "one row");
    assertTrue(Files.exists(out.resolve("_SUCCESS")));
  }

  @Test
  void gifAndSheetNeedThePngsAndFpsWarnsWithoutGif() throws Exception {
    CliRunner.Result r = render(ml, "gif-only", "--projection", "mip", "--outputs", "gif");
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("add png"), r.err);
    assertFalse(Files.exists(tmp.resolve("gif-only")));
    CliRunner.Result w = render(ml, "fps-no-gif", "--projection", "mip", "--outputs", "png", "--fps", "5").ok();
    assertTrue(w.err.contains("--fps applies to --outputs gif and mp4 only"), w.err);
    CliRunner.Result fast = render(ml, "fps-bad", "--projection", "mip", "--outputs", "png,gif", "--fps", "500");
    assertEquals(2, fast.exit, fast.describe());
    assertTrue(fast.err.contains("fps"), fast.err);
  }

  @Test
  void mp4HoldsTheFramePngsAsH264PaddedToEvenDimensions() throws Exception {
    Movies.assumeInstalled();
    int n = 4;
    render(ml, "movie", "--projection", "dvr", "--tf", "mri-brain", "--view", "30,20", "--orbit", "90", "--frames",
        Integer.toString(n), "--size", "31x23", "--outputs", "png,mp4", "--fps", "12").ok();
    Path out = tmp.resolve("movie");
    assertTrue(Files.exists(out.resolve("_SUCCESS")));
    assertFalse(Files.exists(out.resolve("movie.gif")), "only what was asked for");
    Map<String, String> p = Movies.probe(out.resolve("movie.mp4"));
    assertEquals("h264", p.get("codec_name"), p.toString());
    assertEquals("yuv420p", p.get("pix_fmt"), p.toString());
    assertEquals("32", p.get("width"), "31 padded to even: " + p);
    assertEquals("24", p.get("height"), "23 padded to even: " + p);
    assertEquals(Integer.toString(n), p.get("nb_read_frames"), p.toString());
    assertEquals("12/1", p.get("r_frame_rate"), p.toString());
    List<BufferedImage> decoded = Movies.decode(out.resolve("movie.mp4"), 32, 24);
    for (int f = 0; f < n; f++) {
      double[] d = Movies.difference(png("movie", f), decoded.get(f).getSubimage(0, 0, 31, 23));
      assertTrue(Movies.withinTolerance(d), "frame " + f + " of the movie is its PNG within tolerance: " + Arrays.toString(d));
    }
    assertFalse(Arrays.equals(pixels(png("movie", 0)), pixels(png("movie", n - 1))), "the orbit turns the view");
  }

  @Test
  void mp4IsRefusedUpFrontWithoutItsEncoderPngsOrAGoodFps() throws Exception {
    Configuration noEncoder = new Configuration(conf);
    noEncoder.set(ImageKeys.FFMPEG.key(), tmp.resolve("no-such-ffmpeg").toString());
    CliRunner.Result r = CliRunner.run(noEncoder, "render", ml, "--projection", "mip", "--outputs", "png,mp4", "--out",
        tmp.resolve("mp4-no-encoder").toString());
    assertNull(ErrorForm.check(r, "render", java.util.Set.of(2), List.of("--outputs mp4")), r.describe());
    assertTrue(r.err.contains("install ffmpeg") && r.err.contains("apt-get install ffmpeg"), r.err);
    assertFalse(r.err.contains("render: frame"), "refused before rendering: " + r.err);
    assertFalse(Files.exists(tmp.resolve("mp4-no-encoder")));
    CliRunner.Result ref = CliRunner.run(noEncoder, "reference", ml, "--projection", "mip", "--outputs", "png,mp4", "--out",
        tmp.resolve("mp4-ref-no-encoder").toString());
    assertEquals(2, ref.exit, ref.describe());
    assertTrue(ref.err.contains("install ffmpeg"), ref.err);
    assertFalse(Files.exists(tmp.resolve("mp4-ref-no-encoder")));
    // an encoder that is found but fails: the render fails naming the movie and why, and leaves nothing
    Configuration failing = new Configuration(conf);
    failing.set(ImageKeys.FFMPEG.key(), FakeTools.executable(tmp.resolve("failing-ffmpeg"), "#!/bin/sh\n"
        + "case \"$*\" in *-encoders*) echo ' V....D libx264 H.264'; exit 0;; esac\n"
        + "cat >/dev/null\necho 'Conversion failed!' >&2\nexit 1\n").toString());
    CliRunner.Result fails = CliRunner.run(failing, "render", ml, "--projection", "mip", "--outputs", "png,mp4", "--out",
        tmp.resolve("mp4-failing").toString());
    assertNull(ErrorForm.check(fails, "render", java.util.Set.of(1), List.of("movie.mp4")), fails.describe());
    assertTrue(fails.err.contains("exit status 1: Conversion failed!"), fails.err);
    assertFalse(Files.exists(tmp.resolve("mp4-failing")), "nothing published");
    CliRunner.Result alone = render(ml, "mp4-only", "--projection", "mip", "--outputs", "mp4");
    assertEquals(2, alone.exit, alone.describe());
    assertTrue(alone.err.contains("add png"), alone.err);
    for (String fps : new String[] {"0", "101", "ten"}) {
      CliRunner.Result bad = render(ml, "mp4-fps-" + fps, "--projection", "mip", "--outputs", "png,mp4", "--fps", fps);
      assertEquals(2, bad.exit, bad.describe());
      assertTrue(bad.err.contains("fps"), bad.err);
      assertFalse(Files.exists(tmp.resolve("mp4-fps-" + fps)));
    }
  }

  /** Mean difference of RGB pixels from grey samples, over all channels. */
  private static double meanDiff(int[] rgb, int[] grey) {
    double s = 0;
    for (int i = 0; i < rgb.length; i++) {
      for (int c = 0; c < 24; c += 8) {
        s += Math.abs(((rgb[i] >> c) & 0xff) - grey[i]);
      }
    }
    return s / (3.0 * rgb.length);
  }
}
