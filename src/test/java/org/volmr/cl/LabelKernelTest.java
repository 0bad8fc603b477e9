package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import java.util.SplittableRandom;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.LabelTable;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ArraySource;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Images;
import org.volmr.testutil.InProcessRender;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeMeta;

/**
 * DVR coloured by labels ({@code render --labels}): the kernel against the double-precision
 * reference on random volumes with random label maps and random label tables (hidden, coloured
 * and unlisted labels), nearest and trilinear, shaded and not, within the DVR bound of
 * KernelVsReferenceTest (1e-5 colour units: the same samples, composited in float); and the
 * labels visibly change the image (the reference with and without the table differ by far more).
 */
class LabelKernelTest {
  static final double DVR_BOUND = 1e-5;

  @TempDir
  static Path tmp;

  @BeforeAll
  static void needOpenCl() {
    ClAssume.openClAvailable();
  }

  static LabelTable randomTable(SplittableRandom r) {
    LabelTable t = new LabelTable();
    for (int l = 0; l < 6; l++) {
      int kind = r.nextInt(3); // 0 unlisted, 1 hidden, 2 coloured
      if (kind > 0) {
        t.labels.add(new LabelTable.Entry(l, null, new double[] {r.nextDouble(), r.nextDouble(), r.nextDouble()},
            r.nextDouble(), kind == 2));
      }
    }
    if (t.labels.isEmpty()) {
      t.labels.add(new LabelTable.Entry(2, null, new double[] {1, 0, 0}, 1, true));
    }
    return t;
  }

