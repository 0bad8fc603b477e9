package org.volmr.cli;

import org.volmr.config.Echo;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import org.volmr.bench.Bench;
import org.volmr.store.OutputDirs;
import picocli.CommandLine.Command;
import picocli.CommandLine.Option;

/** {@code volmr bench}: VolMR's in-process path and whole job beside VTK's CPU ray caster. */
@Command(name = "bench", mixinStandardHelpOptions = true,
    description = "Time VolMR's in-process path, VolMR's whole job and (with --vtk-python) VTK's fixed-point CPU ray caster on "
        + "the same volumes, orbit, image size, step and transfer function, interleaved over rounds; writes OUTDIR/bench.csv "
        + "and OUTDIR/bench.md (median and spread per frame, samples per second, VolMR's time per stage).")
final class BenchCommand extends HadoopCommand {
  @Option(names = "--volumes", defaultValue = "noise,marschner-lobb,vessels",
      description = "comma-separated: noise, marschner-lobb, vessels (sparse, about 1 %% non-zero), sphere (generated at "
          + "each --sizes), brain (Debian's mricron-data "
          + "T1 MRI) or a .nrrd/.nii/.nii.gz file (default: ${DEFAULT-VALUE})")
  String volumes;

  @Option(names = "--sizes", defaultValue = "256", description = "edges of the generated cubes, e.g. 128,256,512 (default: ${DEFAULT-VALUE})")
  String sizes;

  @Option(names = "--dtypes", defaultValue = "float32",
      description = "voxel types of the generated cubes: float32 and/or uint8 (default: ${DEFAULT-VALUE}; files keep their own)")
  String dtypes;

  @Option(names = "--modes", defaultValue = "mip,dvr,dvr-shaded", description = "mip, dvr and/or dvr-shaded (DVR lit by a "
      + "headlight with the transfer function's shading, else VTK's defaults 0.1/0.7/0.2/10; VTK's caster with ShadeOn and "
      + "the same) (default: ${DEFAULT-VALUE})")
  String modes;

  @Option(names = "--tf", paramLabel = "FILE|PRESET", description = "the DVR transfer function (a file or a preset, "
      + "with its shading and gradient opacity) instead of the bench's ramp over the volume's value range; VTK gets it in "
      + "value units")
  String tf;

  @Option(names = "--images", paramLabel = "DIR", description = "also write each case's first frame from VolMR and from "
      + "VTK as PNG files into DIR (VOLUME-MODE-volmr.png, VOLUME-MODE-vtk.png) and their RMSE into the report (untimed)")
  Path images;

  @Option(names = "--runners", defaultValue = "local,job,vtk,process", description = "local, job, vtk and/or process "
      + "(whole processes: volmr import, volmr render and VTK's Python process, with --volmr-script) (default: ${DEFAULT-VALUE})")
  String runners;

  @Option(names = "--frames", defaultValue = "36", description = "frames of the orbit (default: ${DEFAULT-VALUE})")
  int frames;

  @Option(names = "--image", defaultValue = "512", description = "image edge in pixels (default: ${DEFAULT-VALUE})")
  int image;

  @Option(names = "--step", defaultValue = "1", description = "sample spacing in voxels (default: ${DEFAULT-VALUE})")
  double step;

  @Option(names = "--rounds", defaultValue = "3", description = "interleaved rounds (default: ${DEFAULT-VALUE})")
  int rounds;

  @Option(names = "--ert", paramLabel = "T", description = "VolMR's DVR early ray termination at opacity T in (0, 1] (default: "
      + "the scene's, 0.999); VTK's fixed-point caster stops at its own 1 - 255/32767 = 0.9922 whatever this is")
  Double ert;

  @Option(names = "--no-limit", description = "leave out the measurement of the device's limit for a trilinear sample "
      + "(raycast.cl's sampler alone; the report sets each kernel's rate against it)")
  boolean noLimit;

  @Option(names = "--brick", split = ",", defaultValue = "128", description = "brick edge(s) for the imported volumes, "
      + "e.g. 64,128: VolMR runs each, interleaved, beside one VTK run (default: ${DEFAULT-VALUE}, measured fastest on "
      + "2 cores: docs/measurements.md)")
  List<Integer> bricks;

  @Option(names = "--vtk-python", paramLabel = "PYTHON", description = "a Python with vtk and numpy; without it VTK is left out")
  String vtkPython;

  @Option(names = "--vtk-script", paramLabel = "FILE", defaultValue = "scripts/vtk_bench.py",
      description = "the VTK side (default: ${DEFAULT-VALUE})")
  String vtkScript;

  @Option(names = "--volmr-script", paramLabel = "FILE", description = "scripts/volmr, for the whole processes of "
      + "runner process; without it they are left out")
  String volmrScript;

  @Option(names = "--work", defaultValue = "bench-work", description = "folder for the bench's volumes, kept between runs "
      + "(default: ${DEFAULT-VALUE})")
  Path work;

