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
}
