package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.SplittableRandom;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.FrameWriter;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;
import org.volmr.testutil.InProcessRender;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;

/**
 * Pre-integrated DVR (VOLMR_PREINT, {@link org.volmr.render.PreIntegration}) against the
 * double-precision reference, which integrates every segment exactly: random transfer functions
 * with sharp features, float and 8-bit voxels, nearest, trilinear and cubic samples, orthographic and
 * perspective cameras, one ray per work-item and 16-ray packets, bricks of 3, 7 and the whole
 * volume. The kernels interpolate a 256 x 256 table, so they match the reference to the table's
 * accuracy; the post-classified kernel, on the same inputs, lies far outside it, and the bricks
 * agree with each other to float rounding (each segment is rendered once, by the brick that owns
 * its back sample, which reads the front one through its ghosts). A volume with too few ghosts or
 * too long a step is refused up front.
 */
class PreIntegratedKernelTest {
  static final int[] DIMS = {15, 13, 14};

  @TempDir
  static Path tmp;

  static Configuration conf;
  static org.apache.hadoop.fs.Path[] floatDirs;
  static org.apache.hadoop.fs.Path[] byteDirs;
  static org.apache.hadoop.fs.Path[] cubicFloatDirs;
  static org.apache.hadoop.fs.Path[] cubicByteDirs;
  static org.apache.hadoop.fs.Path thinGhosts;
  static Volume floatVolume;
  static Volume byteVolume;
  static VolumeMeta floatMeta;
  static VolumeMeta byteMeta;

  @BeforeAll
  static void volumes() throws Exception {
    ClAssume.openClAvailable();
    conf = new Configuration();
    int n = DIMS[0] * DIMS[1] * DIMS[2];
    byte[] f = new byte[4 * n];
    byte[] u8 = new byte[n];
    SplittableRandom r = new SplittableRandom(2001);
    int i = 0;
    for (int z = 0; z < DIMS[2]; z++) {
      for (int y = 0; y < DIMS[1]; y++) {
        for (int x = 0; x < DIMS[0]; x++) {
          double ml = VolumeGenerator.marschnerLobb(VolumeGenerator.coordinate(x, DIMS[0]), VolumeGenerator.coordinate(y, DIMS[1]),
              VolumeGenerator.coordinate(z, DIMS[2]));
          double v = 100 * ml + 8 * r.nextDouble();
          DType.FLOAT32.put(f, i, v);
          DType.UINT8.put(u8, i, Math.min(255, Math.max(0, Math.round(v * 2.2))));
          i++;
        }
      }
    }
    double[] sp = {1.0, 0.8, 1.3};
    int[] bricks = {3, 7, 16};
    floatDirs = new org.apache.hadoop.fs.Path[bricks.length];
    byteDirs = new org.apache.hadoop.fs.Path[bricks.length];
    cubicFloatDirs = new org.apache.hadoop.fs.Path[bricks.length];
    cubicByteDirs = new org.apache.hadoop.fs.Path[bricks.length];
    for (int k = 0; k < bricks.length; k++) {
      int[] b = {bricks[k], bricks[k], bricks[k]};
      floatDirs[k] = new org.apache.hadoop.fs.Path(tmp.resolve("f" + bricks[k]).toUri());
      byteDirs[k] = new org.apache.hadoop.fs.Path(tmp.resolve("u" + bricks[k]).toUri());
      new BrickImporter(conf).importVolume(new ArraySource(DIMS, sp, DType.FLOAT32, f), b, 2, floatDirs[k]);
      new BrickImporter(conf).importVolume(new ArraySource(DIMS, sp, DType.UINT8, u8), b, 2, byteDirs[k]);
      // cubic pre-integration reads one more ghost
      cubicFloatDirs[k] = new org.apache.hadoop.fs.Path(tmp.resolve("cf" + bricks[k]).toUri());
      cubicByteDirs[k] = new org.apache.hadoop.fs.Path(tmp.resolve("cu" + bricks[k]).toUri());
      new BrickImporter(conf).importVolume(new ArraySource(DIMS, sp, DType.FLOAT32, f), b, 3, cubicFloatDirs[k]);
      new BrickImporter(conf).importVolume(new ArraySource(DIMS, sp, DType.UINT8, u8), b, 3, cubicByteDirs[k]);
    }
    thinGhosts = new org.apache.hadoop.fs.Path(tmp.resolve("ghost1").toUri());
    new BrickImporter(conf).importVolume(new ArraySource(DIMS, sp, DType.FLOAT32, f), new int[] {7, 7, 7}, 1, thinGhosts);
    floatMeta = VolumeStore.readMeta(conf, floatDirs[0]);
    byteMeta = VolumeStore.readMeta(conf, byteDirs[0]);
    floatVolume = VolumeStore.readVolume(conf, floatDirs[0]);
    byteVolume = VolumeStore.readVolume(conf, byteDirs[0]);
  }

