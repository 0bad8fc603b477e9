package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.mapreduce.Job;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.FrameWriter;
import org.volmr.image.PfmReader;
import org.volmr.scene.Scene;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;
import org.volmr.scene.SceneSpec;

/**
 * Batch frames in one job: sweeps of the isovalue, the slice position and the transfer-function
 * window, and a keyframed flythrough. Each brick is read once per job (BRICKS_READ equals the brick
 * count, not bricks x frames), and every frame equals a one-frame job with that frame's parameters.
 */
class BatchFramesTest {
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
    meta = new BrickImporter(conf).importVolume(VolumeGenerator.source(VolumeGenerator.Shape.MARSCHNER_LOBB,
        new int[] {34, 30, 26}, DType.FLOAT32, 1), new int[] {13, 13, 13}, 2, vol);
  }

  private static List<PfmReader> run(Scene s, Job[] jobOut, String suffix) throws Exception {
    Path out = tmp.resolve("out" + runs++);
    Job job = RenderJob.run(conf, vol, s, new org.apache.hadoop.fs.Path(out.toUri()), 2);
    if (jobOut != null) {
      jobOut[0] = job;
    }
    List<PfmReader> frames = new ArrayList<>();
    for (int f = 0; f < s.frames; f++) {
      frames.add(CliRunner.readPfm(out.resolve(FrameWriter.stem(f) + suffix + ".pfm")));
    }
    return frames;
  }

  private static SceneSpec base(String projection) {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.view = "35,25";
    s.width = 40;
    s.height = 36;
    s.ertThreshold = 1;
    return s;
  }

  private static void sweepMatchesSingleFrames(SceneSpec sweep, java.util.function.BiConsumer<SceneSpec, Double> setSingle, double[] values,
      String suffix) throws Exception {
    Job[] job = new Job[1];
    List<PfmReader> frames = run(sweep.build(), job, suffix);
    int needed = new org.volmr.render.RenderPlan(sweep.build(), meta, true).neededBricks().size();
    assertEquals(needed, job[0].getCounters().findCounter(RenderCounters.BRICKS_READ).getValue(),
        "each brick some frame needs read once for all frames");
    assertEquals((long) needed * sweep.frames, job[0].getCounters().findCounter(RenderCounters.BRICK_FRAMES).getValue()
        + job[0].getCounters().findCounter(RenderCounters.BRICK_FRAMES_CULLED).getValue(), "every (brick, frame) rendered or culled");
    for (int f = 0; f < sweep.frames; f++) {
      SceneSpec one = sweep.copy();
      one.sweep = null;
      one.frames = 1;
      setSingle.accept(one, values[f]);
      PfmReader single = run(one.build(), null, suffix).get(0);
      assertEquals(0, Images.countDiff(single.data, frames.get(f).data), "frame " + f + " equals its one-frame render");
    }
    assertTrue(Images.countDiff(frames.get(0).data, frames.get(frames.size() - 1).data) > 0, "the sweep changes the image");
  }

  @Test
  void isoSweep() throws Exception {
    SceneSpec s = base("iso");
    s.frames = 3;
    s.sweep = new SceneSpec.Sweep();
    s.sweep.parameter = "iso";
    s.sweep.from = new double[] {0.3};
    s.sweep.to = new double[] {0.7};
    sweepMatchesSingleFrames(s, (one, v) -> one.iso = v, new double[] {0.3, 0.5, 0.7}, "-depth");
  }

  @Test
  void sliceSweep() throws Exception {
    SceneSpec s = base("slice");
    s.frames = 3;
    s.sweep = new SceneSpec.Sweep();
    s.sweep.parameter = "slice";
    s.sweep.from = new double[] {-6};
    s.sweep.to = new double[] {6};
    sweepMatchesSingleFrames(s, (one, v) -> one.slice = v, new double[] {-6, 0, 6}, "");
  }

  @Test
  void transferFunctionWindowSweep() throws Exception {
    SceneSpec s = base("dvr");
    s.frames = 3;
    s.sweep = new SceneSpec.Sweep();
    s.sweep.parameter = "window";
    s.sweep.from = new double[] {0.0, 0.6};
    s.sweep.to = new double[] {0.4, 1.0};
    sweepMatchesSingleFrames(s, (one, v) -> one.window = new double[] {v, v + 0.6}, new double[] {0.0, 0.2, 0.4}, "");
  }

  @Test
  void keyframedFlythroughInterpolatesCameras() throws Exception {
    SceneSpec s = base("mip");
    s.camera = "perspective";
    s.fov = 50;
    s.frames = 3;
    s.keyframes = new ArrayList<>();
    SceneSpec.Keyframe a = new SceneSpec.Keyframe();
    a.frame = 0;
    a.eye = new double[] {-40, 10, 30};
    a.center = new double[] {16, 14, 12};
    SceneSpec.Keyframe b = new SceneSpec.Keyframe();
    b.frame = 2;
    b.eye = new double[] {60, 50, -10};
    b.center = new double[] {18, 16, 10};
    s.keyframes.add(a);
    s.keyframes.add(b);
    Job[] job = new Job[1];
    List<PfmReader> frames = run(s.build(), job, "");
    assertEquals(new org.volmr.render.RenderPlan(s.build(), meta, true).neededBricks().size(), job[0].getCounters().findCounter(RenderCounters.BRICKS_READ).getValue());
    double[][] eyes = {a.eye, {10, 30, 10}, b.eye};
    double[][] centers = {a.center, {17, 15, 11}, b.center};
    for (int f = 0; f < 3; f++) {
      SceneSpec one = base("mip");
      one.camera = "perspective";
      one.fov = 50;
      one.eye = eyes[f];
      one.center = centers[f];
      PfmReader single = run(one.build(), null, "").get(0);
      assertEquals(0, Images.countDiff(single.data, frames.get(f).data), "frame " + f + " equals the interpolated camera");
    }
    assertTrue(Images.countDiff(frames.get(0).data, frames.get(1).data) > 0, "the camera moves");
  }
}
