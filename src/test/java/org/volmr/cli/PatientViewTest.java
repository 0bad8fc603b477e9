package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Locale;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.Affine;
import org.volmr.volume.VolumeSource;
import org.volmr.volume.VolumeSources;

/**
 * The patient's orientation: each reader's affine (RAS), anatomical views that show the same image
 * whatever the file's axis order, flips and rotation, and volumes without an orientation.
 */
class PatientViewTest {
  @TempDir
  static Path tmp;
  static Configuration conf;
  static int files;

  @BeforeAll
  static void setUp() {
    conf = CliRunner.localConf(tmp);
  }

  /** A NRRD of float32 voxels {@code v} (x fastest) with the given space, directions and origin. */
  static Path nrrd(int[] d, float[] v, String space, double[][] dirs, double[] origin) throws Exception {
    Path f = tmp.resolve("n" + (files++) + ".nrrd");
    StringBuilder h = new StringBuilder("NRRD0004\ntype: float\ndimension: 3\nsizes: " + d[0] + " " + d[1] + " " + d[2]
        + "\nencoding: raw\nendian: little\n");
    if (space != null) {
      h.append("space: ").append(space).append("\nspace directions:");
      for (double[] a : dirs) {
        h.append(String.format(Locale.ROOT, " (%.17g,%.17g,%.17g)", a[0], a[1], a[2]));
      }
      h.append(String.format(Locale.ROOT, "\nspace origin: (%.17g,%.17g,%.17g)\n", origin[0], origin[1], origin[2]));
    }
    h.append("\n");
    byte[] head = h.toString().getBytes(StandardCharsets.US_ASCII);
    ByteBuffer b = ByteBuffer.allocate(head.length + 4 * v.length).order(ByteOrder.LITTLE_ENDIAN);
    b.put(head);
    for (float x : v) {
      b.putFloat(x);
    }
    Files.write(f, b.array());
    return f;
  }

  static Affine affine(Path f) throws Exception {
    try (VolumeSource s = VolumeSources.open(f, null, null, null)) {
      return s.affine();
    }
  }

  static Path imported(Path src) throws Exception {
    Path vol = tmp.resolve("vol" + (files++));
    CliRunner.Result r = CliRunner.run(conf, "import", src.toString(), "--brick", "16", "--out", vol.toString()).ok();
    assertTrue(r.out.contains("orientation "), r.toString());
    return vol;
  }

  static float[] render(Path vol, String view, String size, String interpolation) throws Exception {
    Path out = tmp.resolve("r" + (files++));
    CliRunner.run(conf, "reference", vol.toString(), "--projection", "mip", "--interpolation", interpolation, "--view", view,
        "--size", size, "--out", out.toString()).ok();
    return CliRunner.readPfm(out.resolve("frame-00000.pfm")).data;
  }

  static float[] perspective(Path vol, String command) throws Exception {
    Path out = tmp.resolve("p" + (files++));
    CliRunner.run(conf, command, vol.toString(), "--projection", "mip", "--view", "anterior:20,10", "--camera", "perspective",
        "--size", "23x19", "--out", out.toString()).ok();
    return CliRunner.readPfm(out.resolve("frame-00000.pfm")).data;
  }

