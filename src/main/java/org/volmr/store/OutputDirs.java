package org.volmr.store;

import java.io.IOException;
import java.io.PrintStream;
import java.nio.file.DirectoryNotEmptyException;
import java.nio.file.FileSystemException;
import java.nio.file.Files;
import java.nio.file.StandardCopyOption;
import java.util.ArrayList;
import java.util.List;
import java.util.UUID;
import java.util.concurrent.TimeUnit;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileContext;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.LocalFileSystem;
import org.apache.hadoop.fs.Options;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.fs.RawLocalFileSystem;
import org.apache.hadoop.util.ShutdownHookManager;

/**
 * The one rule for output directories: a command never writes into {@code --out} itself. It
 * writes under a private temporary directory beside it ({@code .NAME.tmp-<uuid>}, see
 * {@link #claim}) and publishes the finished output with one rename onto the path, which must
 * still not exist ({@link Claim#publish}). So {@code --out} either does not exist or is complete,
 * two jobs given the same {@code --out} cannot mix or delete each other's files (exactly one
 * publishes; the other fails naming the directory), and a job only ever removes what it created.
 * A JVM shutdown hook (SIGINT, SIGTERM) removes the temporary directory of a job that has not
 * published; after {@code kill -9} only the hidden {@code .NAME.tmp-*} directory is left.
 */
public final class OutputDirs {
  /** Runs before Hadoop closes its cached file systems (priority 10), so their paths can still be removed. */
  static final int SHUTDOWN_PRIORITY = FileSystem.SHUTDOWN_HOOK_PRIORITY + 20;

  private OutputDirs() {}

  /** An output path that exists already, or appeared while the job ran: exit status 2, like any bad parameter. */
  public static final class OutputExistsException extends IllegalArgumentException {
    private static final long serialVersionUID = 1L;

    OutputExistsException(String message) {
      super(message);
    }
  }

  /** @throws OutputExistsException naming the directory when it already exists */
  public static void requireAbsent(FileSystem fs, Path dir) throws IOException {
    if (fs.exists(dir)) {
      throw new OutputExistsException("output directory " + dir + " already exists: choose a new one or remove it");
    }
  }

  /**
   * Checks that {@code out} does not exist and makes the private temporary directory the command
   * writes into. The claim must be closed (try-with-resources): unless it was published, closing
   * removes the temporary directory; closing always removes what was registered with {@link Claim#removeOnClose}.
   *
   * @throws OutputExistsException when {@code out} exists
   * @throws IllegalArgumentException when a parent of {@code out} is a file
   * @throws IOException when the temporary directory cannot be made (permissions, read-only storage)
   */
  public static Claim claim(Configuration conf, Path out) throws IOException {
    FileSystem fs = out.getFileSystem(conf);
    Path target = fs.makeQualified(out);
    if (target.getParent() == null) {
      throw new IllegalArgumentException("output directory " + out + " is the root of its file system: name a directory under it");
    }
    requireAbsent(fs, target);
    for (Path p = target.getParent(); p != null; p = p.getParent()) {
      if (fs.exists(p)) {
        if (!fs.getFileStatus(p).isDirectory()) {
          throw new IllegalArgumentException("output directory " + out + ": " + p + " is a file, not a directory");
        }
        break;
      }
    }
    Path tmp = new Path(target.getParent(), "." + target.getName() + ".tmp-" + UUID.randomUUID());
    makeDir(fs, tmp, out);
    return new Claim(fs, tmp, target);
  }

  private static void makeDir(FileSystem fs, Path tmp, Path out) throws IOException {
    java.nio.file.Path local = localPath(fs, tmp);
    if (local != null) {
      // java.nio names the reason (permission denied, read-only file system) where Hadoop's mkdirs returns false
      try {
        Files.createDirectories(local.getParent());
        Files.createDirectory(local);
      } catch (FileSystemException e) {
        throw new IOException("cannot create output directory " + out + ": " + reason(e), e);
      }
    } else if (!fs.mkdirs(tmp)) {
      throw new IOException("cannot create output directory " + out + ": could not make " + tmp);
    }
  }

