package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.TreeSet;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.NrrdWriter;
import org.volmr.volume.VolumeMeta;

/**
 * {@code import --labels}: a label map stored beside the voxels in the same bricks (labels.bin, one
 * record per brick on its stored extent, CRC32C and label set in volume.json); a store without
 * labels is byte for byte what it was; mismatched grids and non-integer labels refused in one line,
 * exit 2, nothing written; {@code --labels-resample} by nearest neighbour.
 */
class LabelImportTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path scan;
  static final int[] DIMS = {13, 11, 9};

  /** The label of voxel (x, y, z) in the test's label maps: blocks of labels 0..5, and 300 in one corner. */
  static int label(int x, int y, int z) {
    if (x > 10 && y > 8 && z > 6) {
      return 300;
    }
    return (x / 4 + 2 * (y / 5) + z / 5) % 6;
  }

  static Path labels(String name, int[] dims, double[] spacing, DType t) throws Exception {
    Path p = tmp.resolve(name);
    NrrdWriter.write(p, dims, spacing, t, false, (z, dst) -> {
      for (int y = 0; y < dims[1]; y++) {
        for (int x = 0; x < dims[0]; x++) {
          t.put(dst, y * dims[0] + x, label(x, y, z) + (t.isFloat() && x == 5 && y == 4 && z == 3 ? 0.5 : 0));
        }
      }
    });
    return p;
  }

  @BeforeAll
  static void inputs() throws Exception {
    conf = CliRunner.localConf(tmp);
    scan = tmp.resolve("scan.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "13,11,9", "--encoding", "raw", "--out", scan.toString())
        .ok();
  }

  @Test
  void labelsStoredOnTheScansBricksAndReadBack() throws Exception {
    Path lab = labels("l16.nrrd", DIMS, new double[] {1, 1, 1}, DType.UINT16);
    Path out = tmp.resolve("with");
    CliRunner.Result r = CliRunner.run(conf, "import", scan.toString(), "--labels", lab.toString(), "--brick", "5", "--out",
        out.toString()).ok();
    assertTrue(r.out.contains("labels from"), r.describe());
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(out.toUri());
    VolumeMeta m = VolumeStore.readMeta(conf, dir);
    assertEquals(VolumeMeta.LABELS_FILE, m.labelsFile);
    short[] all = VolumeStore.readLabels(conf, dir, m);
    for (int z = 0; z < DIMS[2]; z++) {
      for (int y = 0; y < DIMS[1]; y++) {
        for (int x = 0; x < DIMS[0]; x++) {
          assertEquals(label(x, y, z), all[x + DIMS[0] * (y + DIMS[1] * z)] & 0xffff, "voxel " + x + "," + y + "," + z);
        }
      }
    }
    // each brick's label set is the labels of its stored voxels (ghosts included)
    for (BrickInfo b : m.bricks) {
      TreeSet<Integer> want = new TreeSet<>();
      for (int z = 0; z < b.storedSize[2]; z++) {
        for (int y = 0; y < b.storedSize[1]; y++) {
          for (int x = 0; x < b.storedSize[0]; x++) {
            want.add(label(b.storedOrigin[0] + x, b.storedOrigin[1] + y, b.storedOrigin[2] + z));
          }
        }
      }
      assertArrayEquals(want.stream().mapToInt(Integer::intValue).toArray(), b.labels, "brick " + b.index);
    }
    // a corrupt label record fails its checksum, naming the labels of that brick
    Path bin = out.resolve(VolumeMeta.LABELS_FILE);
    byte[] bytes = Files.readAllBytes(bin);
    long at = m.bricks.get(3).labelsOffset + 7;
    bytes[(int) at] ^= 1;
    Path bad = tmp.resolve("bad");
    copyDir(out, bad);
    Files.write(bad.resolve(VolumeMeta.LABELS_FILE), bytes);
    Files.deleteIfExists(bad.resolve("." + VolumeMeta.LABELS_FILE + ".crc"));
    Exception e = org.junit.jupiter.api.Assertions.assertThrows(java.io.IOException.class,
        () -> VolumeStore.readLabels(conf, new org.apache.hadoop.fs.Path(bad.toUri()), m));
    assertTrue(e.getMessage().contains("labels of brick 3") && e.getMessage().contains("CRC32C"), e.getMessage());
  }

  static void copyDir(Path from, Path to) throws Exception {
    Files.createDirectories(to);
    try (var s = Files.list(from)) {
      for (Path p : (Iterable<Path>) s::iterator) {
        Files.copy(p, to.resolve(p.getFileName()));
      }
    }
  }

  @Test
  void aStoreWithoutLabelsIsUnchanged() throws Exception {
    Path a = tmp.resolve("plain-a");
    Path b = tmp.resolve("plain-b");
    Path lab = labels("l8.nrrd", DIMS, new double[] {1, 1, 1}, DType.UINT8);
    CliRunner.run(conf, "import", scan.toString(), "--brick", "5", "--out", a.toString()).ok();
    CliRunner.run(conf, "import", scan.toString(), "--labels", lab.toString(), "--brick", "5", "--out", b.toString()).ok();
    assertFalse(Files.exists(a.resolve(VolumeMeta.LABELS_FILE)));
    String json = Files.readString(a.resolve(VolumeMeta.META_FILE));
    assertFalse(json.contains("label"), json);
    // the intensities are the same records with or without labels (bricks.seq's sync marks are random);
    // volume.json only gains the label fields
    assertArrayEquals(Files.readAllBytes(a.resolve(VolumeMeta.CELLS_FILE)), Files.readAllBytes(b.resolve(VolumeMeta.CELLS_FILE)));
    VolumeMeta m = VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(a.toUri()));
    VolumeMeta mb = VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(b.toUri()));
    mb.labelsFile = null;
    mb.labelsSource = null;
    for (BrickInfo i : mb.bricks) {
      i.labels = null;
      i.labelsOffset = null;
      i.labelsCrc32c = null;
    }
    assertEquals(json, mb.toJson());
    assertNull(m.labelsFile);
    assertNull(VolumeStore.readLabels(conf, new org.apache.hadoop.fs.Path(a.toUri()), m));
    assertNull(m.bricks.get(0).labels);
  }

  static void refused(String field, Path lab, String... more) throws Exception {
    Path out = tmp.resolve("refused-" + lab.getFileName());
    java.util.List<String> args = new java.util.ArrayList<>(java.util.List.of("import", scan.toString(), "--labels",
        lab.toString(), "--brick", "5", "--out", out.toString()));
    args.addAll(java.util.List.of(more));
    CliRunner.Result r = CliRunner.run(conf, args.toArray(new String[0]));
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    assertTrue(r.err.contains(field), r.describe());
    assertFalse(Files.exists(out), "nothing written");
  }

  @Test
  void mismatchedGridsAndNonIntegerLabelsRefused() throws Exception {
    refused("dims 13x11x8 differ from the scan's 13x11x9", labels("short.nrrd", new int[] {13, 11, 8}, new double[] {1, 1, 1},
        DType.UINT8));
    refused("spacing", labels("spaced.nrrd", DIMS, new double[] {1, 1, 2}, DType.UINT8));
    refused("voxel (5, 4, 3) holds 1.5, not a label", labels("float.nrrd", DIMS, new double[] {1, 1, 1}, DType.FLOAT32));
    CliRunner.Result r = CliRunner.run(conf, "import", scan.toString(), "--labels-resample", "--brick", "5", "--out",
        tmp.resolve("no-labels").toString());
    assertEquals(2, r.exit, r.describe());
    assertTrue(r.err.contains("--labels-resample applies with --labels only"), r.describe());
    assertFalse(Files.exists(tmp.resolve("no-labels")));
  }

  /** A raw uint8 NRRD on the test's dims in RAS space, its first voxel at {@code origin}, every voxel {@code value}. */
  static Path rasNrrd(String name, String origin, String directions, int value) throws Exception {
    Path p = tmp.resolve(name);
    String header = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 13 11 9\nspace: right-anterior-superior\n"
        + "space directions: " + directions + "\nspace origin: " + origin + "\nencoding: raw\n\n";
    byte[] h = header.getBytes(java.nio.charset.StandardCharsets.US_ASCII);
    byte[] all = java.util.Arrays.copyOf(h, h.length + 13 * 11 * 9);
    java.util.Arrays.fill(all, h.length, all.length, (byte) value);
    Files.write(p, all);
    return p;
  }

  @Test
  void theAffinesMustAgree() throws Exception {
    String axes = "(1,0,0) (0,1,0) (0,0,1)";
    Path ras = rasNrrd("ras.nrrd", "(0,0,0)", axes, 40);
    Path shifted = rasNrrd("shifted-labels.nrrd", "(5,0,0)", axes, 3);
    Path flipped = rasNrrd("flipped-labels.nrrd", "(0,0,0)", "(-1,0,0) (0,1,0) (0,0,1)", 3);
    Path same = rasNrrd("same-labels.nrrd", "(0,0,0)", axes, 3);
    for (Path[] c : new Path[][] {{shifted, null}, {flipped, null}}) {
      Path out = tmp.resolve("affine-" + c[0].getFileName());
      CliRunner.Result r = CliRunner.run(conf, "import", ras.toString(), "--labels", c[0].toString(), "--brick", "5", "--out",
          out.toString());
      assertEquals(2, r.exit, r.describe());
      assertEquals(1, r.errLines().size(), r.describe());
      assertTrue(r.err.contains(c[0] == shifted ? "affine origin (5.00000, 0.00000, 0.00000) differs from the scan's "
          + "(0.00000, 0.00000, 0.00000)" : "affine directions"), r.describe());
      assertFalse(Files.exists(out));
    }
    CliRunner.run(conf, "import", ras.toString(), "--labels", same.toString(), "--brick", "5", "--out",
        tmp.resolve("affine-same").toString()).ok();
    // resampled through the affines: the label map shifted 5 mm to the right covers the scan's voxels x >= 5
    Path out = tmp.resolve("affine-resampled");
    CliRunner.run(conf, "import", ras.toString(), "--labels", shifted.toString(), "--labels-resample", "--brick", "5", "--out",
        out.toString()).ok();
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(out.toUri());
    short[] all = VolumeStore.readLabels(conf, dir, VolumeStore.readMeta(conf, dir));
    for (int x = 0; x < 13; x++) {
      assertEquals(x >= 5 ? 3 : 0, all[x + 13 * (4 + 11 * 4)], "voxel x = " + x);
    }
  }

  @Test
  void resampledByNearestNeighbourWhereAsked() throws Exception {
    // a label map at half the resolution, covering the same extent from the same first voxel centre
    int[] half = {7, 6, 5};
    Path lab = tmp.resolve("half.nrrd");
    NrrdWriter.write(lab, half, new double[] {2, 2, 2}, DType.UINT8, false, (z, dst) -> {
      for (int y = 0; y < half[1]; y++) {
        for (int x = 0; x < half[0]; x++) {
          dst[y * half[0] + x] = (byte) (1 + x + 7 * y + 42 * z);
        }
      }
    });
    refused("dims 7x6x5 differ", lab);
    Path out = tmp.resolve("resampled");
    CliRunner.run(conf, "import", scan.toString(), "--labels", lab.toString(), "--labels-resample", "--brick", "5", "--out",
        out.toString()).ok();
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(out.toUri());
    VolumeMeta m = VolumeStore.readMeta(conf, dir);
    short[] all = VolumeStore.readLabels(conf, dir, m);
    assertNotNull(all);
    for (int z = 0; z < DIMS[2]; z++) {
      for (int y = 0; y < DIMS[1]; y++) {
        for (int x = 0; x < DIMS[0]; x++) {
          // voxel x lies at x mm; the label map's voxel i at 2i mm: nearest is floor(x/2 + 0.5)
          int i = (int) Math.floor(x / 2.0 + 0.5);
          int j = (int) Math.floor(y / 2.0 + 0.5);
          int k = (int) Math.floor(z / 2.0 + 0.5);
          int want = i < half[0] && j < half[1] && k < half[2] ? 1 + i + 7 * j + 42 * k : 0;
          assertEquals(want, all[x + DIMS[0] * (y + DIMS[1] * z)] & 0xffff, "voxel " + x + "," + y + "," + z);
        }
      }
    }
  }
}
