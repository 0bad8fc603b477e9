package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.Set;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.ErrorForm;
import org.volmr.volume.DicomTestData;
import org.volmr.volume.VolumeMeta;

/**
 * {@code volmr import} of DICOM: the summary names the series, slice count and spacing; a folder of
 * several series is refused with the listing (exit 2) until {@code --series} picks one; an
 * undecodable transfer syntax exits 2 and a truncated file 1, each in one line with nothing written.
 */
class DicomImportTest {
  @TempDir
  static Path tmp;

  static Configuration conf;

  @BeforeAll
  static void setUp() {
    conf = CliRunner.localConf(tmp);
  }

  @Test
  void aFolderOfSeveralSeriesIsRefusedUntilOneIsPicked() throws Exception {
    Path dir = DicomTestData.pydicom("dicomdirtests/98892001");
    Path out = tmp.resolve("two");
    CliRunner.Result r = CliRunner.run(conf, "import", dir.toString(), "--brick", "8", "--out", out.toString());
    assertNull(ErrorForm.check(r, "import", Set.of(2), List.of(dir.toString())));
    assertTrue(r.err.contains("holds 2 series; pick one with --series N or --series UID: 1) "
        + "1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.2 CT 'Scout', 2 slices of 16x16; 2) "
        + "1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.6 CT 'SmartScore - Gated 0.5 sec', 5 slices of 16x16"), r.err);
    assertFalse(Files.exists(out));
    CliRunner.Result ok = CliRunner.run(conf, "import", dir.toString(), "--series", "2", "--brick", "8", "--out",
        out.toString()).ok();
    assertTrue(ok.err.contains("import: DICOM series 2 1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.6 (CT 'SmartScore - Gated "
        + "0.5 sec'): 5 slices of 16x16, spacing 0.488281 x 0.488281 x 2.50000 mm, int16"), ok.err);
    VolumeMeta meta = VolumeMeta.fromJson(Files.readString(out.resolve(VolumeMeta.META_FILE)));
    assertEquals(5, meta.dims[2]);
    assertEquals("int16", meta.dtype);
    assertEquals(2.5, meta.spacing[2], 1e-9);
  }

  @Test
  void anUndecodableSyntaxExits2AndATruncatedFile1WithNothingWritten() throws Exception {
    Path ls = DicomTestData.pydicom("MR_small_jpeg_ls_lossless.dcm");
    Path out = tmp.resolve("ls");
    CliRunner.Result r = CliRunner.run(conf, "import", ls.toString(), "--brick", "8", "--out", out.toString());
    assertNull(ErrorForm.check(r, "import", Set.of(2), List.of("JPEG-LS lossless (1.2.840.10008.1.2.4.80)")));
    assertFalse(Files.exists(out));
    Path cut = DicomTestData.pydicom("MR_truncated.dcm");
    r = CliRunner.run(conf, "import", cut.toString(), "--brick", "8", "--out", out.toString());
    assertNull(ErrorForm.check(r, "import", Set.of(1), List.of(cut.toString())));
    assertFalse(Files.exists(out));
  }

  @Test
  void seriesAndRawFlagsAreRefusedWhereTheyDoNotApply() throws Exception {
    Path mr = DicomTestData.pydicom("MR_small.dcm");
    CliRunner.Result r = CliRunner.run(conf, "import", mr.toString(), "--spacing", "1,1,1", "--brick", "8", "--out",
        tmp.resolve("x").toString());
    assertNull(ErrorForm.check(r, "import", Set.of(2), List.of("--spacing does not apply to DICOM")));
    Path nrrd = tmp.resolve("v.raw");
    Files.write(nrrd, new byte[8]);
    r = CliRunner.run(conf, "import", nrrd.toString(), "--dims", "2,2,2", "--dtype", "uint8", "--series", "1", "--brick", "8",
        "--out", tmp.resolve("y").toString());
    assertNull(ErrorForm.check(r, "import", Set.of(2), List.of("--series applies to DICOM input only")));
  }
}
