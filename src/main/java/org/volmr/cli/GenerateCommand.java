package org.volmr.cli;

import org.volmr.config.Echo;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Locale;
import java.util.stream.Stream;
import java.io.IOException;
import java.util.concurrent.Callable;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;
import picocli.CommandLine.Command;
import picocli.CommandLine.Option;

/**
 * {@code volmr generate}: writes a synthetic volume as NRRD, or with {@code --timesteps N} a time
 * series of the moving {@code plume}, one NRRD file a timestep, into a new directory published in
 * one rename.
 */
@Command(name = "generate", mixinStandardHelpOptions = true,
    description = "Write a synthetic volume (sphere, Marschner-Lobb, noise, vessels or plume) as a NRRD file, "
        + "or a plume's time series (--timesteps N) as NRRD files in a new directory.")
final class GenerateCommand implements Callable<Integer> {
  @Option(names = "--shape", required = true, description = "sphere, marschner-lobb, noise, vessels or plume")
  String shape;

  @Option(names = "--dims", required = true, description = "X,Y,Z voxels")
  String dims;

  @Option(names = "--dtype", defaultValue = "uint8", description = "uint8, uint16 or float32 (default: ${DEFAULT-VALUE})")
  String dtype;

  @Option(names = "--seed", defaultValue = "1", description = "random seed for noise and vessels (default: ${DEFAULT-VALUE})")
  long seed;

  @Option(names = "--encoding", defaultValue = "gzip", description = "raw or gzip (default: ${DEFAULT-VALUE})")
  String encoding;

  @Option(names = "--time", defaultValue = "0", description = "the plume's time in [0, 1] (default: ${DEFAULT-VALUE})")
  double time;

  @Option(names = "--timesteps", description = "a plume's time series of N timesteps at times i / (N - 1), "
      + "written as DIR/plume-000.nrrd, ... (--out names the new directory)")
  Integer timesteps;

  @Option(names = "--out", required = true, description = "output FILE.nrrd, or with --timesteps a new directory")
  Path out;

  @Override
  public Integer call() throws Exception {
    VolumeGenerator.Shape s = VolumeGenerator.Shape.parse(shape);
    int[] d = Args.dims(dims, "--dims");
    DType t = DType.parse(dtype);
    if (!"raw".equals(encoding) && !"gzip".equals(encoding)) {
      throw new IllegalArgumentException("--encoding must be raw or gzip, got " + Echo.quote(encoding));
    }
    if (s != VolumeGenerator.Shape.PLUME && (time != 0 || timesteps != null)) {
      throw new IllegalArgumentException("--time and --timesteps are for --shape plume (the other shapes do not move)");
    }
    if (!(time >= 0 && time <= 1)) {
      throw new IllegalArgumentException("--time must lie in [0, 1], got " + time);
    }
    if (timesteps != null) {
      return series(t, d);
    }
    if (!out.getFileName().toString().endsWith(".nrrd")) {
      throw new IllegalArgumentException("--out must name a .nrrd file, got " + out);
    }
    if (Files.exists(out)) {
      throw new IllegalArgumentException("output file " + out + " already exists: choose a new name or remove it");
    }
    VolumeGenerator.writeNrrd(s, d, t, seed, time, "gzip".equals(encoding), out);
    System.out.println("wrote " + out + " (" + s.id() + ", " + d[0] + "x" + d[1] + "x" + d[2] + " " + t + ", " + encoding + ")");
    return 0;
  }

  /** The plume's {@code timesteps} files, written into a hidden directory beside {@code out}, then renamed to it. */
  private int series(DType t, int[] d) throws IOException {
    if (timesteps < 1 || timesteps > 100_000) {
      throw new IllegalArgumentException("--timesteps must lie in 1..100000, got " + timesteps);
    }
    if (Files.exists(out)) {
      throw new IllegalArgumentException("output directory " + out + " already exists: choose a new name or remove it");
    }
    Path abs = out.toAbsolutePath();
    Path tmp = abs.resolveSibling("." + abs.getFileName() + ".tmp-" + ProcessHandle.current().pid());
    int digits = Math.max(3, Integer.toString(timesteps - 1).length());
    try {
      Files.createDirectories(tmp);
      for (int i = 0; i < timesteps; i++) {
        double ti = timesteps == 1 ? 0 : (double) i / (timesteps - 1);
        Path f = tmp.resolve(String.format(Locale.ROOT, "plume-%0" + digits + "d.nrrd", i));
        VolumeGenerator.writeNrrd(VolumeGenerator.Shape.PLUME, d, t, seed, ti, "gzip".equals(encoding), f);
      }
      Files.move(tmp, abs);
    } finally {
      if (Files.exists(tmp)) {
        try (Stream<Path> files = Files.list(tmp)) {
          for (Path f : (Iterable<Path>) files::iterator) {
            Files.deleteIfExists(f);
          }
        }
        Files.deleteIfExists(tmp);
      }
    }
    System.out.println("wrote " + out + " (plume, " + timesteps + " timesteps of " + d[0] + "x" + d[1] + "x" + d[2]
        + " " + t + ", " + encoding + ")");
    return 0;
  }
}
