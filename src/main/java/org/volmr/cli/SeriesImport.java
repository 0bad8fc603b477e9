package org.volmr.cli;

import org.apache.hadoop.fs.Path;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.ImageStackReader;
import org.volmr.volume.RequantizedSource;
import org.volmr.volume.VolumeMeta;
import org.volmr.volume.VolumeSource;

/** {@code volmr import} of a series ({@link SeriesInputs}): in process, or as a job ({@code --job}). */
final class SeriesImport {
  private SeriesImport() {}

  /**
   * Imports a series: files several at once, a 4-D file's timesteps in turn (a first pass over all of them
   * finds the range to requantise over when --requantize comes without --range). Warnings are
   * those of the first timestep.
   */
  static VolumeMeta inProcess(ImportCommand c, BrickImporter importer, SeriesInputs in, int[] bricks, Path outDir)
      throws java.io.IOException {
    double[] times = c.time == null ? null : times(c.time, in.count());
    DType target = c.requantize == null ? null : DType.parse(c.requantize);
    double[] lohi = c.range == null ? null : Args.pair(c.range, "--range");
    if (target != null && lohi == null) {
      lohi = new double[] {Double.POSITIVE_INFINITY, Double.NEGATIVE_INFINITY};
      for (int t = 0; t < in.count(); t++) {
        try (VolumeSource pass = in.open(t)) {
          double[] r = RequantizedSource.range(pass);
          lohi[0] = Math.min(lohi[0], r[0]);
          lohi[1] = Math.max(lohi[1], r[1]);
        }
      }
      in.again();
    }
    double[] q = lohi;
    BrickImporter.Timesteps steps = new BrickImporter.Timesteps() {
      @Override
      public int count() {
        return in.count();
      }

      @Override
      public boolean independent() {
        return in.independent();
      }

      @Override
      public VolumeSource open(int t) throws java.io.IOException {
        VolumeSource src = in.open(t);
        if (t == 0) {
          c.warned(src);
        }
        if (target == null) {
          return src;
        }
        return new RequantizedSource(src, target, q[0], q[1]);
      }
    };
    if (target == null) {
      return importer.importSeries(steps, bricks, c.ghost, outDir, 1, 0, times);
    }
    // the mapping depends on the range alone: the same for every timestep
    org.volmr.volume.Requantization rule = new org.volmr.volume.Requantization(target, q[0], q[1]);
    return importer.importSeries(steps, bricks, c.ghost, outDir, rule.scale(), rule.offset(), times);
  }

  /** {@code --job}: the inputs as given (Hadoop paths and globs), each timestep a map task. */
  static int job(ImportCommand c, Path outDir) throws Exception {
    String flag = c.dims != null ? "--dims" : c.dtype != null ? "--dtype" : c.spacing != null ? "--spacing" : c.bigEndian
        ? "--big-endian" : c.labels != null ? "--labels" : c.series != null ? "--series" : c.array != null ? "--array" : null;
    if (flag != null) {
      throw new IllegalArgumentException(flag + " does not apply with --job, which imports volume files whose headers "
          + "give their size, type and spacing (NRRD, NIfTI, MetaImage, VTK image), one timestep a file");
    }
    if (c.range != null && c.requantize == null) {
      throw new IllegalArgumentException("--range applies with --requantize only");
    }
    if (c.requantize != null && c.range == null) {
      throw new IllegalArgumentException("--requantize with --job needs --range LO,HI: the map tasks read one timestep "
          + "each, so none knows the whole series' range");
    }
    String[] q = null;
    if (c.requantize != null) {
      DType.parse(c.requantize);
      double[] lohi = Args.pair(c.range, "--range");
      if (!(lohi[0] < lohi[1])) {
        throw new IllegalArgumentException("--range " + c.range + ": expected LO below HI");
      }
      q = new String[] {c.requantize, Double.toString(lohi[0]), Double.toString(lohi[1])};
    }
    java.util.List<Path> inputs = new java.util.ArrayList<>();
    for (picocli.CommandLine.Model.PositionalParamSpec pp : c.spec.positionalParameters()) {
      for (String arg : pp.originalStringValues()) {
        Path p = new Path(arg);
        org.apache.hadoop.fs.FileStatus[] found = p.getFileSystem(c.conf).globStatus(p);
        if (found == null || found.length == 0) {
          throw new IllegalArgumentException(arg + ": " + (ImageStackReader.isStack(java.nio.file.Path.of(p.getName()))
              ? "no file matches the pattern" : "not found"));
        }
        for (org.apache.hadoop.fs.FileStatus st : found) {
          if (!st.isFile() || !SeriesInputs.isVolumeFile(st.getPath().getName())) {
            throw new IllegalArgumentException(st.getPath() + ": --job imports volume files (.nrrd, .nhdr, .nii, .nii.gz, "
                + ".mha, .mhd, .vti), one timestep each");
          }
          inputs.add(st.getPath());
        }
      }
    }
    inputs.sort(java.util.Comparator.comparing(Path::toString, ImageStackReader.NATURAL_ORDER));
    for (int i = 1; i < inputs.size(); i++) {
      if (inputs.get(i).equals(inputs.get(i - 1))) {
        throw new IllegalArgumentException(inputs.get(i) + ": given twice; each timestep of a series is one file");
      }
    }
    double[] times = c.time == null ? null : times(c.time, inputs.size());
    long t0 = System.nanoTime();
    org.apache.hadoop.conf.Configuration jobConf = new org.apache.hadoop.conf.Configuration(c.conf);
    jobConf.set(org.volmr.mapreduce.ImportJob.BRICK_ORDER, c.brickOrder);
    VolumeMeta meta = org.volmr.mapreduce.ImportJob.run(jobConf, inputs, c.brick, c.ghost, q, times, outDir);
    int steps = meta.timestepCount();
    double[] values = meta.seriesRange();
    System.out.println("imported " + inputs.size() + " file(s), " + inputs.get(0) + (inputs.size() > 1 ? " to "
        + inputs.get(inputs.size() - 1) : "") + " -> " + c.out + " in one job: " + (steps > 1 ? steps + " timesteps of " : "")
        + meta.dims[0] + "x" + meta.dims[1] + "x" + meta.dims[2] + " " + meta.dtype + ", " + meta.bricks.size()
        + " bricks of " + c.brick + (steps > 1 ? " each" : "") + " (ghost " + c.ghost + "), values " + values[0] + ".."
        + values[1]);
    if (!c.progressOptions.quiet) {
      System.err.println("import: " + steps + " timestep(s) in one job, " + Progress.seconds((System.nanoTime() - t0) / 1e9));
    }
    return 0;
  }

  /** --time: one finite time per timestep, ascending. */
  static double[] times(String time, int n) {
    double[] t = Args.finite(time, "--time", "T0,T1,... (comma-separated)", time);
    if (t.length != n) {
      throw new IllegalArgumentException("--time lists " + t.length + " times, the series has " + n + " timesteps: give one "
          + "time per timestep");
    }
    for (int i = 1; i < n; i++) {
      if (!(t[i] > t[i - 1])) {
        throw new IllegalArgumentException("--time must list ascending times, got " + t[i] + " after " + t[i - 1]);
      }
    }
    return t;
  }
}
