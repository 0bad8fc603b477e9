package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import java.util.Locale;
import java.util.SplittableRandom;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Job;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.CsvSource;
import org.volmr.image.FrameWriter;
import org.volmr.image.PfmReader;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;
import org.volmr.render.RenderKeys;
import org.volmr.volume.Brick;
import org.volmr.scene.SceneSpec;

/**
 * Invariant 1 through the job: the image does not depend on how the volume is bricked, split,
 * tiled or reduced. One float32 volume (100x90x80, smooth Marschner-Lobb plus noise) imported
 * with bricks of the whole volume, 64 and 37, rendered at one rotated view with 1 and 3 reducers,
 * screen tiles of 16 and 64 and 1 or all-in-a-block bricks per split. Six combinations cover every
 * brick size with both reducer counts, and every brick size and reducer count with both tile sizes
 * and both split settings; each projection is rendered once per combination (18 local jobs);
 * jittered lattices ({@code -jitter}) alike. Shaded DVR with a gradient opacity is among them: its
 * gradients read one voxel past each sample, through the ghost voxels (2, the import default).
 */
class BrickingInvarianceTest {
  static final int[] DIMS = {100, 90, 80};
  /** Brick sizes; the first is at least the largest dim: one brick holding the whole volume. */
  static final int[] BRICKS = {128, 64, 37};
  static final int SIZE = 96;
  /**
   * DVR images of different brickings may differ by this much (colour units, 0..1): each brick
   * composites its ray segment in float and the reducer composites the segments, so moving the
   * brick faces regroups the same float32 sums; the samples themselves are identical. MIP picks
   * one sample per pixel and must match exactly.
   */
  static final double DVR_BOUND = 1e-5;

  @TempDir
  static Path tmp;

  static Configuration conf;
  static org.apache.hadoop.fs.Path[] volumes = new org.apache.hadoop.fs.Path[BRICKS.length];
  static VolumeMeta[] metas = new VolumeMeta[BRICKS.length];
  static String view;

