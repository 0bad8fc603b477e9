package org.volmr.render;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;

import java.util.Random;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.ValueSource;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;

/** The reference on a subset of the pixels (what the error budget samples) is the whole render's on those pixels, bit for bit. */
class PixelSubsetReferenceTest {
  @ParameterizedTest
  @ValueSource(strings = {"mip", "average", "sum", "dvr", "iso"})
  void aSubsetRenderEqualsTheWholeRenderOnItsPixels(String projection) {
    int[] dims = {12, 10, 9};
    VolumeMeta meta = TestMetas.of(dims, new int[] {16, 16, 16}, new double[] {1, 1.2, 0.9});
    float[] v = new float[dims[0] * dims[1] * dims[2]];
    Random r = new Random(3);
    for (int i = 0; i < v.length; i++) {
      v[i] = r.nextFloat();
    }
    Volume vol = new Volume(dims, meta.spacing, v);
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.view = "30,20";
    s.width = 21;
    s.height = 17;
    s.step = 0.5;
    s.jitter = !"iso".equals(projection);
    Scene scene = s.build();
    boolean[] only = new boolean[21 * 17];
    for (int i = 0; i < only.length; i++) {
      only[i] = r.nextInt(3) == 0;
    }
    float[] whole = new ReferenceRenderer(vol, meta, scene).render(1);
    float[] part = new ReferenceRenderer(vol, meta, scene).render(1, only);
    int ch = scene.projectionMode().finishedChannels();
    for (int i = 0; i < only.length; i++) {
      if (only[i]) {
        for (int c = 0; c < ch; c++) {
          assertEquals(whole[i * ch + c], part[i * ch + c], "pixel " + i + " channel " + c);
        }
      }
    }
    assertThrows(IllegalArgumentException.class, () -> new ReferenceRenderer(vol, meta, scene).render(0, new boolean[5]));
  }
}