  @Option(names = "--commit", defaultValue = "unknown", description = "the commit measured, for the report")
  String commit;

  @Option(names = "--out", required = true, description = "output directory for bench.csv and bench.md (must not exist)")
  Path out;

  @Option(names = "--series", paramLabel = "N", description = "instead of the orbits: a time series of N timesteps of the "
      + "moving plume, one DVR frame each, rendered by one VolMR job, by N separate VolMR jobs and by one VTK process "
      + "(whole processes; needs --volmr-script)")
  Integer series;

  @Option(names = "--series-edge", defaultValue = "128", description = "the series' cube edge in voxels (default: ${DEFAULT-VALUE})")
  int seriesEdge;

  @Override
  public Integer call() throws Exception {
    OutputDirs.check(conf, new org.apache.hadoop.fs.Path(out.toAbsolutePath().toUri()));
    Bench.Options o = new Bench.Options();
    o.volumes = list(volumes);
    o.sizes = new ArrayList<>();
    for (String s : list(sizes)) {
      int[] d = Args.dims(s + "," + s + "," + s, "--sizes");
      o.sizes.add(d[0]);
    }
    o.dtypes = new ArrayList<>();
    for (String d : list(dtypes)) {
      if (!d.equals("float32") && !d.equals("uint8")) {
        throw new IllegalArgumentException("--dtypes takes float32 and uint8, got '" + d + "'");
      }
      o.dtypes.add(org.volmr.volume.DType.parse(d));
    }
    o.modes = list(modes);
    for (String m : o.modes) {
      if (!List.of("mip", "dvr", Bench.SHADED).contains(m)) {
        throw new IllegalArgumentException("--modes takes mip, dvr and " + Bench.SHADED + ", got " + Echo.quote(m));
      }
    }
    if (tf != null) {
      o.tf = SceneOptions.readTransferFunction(conf, tf);
    }
    o.images = images;
    o.runners = list(runners);
    for (String r : o.runners) {
      if (!List.of("local", "job", "vtk", Bench.PROCESS).contains(r)) {
        throw new IllegalArgumentException("--runners takes local, job, vtk and " + Bench.PROCESS + ", got " + Echo.quote(r));
      }
    }
    if (frames < 2) {
      throw new IllegalArgumentException("--frames must be at least 2 (the first is timed apart), got " + frames);
    }
    if (image < 1 || image > 16384) {
      throw new IllegalArgumentException("--image must lie in 1..16384, got " + image);
    }
    if (!(step > 0) || !Double.isFinite(step)) {
      throw new IllegalArgumentException("--step must be a positive number of voxels, got " + step);
    }
    if (rounds < 1) {
      throw new IllegalArgumentException("--rounds must be at least 1, got " + rounds);
    }
    if (ert != null && !(ert > 0 && ert <= 1)) {
      throw new IllegalArgumentException("--ert must lie in (0, 1], got " + ert);
    }
    o.ert = ert;
    o.limit = !noLimit;
    o.frames = frames;
    o.imageSize = image;
    o.step = step;
    o.rounds = rounds;
    for (int b : bricks) {
      if (b < 1) {
        throw new IllegalArgumentException("--brick must be >= 1, got " + b);
      }
    }
    o.bricks = List.copyOf(new java.util.LinkedHashSet<>(bricks));
    o.commit = commit;
    if (volmrScript != null && o.runners.contains(Bench.PROCESS)) {
      if (!Files.isExecutable(Path.of(volmrScript))) {
        throw new IllegalArgumentException("--volmr-script " + volmrScript + " is not an executable file");
      }
      o.volmrScript = volmrScript;
    } else if (o.runners.contains(Bench.PROCESS)) {
      System.err.println("volmr: bench: no --volmr-script given: the whole processes are left out");
    }
    if (vtkPython != null && (o.runners.contains("vtk") || o.runners.contains(Bench.PROCESS))) {
      if (!Files.exists(Path.of(vtkScript))) {
        throw new IllegalArgumentException("--vtk-script " + vtkScript + " not found");
      }
      o.vtkPython = vtkPython;
      o.vtkScript = vtkScript;
    } else if (o.runners.contains("vtk")) {
      System.err.println("volmr: bench: no --vtk-python given: VTK is left out, VolMR's side runs alone");
    }
    if (series != null) {
      if (series < 1 || series > 100_000) {
        throw new IllegalArgumentException("--series must lie in 1..100000, got " + series);
      }
      Args.dims(seriesEdge + "," + seriesEdge + "," + seriesEdge, "--series-edge");
      new org.volmr.bench.SeriesBench(conf, o, series, seriesEdge, work, System.err).run(out);
    } else {
      new Bench(conf, o, work, System.err).run(out);
    }
    System.out.println("wrote " + out.resolve("bench.csv") + " and " + out.resolve("bench.md"));
    return 0;
  }

  private static List<String> list(String s) {
    return Arrays.stream(s.split(",")).map(String::trim).filter(x -> !x.isEmpty()).toList();
  }
}
