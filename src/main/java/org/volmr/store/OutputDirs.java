package org.volmr.store;

import java.io.IOException;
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
 * published and records it ({@link #interrupted}); after {@code kill -9} only the hidden {@code .NAME.tmp-*}
 * directory is left. Whether the output can be published at all is checked before any work ({@link #check}).
 */
public final class OutputDirs {
  /** Runs before Hadoop closes its cached file systems (priority 10), so their paths can still be removed. */
  static final int SHUTDOWN_PRIORITY = FileSystem.SHUTDOWN_HOOK_PRIORITY + 20;

  private OutputDirs() {}

  /** What the shutdown did with each claim it interrupted (see {@link #interrupted}). */
  private static final List<String> INTERRUPTED = new java.util.concurrent.CopyOnWriteArrayList<>();

  /**
   * What a JVM shutdown (SIGINT, SIGTERM) did with the outputs of the claims it interrupted, one phrase each in the
   * order they were removed: {@code nothing written to OUT}, or that the unfinished output could not be removed. The
   * command line prints them in its one line about the stop; empty when no claim was open.
   */
  public static List<String> interrupted() {
    return List.copyOf(INTERRUPTED);
  }

  /** An output path that exists already, or appeared while the job ran: exit status 2, like any bad parameter. */
  public static final class OutputExistsException extends IllegalArgumentException {
    private static final long serialVersionUID = 1L;

    OutputExistsException(String message) {
      super(message);
    }
  }

  /**
   * The output path an option names ({@code --out}), checked as {@link #check(Configuration, Path)} checks it, and
   * before that refused in one line when it is no path at all: a {@code ':'} in a name reads as a file system
   * scheme ({@code out-12:30}), and a scheme no file system serves.
   *
   * @throws IllegalArgumentException naming {@code out}, what is wrong and what to do
   * @throws OutputExistsException when it exists
   */
  public static Path check(Configuration conf, String out) throws IOException {
    Path p;
    try {
      p = new Path(out);
    } catch (IllegalArgumentException e) {
      throw colon(out);
    }
    return check(conf, p);
  }

  /**
   * Everything that decides whether {@code out} can be published, checked before any work: it does not exist, is no
   * symbolic link (a dangling link would make the final rename fail after the work), holds no {@code ':'} in a name,
   * its nearest existing parent is a directory, and that directory lets this user create (and so rename) in it.
   * Commands call it first; {@link #claim} checks the same again.
   *
   * @return {@code out}
   * @throws OutputExistsException when {@code out} exists
   * @throws IllegalArgumentException for any other of the reasons above, naming the path and what to do
   */
  public static Path check(Configuration conf, Path out) throws IOException {
    if (out.toUri().getPath().contains(":")) {
      throw colon(out.toString());
    }
    FileSystem fs;
    try {
      fs = out.getFileSystem(conf);
    } catch (org.apache.hadoop.fs.UnsupportedFileSystemException e) {
      throw new IllegalArgumentException("output directory " + out + ": no file system serves '" + out.toUri().getScheme()
          + ":' (a ':' in a name reads as a scheme): use another character than ':', or a scheme such as file: or hdfs:");
    }
    Path target = fs.makeQualified(out);
    if (target.getParent() == null) {
      throw new IllegalArgumentException("output directory " + out + " is the root of its file system: name a directory under it");
    }
    requireAbsent(fs, target);
    java.nio.file.Path local = localPath(fs, target);
    if (local != null) {
      checkLocal(out, local);
      return out;
    }
    for (Path p = target.getParent(); p != null; p = p.getParent()) {
      if (fs.exists(p)) {
        if (!fs.getFileStatus(p).isDirectory()) {
          throw notDirectory(out, p.toString());
        }
        try {
          fs.access(p, org.apache.hadoop.fs.permission.FsAction.WRITE_EXECUTE);
        } catch (org.apache.hadoop.security.AccessControlException e) {
          throw notWritable(out, p.toString());
        } catch (UnsupportedOperationException e) {
          // a file system that cannot tell: the claim's mkdir finds out, still before the work
        }
        break;
      }
    }
    return out;
  }

  private static void checkLocal(Path out, java.nio.file.Path local) {
    if (Files.isSymbolicLink(local)) {
      throw danglingLink(out, local);
    }
    for (java.nio.file.Path p = local.getParent(); p != null; p = p.getParent()) {
      if (Files.exists(p)) {
        if (!Files.isDirectory(p)) {
          throw notDirectory(out, p.toString());
        }
        if (!Files.isWritable(p) || !Files.isExecutable(p)) {
          throw notWritable(out, p.toString());
        }
        return;
      }
      if (Files.isSymbolicLink(p)) {
        throw danglingLink(out, p);
      }
    }
  }

  private static IllegalArgumentException colon(String out) {
    return new IllegalArgumentException("output directory '" + out + "': a name holding ':' cannot be written (it reads as "
        + "a file system scheme): use another character, e.g. '" + out.replace(':', '-') + "'");
  }

  private static IllegalArgumentException danglingLink(Path out, java.nio.file.Path link) {
    String to;
    try {
      to = String.valueOf(Files.readSymbolicLink(link));
    } catch (IOException e) {
      to = "?";
    }
    return new IllegalArgumentException("output directory " + out + ": " + link + " is a symbolic link to " + to
        + ", which does not exist: remove the link, or give its target (or another new path) as the output");
  }

  private static IllegalArgumentException notDirectory(Path out, String parent) {
    return new IllegalArgumentException("output directory " + out + ": " + parent + " is a file, not a directory: "
        + "name an output under a directory");
  }

  private static IllegalArgumentException notWritable(Path out, String parent) {
    return new IllegalArgumentException("output directory " + out + " cannot be created: " + parent + " is not writable "
        + "by this user (permission denied or read-only storage): name an output in a directory you can write");
  }

  /** @throws OutputExistsException naming the directory when it already exists */
  public static void requireAbsent(FileSystem fs, Path dir) throws IOException {
    if (fs.exists(dir)) {
      throw new OutputExistsException("output directory " + dir + " already exists: choose a new one or remove it");
    }
  }

  /**
   * Checks {@code out} ({@link #check(Configuration, Path)}) and makes the private temporary directory the command
   * writes into. The claim must be closed (try-with-resources): unless it was published, closing
   * removes the temporary directory; closing always removes what was registered with {@link Claim#removeOnClose}.
   *
   * @throws OutputExistsException when {@code out} exists
   * @throws IllegalArgumentException when {@code out} cannot be published (see {@link #check(Configuration, Path)})
   * @throws IOException when the temporary directory cannot be made (permissions, read-only storage)
   */
  public static Claim claim(Configuration conf, Path out) throws IOException {
    check(conf, out);
    FileSystem fs = out.getFileSystem(conf);
    Path target = fs.makeQualified(out);
    Path tmp = new Path(target.getParent(), "." + target.getName() + ".tmp-" + UUID.randomUUID());
    makeDir(fs, tmp, out);
    return new Claim(fs, tmp, target, out);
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
    private final Path given;
    private final List<Runnable> onInterrupt = new ArrayList<>();
    private final List<Object[]> alsoRemove = new ArrayList<>();
    private final Runnable hook = this::interrupted;
    private State state = State.OPEN;

    private Claim(FileSystem fs, Path dir, Path target, Path given) {
      this.fs = fs;
      this.dir = dir;
      this.target = target;
      this.given = given;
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

    /** The shutdown hook: stop the work, remove what it created, record it for the stop's one line. */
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
      try {
        removeUntilGone(fs, dir);
        INTERRUPTED.add("nothing written to " + given);
      } catch (IOException e) {
        INTERRUPTED.add("could not remove the unfinished output " + dir + " (" + e.getMessage() + "): remove it by hand");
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
