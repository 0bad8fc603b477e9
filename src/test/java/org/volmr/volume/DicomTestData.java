package org.volmr.volume;

import java.nio.file.Files;
import java.nio.file.Path;
import org.junit.jupiter.api.Assumptions;

/**
 * The real DICOM files of the pydicom 3.0.2, pydicom-data 1.0.0 and nibabel 5.4.2 wheels, which {@code scripts/setup
 * --test} unpacks into {@code ${XDG_CACHE_HOME:-~/.cache}/volmr/dicom-testdata}
 * ({@code -Dvolmr.dicom.testdata=DIR} names another place).
 */
public final class DicomTestData {
  private DicomTestData() {}

  static Path root() {
    String p = System.getProperty("volmr.dicom.testdata");
    if (p != null) {
      return Path.of(p);
    }
    String cache = System.getenv("XDG_CACHE_HOME");
    return (cache == null || cache.isEmpty() ? Path.of(System.getProperty("user.home"), ".cache") : Path.of(cache))
        .resolve("volmr/dicom-testdata");
  }

  /** A file of pydicom's test_files folder; the test skips, naming it, when it is not there. */
  public static Path pydicom(String name) {
    return need(root().resolve("pydicom-3.0.2/pydicom/data/test_files").resolve(name));
  }

  /** A file of the pydicom-data 1.0.0 wheel's data_store/data folder (those scripts/setup --test keeps). */
  public static Path pydicomData(String name) {
    return need(root().resolve("pydicom_data-1.0.0/data_store/data").resolve(name));
  }

  /** A file under nibabel's package folder (e.g. {@code nicom/tests/data/0.dcm}). */
  public static Path nibabel(String name) {
    return need(root().resolve("nibabel-5.4.2/nibabel").resolve(name));
  }

  private static Path need(Path p) {
    Assumptions.assumeTrue(Files.exists(p), p + " not there: scripts/setup --test fetches it (pip download of the pydicom, "
        + "pydicom-data and nibabel wheels)");
    return p;
  }
}