  @BeforeAll
  static void importThreeBrickings() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    SplittableRandom r = new SplittableRandom(2010);
    view = String.format(Locale.ROOT, "%.3f,%.3f", 360 * r.nextDouble(), 150 * r.nextDouble() - 75);
    int n = DIMS[0] * DIMS[1] * DIMS[2];
    byte[] b = new byte[4 * n];
    int i = 0;
    for (int z = 0; z < DIMS[2]; z++) {
      for (int y = 0; y < DIMS[1]; y++) {
        for (int x = 0; x < DIMS[0]; x++) {
          double ml = VolumeGenerator.marschnerLobb(VolumeGenerator.coordinate(x, DIMS[0]),
              VolumeGenerator.coordinate(y, DIMS[1]), VolumeGenerator.coordinate(z, DIMS[2]));
          DType.FLOAT32.put(b, i++, 100 * ml + 25 * r.nextDouble());
        }
      }
    }
    byte[] labels = org.volmr.testutil.LabelMaps.random(DIMS, 2010);
    int[] expectedBricks = {1, 2 * 2 * 2, 3 * 3 * 3};
    for (int k = 0; k < BRICKS.length; k++) {
      volumes[k] = new org.apache.hadoop.fs.Path(tmp.resolve("vol" + BRICKS[k]).toUri());
      VolumeMeta m = metas[k] = new BrickImporter(conf).withLabels(new ArraySource(DIMS, new double[] {1, 1, 1}, DType.UINT16,
          labels)).importVolume(new ArraySource(DIMS, new double[] {1, 1, 1}, DType.FLOAT32, b),
          new int[] {BRICKS[k], BRICKS[k], BRICKS[k]}, 2, volumes[k]);
      assertEquals(expectedBricks[k], m.bricks.size(), "bricks of " + BRICKS[k]);
    }
  }

  /** The label table of the label rows: 0 and 5 unlisted (the transfer function), 1 hidden, 2..4 coloured. */
  static org.volmr.scene.LabelTable labelTable() {
    org.volmr.scene.LabelTable t = new org.volmr.scene.LabelTable();
    t.labels.add(new org.volmr.scene.LabelTable.Entry(1, null, new double[] {1, 1, 1}, 1, false));
    t.labels.add(new org.volmr.scene.LabelTable.Entry(2, null, new double[] {1, 0, 0}, 1, true));
    t.labels.add(new org.volmr.scene.LabelTable.Entry(3, null, new double[] {0, 1, 0.2}, 0.5, true));
    t.labels.add(new org.volmr.scene.LabelTable.Entry(4, null, new double[] {0.1, 0.2, 1}, 0.8, true));
    return t;
  }

  @ParameterizedTest(name = "{0} {1} {2} {3}")
  @CsvSource({"mip, trilinear, ortho, whole", "mip, nearest, ortho, whole", "dvr, trilinear, ortho, whole",
      "minip, nearest, ortho, whole", "average, trilinear, ortho, whole", "sum, trilinear, ortho, whole",
      "slice, trilinear, ortho, whole", "iso, trilinear, ortho, whole", "mip, cubic, ortho, whole",
      "dvr, trilinear, inside, whole", "mip, nearest, inside, whole", "mip, nearest, ortho, cut", "dvr, trilinear, ortho, cut",
      "sum, cubic, inside, cut", "iso, trilinear, ortho, cut", "mip, nearest, ortho-jitter, whole",
      "dvr, trilinear, inside-jitter, whole", "sum, trilinear, ortho-jitter, cut", "iso, trilinear, ortho-jitter, whole",
      "dvr-shaded, trilinear, ortho, whole", "dvr-shaded, nearest, inside, whole",
      "dvr-labels, trilinear, ortho, whole", "dvr-labels, nearest, inside-jitter, cut", "dvr-labels-shaded, trilinear, ortho, whole",
      "mip-mask, nearest, ortho, whole", "average-mask, trilinear, inside, cut", "minip-mask, trilinear, ortho-jitter, whole",
      "iso-labels, trilinear, ortho, whole", "iso-labels, nearest, inside, cut"})
  void imageIndependentOfBrickingSplitsTilesAndReducers(String label, String interpolation, String camera, String cut)
      throws Exception {
    // dvr-shaded: DVR lit from the side, with a gradient opacity (both read one voxel past each sample, through the ghosts)
    boolean shaded = label.endsWith("-shaded");
    String projection = label.startsWith("dvr") ? "dvr" : label.replaceFirst("-.*", "");
    SceneSpec s = new SceneSpec();
    if ("cut".equals(cut)) {
      // a crop box with fractional faces, one inside the ghost layer of the 64 bricking's face at
      // x = 63.5 and one on the 37 bricking's face at y = 73.5, an oblique plane and one
      // parallel to z through the 37 bricking's ghost layer
      s.crop = new double[][] {{3.25, 63.3}, {10, 73}, {0, 71.6}};
      s.clipPlanes = new double[][] {{1, 2, -0.5, 120}, {0, 0, -3, -3 * 36.2}};
    }
    s.projection = projection;
    s.interpolation = interpolation;
    s.view = view;
    if (camera.endsWith("-jitter")) {
      // each ray's own lattice, hashed from its global pixel: the same whatever the bricking
      s.jitter = true;
      s.jitterSeed = 2010;
    }
    if (camera.startsWith("inside")) {
      // perspective with the eye inside the volume (inside a brick of every bricking)
      s.camera = "perspective";
      s.fov = 70;
      s.eye = new double[] {41.3, 52.7, 33.1};
      s.center = new double[] {70, 20, 60};
    }
    if ("iso".equals(projection)) {
      s.iso = 70.0;
    }
    if (label.endsWith("-mask")) {
      // only samples of labels 2 and 3 count: boundaries of the mask cross every brick face
      s.maskLabels = new int[] {2, 3};
    }
    if ("iso-labels".equals(label)) {
      // the surface of labels 2 and 4 (their indicator at 0.5)
      s.iso = null;
      s.isoLabels = new int[] {2, 4};
    }
    s.width = SIZE;
    s.height = SIZE;
    s.step = 0.5;
    s.ertThreshold = 1.0;
    if ("dvr".equals(projection)) {
      // faint enough that every ray crosses the whole volume, so every brick face is composited across
      TransferFunction tf = new TransferFunction();
      tf.space = "normalized";
      tf.points.add(new TransferFunction.Point(0.0, 0, 0, 0, 0));
      tf.points.add(new TransferFunction.Point(0.4, 0.2, 0.5, 0.9, 0.01));
      tf.points.add(new TransferFunction.Point(0.8, 0.9, 0.6, 0.2, 0.03));
      tf.points.add(new TransferFunction.Point(1.0, 1, 1, 1, 0.08));
      s.transferFunction = tf;
      if (label.startsWith("dvr-labels")) {
        // each sample coloured by its nearest voxel's label: label boundaries cross every brick face
        s.labels = labelTable();
      }
      if (shaded) {
        s.shade = true;
        s.light = new double[] {35, -20};
        tf.gradientOpacity = java.util.List.of(new TransferFunction.GradientPoint(0, 0.2),
            new TransferFunction.GradientPoint(30, 1));
      }
    }
    // (brick index, reducers, tile size, bricks per split)
    int[][] combos = {{0, 1, 64, 0}, {0, 3, 16, 1}, {1, 1, 16, 1}, {1, 3, 64, 0}, {2, 1, 64, 1}, {2, 3, 16, 0}};
    PfmReader base = null;
    String baseName = null;
    for (int[] c : combos) {
      String name = String.format(Locale.ROOT, "%s-%s-%s-%s-brick%d-r%d-tile%d-bps%d", label, interpolation, camera, cut,
          BRICKS[c[0]], c[1], c[2], c[3]);
      Configuration jc = new Configuration(conf);
      jc.setInt(RenderKeys.TILE_SIZE.key(), c[2]);
      jc.setInt(JobKeys.BRICKS_PER_SPLIT.key(), c[3]);
      Path out = tmp.resolve(name);
      Job job = RenderJob.run(jc, volumes[c[0]], s.build(), new org.apache.hadoop.fs.Path(out.toUri()), c[1]);
      // the settings took effect: every brick read once, in one split each or all in one (a 2.9 MB
      // file lies in one block of the local file system)
      long bricks = job.getCounters().findCounter(RenderCounters.BRICKS_READ).getValue();
      assertEquals(new org.volmr.render.RenderPlan(s.build(), metas[c[0]], true).neededBricks().size(), bricks, name + ": bricks read (all the scene needs)");
      Job probe = Job.getInstance(job.getConfiguration());
      assertEquals(c[3] == 1 ? bricks : 1, new VolumeInputFormat().getSplits(probe).size(), name + ": input splits");
      PfmReader img = CliRunner.readPfm(out.resolve(FrameWriter.stem(0) + ".pfm"));
      assertEquals(SIZE, img.width);
      assertEquals(SIZE, img.height);
      if (base == null) {
        base = img;
        baseName = name;
        double need = "dvr".equals(projection) ? 0.05 : "iso".equals(projection) ? 0.2 : 10;
        assertTrue(Images.spread(base.data) > need, name + ": image has structure");
        continue;
      }
      switch (projection) {
        case "mip":
        case "minip":
        case "slice": {
          // one sample (or the max/min of samples) per pixel: exactly the same whatever the bricking
          int diff = Images.countDiff(base.data, img.data);
          assertEquals(0, diff, name + " vs " + baseName + " at view " + view + ": " + diff + " pixels differ");
          break;
        }
        case "iso": {
          // the same crossings, except where a sample lies within float rounding of the iso value
          int off = 0;
          for (int p = 0; p < base.data.length; p++) {
            if (Math.abs(base.data[p] - img.data[p]) > 1e-4) {
              off++;
            }
          }
          assertTrue(off <= base.data.length / 500, name + " vs " + baseName + ": " + off + " isosurface pixels differ");
          break;
        }
        default: {
          // float sums regrouped at brick faces: DVR in colour units, average and sum relative to the image's scale
          double scale = "dvr".equals(projection) ? 1 : Images.spread(base.data) + Math.abs(base.data[0]);
          double err = Images.maxAbsDiff(base.data, img.data);
          assertTrue(err <= DVR_BOUND * scale, name + " vs " + baseName + " at view " + view + ": differs by " + err + " > "
              + DVR_BOUND * scale);
        }
      }
    }
  }
}
