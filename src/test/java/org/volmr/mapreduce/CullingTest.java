package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Job;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.ValueSource;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.FrameWriter;
import org.volmr.image.PfmReader;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;
import org.volmr.render.RenderKeys;
import org.volmr.scene.SceneSpec;

/**
 * Invariant 5: bricks that cannot change the image are never read. For scenes where some bricks
 * are transparent (DVR), below the iso value, missed by the slice, or off-screen (zoomed in), the
 * job reads fewer bricks than the volume has and the image is bit-identical to the unculled one.
 */
class CullingTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static org.apache.hadoop.fs.Path vol;
  static VolumeMeta meta;
  static int runs;

  @BeforeAll
  static void volume() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    vol = new org.apache.hadoop.fs.Path(tmp.resolve("vol").toUri());
    // a sphere: high in the middle, zero in the corners, so corner bricks are empty
    meta = new BrickImporter(conf).importVolume(VolumeGenerator.source(VolumeGenerator.Shape.SPHERE, new int[] {40, 36, 32},
        DType.FLOAT32, 1), new int[] {10, 10, 10}, 3, vol);
  }

  private Object[] run(Scene s, boolean cull) throws Exception {
    Configuration c = new Configuration(conf);
    c.setBoolean(RenderKeys.CULL.key(), cull);
    Path out = tmp.resolve("o" + runs++);
    Job job = RenderJob.run(c, vol, s, new org.apache.hadoop.fs.Path(out.toUri()), 2);
    return new Object[] {job.getCounters().findCounter(RenderCounters.BRICKS_READ).getValue(),
        CliRunner.readPfm(out.resolve(FrameWriter.stem(0) + ".pfm"))};
  }

  @ParameterizedTest
  @ValueSource(strings = {"dvr", "iso", "iso-cubic", "slice", "zoomed-mip"})
  void culledBricksChangeNothing(String mode) throws Exception {
    SceneSpec s = new SceneSpec();
    s.view = "25,35";
    s.width = 48;
    s.height = 40;
    s.ertThreshold = 1;
    switch (mode) {
      case "dvr": {
        s.projection = "dvr";
        TransferFunction tf = new TransferFunction();
        tf.space = "normalized";
        tf.points.add(new TransferFunction.Point(0.5, 0, 0, 0, 0));
        tf.points.add(new TransferFunction.Point(1.0, 1, 0.7, 0.3, 0.2));
        s.transferFunction = tf;
        break;
      }
      case "iso":
      case "iso-cubic":
        s.projection = "iso";
        s.iso = 0.6;
        s.interpolation = mode.equals("iso") ? "trilinear" : "cubic";
        break;
      case "slice":
        s.projection = "slice";
        s.slice = 6;
        break;
      default:
        s.projection = "mip";
        s.zoom = 3;
    }
    Object[] culled = run(s.build(), true);
    Object[] full = run(s.build(), false);
    long read = (Long) culled[0];
    assertEquals(meta.bricks.size(), (long) (Long) full[0], mode + ": without culling every brick is read");
    assertTrue(read < meta.bricks.size(), mode + ": culling skips bricks (" + read + " of " + meta.bricks.size() + " read)");
    assertTrue(read > 0, mode + ": some bricks are needed");
    PfmReader a = (PfmReader) culled[1];
    PfmReader b = (PfmReader) full[1];
    assertTrue(Images.spread(b.data) > 0, mode + ": image has structure");
    assertEquals(0, Images.countDiff(a.data, b.data), mode + ": culled image differs from the full one");
  }
}
