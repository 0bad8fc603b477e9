package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.RandomAccessFile;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.List;
import java.util.concurrent.TimeUnit;
import javax.imageio.ImageIO;
import javax.imageio.ImageReadParam;
import javax.imageio.ImageReader;
import javax.imageio.stream.ImageInputStream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.PfmReader;
import org.volmr.render.RenderKeys;
import org.volmr.render.Resample;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;

/**
 * Task memory does not grow with the frame: a child JVM with a 256 MiB heap renders (local runner,
 * so maps, reduce and the frame assembly all run in it) an 8192x8192 MIP, whose float image alone
 * is 256 MiB, at 2D scale 16 (rendered at 512x512, each raw tile row scaled up as it is written).
 * The PNG and PFM it writes are checked at rows spread over the frame against a 512x512 render of
 * the same view, scaled up here row by row. And a map task's memory does not grow with a brick's
 * footprint: the same heap renders a 4096x4096 DVR at scale 1 of a one-brick volume, whose
 * footprint's per-ray arrays alone would take 1.5 GiB, in launches of at most
 * {@code volmr.render.max-rays-per-launch} rays.
 */
class LargeFrameTest {
  static final int SIZE = 8192;
  static final int SCALE = 16;

  @TempDir
  Path tmp;

  @Test
  void aFrameLargerThanTheHeapIsRenderedInBands() throws Exception {
    ClAssume.openClAvailable();
    Configuration conf = CliRunner.localConf(tmp);
    String nrrd = tmp.resolve("sphere.nrrd").toString();
    String vol = tmp.resolve("sphere").toString();
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "24,24,24", "--dtype", "uint8", "--out", nrrd).ok();
    CliRunner.run(conf, "import", nrrd, "--brick", "12", "--out", vol).ok();
    Path out = tmp.resolve("large");
    renderInSmallHeap(conf, List.of("render", vol, "--projection", "mip", "--view", "30,20", "--size", SIZE + "x" + SIZE, "--scale",
        Integer.toString(SCALE), "--reducers", "2", "--out", out.toString()), out, "the 8192x8192 render");

    // the same view rendered at the 2D scale's resolution, in process
    Path small = tmp.resolve("small");
    CliRunner.run(conf, "render", vol, "--projection", "mip", "--view", "30,20", "--size", (SIZE / SCALE) + "x" + (SIZE / SCALE),
        "--out", small.toString()).ok();
    PfmReader low = CliRunner.readPfm(small.resolve("frame-00000.pfm"));
    int sw = low.width;
    int sh = low.height;

