package org.volmr.testutil;

import java.io.IOException;
import java.io.OutputStream;
import java.net.URI;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FSDataOutputStream;
import org.apache.hadoop.fs.FsErrors;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.fs.RawLocalFileSystem;
import org.apache.hadoop.fs.permission.FsPermission;
import org.apache.hadoop.util.Progressable;

/**
 * The local file system under the scheme {@code full:}, whose disk fills up: a file written past
 * {@link #LIMIT} bytes fails as Hadoop's local file system fails on a full disk, with an
 * {@code FSError} ("No space left on device"). {@link #configure} registers it.
 */
public final class FullDiskFileSystem extends RawLocalFileSystem {
  /** Bytes a file may hold before the disk is full. */
  public static final int LIMIT = 512;

  /** Registers the scheme {@code full:} in {@code conf}. */
  public static Configuration configure(Configuration conf) {
    conf.set("fs.full.impl", FullDiskFileSystem.class.getName());
    conf.setBoolean("fs.full.impl.disable.cache", true);
    return conf;
  }

  @Override
  public URI getUri() {
    return URI.create("full:///");
  }

  @Override
  public String getScheme() {
    return "full";
  }

  @Override
  public FSDataOutputStream create(Path f, boolean overwrite, int bufferSize, short replication, long blockSize,
      Progressable progress) throws IOException {
    return full(super.create(f, overwrite, bufferSize, replication, blockSize, progress));
  }

  @Override
  public FSDataOutputStream create(Path f, FsPermission permission, boolean overwrite, int bufferSize, short replication,
      long blockSize, Progressable progress) throws IOException {
    return full(super.create(f, permission, overwrite, bufferSize, replication, blockSize, progress));
  }

  private FSDataOutputStream full(FSDataOutputStream real) throws IOException {
    return new FSDataOutputStream(new OutputStream() {
      long written;

      @Override
      public void write(int b) throws IOException {
        write(new byte[] {(byte) b}, 0, 1);
      }

      @Override
      public void write(byte[] b, int off, int len) throws IOException {
        if (written + len > LIMIT) {
          throw FsErrors.diskFull();
        }
        real.write(b, off, len);
        written += len;
      }

      @Override
      public void close() throws IOException {
        real.close();
      }
    }, statistics);
  }
}
