package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.PfmReader;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;
import org.volmr.store.VolumeStore;

/**
 * {@code import --requantize}: voxels stored with fewer bits, volume.json mapping them back to
 * values; every voxel within half a level of the source, renders in value units, a quarter of the
 * bytes for uint8 from float32.
 */
class RequantizeImportTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path nrrd;
  static org.apache.hadoop.fs.Path full;
  static org.apache.hadoop.fs.Path q8;

  @BeforeAll
  static void volumes() throws Exception {
    conf = CliRunner.localConf(tmp);
    nrrd = tmp.resolve("ml.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "30,26,22", "--dtype", "float32", "--encoding", "raw",
        "--out", nrrd.toString()).ok();
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "10", "--out", tmp.resolve("full").toString()).ok();
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "10", "--requantize", "uint8", "--out", tmp.resolve("q8").toString())
        .ok();
    full = new org.apache.hadoop.fs.Path(tmp.resolve("full").toUri());
    q8 = new org.apache.hadoop.fs.Path(tmp.resolve("q8").toUri());
  }

  @Test
  void voxelsWithinHalfALevelAndAQuarterOfTheBytes() throws Exception {
    VolumeMeta mf = VolumeStore.readMeta(conf, full);
    VolumeMeta mq = VolumeStore.readMeta(conf, q8);
    assertEquals("uint8", mq.dtype);
    double unit = (mf.valueRange[1] - mf.valueRange[0]) / 255;
    assertEquals(unit, mq.valueScale, 1e-12 * unit);
    assertEquals(mf.valueRange[0], mq.valueOffset, 0);
    assertEquals(mf.valueRange[0], mq.valueRange[0], 1e-9);
    assertEquals(mf.valueRange[1], mq.valueRange[1], 1e-6);
    float[] a = VolumeStore.readVolume(conf, full).data();
    float[] b = VolumeStore.readVolume(conf, q8).data();
    double max = 0;
    for (int i = 0; i < a.length; i++) {
      max = Math.max(max, Math.abs(a[i] - b[i]));
    }
    assertTrue(max > 0 && max <= unit / 2 * (1 + 1e-5), "requantised voxels within half a level: " + max + " vs " + unit / 2);
    long fb = Files.size(tmp.resolve("full").resolve("bricks.seq"));
    long qb = Files.size(tmp.resolve("q8").resolve("bricks.seq"));
    assertTrue(qb < 0.3 * fb, "uint8 bricks take about a quarter of float32's bytes: " + qb + " vs " + fb);
    for (int i = 0; i < mq.bricks.size(); i++) {
      assertTrue(mq.bricks.get(i).max <= mq.valueRange[1] + 1e-9 && mq.bricks.get(i).min >= mq.valueRange[0] - 1e-9,
          "brick min/max in value units");
    }
  }

  @Test
  void rendersInValueUnits() throws Exception {
    ClAssume.openClAvailable();
    String[] common = {"--projection", "mip", "--interpolation", "nearest", "--view", "+z"};
    for (String[] v : new String[][] {{"full", "mfull"}, {"q8", "mq8"}, {"q8", "rq8"}}) {
      String cmd = v[1].startsWith("r") ? "reference" : "render";
      String[] args = new String[common.length + 4];
      args[0] = cmd;
      args[1] = tmp.resolve(v[0]).toString();
      System.arraycopy(common, 0, args, 2, common.length);
      args[common.length + 2] = "--out";
      args[common.length + 3] = tmp.resolve(v[1]).toString();
      CliRunner.run(conf, args).ok();
    }
    PfmReader f = CliRunner.readPfm(tmp.resolve("mfull/frame-00000.pfm"));
    PfmReader q = CliRunner.readPfm(tmp.resolve("mq8/frame-00000.pfm"));
    PfmReader r = CliRunner.readPfm(tmp.resolve("rq8/frame-00000.pfm"));
    VolumeMeta mq = VolumeStore.readMeta(conf, q8);
    double max = 0;
    for (int i = 0; i < f.data.length; i++) {
      assertEquals(r.data[i], q.data[i], 1e-6 * mq.valueScale, "the job on the requantised volume equals its reference");
      max = Math.max(max, Math.abs(f.data[i] - q.data[i]));
    }
    assertTrue(max <= mq.valueScale / 2 * (1 + 1e-4), "the MIP moves by at most half a level: " + max);
  }

  @Test
  void rangeClampsAndBadOptionsFail() throws Exception {
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "10", "--requantize", "uint16", "--range", "0.2,0.8", "--out",
        tmp.resolve("q16").toString()).ok();
    VolumeMeta m = VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(tmp.resolve("q16").toUri()));
    assertEquals("uint16", m.dtype);
    assertEquals(0.2, m.valueOffset, 0);
    assertEquals(0.6 / 65535, m.valueScale, 1e-15);
    assertTrue(m.valueRange[0] >= 0.2 - 1e-12 && m.valueRange[1] <= 0.8 + 1e-9, "values clamped to the range");
    CliRunner.Result bad = CliRunner.run(conf, "import", nrrd.toString(), "--brick", "10", "--requantize", "int32", "--out",
        tmp.resolve("bad").toString());
    assertEquals(2, bad.exit, bad.describe());
    assertTrue(bad.errLines().get(0).contains("uint8 or uint16"), bad.describe());
    CliRunner.Result noq = CliRunner.run(conf, "import", nrrd.toString(), "--brick", "10", "--range", "0,1", "--out",
        tmp.resolve("bad2").toString());
    assertEquals(2, noq.exit, noq.describe());
    assertTrue(!Files.exists(tmp.resolve("bad")) && !Files.exists(tmp.resolve("bad2")));
    assertEquals(DType.UINT16, m.dataType());
  }
}