  /** A transfer function over normalized values with a few sharp opacity spikes and one opaque plateau. */
  static TransferFunction sharpTf(SplittableRandom r) {
    TransferFunction tf = new TransferFunction();
    tf.space = "normalized";
    tf.unitDistance = 0.5 + r.nextDouble();
    tf.integration = TransferFunction.PREINTEGRATED;
    double v = 0;
    tf.points.add(new TransferFunction.Point(0, 0, 0, 0, 0));
    while (v < 0.9) {
      v += 0.05 + 0.15 * r.nextDouble();
      double w = 0.005 + 0.02 * r.nextDouble();
      tf.points.add(new TransferFunction.Point(Math.min(v, 0.97), 0, 0, 0, 0));
      tf.points.add(new TransferFunction.Point(Math.min(v + w, 0.98), r.nextDouble(), r.nextDouble(), r.nextDouble(),
          r.nextInt(5) == 0 ? 1 : 0.2 + 0.6 * r.nextDouble()));
      tf.points.add(new TransferFunction.Point(Math.min(v + 2 * w, 0.99), 0, 0, 0, 0));
      v += 2 * w;
    }
    tf.points.add(new TransferFunction.Point(1, 0.3, 0.3, 0.3, 0.05));
    return tf;
  }

  static Scene scene(TransferFunction tf, String interpolation, String camera, String view, double step) {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = interpolation;
    s.camera = camera;
    s.view = view;
    s.fov = 50;
    s.width = 22;
    s.height = 20;
    s.step = step;
    s.ertThreshold = 1;
    s.transferFunction = tf;
    return s.build();
  }

  static Configuration packets(String packet) {
    Configuration c = new Configuration(conf);
    c.set(ClKeys.PACKET.key(), packet);
    return c;
  }

  @Test
  void matchesTheExactReferenceAtEveryBrickingAndPostClassificationDoesNot() throws Exception {
    SplittableRandom r = new SplittableRandom(77);
    // cubic's cameras and steps drawn apart, so the other samplers' cases stay as they were
    SplittableRandom cubicR = new SplittableRandom(78);
    int cases = 0;
    double worstCubic = 0;
    double worstCubicKernel = 0;
    double worstKernel = 0;
    double worstTable = 0;
    double worstRatio = 0;
    for (int trial = 0; trial < 4; trial++) {
      TransferFunction tf = sharpTf(r);
      TransferFunction post = tf.copy();
      post.integration = TransferFunction.POST;
      for (String interp : new String[] {"trilinear", "nearest", "cubic"}) {
        boolean cubic = "cubic".equals(interp);
        SplittableRandom draw = cubic ? cubicR : r;
        for (String cam : new String[] {"orthographic", "perspective"}) {
          String view = (draw.nextInt(360) - 180) + "," + (draw.nextInt(120) - 60);
          double step = 0.3 + 0.7 * draw.nextDouble();
          for (boolean bytes : new boolean[] {false, true}) {
            Volume vol = bytes ? byteVolume : floatVolume;
            VolumeMeta meta = bytes ? byteMeta : floatMeta;
            org.apache.hadoop.fs.Path[] dirs = cubic ? (bytes ? cubicByteDirs : cubicFloatDirs) : bytes ? byteDirs : floatDirs;
            Scene s = scene(tf, interp, cam, view, step);
            float[] exact = new ReferenceRenderer(vol, meta, s).render(0);
            float[] tabled = new ReferenceRenderer(vol, meta, s).withPreIntegrationTable().render(0);
            String what = "trial " + trial + " " + interp + " " + cam + " view " + view + " step " + step
                + (bytes ? " uint8" : " float");
            assertTrue(Images.spread(exact) > 0.02, what + ": has structure");
            // the same scene post-classified misses what pre-integration catches
            double postErr = Images.maxAbsDiff(exact,
                InProcessRender.render(packets("16"), dirs[1], scene(post, interp, cam, view, step), 0, 8));
            assertTrue(postErr > 0.05, what + ": post-classification differs from the exact integral by only " + postErr);
            float[] first = null;
            for (org.apache.hadoop.fs.Path dir : dirs) {
              for (String packet : new String[] {"0", "16"}) {
                float[] got = InProcessRender.render(packets(packet), dir, s, 0, 8);
                String at = what + " " + dir.getName() + " packet " + packet;
                double err = Images.maxAbsDiff(tabled, got);
                worstKernel = Math.max(worstKernel, err);
                assertTrue(err <= 2e-5, at + ": error " + err + " against the reference through the same table");
                double tableErr = Images.maxAbsDiff(exact, got);
                worstTable = Math.max(worstTable, tableErr);
                if (cubic) {
                  worstCubic = Math.max(worstCubic, tableErr);
                  worstCubicKernel = Math.max(worstCubicKernel, err);
                }
                worstRatio = Math.max(worstRatio, tableErr / postErr);
                assertTrue(tableErr <= 0.2 * postErr && tableErr <= 0.05, at + ": error " + tableErr
                    + " against the exact integrals, post-classification's " + postErr);
                if (first == null) {
                  first = got;
                } else {
                  assertTrue(Images.maxAbsDiff(first, got) <= 2e-5, at + ": bricks and kernels disagree by "
                      + Images.maxAbsDiff(first, got));
                }
                cases++;
              }
            }
          }
        }
      }
    }
    // measured 2026-12-16: worst 4.5e-6 against the tabled reference, 0.0285 against the exact
    // integrals, at most 0.097 of post-classification's error
    // cubic (2026-12-24, ghost 3): worst 7.8e-6 against the tabled reference, 0.0153 against the
    // exact integrals, within the same bounds
    System.out.println("pre-integrated: worst " + worstKernel + " against the table, " + worstTable
        + " against the exact integrals (cubic " + worstCubicKernel + ", " + worstCubic + ")");
    assertTrue(cases == 4 * 3 * 2 * 2 * 3 * 2, "cases " + cases);
    assertTrue(worstTable > worstKernel, "the table's interpolation shows against the exact integrals");
  }

