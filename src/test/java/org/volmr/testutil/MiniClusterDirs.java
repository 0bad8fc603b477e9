package org.volmr.testutil;

import java.io.File;
import java.io.IOException;
import java.nio.file.Files;
import org.apache.hadoop.fs.FileUtil;

/**
 * The folders of a test class's mini cluster: {@code base}, a fresh folder named for the class
 * under {@code volmr.test.dir} (or under a temporary folder made for it), with Hadoop's test data
 * property ({@code test.build.data}, where MiniYARNCluster puts its work dir) pointed at
 * {@code base/yarn} while the class runs. {@link #close} puts the property back and removes the
 * temporary folder.
 */
public final class MiniClusterDirs {
  /** Hadoop's test data folder property (GenericTestUtils). */
  public static final String TEST_DATA = "test.build.data";

  /** The class's own folder, empty at the start. */
  public final File base;
  /** The temporary folder made when volmr.test.dir is unset, else null. */
  private final File ownTempDir;
  private final String previousTestData;

  private MiniClusterDirs(File base, File ownTempDir, String previousTestData) {
    this.base = base;
    this.ownTempDir = ownTempDir;
    this.previousTestData = previousTestData;
  }

  /** Makes {@code name}'s empty folder and points the test data property into it. */
  public static MiniClusterDirs open(String name) throws IOException {
    String root = System.getProperty("volmr.test.dir");
    File own = root == null ? Files.createTempDirectory("volmr-it").toFile() : null;
    File base = new File(root != null ? new File(root) : own, name).getAbsoluteFile();
    FileUtil.fullyDelete(base);
    if (!base.mkdirs() && !base.isDirectory()) {
      throw new IOException("cannot create " + base);
    }
    String previous = System.getProperty(TEST_DATA);
    System.setProperty(TEST_DATA, new File(base, "yarn").getPath());
    return new MiniClusterDirs(base, own, previous);
  }

  /** Puts the test data property back and removes the temporary folder, if one was made. */
  public void close() {
    if (previousTestData == null) {
      System.clearProperty(TEST_DATA);
    } else {
      System.setProperty(TEST_DATA, previousTestData);
    }
    if (ownTempDir != null) {
      FileUtil.fullyDelete(ownTempDir);
    }
  }
}