    double[] range = org.volmr.store.VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(vol)).valueRange;
    Path pfm = out.resolve("frame-00000.pfm");
    String header = "Pf\n" + SIZE + " " + SIZE + "\n-1.0\n";
    assertEquals(header.length() + 4L * SIZE * SIZE, Files.size(pfm), "PFM of one float per pixel");
    Path png = out.resolve("frame-00000.png");
    int[] rows = {0, 1, 15, 16, 17, 1234, SIZE / 2, 5555, SIZE - 2, SIZE - 1};
    float[] expected = new float[SIZE];
    float[] a = new float[sw];
    float[] b = new float[sw];
    Resample.RowWeights wts = new Resample.RowWeights();
    float max = Float.NEGATIVE_INFINITY;
    try (RandomAccessFile f = new RandomAccessFile(pfm.toFile(), "r")) {
      byte[] head = new byte[header.length()];
      f.readFully(head);
      assertEquals(header, new String(head, StandardCharsets.US_ASCII));
      byte[] bytes = new byte[4 * SIZE];
      for (int y : rows) {
        Resample.sourceRows(y, sh, SIZE, wts);
        System.arraycopy(low.data, wts.y0 * sw, a, 0, sw);
        System.arraycopy(low.data, wts.y1 * sw, b, 0, sw);
        Resample.bilinearRow(a, b, wts.fy, sw, 1, SIZE, expected);
        f.seek(header.length() + 4L * SIZE * (SIZE - 1 - y)); // PFM rows bottom to top
        f.readFully(bytes);
        float[] got = new float[SIZE];
        ByteBuffer.wrap(bytes).order(ByteOrder.LITTLE_ENDIAN).asFloatBuffer().get(got);
        for (int x = 0; x < SIZE; x++) {
          assertEquals(expected[x], got[x], 1e-3, "PFM pixel (" + x + "," + y + ") is the 512x512 render scaled up");
          max = Math.max(max, got[x]);
        }
        int[] grey = pngRow(png, y);
        for (int x = 0; x < SIZE; x += 97) {
          double unit = (got[x] - range[0]) / (range[1] - range[0]);
          assertEquals((double) Math.round(Math.max(0, Math.min(1, unit)) * 255), grey[x], 1, "PNG pixel (" + x + "," + y + ")");
        }
      }
    }
    assertTrue(max > range[0] + 0.8 * (range[1] - range[0]), "the sphere's bright centre reached the middle rows (max " + max
        + ", range " + range[0] + ".." + range[1] + ")");
  }

  /**
   * Runs {@code volmr ARGS} in a child JVM with a 256 MiB heap (local runner, {@code conf}'s file
   * system and scratch folders), which exits on the first OutOfMemoryError; asserts it finished in
   * 180 s with exit 0 and {@code out/_SUCCESS}; returns what it printed.
   */
  private String renderInSmallHeap(Configuration conf, List<String> args, Path out, String what) throws Exception {
    List<String> cmd = new ArrayList<>(List.of(Paths.get(System.getProperty("java.home"), "bin", "java").toString(), "-Xmx256m",
        "-XX:+ExitOnOutOfMemoryError", "-Dlog4j.configuration=volmr-log4j.properties", "-cp",
        System.getProperty("java.class.path"), VolmrTool.class.getName()));
    for (String key : new String[] {"mapreduce.framework.name", "fs.defaultFS", "hadoop.tmp.dir",
        "mapreduce.jobtracker.staging.root.dir"}) {
      cmd.add("-D");
      cmd.add(key + "=" + conf.get(key));
    }
    cmd.addAll(args);
    Path log = tmp.resolve(out.getFileName() + ".log");
    Process child = new ProcessBuilder(cmd).redirectErrorStream(true).redirectOutput(log.toFile()).start();
    boolean done = child.waitFor(180, TimeUnit.SECONDS);
    if (!done) {
      child.destroyForcibly().waitFor();
    }
    String printed = Files.readString(log, StandardCharsets.UTF_8);
    assertTrue(done, what + " did not finish in 180 s:\n" + printed);
    assertEquals(0, child.exitValue(), what + " in a 256 MiB heap failed:\n" + printed);
    assertTrue(Files.exists(out.resolve("_SUCCESS")), printed);
    return printed;
  }

  /**
   * One brick (a 24^3 sphere) seen from +z fills most of a 4096x4096 frame: its footprint has
   * about 16.7 million rays, whose host arrays (96 bytes a ray before chunking) would take 1.5 GiB,
   * six times the child's heap; unchunked ({@code -D volmr.render.max-rays-per-launch=268435456})
   * the child dies of OutOfMemoryError within seconds. With the default bound it renders, and its
   * PFM equals, byte for byte, the same frame rendered here in launches of another size (runs of
   * tiles within a row, not bands); the frame is mirror-symmetric like the sphere, transparent in
   * the corners and dense in the middle.
   */
  @Test
  void aBrickFootprintLargerThanTheHeapIsRenderedInChunks() throws Exception {
    ClAssume.openClAvailable();
    Configuration conf = CliRunner.localConf(tmp);
    String nrrd = tmp.resolve("ball.nrrd").toString();
    String vol = tmp.resolve("ball").toString();
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "24,24,24", "--dtype", "uint8", "--out", nrrd).ok();
    CliRunner.run(conf, "import", nrrd, "--brick", "24", "--out", vol).ok();
    int size = 4096;
    List<String> scene = List.of("--projection", "dvr", "--view", "+z", "--size", size + "x" + size, "--step", "4", "--outputs",
        "pfm");
    Path out = tmp.resolve("footprint");
    List<String> args = new ArrayList<>(List.of("render", vol));
    args.addAll(scene);
    args.addAll(List.of("--out", out.toString()));
    String printed = renderInSmallHeap(conf, args, out, "the 4096x4096 DVR of one brick");
    assertTrue(printed.contains("1 bricks read"), printed);

    Path other = tmp.resolve("other-chunks");
    List<String> here = new ArrayList<>(List.of("-D", "volmr.render.max-rays-per-launch=100000", "render", vol));
    here.addAll(scene);
    here.addAll(List.of("--out", other.toString()));
    CliRunner.run(conf, here.toArray(new String[0])).ok();
    Path pfm = out.resolve("frame-00000.pfm");
    String header = "PF\n" + size + " " + size + "\n-1.0\n";
    assertEquals(header.length() + 12L * size * size, Files.size(pfm), "PFM of RGB floats");
    assertEquals(-1L, Files.mismatch(pfm, other.resolve("frame-00000.pfm")),
        "the frame rendered in launches of at most " + RenderKeys.MAX_RAYS_PER_LAUNCH.defaultValue()
            + " rays (child) and of 100,000 rays (here) differ");

    try (RandomAccessFile f = new RandomAccessFile(pfm.toFile(), "r")) {
      float[] top = pfmRow(f, header.length(), size, 700);
      float[] bottom = pfmRow(f, header.length(), size, size - 1 - 700);
      float[] middle = pfmRow(f, header.length(), size, size / 2);
      float worst = 0;
      for (int x = 0; x < size; x++) {
        for (int c = 0; c < 3; c++) {
          worst = Math.max(worst, Math.abs(top[3 * x + c] - top[3 * (size - 1 - x) + c]));
          worst = Math.max(worst, Math.abs(top[3 * x + c] - bottom[3 * x + c]));
          worst = Math.max(worst, Math.abs(middle[3 * x + c] - middle[3 * (size - 1 - x) + c]));
        }
      }
      assertTrue(worst <= 1e-3, "mirror asymmetry " + worst);
      float[] corner = pfmRow(f, header.length(), size, 0);
      assertEquals(0f, corner[0] + corner[1] + corner[2], "a corner is background");
      assertTrue(middle[3 * (size / 2)] > 0.2, "the middle is dense: " + middle[3 * (size / 2)]);
    }
  }

  /** Row {@code y} (top down) of a little-endian RGB PFM of {@code width} columns whose header has {@code header} bytes. */
  private static float[] pfmRow(RandomAccessFile f, int header, int width, int y) throws Exception {
    long rows = (f.length() - header) / (12L * width);
    byte[] bytes = new byte[12 * width];
    f.seek(header + 12L * width * (rows - 1 - y)); // PFM rows bottom to top
    f.readFully(bytes);
    float[] row = new float[3 * width];
    ByteBuffer.wrap(bytes).order(ByteOrder.LITTLE_ENDIAN).asFloatBuffer().get(row);
    return row;
  }

  /** Row {@code y} of a grey PNG, decoded without holding the image. */
  private static int[] pngRow(Path png, int y) throws Exception {
    try (ImageInputStream in = ImageIO.createImageInputStream(png.toFile())) {
      ImageReader r = ImageIO.getImageReaders(in).next();
      try {
        r.setInput(in, true, true);
        assertEquals(SIZE, r.getWidth(0));
        assertEquals(SIZE, r.getHeight(0));
        ImageReadParam p = r.getDefaultReadParam();
        p.setSourceRegion(new java.awt.Rectangle(0, y, SIZE, 1));
        return r.read(0, p).getRaster().getPixels(0, 0, SIZE, 1, (int[]) null);
      } finally {
        r.dispose();
      }
    }
  }
}
