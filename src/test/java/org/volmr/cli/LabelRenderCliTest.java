package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.image.PfmReader;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.Images;

/**
 * {@code render --labels} from the command line: the AAL atlas over ch2.nii.gz (mricron-data)
 * imported and rendered by the job and by the reference, which agree and show the atlas' colours;
 * and every bad label input refused in one line, exit 2, nothing written.
 */
class LabelRenderCliTest {
  static final Path TEMPLATES = Paths.get("/usr/share/mricron/templates");
  static final Path CH2 = TEMPLATES.resolve("ch2.nii.gz");
  static final Path AAL = TEMPLATES.resolve("aal.nii.gz");
  static final Path AAL_LUT = TEMPLATES.resolve("aal.nii.lut");

  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path labelled;
  static Path plain;

  @BeforeAll
  static void volumes() throws Exception {
    conf = CliRunner.localConf(tmp);
    labelled = tmp.resolve("labelled");
    Path scan = tmp.resolve("scan.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "12,11,10", "--encoding", "raw", "--out", scan.toString()).ok();
    CliRunner.run(conf, "import", scan.toString(), "--labels", scan.toString(), "--brick", "6", "--out", labelled.toString()).ok();
    plain = tmp.resolve("plain");
    CliRunner.run(conf, "import", scan.toString(), "--brick", "6", "--out", plain.toString()).ok();
  }

  @Test
  void aalOverCh2MatchesTheReferenceInTheAtlasColours() throws Exception {
    ClAssume.openClAvailable();
    Assumptions.assumeTrue(Files.isReadable(CH2) && Files.isReadable(AAL) && Files.isReadable(AAL_LUT),
        AAL + " with " + CH2 + " and " + AAL_LUT + " not installed (Debian package mricron-data; scripts/setup --test installs it)");
    Path vol = tmp.resolve("aal");
    CliRunner.Result imp = CliRunner.run(conf, "import", CH2.toString(), "--labels", AAL.toString(), "--brick", "64", "--out",
        vol.toString()).ok();
    assertTrue(imp.out.contains("labels from " + AAL), imp.describe());
    String[] view = {"--projection", "dvr", "--tf", "ct-muscle", "--labels", AAL_LUT.toString(), "--view", "-y", "--size", "48x48",
        "--step", "1", "--ert", "1"};
    Path job = tmp.resolve("aal-job");
    Path ref = tmp.resolve("aal-ref");
    CliRunner.run(conf, concat(new String[] {"render", vol.toString(), "--out", job.toString()}, view)).ok();
    CliRunner.run(conf, concat(new String[] {"reference", vol.toString(), "--out", ref.toString()}, view)).ok();
    PfmReader a = CliRunner.readPfm(job.resolve("frame-00000.pfm"));
    PfmReader b = CliRunner.readPfm(ref.resolve("frame-00000.pfm"));
    double err = Images.maxAbsDiff(a.data, b.data);
    // without early ray termination: the same samples composited in float (KernelVsReferenceTest's DVR bound)
    assertTrue(err <= 1e-5, "job vs reference: " + err);
    // coloured regions: pixels far from grey (the transfer function alone gives greys and skin tones)
    int coloured = 0;
    for (int p = 0; p + 2 < b.data.length; p += 3) {
      double r = b.data[p];
      double g = b.data[p + 1];
      double bl = b.data[p + 2];
      if (Math.max(r, Math.max(g, bl)) - Math.min(r, Math.min(g, bl)) > 0.2) {
        coloured++;
      }
    }
    assertTrue(coloured > 100, coloured + " coloured pixels");
  }

  static String[] concat(String[] a, String[] b) {
    String[] c = java.util.Arrays.copyOf(a, a.length + b.length);
    System.arraycopy(b, 0, c, a.length, b.length);
    return c;
  }

  static void refused(String expect, Path volume, String... more) throws Exception {
    Path out = tmp.resolve("refused-" + Integer.toHexString(String.join(" ", more).hashCode()));
    boolean projection = java.util.Arrays.asList(more).contains("--projection") || java.util.Arrays.asList(more).contains(
        "--iso-labels");
    CliRunner.Result r = CliRunner.run(conf, concat(new String[] {"render", volume.toString(), "--size", "16x16", "--out",
        out.toString()}, projection ? more : concat(new String[] {"--projection", "dvr"}, more)));
    assertEquals(2, r.exit, r.describe());
    assertEquals(1, r.errLines().size(), r.describe());
    assertTrue(r.err.contains(expect), r.describe());
    assertFalse(Files.exists(out), "nothing written");
  }

  @Test
  void maskAndLabelIsosurfaceFromTheCommandLine() throws Exception {
    ClAssume.openClAvailable();
    // the sphere's labels are its values: with nearest samples and the mask 0, every sample counted is 0
    Path mip = tmp.resolve("mask-mip");
    Path all = tmp.resolve("all-mip");
    String[] view = {"--projection", "mip", "--interpolation", "nearest", "--size", "16x16", "--view", "30,20"};
    CliRunner.run(conf, concat(new String[] {"render", labelled.toString(), "--mask-labels", "0", "--out", mip.toString()}, view))
        .ok();
    CliRunner.run(conf, concat(new String[] {"render", labelled.toString(), "--out", all.toString()}, view)).ok();
    PfmReader m = CliRunner.readPfm(mip.resolve("frame-00000.pfm"));
    PfmReader a = CliRunner.readPfm(all.resolve("frame-00000.pfm"));
    double maxMasked = Double.NEGATIVE_INFINITY;
    double maxAll = Double.NEGATIVE_INFINITY;
    for (int p = 0; p < m.data.length; p++) {
      maxMasked = Math.max(maxMasked, m.data[p]);
      maxAll = Math.max(maxAll, a.data[p]);
    }
    assertEquals(0, maxMasked, "only label-0 samples count");
    assertTrue(maxAll > 0, "the unmasked image is brighter: " + maxAll);
    Path iso = tmp.resolve("iso-labels");
    CliRunner.Result r = CliRunner.run(conf, "render", labelled.toString(), "--iso-labels", "1,2,3", "--size", "16x16", "--out",
        iso.toString()).ok();
    assertTrue(r.out.contains("of iso"), r.describe());
  }

  @Test
  void labelsAreReadOnlyByRendersThatUseThem() throws Exception {
    ClAssume.openClAvailable();
    // a copy whose label records are all damaged (the header intact): renders without labels never read them
    Path broken = tmp.resolve("broken-labels");
    Files.createDirectories(broken);
    try (var files = Files.list(labelled)) {
      for (Path f : (Iterable<Path>) files::iterator) {
        if (!f.getFileName().toString().equals("." + org.volmr.volume.VolumeMeta.LABELS_FILE + ".crc")) {
          Files.copy(f, broken.resolve(f.getFileName()));
        }
      }
    }
    Path bin = broken.resolve(org.volmr.volume.VolumeMeta.LABELS_FILE);
    byte[] b = Files.readAllBytes(bin);
    for (int i = 8; i < b.length; i++) {
      b[i] ^= 0x55;
    }
    Files.write(bin, b);
    CliRunner.run(conf, "render", broken.toString(), "--projection", "mip", "--size", "16x16", "--out",
        tmp.resolve("plain-of-broken").toString()).ok();
    CliRunner.Result r = CliRunner.run(conf, "render", broken.toString(), "--projection", "mip", "--mask-labels", "0",
        "--size", "16x16", "--out", tmp.resolve("masked-of-broken").toString());
    assertEquals(1, r.exit, r.describe());
    assertTrue(r.err.contains("labels of brick") && r.err.contains("CRC32C"), r.describe());
    assertFalse(Files.exists(tmp.resolve("masked-of-broken")), "nothing written");
  }

  @Test
  void badLabelInputsRefusedInOneLine() throws Exception {
    refused("--labels " + tmp.resolve("none.json") + ": no such file", labelled, "--labels", tmp.resolve("none.json").toString());
    Path bad = tmp.resolve("bad.json");
    Files.writeString(bad, "{\"labels\": [{\"label\": 1, \"color\": [0, 0, 3]}]}");
    refused(bad + ": labels[0].color components must lie in [0, 1]", labelled, "--labels", bad.toString());
    Path unknown = tmp.resolve("unknown.json");
    Files.writeString(unknown, "{\"labels\": [{\"label\": 1, \"color\": [0, 0, 0], \"alpha\": 1}]}");
    refused(unknown.toString(), labelled, "--labels", unknown.toString());
    Path lut = tmp.resolve("short.lut");
    Files.write(lut, new byte[100]);
    refused("short.lut: is 100 bytes, expected mricron's colour table of 768", labelled, "--labels", lut.toString());
    Path txt = tmp.resolve("alone.txt");
    Files.writeString(txt, "1 One\n");
    refused("alone.lut (their colours) does not exist", labelled, "--labels", txt.toString());
    Path ok = tmp.resolve("ok.json");
    Files.writeString(ok, "{\"labels\": [{\"label\": 1, \"color\": [1, 0, 0]}]}");
    refused("this volume has no label map; import it with --labels", plain, "--labels", ok.toString());
    refused("leave out --preintegrate", labelled, "--labels", ok.toString(), "--preintegrate");
    refused("--mask-labels '1,x': 'x' is not a label", labelled, "--projection", "mip", "--mask-labels", "1,x");
    refused("--mask-labels '70000': label 70000 lies outside 0..65535", labelled, "--projection", "mip", "--mask-labels",
        "70000");
    refused("--iso-labels '': '' is not a label", labelled, "--iso-labels", "");
    refused("iso and isoLabels both given", labelled, "--projection", "iso", "--iso", "3", "--iso-labels", "1");
    refused("--mask-labels: this volume has no label map", plain, "--projection", "mip", "--mask-labels", "1");
    refused("--iso-labels: this volume has no label map", plain, "--iso-labels", "1");
    refused("--error-budget measure renders of the intensities only", labelled, "--projection", "mip", "--mask-labels", "0",
        "--error-budget", "0.01");
  }
}