  @Test
  void renderPreintegrateSelectsItAndRefusesThinGhostsWithExit2() throws Exception {
    Configuration local = CliRunner.localConf(tmp);
    Path out = tmp.resolve("cli-pre");
    CliRunner.run(local, "render", tmp.resolve("f7").toString(), "--projection", "dvr", "--preintegrate",
        "--view", "30,20", "--size", "24x20", "--step", "0.5", "--out", out.toString()).ok();
    Path post = tmp.resolve("cli-post");
    CliRunner.run(local, "render", tmp.resolve("f7").toString(), "--projection", "dvr",
        "--view", "30,20", "--size", "24x20", "--step", "0.5", "--out", post.toString()).ok();
    float[] a = CliRunner.readPfm(out.resolve(FrameWriter.stem(0) + ".pfm")).data;
    float[] b = CliRunner.readPfm(post.resolve(FrameWriter.stem(0) + ".pfm")).data;
    assertTrue(Images.maxAbsDiff(a, b) > 1e-4, "--preintegrate changes the image");
    CliRunner.Result bad = CliRunner.run(local, "render", tmp.resolve("ghost1").toString(),
        "--projection", "dvr", "--preintegrate", "--view", "30,20", "--size", "24x20", "--out", tmp.resolve("cli-bad").toString());
    assertTrue(bad.exit == 2 && bad.errLines().get(0).contains("needs bricks with 2 ghost voxels"), bad.describe());
    assertTrue(!Files.exists(tmp.resolve("cli-bad")), "nothing written");
  }

  @Test
  void tooFewGhostsOrTooLongAStepIsRefusedUpFront() throws Exception {
    TransferFunction tf = sharpTf(new SplittableRandom(1));
    Scene s = scene(tf, "trilinear", "orthographic", "30,20", 0.7);
    String m = assertThrows(IllegalArgumentException.class, () -> InProcessRender.render(conf, thinGhosts, s, 0, 8)).getMessage();
    assertTrue(m.contains("a pre-integrated transfer function needs bricks with 2 ghost voxels, this volume has 1")
        && m.contains("--ghost 2"), m);
    Scene longStep = scene(tf, "trilinear", "orthographic", "30,20", 1.5);
    m = assertThrows(IllegalArgumentException.class, () -> InProcessRender.render(conf, floatDirs[1], longStep, 0, 8))
        .getMessage();
    assertTrue(m.contains("a pre-integrated transfer function needs --step <= 1 voxel"), m);
  }

  /**
   * Pre-integrated DVR on jittered lattices: the segments run between each ray's own samples, the
   * entry and exit segments to its own first and last; the kernels within 2e-5 of the reference
   * through the same table at every bricking, packets or not, orthographic and perspective; the
   * jitter changes the image by far more.
   */
  @Test
  void jitteredLatticesMatchTheTabledReference() throws Exception {
    SplittableRandom r = new SplittableRandom(79);
    for (String cam : new String[] {"orthographic", "perspective"}) {
      TransferFunction tf = sharpTf(r);
      String view = (r.nextInt(360) - 180) + "," + (r.nextInt(120) - 60);
      double step = 0.3 + 0.7 * r.nextDouble();
      SceneSpec spec = scene(tf, "trilinear", cam, view, step).toSpec();
      spec.jitter = true;
      spec.jitterSeed = 1 + r.nextInt(1000);
      Scene s = spec.build();
      float[] tabled = new ReferenceRenderer(floatVolume, floatMeta, s).withPreIntegrationTable().render(0);
      float[] plain = new ReferenceRenderer(floatVolume, floatMeta, scene(tf, "trilinear", cam, view, step))
          .withPreIntegrationTable().render(0);
      String what = cam + " view " + view + " step " + step;
      assertTrue(Images.maxAbsDiff(tabled, plain) > 1e-3, what + ": jitter changes the image by only "
          + Images.maxAbsDiff(tabled, plain));
      for (org.apache.hadoop.fs.Path dir : floatDirs) {
        for (String packet : new String[] {"0", "16"}) {
          double err = Images.maxAbsDiff(tabled, InProcessRender.render(packets(packet), dir, s, 0, 8));
          assertTrue(err <= 2e-5, what + " " + dir.getName() + " packet " + packet + ": jittered error " + err);
        }
      }
    }
  }
}