  private static String reason(FileSystemException e) {
    String why = e.getReason() != null ? e.getReason() : e.getClass().getSimpleName().replace("Exception", "");
    return e.getFile() + ": " + why;
  }

  /** The java.nio path of {@code p} on the local file system, null on any other. */
  static java.nio.file.Path localPath(FileSystem fs, Path p) {
    FileSystem raw = fs instanceof LocalFileSystem ? ((LocalFileSystem) fs).getRaw() : fs;
    return raw instanceof RawLocalFileSystem ? ((RawLocalFileSystem) raw).pathToFile(p).toPath() : null;
  }

  /**
   * Renames the directory {@code src} to {@code dst}, failing (never nesting, never replacing a
   * non-empty directory) when {@code dst} exists. {@code FileSystem.rename} is no good here: onto
   * an existing directory it moves {@code src} inside it (HDFS and the local file system alike).
   * The local file system uses rename(2) directly, which refuses a non-empty directory or a file
   * as its target; other file systems use {@code FileContext.rename} with {@code Rename.NONE}
   * (atomic on HDFS).
   *
   * @throws OutputExistsException when {@code dst} exists
   */
  static void renameExclusive(FileSystem fs, Path src, Path dst) throws IOException {
    java.nio.file.Path from = localPath(fs, src);
    try {
      if (from != null) {
        java.nio.file.Path to = localPath(fs, dst);
        if (Files.exists(to, java.nio.file.LinkOption.NOFOLLOW_LINKS)) {
          throw new java.nio.file.FileAlreadyExistsException(to.toString());
        }
        try {
          Files.move(from, to, StandardCopyOption.ATOMIC_MOVE);
        } catch (DirectoryNotEmptyException e) {
          throw new java.nio.file.FileAlreadyExistsException(to.toString());
        } catch (FileSystemException e) {
          if (Files.exists(to, java.nio.file.LinkOption.NOFOLLOW_LINKS)) {
            throw new java.nio.file.FileAlreadyExistsException(to.toString());
          }
          throw new IOException("could not rename " + src + " to " + dst + ": " + reason(e), e);
        }
      } else {
        FileContext.getFileContext(fs.getUri(), fs.getConf()).rename(src, dst, Options.Rename.NONE);
      }
    } catch (java.nio.file.FileAlreadyExistsException | org.apache.hadoop.fs.FileAlreadyExistsException e) {
      throw new OutputExistsException("output directory " + dst + " appeared while this job ran (another job given the "
          + "same output?): this job's output is discarded; choose a new one");
    }
  }

  /**
   * A private temporary directory for one output, published onto the output path with one
   * rename. Between {@link OutputDirs#claim} and {@link #close} a shutdown hook removes the
   * temporary directory (after running the {@link #onInterrupt} actions) if the JVM exits first.
   */
  public static final class Claim implements AutoCloseable {
    private enum State { OPEN, PUBLISHED, INTERRUPTED, CLOSED }

    private final FileSystem fs;
    private final Path dir;
    private final Path target;
    private final List<Runnable> onInterrupt = new ArrayList<>();
    private final List<Object[]> alsoRemove = new ArrayList<>();
    private final Runnable hook = this::interrupted;
    private State state = State.OPEN;

    private Claim(FileSystem fs, Path dir, Path target) {
      this.fs = fs;
      this.dir = dir;
      this.target = target;
      ShutdownHookManager.get().addShutdownHook(hook, SHUTDOWN_PRIORITY, 30, TimeUnit.SECONDS);
    }

    /** The temporary directory to write into. */
    public Path dir() {
      return dir;
    }

    /** The output path the claim publishes to. */
    public Path target() {
      return target;
    }

    /** Runs {@code r} first when the JVM is shut down before publishing (e.g. to kill a running job). */
    public synchronized void onInterrupt(Runnable r) {
      onInterrupt.add(r);
    }