  @Test
  void labelledDvrMatchesTheReference() throws Exception {
    double worstChange = Double.POSITIVE_INFINITY;
    for (int i = 0; i < 8; i++) {
      long seed = 2700 + i;
      SplittableRandom r = new SplittableRandom(seed);
      int[] dims = {20 + r.nextInt(24), 20 + r.nextInt(24), 20 + r.nextInt(24)};
      double[] sp = {0.6 + r.nextDouble(), 0.6 + r.nextDouble(), 0.6 + r.nextDouble()};
      Configuration conf = new Configuration();
      org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("v" + seed).toUri());
      int brick = 5 + r.nextInt(20);
      boolean shaded = i % 2 == 1;
      String interpolation = i % 4 < 2 ? "trilinear" : "nearest";
      new BrickImporter(conf).withLabels(new ArraySource(dims, sp, DType.UINT16, org.volmr.testutil.LabelMaps.random(dims, seed)))
          .importVolume(ArraySource.randomFloat(dims, sp, seed, -50, 150), new int[] {brick, brick, brick}, shaded ? 2 : 1, dir);
      VolumeMeta meta = VolumeStore.readMeta(conf, dir);
      SceneSpec s = new SceneSpec();
      s.projection = "dvr";
      s.interpolation = interpolation;
      s.view = (r.nextDouble() * 360) + "," + (r.nextDouble() * 170 - 85);
      s.width = 24 + r.nextInt(30);
      s.height = 24 + r.nextInt(30);
      s.step = 0.3 + r.nextDouble();
      s.ertThreshold = 1.0;
      TransferFunction tf = new TransferFunction();
      tf.space = "normalized";
      tf.points.add(new TransferFunction.Point(0, 0.5, 0.5, 0.5, 0.02));
      tf.points.add(new TransferFunction.Point(1, 1, 1, 1, 0.2));
      tf.unitDistance = 0.5 + r.nextDouble();
      s.transferFunction = tf;
      s.shade = shaded;
      s.labels = randomTable(r);
      short[] labels = VolumeStore.readLabels(conf, dir, meta);
      org.volmr.volume.Volume volume = VolumeStore.readVolume(conf, dir);
      float[] ref = new ReferenceRenderer(volume, meta, s.build()).withLabels(labels).render(0);
      float[] cl = InProcessRender.render(new Configuration(), dir, s.build(), 0, 8 + r.nextInt(40));
      assertEquals(ref.length, cl.length);
      double err = Images.maxAbsDiff(ref, cl);
      assertTrue(err <= DVR_BOUND, "case " + i + " (" + interpolation + (shaded ? ", shaded" : "") + "): labelled DVR error "
          + err + " > " + DVR_BOUND);
      SceneSpec plain = s.copy();
      plain.labels = null;
      float[] without = new ReferenceRenderer(volume, meta, plain.build()).render(0);
      worstChange = Math.min(worstChange, Images.maxAbsDiff(ref, without));
    }
    assertTrue(worstChange > 100 * DVR_BOUND, "the labels change every image, by " + worstChange + " at least");
  }

  @Test
  void aVolumeWithoutLabelsRefusesATable() throws Exception {
    Configuration conf = new Configuration();
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("plain").toUri());
    int[] dims = {9, 8, 7};
    new BrickImporter(conf).importVolume(ArraySource.randomFloat(dims, new double[] {1, 1, 1}, 1, 0, 1), new int[] {5, 5, 5}, 1,
        dir);
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.labels = randomTable(new SplittableRandom(3));
    VolumeMeta meta = VolumeStore.readMeta(conf, dir);
    String m = org.junit.jupiter.api.Assertions.assertThrows(IllegalArgumentException.class,
        () -> s.build().requireServable(meta)).getMessage();
    assertTrue(m.contains("this volume has no label map; import it with --labels"), m);
  }

  /** A random volume with a random label map ({@link org.volmr.testutil.LabelMaps}) imported at a random brick size. */
  static org.apache.hadoop.fs.Path labelledVolume(long seed, SplittableRandom r, int ghost) throws Exception {
    int[] dims = {20 + r.nextInt(24), 20 + r.nextInt(24), 20 + r.nextInt(24)};
    double[] sp = {0.6 + r.nextDouble(), 0.6 + r.nextDouble(), 0.6 + r.nextDouble()};
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("m" + seed).toUri());
    int brick = 5 + r.nextInt(20);
    new BrickImporter(new Configuration()).withLabels(new ArraySource(dims, sp, DType.UINT16,
        org.volmr.testutil.LabelMaps.random(dims, seed))).importVolume(ArraySource.randomFloat(dims, sp, seed, -50, 150),
        new int[] {brick, brick, brick}, ghost, dir);
    return dir;
  }

  /**
   * --mask-labels: MIP, MinIP, average, sum and slices counting only samples of the mask's labels
   * against the reference: nearest MIP, MinIP and slices exactly, the rest (float sums, trilinear
   * samples) within KernelVsReferenceTest's MIP bound (1e-5 of the value range, sums of their
   * image's scale); the mask changes every image.
   */
  @Test
  void maskedProjectionsMatchTheReference() throws Exception {
    String[] projections = {"mip", "minip", "average", "sum", "slice"};
    for (int i = 0; i < 10; i++) {
      long seed = 2800 + i;
      SplittableRandom r = new SplittableRandom(seed);
      org.apache.hadoop.fs.Path dir = labelledVolume(seed, r, 1);
      Configuration conf = new Configuration();
      VolumeMeta meta = VolumeStore.readMeta(conf, dir);
      SceneSpec s = new SceneSpec();
      s.projection = projections[i % projections.length];
      s.interpolation = i < 5 ? "nearest" : "trilinear";
      s.view = (r.nextDouble() * 360) + "," + (r.nextDouble() * 170 - 85);
      s.width = 24 + r.nextInt(30);
      s.height = 24 + r.nextInt(30);
      s.step = 0.3 + r.nextDouble();
      s.slice = r.nextDouble() * 4 - 2;
      s.maskLabels = new int[] {1 + r.nextInt(2), 3 + r.nextInt(3)};
      org.volmr.volume.Volume volume = VolumeStore.readVolume(conf, dir);
      short[] labels = VolumeStore.readLabels(conf, dir, meta);
      float[] ref = new ReferenceRenderer(volume, meta, s.build()).withLabels(labels).render(0);
      float[] cl = InProcessRender.render(new Configuration(), dir, s.build(), 0, 8 + r.nextInt(40));
      SceneSpec plain = s.copy();
      plain.maskLabels = null;
      float[] all = new ReferenceRenderer(volume, meta, plain.build()).render(0);
      String at = "case " + i + " (" + s.projection + ", " + s.interpolation + ")";
      assertTrue(Images.countDiff(ref, all) > ref.length / 50, at + ": the mask changes the image");
      if ("nearest".equals(s.interpolation) && !"average".equals(s.projection) && !"sum".equals(s.projection)) {
        assertEquals(0, Images.countDiff(ref, cl), at + ": masked nearest differs from the reference");
      } else {
        double range = meta.valueRange[1] - meta.valueRange[0];
        double scale = "sum".equals(s.projection) ? Images.spread(ref) + range : range;
        double err = Images.maxAbsDiff(ref, cl);
        assertTrue(err <= 1e-5 * scale, at + ": masked error " + err + " > " + 1e-5 * scale);
      }
    }
  }

  /**
   * --iso-labels: the isosurface at 0.5 of the labels' indicator against the reference, with
   * isosurfaceMatchesReference's bound: outside rays with a sample within 1e-4 of 0.5, hit and miss
   * agree, depth within 1e-4 of a step, shading within 1e-4.
   */
  @Test
  void labelIsosurfaceMatchesTheReference() throws Exception {
    int checked = 0;
    for (int i = 0; i < 6; i++) {
      long seed = 2900 + i;
      SplittableRandom r = new SplittableRandom(seed);
      org.apache.hadoop.fs.Path dir = labelledVolume(seed, r, 2);
      Configuration conf = new Configuration();
      VolumeMeta meta = VolumeStore.readMeta(conf, dir);
      SceneSpec s = new SceneSpec();
      s.projection = "iso";
      s.isoLabels = new int[] {r.nextInt(6), r.nextInt(6)};
      s.interpolation = i % 3 == 2 ? "nearest" : "trilinear";
      s.view = (r.nextDouble() * 360) + "," + (r.nextDouble() * 170 - 85);
      s.width = 40;
      s.height = 36;
      s.step = 0.3 + 0.7 * r.nextDouble();
      ReferenceRenderer ref = new ReferenceRenderer(VolumeStore.readVolume(conf, dir), meta, s.build())
          .withLabels(VolumeStore.readLabels(conf, dir, meta));
      float[] rawRef = ref.renderRaw(0);
      float[] margins = ref.isoMargins();
      float[] shadeRef = org.volmr.render.Compositing.finish(s.build().projectionMode(), rawRef, 40 * 36, s.build(), meta);
      float[] depthRef = org.volmr.render.Compositing.depth(rawRef, 40 * 36);
      float[] shadeCl = InProcessRender.render(conf, dir, s.build(), 0, 16);
      float[] depthCl = InProcessRender.depth(conf, dir, s.build(), 0, 16);
      double dt = s.build().worldStep(meta);
      int hits = 0;
      for (int p = 0; p < shadeRef.length; p++) {
        if (margins[p] < 1e-4) {
          continue;
        }
        checked++;
        boolean hitRef = Float.isFinite(rawRef[2 * p]);
        assertEquals(hitRef, depthCl[p] != 0, "case " + i + " pixel " + p + ": hit/miss differs");
        if (hitRef) {
          hits++;
          assertEquals(depthRef[p], depthCl[p], 1e-4 * dt, "case " + i + " pixel " + p + ": depth");
          assertEquals(shadeRef[p], shadeCl[p], 1e-4, "case " + i + " pixel " + p + ": shade");
        }
      }
      assertTrue(hits > 50, "case " + i + ": the labels' surface covers the image (" + hits + " hits)");
    }
    assertTrue(checked > 6 * 40 * 36 * 0.5, "most pixels are unambiguous: " + checked);
  }
}
