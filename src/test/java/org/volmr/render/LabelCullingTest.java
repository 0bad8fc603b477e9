package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.scene.LabelTable;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.store.BrickImporter;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ArraySource;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeMeta;

/**
 * Bricks culled by their label sets: DVR drops a brick whose every label is hidden, masked
 * projections one holding no label of the mask, the labels' isosurface one holding none of its
 * labels; every other brick is kept.
 */
class LabelCullingTest {
  @TempDir
  static Path tmp;

  @Test
  void bricksCulledByTheirLabels() throws Exception {
    // 16x8x8 in bricks of 8 (ghost 1): x < 9 holds label 1, x >= 9 label 2 (brick 0 sees label 1 only,
    // brick 1 sees 1 in its ghost layer at x = 7 and 8 and 2 elsewhere)
    int[] dims = {16, 8, 8};
    byte[] labels = new byte[2 * 16 * 8 * 8];
    for (int v = 0; v < 16 * 8 * 8; v++) {
      DType.UINT16.put(labels, v, v % 16 < 9 ? 1 : 2);
    }
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(tmp.resolve("v").toUri());
    new BrickImporter(new Configuration()).withLabels(new ArraySource(dims, new double[] {1, 1, 1}, DType.UINT16, labels))
        .importVolume(ArraySource.randomFloat(dims, new double[] {1, 1, 1}, 5, 1, 2), new int[] {8, 8, 8}, 1, dir);
    VolumeMeta meta = VolumeStore.readMeta(new Configuration(), dir);
    BrickInfo b0 = meta.bricks.get(0);
    BrickInfo b1 = meta.bricks.get(1);
    assertEquals(java.util.List.of(1), java.util.Arrays.stream(b0.labels).boxed().toList());
    assertEquals(java.util.List.of(1, 2), java.util.Arrays.stream(b1.labels).boxed().toList());

    SceneSpec dvr = new SceneSpec();
    dvr.projection = "dvr";
    dvr.labels = new LabelTable();
    dvr.labels.labels.add(new LabelTable.Entry(1, null, new double[] {1, 0, 0}, 1, false));
    assertFalse(needed(dvr, meta, b0), "DVR: every label of brick 0 hidden");
    assertTrue(needed(dvr, meta, b1), "DVR: brick 1 shows label 2 by the transfer function");
    dvr.labels.labels.get(0).visible = true;
    dvr.labels.labels.get(0).opacity = 0;
    assertFalse(needed(dvr, meta, b0), "DVR: an opacity of 0 hides as well");
    dvr.labels.labels.get(0).opacity = 0.5;
    assertTrue(needed(dvr, meta, b0), "DVR: a visible label keeps its brick");

    SceneSpec mip = new SceneSpec();
    mip.projection = "mip";
    mip.maskLabels = new int[] {2};
    assertFalse(needed(mip, meta, b0), "mask 2: brick 0 holds none");
    assertTrue(needed(mip, meta, b1), "mask 2: brick 1 holds it");

    SceneSpec iso = new SceneSpec();
    iso.projection = "iso";
    iso.isoLabels = new int[] {2};
    assertFalse(needed(iso, meta, b0), "labels' isosurface of 2: brick 0's indicator is 0 throughout");
    assertTrue(needed(iso, meta, b1), "labels' isosurface of 2: brick 1 holds it");
  }

  static boolean needed(SceneSpec s, VolumeMeta meta, BrickInfo b) {
    s.view = "+z";
    s.width = 32;
    s.height = 32;
    Scene scene = s.build();
    return BrickCulling.needed(scene, meta, b, new FrameGeometry(scene, 0, meta), 0);
  }
}
