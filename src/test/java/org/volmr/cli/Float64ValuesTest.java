package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.file.Files;
import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.DType;
import org.volmr.volume.NrrdWriter;

/**
 * float64 sources (NRRD {@code double}, NIfTI datatype 64) whose values float32 cannot hold are
 * refused at import in one line naming the file, the voxel and the range float32 holds, leaving no
 * output (before, values near 1e40 rendered as Inf or 0 and one voxel of 1e300 zeroed whole images,
 * exit 0); float64 sources whose values float32 holds import and render as the same values stored as
 * float32 do.
 */
class Float64ValuesTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static final int[] DIMS = {5, 4, 6};
  static int files;

  @BeforeAll
  static void setUp() {
    conf = CliRunner.localConf(tmp);
  }

  /** Voxel i of the ramp, with {@code at} (x, y, z) replaced by {@code odd}. */
  private static double[] values(double base, int[] at, double odd) {
    double[] v = new double[DIMS[0] * DIMS[1] * DIMS[2]];
    for (int i = 0; i < v.length; i++) {
      v[i] = base * (1 + i % 7);
    }
    if (at != null) {
      v[at[0] + DIMS[0] * (at[1] + DIMS[1] * at[2])] = odd;
    }
    return v;
  }

  private static Path nrrd(double[] v, DType t) throws Exception {
    Path f = tmp.resolve("f" + (files++) + ".nrrd");
    int n = DIMS[0] * DIMS[1];
    NrrdWriter.write(f, DIMS, new double[] {1, 1, 1}, t, false, (z, dst) -> {
      for (int i = 0; i < n; i++) {
        t.put(dst, i, v[z * n + i]);
      }
    });
    return f;
  }

  /** A NIfTI-1 file of float64 voxels (datatype 64), little-endian, no scaling. */
  private static Path nifti(double[] v) throws Exception {
    Path f = tmp.resolve("f" + (files++) + ".nii");
    ByteBuffer b = ByteBuffer.allocate(352 + 8 * v.length).order(ByteOrder.LITTLE_ENDIAN);
    b.putInt(0, 348);
    short[] dim = {3, (short) DIMS[0], (short) DIMS[1], (short) DIMS[2], 1, 1, 1, 1};
    for (int i = 0; i < 8; i++) {
      b.putShort(40 + 2 * i, dim[i]);
      b.putFloat(76 + 4 * i, 1);
    }
    b.putShort(70, (short) 64);
    b.putShort(72, (short) 64);
    b.putFloat(108, 352);
    b.put(344, (byte) 'n').put(345, (byte) '+').put(346, (byte) '1');
    for (int i = 0; i < v.length; i++) {
      b.putDouble(352 + 8 * i, v[i]);
    }
    Files.write(f, b.array());
    return f;
  }

  private static void assertRefused(Path source, int[] voxel, String value, String... extra) throws Exception {
    Path out = tmp.resolve("out" + (files++));
    String[] args = new String[6 + extra.length];
    args[0] = "import";
    args[1] = source.toString();
    args[2] = "--brick";
    args[3] = "3";
    System.arraycopy(extra, 0, args, 4, extra.length);
    args[4 + extra.length] = "--out";
    args[5 + extra.length] = out.toString();
    CliRunner.Result r = CliRunner.run(conf, args);
    assertNotEquals(0, r.exit, r.toString());
    String err = r.err.strip();
    assertEquals(1, err.lines().count(), "one line: " + err);
    assertTrue(err.contains(source.getFileName().toString()), "names the file: " + err);
    String at = "voxel (" + voxel[0] + "," + voxel[1] + "," + voxel[2] + ")";
    assertTrue(err.contains(at), "names " + at + ": " + err);
    assertTrue(err.contains(value), "names the value " + value + ": " + err);
    assertTrue(err.contains("3.4028235E38") && err.contains("1.4E-45"), "states the range float32 holds: " + err);
    assertFalse(Files.exists(out), "no output is left: " + r);
  }

  @Test
  void valuesFloat32CannotHoldAreRefusedNamingTheVoxel() throws Exception {
    // every voxel near 1e40 (the first is refused), NRRD and NIfTI
    assertRefused(nrrd(values(1e40, null, 0), DType.FLOAT64), new int[] {0, 0, 0}, "1.0E40");
    assertRefused(nifti(values(-1e40, null, 0)), new int[] {0, 0, 0}, "-1.0E40");
    // one voxel of 3.5e38 (just beyond FLT_MAX) or 1e300 among small values
    assertRefused(nrrd(values(1, new int[] {2, 1, 3}, 3.5e38), DType.FLOAT64), new int[] {2, 1, 3}, "3.5E38");
    assertRefused(nifti(values(1, new int[] {4, 3, 5}, 1e300)), new int[] {4, 3, 5}, "1.0E300");
    // non-zero values that float32 would turn into 0
    assertRefused(nrrd(values(1e-50, null, 0), DType.FLOAT64), new int[] {0, 0, 0}, "1.0E-50");
    assertRefused(nifti(values(1, new int[] {1, 2, 0}, -3e-46)), new int[] {1, 2, 0}, "-3.0E-46");
    // requantising does not let them in either (its value range would not fit an image)
    assertRefused(nrrd(values(1, new int[] {3, 0, 2}, 1e39), DType.FLOAT64), new int[] {3, 0, 2}, "1.0E39",
        "--requantize", "uint8");
  }

  /**
   * float64 values float32 holds (its extremes, subnormals, zeros, values float64 holds more
   * precisely) import as before: the images equal those of the same values stored as float32.
   */
  @Test
  void float64ValuesFloat32HoldsRenderAsFloat32() throws Exception {
    ClAssume.openClAvailable();
    double[] v = values(0.1, null, 0);
    v[3] = Float.MAX_VALUE;
    v[17] = -Float.MAX_VALUE;
    v[29] = Float.MIN_VALUE;
    v[31] = -Float.MIN_VALUE * 3;
    v[40] = 0.6 * Float.MIN_VALUE; // rounds to Float.MIN_VALUE, not to 0
    v[41] = -0.0;
    double[] f = new double[v.length];
    for (int i = 0; i < v.length; i++) {
      f[i] = (float) v[i];
    }
    String[][] sources = {{"d", nrrd(v, DType.FLOAT64).toString()}, {"n", nifti(v).toString()}, {"s", nrrd(f, DType.FLOAT32).toString()}};
    for (String[] s : sources) {
      CliRunner.run(conf, "import", s[1], "--brick", "3", "--out", tmp.resolve("vol-" + s[0]).toString()).ok();
    }
    for (String p : new String[] {"mip", "minip", "average", "slice"}) {
      float[][] img = new float[3][];
      for (int k = 0; k < 3; k++) {
        String out = tmp.resolve(p + "-" + sources[k][0]).toString();
        CliRunner.run(conf, "render", tmp.resolve("vol-" + sources[k][0]).toString(), "--projection", p, "--interpolation",
            "nearest", "--view", "30,40", "--size", "24x24", "--out", out).ok();
        img[k] = CliRunner.readPfm(Path.of(out, "frame-00000.pfm")).data;
      }
      assertArrayEquals(img[2], img[0], p + ": the NRRD double renders as its float32 values");
      assertArrayEquals(img[2], img[1], p + ": the NIfTI float64 renders as its float32 values");
    }
  }

  /**
   * What reaches a render without a source to check: a volume.json whose value range float32 cannot
   * hold (an old import of such a source, or an edited file) and an import's {@code --range} beyond it
   * are refused in one line naming the file or option.
   */
  @Test
  void valueRangesFloat32CannotHoldAreRefused() throws Exception {
    Path src = nrrd(values(1, null, 0), DType.FLOAT64);
    Path vol = tmp.resolve("edited");
    CliRunner.run(conf, "import", src.toString(), "--brick", "3", "--out", vol.toString()).ok();
    Path json = vol.resolve("volume.json");
    String text = Files.readString(json);
    String edited = text.replaceFirst("\"valueRange\" : \\[ [^,]+,", "\"valueRange\" : [ -1.0E40,");
    assertNotEquals(text, edited, "the value range is edited");
    Files.writeString(json, edited);
    Files.deleteIfExists(vol.resolve(".volume.json.crc"));
    CliRunner.Result r = CliRunner.run(conf, "render", vol.toString(), "--projection", "mip", "--out", tmp.resolve("r1").toString());
    assertNotEquals(0, r.exit, r.toString());
    String err = r.err.strip();
    assertEquals(1, err.lines().count(), "one line: " + err);
    assertTrue(err.contains("volume.json") && err.contains("-1.0E40") && err.contains("3.4028235E38"), err);
    assertFalse(Files.exists(tmp.resolve("r1")), "no output");

    CliRunner.Result q = CliRunner.run(conf, "import", src.toString(), "--brick", "3", "--requantize", "uint8", "--range", "0,1e39",
        "--out", tmp.resolve("q").toString());
    assertNotEquals(0, q.exit, q.toString());
    assertTrue(q.err.strip().lines().count() == 1 && q.err.contains("--range") && q.err.contains("3.4028235E38"), q.err);
    assertFalse(Files.exists(tmp.resolve("q")), "no output");
  }
}