    /** Also removes {@code path} (which this job created) when the claim closes or the JVM shuts down. */
    public synchronized void removeOnClose(FileSystem pathFs, Path path) {
      alsoRemove.add(new Object[] {pathFs, path});
    }

    /**
     * Publishes the finished output: one rename of the temporary directory onto the output path.
     *
     * @throws OutputExistsException when the output path appeared meanwhile (this output is then discarded)
     * @throws IOException when the JVM is shutting down or the rename fails
     */
    public synchronized void publish() throws IOException {
      if (state != State.OPEN) {
        throw new IOException("output " + target + " not published: the job was " + state.name().toLowerCase(java.util.Locale.ROOT));
      }
      renameExclusive(fs, dir, target);
      state = State.PUBLISHED;
    }

    /** Removes the temporary directory unless published, and everything registered to go with it. */
    @Override
    public void close() throws IOException {
      State was;
      synchronized (this) {
        was = state;
        if (state == State.OPEN || state == State.PUBLISHED) {
          state = State.CLOSED;
        }
      }
      if (was == State.INTERRUPTED) {
        return; // the hook cleans up
      }
      try {
        ShutdownHookManager.get().removeShutdownHook(hook);
      } catch (IllegalStateException shuttingDown) {
        // the hook runs, finds the claim closed and does nothing
      }
      IOException first = null;
      if (was == State.OPEN) {
        try {
          fs.delete(dir, true);
        } catch (IOException e) {
          first = e;
        }
      }
      first = removeRegistered(first);
      if (first != null) {
        throw first;
      }
    }

    private IOException removeRegistered(IOException first) {
      List<Object[]> paths;
      synchronized (this) {
        paths = new ArrayList<>(alsoRemove);
        alsoRemove.clear();
      }
      for (Object[] p : paths) {
        try {
          ((FileSystem) p[0]).delete((Path) p[1], true);
        } catch (IOException e) {
          if (first == null) {
            first = e;
          }
        }
      }
      return first;
    }

    /** The shutdown hook: stop the work, remove what it created, say so in one line. */
    private void interrupted() {
      List<Runnable> actions;
      synchronized (this) {
        if (state != State.OPEN) {
          return;
        }
        state = State.INTERRUPTED;
        actions = new ArrayList<>(onInterrupt);
      }
      for (Runnable r : actions) {
        try {
          r.run();
        } catch (RuntimeException ignored) {
          // cleanup goes on whatever a stop action does
        }
      }
      PrintStream err = System.err;
      try {
        removeUntilGone(fs, dir);
        err.println("volmr: interrupted: removed the unfinished output " + dir + " (" + target + " was not written)");
      } catch (IOException e) {
        err.println("volmr: interrupted: could not remove the unfinished output " + dir + ": " + e.getMessage());
      }
      List<Object[]> paths;
      synchronized (this) {
        paths = new ArrayList<>(alsoRemove);
        alsoRemove.clear();
      }
      for (Object[] p : paths) {
        try {
          removeUntilGone((FileSystem) p[0], (Path) p[1]);
        } catch (IOException ignored) {
          // best effort while the JVM goes down
        }
      }
      err.flush();
    }

    /**
     * Deletes {@code p} and keeps deleting while something (a task thread of a killed local job
     * finishing its brick) writes it again: until it has stayed gone for 0.5 s, 10 s at most.
     */
    private static void removeUntilGone(FileSystem fs, Path p) throws IOException {
      long end = System.nanoTime() + 10_000_000_000L;
      long goneSince = -1;
      while (System.nanoTime() < end) {
        if (fs.exists(p)) {
          fs.delete(p, true);
          goneSince = -1;
        } else if (goneSince < 0) {
          goneSince = System.nanoTime();
        } else if (System.nanoTime() - goneSince > 500_000_000L) {
          return;
        }
        try {
          Thread.sleep(50);
        } catch (InterruptedException e) {
          Thread.currentThread().interrupt();
          fs.delete(p, true);
          return;
        }
      }
    }
  }
}
