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
import org.volmr.render.Resample;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;

/**
 * Task memory does not grow with the frame: a child JVM with a 256 MiB heap renders (local runner,
 * so maps, reduce and the frame assembly all run in it) an 8192x8192 MIP, whose float image alone
 * is 256 MiB, at 2D scale 16 (rendered at 512x512, each raw tile row scaled up as it is written).
 * The PNG and PFM it writes are checked at rows spread over the frame against a 512x512 render of
 * the same view, scaled up here row by row.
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
    List<String> cmd = new ArrayList<>(List.of(Paths.get(System.getProperty("java.home"), "bin", "java").toString(), "-Xmx256m",
        "-XX:+ExitOnOutOfMemoryError", "-Dlog4j.configuration=volmr-log4j.properties", "-cp",
        System.getProperty("java.class.path"), VolmrTool.class.getName()));
    for (String key : new String[] {"mapreduce.framework.name", "fs.defaultFS", "hadoop.tmp.dir",
        "mapreduce.jobtracker.staging.root.dir"}) {
      cmd.add("-D");
      cmd.add(key + "=" + conf.get(key));
    }
    cmd.addAll(List.of("render", vol, "--projection", "mip", "--view", "30,20", "--size", SIZE + "x" + SIZE, "--scale",
        Integer.toString(SCALE), "--reducers", "2", "--out", out.toString()));
    Path log = tmp.resolve("child.log");
    Process child = new ProcessBuilder(cmd).redirectErrorStream(true).redirectOutput(log.toFile()).start();
    boolean done = child.waitFor(180, TimeUnit.SECONDS);
    if (!done) {
      child.destroyForcibly().waitFor();
    }
    String printed = Files.readString(log, StandardCharsets.UTF_8);
    assertTrue(done, "the 8192x8192 render did not finish in 180 s:\n" + printed);
    assertEquals(0, child.exitValue(), "the 8192x8192 render in a 256 MiB heap failed:\n" + printed);
    assertTrue(Files.exists(out.resolve("_SUCCESS")), printed);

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
