package org.volmr.cli;

import org.volmr.config.Echo;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.concurrent.Callable;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;
import picocli.CommandLine.Command;
import picocli.CommandLine.Option;

/** {@code volmr generate}: writes a synthetic volume as NRRD. */
@Command(name = "generate", mixinStandardHelpOptions = true,
    description = "Write a synthetic volume (sphere, Marschner-Lobb, noise or vessels) as a NRRD file.")
final class GenerateCommand implements Callable<Integer> {
  @Option(names = "--shape", required = true, description = "sphere, marschner-lobb, noise or vessels")
  String shape;

  @Option(names = "--dims", required = true, description = "X,Y,Z voxels")
  String dims;

  @Option(names = "--dtype", defaultValue = "uint8", description = "uint8, uint16 or float32 (default: ${DEFAULT-VALUE})")
  String dtype;

  @Option(names = "--seed", defaultValue = "1", description = "random seed for noise and vessels (default: ${DEFAULT-VALUE})")
  long seed;

  @Option(names = "--encoding", defaultValue = "gzip", description = "raw or gzip (default: ${DEFAULT-VALUE})")
  String encoding;

  @Option(names = "--out", required = true, description = "output FILE.nrrd")
  Path out;

  @Override
  public Integer call() throws Exception {
    VolumeGenerator.Shape s = VolumeGenerator.Shape.parse(shape);
    int[] d = Args.dims(dims, "--dims");
    DType t = DType.parse(dtype);
    if (!"raw".equals(encoding) && !"gzip".equals(encoding)) {
      throw new IllegalArgumentException("--encoding must be raw or gzip, got " + Echo.quote(encoding));
    }
    if (!out.getFileName().toString().endsWith(".nrrd")) {
      throw new IllegalArgumentException("--out must name a .nrrd file, got " + out);
    }
    if (Files.exists(out)) {
      throw new IllegalArgumentException("output file " + out + " already exists: choose a new name or remove it");
    }
    VolumeGenerator.writeNrrd(s, d, t, seed, "gzip".equals(encoding), out);
    System.out.println("wrote " + out + " (" + s.id() + ", " + d[0] + "x" + d[1] + "x" + d[2] + " " + t + ", " + encoding + ")");
    return 0;
  }
}