  /**
   * The OpenCL renderer's patient views of the rotated and the mirrored file (a left-handed world
   * frame) match its view of the axis-aligned file, and the reference renderer's, within float rounding.
   */
  @Test
  void openClRendersPatientViewsAsTheReference() throws Exception {
    org.volmr.testutil.ClAssume.openClAvailable();
    int dx = 9;
    int dy = 7;
    int dz = 6;
    float[] a = new float[dx * dy * dz];
    float[] c = new float[a.length];
    for (int k = 0; k < dz; k++) {
      for (int j = 0; j < dy; j++) {
        for (int i = 0; i < dx; i++) {
          a[i + dx * (j + dy * k)] = value(i, j, k);
          c[i + dx * (j + dy * k)] = value(dx - 1 - i, j, k);
        }
      }
    }
    Path va = imported(nrrd(new int[] {dx, dy, dz}, a, "RAS", new double[][] {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
        new double[3]));
    Path vc = imported(nrrd(new int[] {dx, dy, dz}, c, "RAS", new double[][] {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
        new double[] {dx - 1, 0, 0}));
    for (String projection : new String[] {"mip", "dvr"}) {
      float[][] img = new float[3][];
      int n = 0;
      for (Object[] run : new Object[][] {{"render", va}, {"render", vc}, {"reference", va}}) {
        Path out = tmp.resolve("cl" + (files++));
        CliRunner.run(conf, (String) run[0], run[1].toString(), "--projection", projection, "--view", "anterior:30,20",
            "--size", "23x19", "--out", out.toString()).ok();
        img[n++] = CliRunner.readPfm(out.resolve("frame-00000.pfm")).data;
      }
      assertTrue(maxDiff(img[0], img[1]) <= 1e-5, projection + " mirrored: " + maxDiff(img[0], img[1]));
      assertTrue(maxDiff(img[0], img[2]) <= 1e-4, projection + " against the reference: " + maxDiff(img[0], img[2]));
    }
  }

  static int differing(float[] a, float[] b) {
    int n = 0;
    for (int i = 0; i < a.length; i++) {
      n += a[i] == b[i] ? 0 : 1;
    }
    return n;
  }

  static double maxDiff(float[] a, float[] b) {
    assertEquals(a.length, b.length);
    double m = 0;
    for (int i = 0; i < a.length; i++) {
      m = Math.max(m, Math.abs(a[i] - b[i]));
    }
    return m;
  }

  @Test
  void nrrdSpacesReadAsRas() throws Exception {
    int[] d = {2, 2, 2};
    float[] v = new float[8];
    double[][] dirs = {{2, 0, 0}, {0, 3, 0}, {0, 0, 4}};
    Affine ras = affine(nrrd(d, v, "right-anterior-superior", dirs, new double[] {1, 2, 3}));
    assertArrayEquals(new double[] {1, 0, 0}, ras.directions[0]);
    assertArrayEquals(new double[] {1, 2, 3}, ras.origin);
    assertEquals("RAS", ras.describe());
    Affine lps = affine(nrrd(d, v, "left-posterior-superior", dirs, new double[] {1, 2, 3}));
    assertArrayEquals(new double[] {-1, 0, 0}, lps.directions[0]);
    assertArrayEquals(new double[] {0, -1, 0}, lps.directions[1]);
    assertArrayEquals(new double[] {-1, -2, 3}, lps.origin);
    assertEquals("LPS", lps.describe());
    Affine las = affine(nrrd(d, v, "LAS", dirs, new double[] {1, 2, 3}));
    assertEquals("LAS", las.describe());
    assertNull(affine(nrrd(d, v, null, null, null)), "no space directions: orientation unknown");
    double c = Math.cos(Math.toRadians(12));
    double s = Math.sin(Math.toRadians(12));
    Affine oblique = affine(nrrd(d, v, "RAS", new double[][] {{c, s, 0}, {-s, c, 0}, {0, 0, 1}}, new double[3]));
    assertEquals("RAS, oblique 12 degrees", oblique.describe());
    CliRunner.Result r = CliRunner.run(conf, "import", nrrd(d, v, "RAS", new double[][] {{1, 0, 0}, {2, 0, 0}, {0, 0, 1}},
        new double[3]).toString(), "--brick", "16", "--out", tmp.resolve("singular").toString());
    assertEquals(2, r.exit, r.toString());
    assertTrue(r.err.strip().lines().count() == 1 && r.err.contains("parallel"), r.toString());
    assertTrue(Files.notExists(tmp.resolve("singular")));
  }

  /** A NIfTI-1 file, 2x2x2 uint8, with qform/sform codes and fields set by {@code fill}. */
  static Path nifti(java.util.function.Consumer<ByteBuffer> fill) throws Exception {
    Path f = tmp.resolve("n" + (files++) + ".nii");
    ByteBuffer b = ByteBuffer.allocate(352 + 8).order(ByteOrder.LITTLE_ENDIAN);
    b.putInt(0, 348);
    short[] dim = {3, 2, 2, 2, 1, 1, 1, 1};
    for (int i = 0; i < 8; i++) {
      b.putShort(40 + 2 * i, dim[i]);
      b.putFloat(76 + 4 * i, 1);
    }
    b.putFloat(80, 2);
    b.putShort(70, (short) 2);
    b.putShort(72, (short) 8);
    b.putFloat(108, 352);
    b.put(344, (byte) 'n').put(345, (byte) '+').put(346, (byte) '1');
    fill.accept(b);
    Files.write(f, b.array());
    return f;
  }

  @Test
  void niftiSformElseQformElseNibabelDefault() throws Exception {
    Affine s = affine(nifti(b -> {
      b.putShort(254, (short) 1);
      b.putShort(252, (short) 1); // a qform too: the sform wins
      b.putFloat(256, 1f);
      float[] srow = {0, 0, -2, 5, 1, 0, 0, 6, 0, 1, 0, 7};
      for (int i = 0; i < 12; i++) {
        b.putFloat(280 + 4 * i, srow[i]);
      }
    }));
    assertArrayEquals(new double[][] {{0, 1, 0}, {0, 0, 1}, {-1, 0, 0}}, s.directions);
    assertArrayEquals(new double[] {5, 6, 7}, s.origin);
    assertEquals("ASL", s.describe());
    // qform: quaternion b=0, c=1, d=0 (a=0) turns 180 degrees about y; qfac -1 flips z: LAS (as AICHAmc.nii.gz)
    Affine q = affine(nifti(b -> {
      b.putShort(252, (short) 2);
      b.putFloat(260, 1f);
      b.putFloat(76, -1f);
      b.putFloat(268, 90f);
    }));
    assertArrayEquals(new double[][] {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, q.directions);
    assertArrayEquals(new double[] {90, 0, 0}, q.origin);
    assertEquals("LAS", q.describe());
    Path nan = nifti(b -> {
      b.putShort(254, (short) 1);
      b.putFloat(280, Float.NaN);
    });
    org.volmr.volume.VolumeFormatException e = org.junit.jupiter.api.Assertions.assertThrows(
        org.volmr.volume.BadContentException.class, () -> affine(nan));
    assertTrue(e.getMessage().contains("sform") && e.getMessage().contains("finite"), e.getMessage());
    Affine none = affine(nifti(b -> { }));
    assertArrayEquals(new double[][] {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, none.directions, "nibabel: x flipped");
    assertArrayEquals(new double[] {1, -0.5, -0.5}, none.origin, "centred: pixdim 2, 1, 1");
  }

  /** A value per voxel that tells every voxel from its mirror images. */
  static float value(int i, int j, int k) {
    return (float) (((i * 7 + j * 3 + k * 5) % 11) / 10.0 + (i == 1 && j == 2 ? 1 : 0));
  }

  @Test
  void permutedAndFlippedAxesGiveTheSameImages() throws Exception {
    int dx = 9;
    int dy = 7;
    int dz = 6;
    float[] a = new float[dx * dy * dz];
    for (int k = 0; k < dz; k++) {
      for (int j = 0; j < dy; j++) {
        for (int i = 0; i < dx; i++) {
          a[i + dx * (j + dy * k)] = value(i, j, k);
        }
      }
    }
    // B(p, q, r) = A(q, dy-1-r, dz-1-p): B's x runs along -z, y along +x, z along -y (a rotation)
    float[] b = new float[a.length];
    for (int r = 0; r < dy; r++) {
      for (int q = 0; q < dx; q++) {
        for (int p = 0; p < dz; p++) {
          b[p + dz * (q + dx * r)] = value(q, dy - 1 - r, dz - 1 - p);
        }
      }
    }
    // C(p, q, r) = A(dx-1-p, q, r): x mirrored (LAS, determinant -1)
    float[] c = new float[a.length];
    for (int k = 0; k < dz; k++) {
      for (int j = 0; j < dy; j++) {
        for (int p = 0; p < dx; p++) {
          c[p + dx * (j + dy * k)] = value(dx - 1 - p, j, k);
        }
      }
    }
    double[][] id = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    Path va = imported(nrrd(new int[] {dx, dy, dz}, a, "RAS", id, new double[3]));
    // the same A, written in LPS
    Path vl = imported(nrrd(new int[] {dx, dy, dz}, a, "LPS", new double[][] {{-1, 0, 0}, {0, -1, 0}, {0, 0, 1}},
        new double[3]));
    Path vb = imported(nrrd(new int[] {dz, dx, dy}, b, "RAS", new double[][] {{0, 0, -1}, {1, 0, 0}, {0, -1, 0}},
        new double[] {0, dy - 1, dz - 1}));
    Path vc = imported(nrrd(new int[] {dx, dy, dz}, c, "RAS", new double[][] {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
        new double[] {dx - 1, 0, 0}));
    for (String view : new String[] {"anterior", "left", "superior", "inferior", "anterior:30,20", "anterior:-100,-45"}) {
      for (String interp : new String[] {"nearest", "trilinear"}) {
        float[] ia = render(va, view, "23x19", interp);
        assertEquals(0, maxDiff(ia, render(vl, view, "23x19", interp)), view + " " + interp + ": LPS file");
        double db = maxDiff(ia, render(vb, view, "23x19", interp));
        double dc = maxDiff(ia, render(vc, view, "23x19", interp));
        if (interp.equals("trilinear")) {
          assertTrue(db == 0 && dc == 0, view + " " + interp + ": rotated " + db + ", mirrored " + dc);
        } else {
          // nearest: a sample exactly half-way between two voxels takes the upper one, which a flip makes the other
          assertTrue(differing(ia, render(vb, view, "23x19", interp)) <= ia.length / 10
              && differing(ia, render(vc, view, "23x19", interp)) <= ia.length / 10, view + " nearest");
        }
      }
    }
    // an orbit turns about the superior axis: a quarter turn from anterior is the left view
    Path orbit = tmp.resolve("orbit" + (files++));
    CliRunner.run(conf, "reference", va.toString(), "--projection", "mip", "--view", "anterior", "--frames", "4", "--orbit",
        "360", "--size", "23x19", "--out", orbit.toString()).ok();
    assertEquals(0, maxDiff(render(va, "left", "23x19", "trilinear"),
        CliRunner.readPfm(orbit.resolve("frame-00001.pfm")).data), "anterior turned 90 is left");
    // perspective patient views follow the affine too
    for (Path v : new Path[] {vb, vc}) {
      assertEquals(0, maxDiff(perspective(va, "reference"), perspective(v, "reference")), "perspective " + v);
    }
    // clip planes in patient coordinates (--clip-space patient) cut the same anatomy whatever the file's axes
    float[] whole = render(va, "anterior", "23x19", "trilinear");
    float[] cutA = clipped(va, "patient");
    assertTrue(maxDiff(whole, cutA) > 0.1, "the patient plane cuts");
    for (Path v : new Path[] {vl, vb, vc}) {
      assertTrue(maxDiff(cutA, clipped(v, "patient")) < 1e-6, "patient clip plane on " + v);
    }
    assertTrue(maxDiff(cutA, clipped(vc, "world")) > 0.1, "a world plane cuts the mirrored file elsewhere");
    // the plain world views still show stored order: the mirrored file's +y view is the mirror image of A's
    float[] wa = render(va, "+y", "9x6", "nearest");
    float[] wc = render(vc, "+y", "9x6", "nearest");
    assertTrue(maxDiff(wa, wc) > 0.1, "world views do not follow the affine");
    float[] ant = render(va, "anterior", "23x19", "nearest");
    float[] post = render(va, "posterior", "23x19", "nearest");
    assertTrue(maxDiff(ant, post) > 0.1, "anterior and posterior differ");
  }

  /** The anterior trilinear MIP of {@code vol} keeping {@code 1.0 x + 0.3 y + 0.2 z <= 3.5} in {@code space}. */
  static float[] clipped(Path vol, String space) throws Exception {
    Path out = tmp.resolve("c" + (files++));
    CliRunner.run(conf, "reference", vol.toString(), "--projection", "mip", "--interpolation", "trilinear", "--view",
        "anterior", "--size", "23x19", "--clip", "1,0.3,0.2,3.5", "--clip-space", space, "--out", out.toString()).ok();
    return CliRunner.readPfm(out.resolve("frame-00000.pfm")).data;
  }

  /** Three Gaussian blobs placed asymmetrically about the patient's origin. */
  static float blobs(double x, double y, double z) {
    double[][] c = {{4, -2, 1, 1}, {-3, 5, -2, 0.8}, {1, 2, 6, 0.6}};
    double v = 0;
    for (double[] b : c) {
      double d2 = (x - b[0]) * (x - b[0]) + (y - b[1]) * (y - b[1]) + (z - b[2]) * (z - b[2]);
      v += b[3] * Math.exp(-d2 / (2 * 2.5 * 2.5));
    }
    return (float) v;
  }

  /** The blobs sampled on an n^3 grid of spacing 1 centred on the origin with axis directions {@code r}. */
  static Path blobGrid(int n, double[][] r) throws Exception {
    float[] v = new float[n * n * n];
    double h = (n - 1) / 2.0;
    double[] origin = new double[3];
    for (int a = 0; a < 3; a++) {
      origin[a] = -h * (r[0][a] + r[1][a] + r[2][a]);
    }
    for (int k = 0; k < n; k++) {
      for (int j = 0; j < n; j++) {
        for (int i = 0; i < n; i++) {
          double[] p = new double[3];
          for (int a = 0; a < 3; a++) {
            p[a] = origin[a] + i * r[0][a] + j * r[1][a] + k * r[2][a];
          }
          v[i + n * (j + n * k)] = blobs(p[0], p[1], p[2]);
        }
      }
    }
    return nrrd(new int[] {n, n, n}, v, "RAS", r, origin);
  }

  /**
   * An oblique acquisition (axes turned 25 degrees about (1, 2, 3)) of the same smooth object
   * renders, in each anatomical view, what the axis-aligned one does within trilinear
   * interpolation's error: at most {@link #OBLIQUE_BOUND} of the peak (1), twice trilinear
   * interpolation's bound {@code h^2 / 8 max|f''|} (h = 1 voxel, {@code |f''| <= 1 / sigma^2} for a
   * unit Gaussian of sigma 2.5 voxels: 0.02), one for each grid; the world view {@code +y} of the
   * two differs by far more. Measured: 0.017 (anterior), 0.014 (left), 0.027 (superior).
   */
  static final double OBLIQUE_BOUND = 0.04;

  @Test
  void obliqueMatchesAxisAlignedWithinResampling() throws Exception {
    double[] ax = {1, 2, 3};
    double n = Math.sqrt(14);
    double t = Math.toRadians(25);
    double[][] r = new double[3][3];
    for (int i = 0; i < 3; i++) {
      double[] e = new double[3];
      e[i] = 1;
      // Rodrigues: e cos t + (k x e) sin t + k (k.e)(1 - cos t)
      double[] k = {ax[0] / n, ax[1] / n, ax[2] / n};
      double[] kxe = {k[1] * e[2] - k[2] * e[1], k[2] * e[0] - k[0] * e[2], k[0] * e[1] - k[1] * e[0]};
      for (int a = 0; a < 3; a++) {
        r[i][a] = e[a] * Math.cos(t) + kxe[a] * Math.sin(t) + k[a] * k[i] * (1 - Math.cos(t));
      }
    }
    Path straight = imported(blobGrid(32, new double[][] {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}));
    Path turned = imported(blobGrid(32, r));
    double worst = 0;
    for (String view : new String[] {"anterior", "left", "superior", "anterior:40,30"}) {
      double d = maxDiff(render(straight, view, "40x40", "trilinear"), render(turned, view, "40x40", "trilinear"));
      worst = Math.max(worst, d);
      assertTrue(d <= OBLIQUE_BOUND, view + ": " + d);
    }
    double world = maxDiff(render(straight, "+y", "40x40", "trilinear"), render(turned, "+y", "40x40", "trilinear"));
    assertTrue(world > 10 * OBLIQUE_BOUND, "the world views differ: " + world + " (patient views at most " + worst + ")");
  }

  @Test
  void withoutOrientationPatientViewsAreRefused() throws Exception {
    int[] d = {3, 3, 3};
    Path vol = imported(nrrd(d, new float[27], null, null, null));
    CliRunner.Result r = CliRunner.run(conf, "reference", vol.toString(), "--view", "anterior", "--out",
        tmp.resolve("refused").toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("orientation is unknown") && r.err.strip().lines().count() == 1, r.describe());
    CliRunner.run(conf, "reference", vol.toString(), "--view", "30,25", "--out", tmp.resolve("plain").toString()).ok();
    CliRunner.Result clip = CliRunner.run(conf, "reference", vol.toString(), "--view", "30,25", "--clip", "1,0,0,1",
        "--clip-space", "patient", "--out", tmp.resolve("clip-refused").toString());
    assertEquals(2, clip.exit, clip.describe());
    assertTrue(clip.err.contains("--clip-space patient needs the patient's orientation")
        && clip.err.strip().lines().count() == 1, clip.describe());
    CliRunner.Result space = CliRunner.run(conf, "reference", vol.toString(), "--clip-space", "ras", "--out",
        tmp.resolve("space-refused").toString());
    assertEquals(2, space.exit, space.describe());
    assertTrue(space.err.contains("clipSpace 'ras'") && space.err.strip().lines().count() == 1, space.describe());
    // a singular affine in volume.json: one line, exit 1, as a volume.json that does not describe its bricks
    Path good = imported(nrrd(d, new float[27], "RAS", new double[][] {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, new double[3]));
    Path meta = good.resolve("volume.json");
    String json = Files.readString(meta);
    assertTrue(json.contains("\"affine\""), json);
    Files.delete(good.resolve(".volume.json.crc"));
    Files.writeString(meta, json.replaceFirst("\\[ 0\\.0, 0\\.0, 1\\.0 \\]", "[ 1.0, 0.0, 0.0 ]"));
    CliRunner.Result bad = CliRunner.run(conf, "reference", good.toString(), "--view", "anterior", "--out",
        tmp.resolve("bad").toString());
    assertEquals(1, bad.exit, bad.describe());
    assertTrue(bad.err.contains("singular") && bad.err.strip().lines().count() == 1, bad.describe());
  }
}
