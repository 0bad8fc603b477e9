package org.volmr.bench;

import com.fasterxml.jackson.databind.ObjectMapper;
import java.io.IOException;
import java.io.PrintStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.FileSystem;
import org.volmr.scene.SceneSpec;
import org.volmr.scene.TransferFunction;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeGenerator;

/**
 * The time-series bench ({@code volmr bench --series N}): N timesteps of the moving, deforming
 * {@code plume} ({@link org.volmr.volume.PlumeField}) as raw float32 NRRD files of an edge's cube,
 * generated once and untimed, rendered to one DVR frame each at the bench's image size and view,
 * three ways, each timed as a user waits for it, from its first process's start to its last's exit:
 *
 * <ul>
 *   <li><b>one job</b>: {@code volmr import 'DIR/*.nrrd'} of the whole series into one store, then
 *       one {@code volmr render --timesteps all} (two processes);
 *   <li><b>separate jobs</b>: for every file, {@code volmr import FILE} and {@code volmr render} of
 *       its one frame (2 N processes);
 *   <li><b>VTK</b>: one Python process ({@code scripts/vtk_bench.py --series}) reading each file with
 *       vtkNrrdReader and rendering it with vtkFixedPointVolumeRayCastMapper.
 * </ul>
 *
 * <p>The three share the transfer function (the bench's ramp over [0, 1], the plume's range), the
 * view (30, 25, fixed), trilinear sampling and the step. Rounds interleave the three.
 */
public final class SeriesBench {
  private static final ObjectMapper JSON = new ObjectMapper();

  /** One round's wall seconds: the series job's import and render, the separate jobs' sums, VTK's process. */
  static final class Round {
    double jobImport;
    double jobRender;
    double separateImport;
    double separateRender;
    double vtk = Double.NaN;

    double job() {
      return jobImport + jobRender;
    }

    double separate() {
      return separateImport + separateRender;
    }
  }

  private final Configuration conf;
  private final Bench.Options o;
  private final int timesteps;
  private final int edge;
  private final Path work;
  private final PrintStream log;

  public SeriesBench(Configuration conf, Bench.Options o, int timesteps, int edge, Path work, PrintStream log) {
    if (o.volmrScript == null) {
      throw new IllegalArgumentException("the series bench runs whole processes: give --volmr-script");
    }
    this.conf = conf;
    this.o = o;
    this.timesteps = timesteps;
    this.edge = edge;
    this.work = work;
    this.log = log;
  }

  /** Runs the rounds and writes bench.md and bench.csv into {@code out}. */
  public List<Round> run(Path out) throws Exception {
    Files.createDirectories(work);
    Path series = generate();
    List<Path> files = files(series);
    int brick = o.bricks.get(0);
    TransferFunction tf = Bench.benchTransferFunction(0, 1);
    Path tfFile = work.resolve("series-tf.json");
    Files.writeString(tfFile, JSON.writeValueAsString(tf));
    Path scene = work.resolve("series-scene.json");
    Files.writeString(scene, JSON.writeValueAsString(spec(tf)));
    Path list = work.resolve("series-files.txt");
    Files.write(list, files.stream().map(Path::toString).toList());
    List<Round> rounds = new ArrayList<>();
    // untimed: the first render after a build writes scripts/volmr's class-data archive
    seriesJob(series, brick, scene, new Round());
    for (int r = 0; r < o.rounds; r++) {
      Round round = new Round();
      seriesJob(series, brick, scene, round);
      log.printf(Locale.ROOT, "bench: series round %d: one job %.2f s (import %.2f, render %.2f)%n", r, round.job(),
          round.jobImport, round.jobRender);
      separateJobs(files, brick, scene, round);
      log.printf(Locale.ROOT, "bench: series round %d: %d separate jobs %.2f s (imports %.2f, renders %.2f)%n", r,
          files.size(), round.separate(), round.separateImport, round.separateRender);
      if (o.vtkPython != null) {
        round.vtk = Bench.runProcess(List.of(o.vtkPython, o.vtkScript, "--series", list.toString(), "--dims",
            edge + "," + edge + "," + edge, "--mode", "dvr", "--size", Integer.toString(o.imageSize), "--step",
            Double.toString(o.step), "--view", "30,25", "--orbit", "0", "--tf", tfFile.toString()), null);
        log.printf(Locale.ROOT, "bench: series round %d: VTK %.2f s%n", r, round.vtk);
      }
      rounds.add(round);
    }
    Files.createDirectories(out);
    StringBuilder csv = new StringBuilder("round,timesteps,edge,job_import_s,job_render_s,separate_import_s,"
        + "separate_render_s,vtk_s\n");
    for (int r = 0; r < rounds.size(); r++) {
      Round x = rounds.get(r);
      csv.append(String.format(Locale.ROOT, "%d,%d,%d,%s,%s,%s,%s,%s%n", r, timesteps, edge, Bench.num(x.jobImport),
          Bench.num(x.jobRender), Bench.num(x.separateImport), Bench.num(x.separateRender), Bench.num(x.vtk)));
    }
    Files.writeString(out.resolve("bench.csv"), csv, StandardCharsets.UTF_8);
    Files.writeString(out.resolve("bench.md"), markdown(rounds, new Bench(conf, o, work, log).machine()),
        StandardCharsets.UTF_8);
    return rounds;
  }

  /** The series' NRRD files in {@code work}, generated once (untimed). */
  private Path generate() throws IOException {
    Path dir = work.resolve("plume-" + edge + "-t" + timesteps);
    if (Files.isDirectory(dir)) {
      return dir;
    }
    Path tmp = work.resolve(".plume-" + edge + "-t" + timesteps + ".tmp");
    FileSystem.getLocal(conf).delete(new org.apache.hadoop.fs.Path(tmp.toUri()), true);
    Files.createDirectories(tmp);
    int digits = Math.max(3, Integer.toString(timesteps - 1).length());
    for (int i = 0; i < timesteps; i++) {
      double t = timesteps == 1 ? 0 : (double) i / (timesteps - 1);
      VolumeGenerator.writeNrrd(VolumeGenerator.Shape.PLUME, new int[] {edge, edge, edge}, DType.FLOAT32, 1, t, false,
          tmp.resolve(String.format(Locale.ROOT, "plume-%0" + digits + "d.nrrd", i)));
    }
    Files.move(tmp, dir);
    return dir;
  }

  private static List<Path> files(Path dir) throws IOException {
    try (Stream<Path> s = Files.list(dir)) {
      return s.filter(p -> p.getFileName().toString().endsWith(".nrrd")).sorted().toList();
    }
  }

  /** The scene of every render: one DVR frame, the bench's view and sampling. */
  private SceneSpec spec(TransferFunction tf) {
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.interpolation = "trilinear";
    s.step = o.step;
    s.view = "30,25";
    s.width = o.imageSize;
    s.height = o.imageSize;
    s.outputs = new ArrayList<>(List.of("png"));
    s.transferFunction = tf;
    if (o.ert != null) {
      s.ertThreshold = o.ert;
    }
    return s;
  }

  private void seriesJob(Path series, int brick, Path scene, Round round) throws IOException, InterruptedException {
    Path store = work.resolve("series-store");
    Path frames = work.resolve("series-frames");
    delete(store);
    delete(frames);
    round.jobImport = Bench.runProcess(List.of(o.volmrScript, "import", series.resolve("*.nrrd").toString(), "--brick",
        Integer.toString(brick), "--quiet", "--out", store.toString()), null);
    round.jobRender = Bench.runProcess(List.of(o.volmrScript, "render", store.toString(), "--timesteps", "all",
        "--scene", scene.toString(), "--quiet", "--out", frames.toString()), null);
    checkFrames(frames, timesteps);
    delete(store);
    delete(frames);
  }

  private void separateJobs(List<Path> files, int brick, Path scene, Round round) throws IOException, InterruptedException {
    Path store = work.resolve("separate-store");
    Path frames = work.resolve("separate-frames");
    for (Path f : files) {
      delete(store);
      delete(frames);
      round.separateImport += Bench.runProcess(List.of(o.volmrScript, "import", f.toString(), "--brick",
          Integer.toString(brick), "--quiet", "--out", store.toString()), null);
      round.separateRender += Bench.runProcess(List.of(o.volmrScript, "render", store.toString(), "--scene",
          scene.toString(), "--quiet", "--out", frames.toString()), null);
      checkFrames(frames, 1);
    }
    delete(store);
    delete(frames);
  }

  /** Fails unless the render wrote {@code n} PNG frames (a bench of a failed render would time nothing). */
  private static void checkFrames(Path frames, int n) throws IOException {
    long pngs;
    try (Stream<Path> s = Files.walk(frames)) {
      pngs = s.filter(p -> p.getFileName().toString().endsWith(".png")).count();
    }
    if (pngs != n) {
      throw new IOException("bench: " + frames + " holds " + pngs + " PNG frames, expected " + n);
    }
  }

  private void delete(Path p) throws IOException {
    FileSystem.getLocal(conf).delete(new org.apache.hadoop.fs.Path(p.toUri()), true);
  }

  /** The page: the machine, the settings, then per round and their medians each way's wall time and the ratios. */
  String markdown(List<Round> rounds, Map<String, String> machine) {
    StringBuilder s = new StringBuilder();
    s.append("# Bench: a time series, VolMR beside VTK on ").append(machine.getOrDefault("cpu", "an unknown CPU")).append("\n\n");
    s.append("Measured ").append(machine.get("date")).append(", commit ").append(machine.get("commit")).append(".\n\n");
    for (Map.Entry<String, String> e : machine.entrySet()) {
      if (!e.getKey().equals("date") && !e.getKey().equals("commit")) {
        s.append("- ").append(e.getKey()).append(": ").append(e.getValue()).append('\n');
      }
    }
    s.append(String.format(Locale.ROOT, "- settings: %d timesteps of the moving plume (`volmr generate --shape plume`), "
        + "%d^3 float32, raw NRRD files; one DVR frame a timestep, %dx%d pixels, orthographic, view 30,25, trilinear, "
        + "step %s voxel(s), the bench's ramp over [0, 1]; VolMR's bricks of %d; %d round(s) interleaved%n%n",
        timesteps, edge, o.imageSize, o.imageSize, BenchReport.plain(o.step), o.bricks.get(0), rounds.size()));
    s.append("Wall seconds, each way as a user runs it: *one job* is `volmr import 'DIR/*.nrrd'` into one store and "
        + "one `volmr render --timesteps all`; *separate jobs* are an import and a render for every file; *VTK* is one "
        + "Python process reading every file with vtkNrrdReader and rendering it with vtkFixedPointVolumeRayCastMapper. "
        + "Reading is in all three; the files' generation in none. Medians over rounds:\n\n");
    double[] job = rounds.stream().mapToDouble(Round::job).toArray();
    double[] jobImport = rounds.stream().mapToDouble(r -> r.jobImport).toArray();
    double[] jobRender = rounds.stream().mapToDouble(r -> r.jobRender).toArray();
    double[] sep = rounds.stream().mapToDouble(Round::separate).toArray();
    double[] sepImport = rounds.stream().mapToDouble(r -> r.separateImport).toArray();
    double[] sepRender = rounds.stream().mapToDouble(r -> r.separateRender).toArray();
    double[] vtk = rounds.stream().mapToDouble(r -> r.vtk).filter(Double::isFinite).toArray();
    double mj = BenchReport.median(job);
    double ms = BenchReport.median(sep);
    double mv = vtk.length == 0 ? Double.NaN : BenchReport.median(vtk);
    s.append("| way | import (s) | render (s) | total (s) | per timestep (s) | throughput / separate jobs | total / VTK |\n");
    s.append("|---|---|---|---|---|---|---|\n");
    s.append(row("VolMR, one job", BenchReport.median(jobImport), BenchReport.median(jobRender), mj, ms / mj, mj / mv));
    s.append(row("VolMR, " + timesteps + " separate jobs", BenchReport.median(sepImport), BenchReport.median(sepRender), ms,
        1, ms / mv));
    if (vtk.length > 0) {
      s.append(row("VTK, one process", Double.NaN, Double.NaN, mv, ms / mv, 1));
    }
    s.append(String.format(Locale.ROOT, "%nTargets: one job at least 10x the throughput of separate jobs (%s: %s); at most "
        + "0.5 of VTK's time end to end (%s: %s).%n%nRounds (total seconds): one job %s; separate jobs %s; VTK %s.%n",
        BenchReport.fmt(ms / mj), ms / mj >= 10 ? "met" : "missed", BenchReport.fmt(mj / mv),
        !Double.isFinite(mv) ? "not measured" : mj / mv <= 0.5 ? "met" : "missed", list(job), list(sep),
        vtk.length == 0 ? "not run" : list(vtk)));
    return s.toString();
  }

  private String row(String way, double imp, double render, double total, double throughput, double overVtk) {
    return String.format(Locale.ROOT, "| %s | %s | %s | %s | %s | %s | %s |%n", way, BenchReport.fmt(imp),
        BenchReport.fmt(render), BenchReport.fmt(total), BenchReport.fmt(total / timesteps), BenchReport.fmt(throughput),
        BenchReport.fmt(overVtk));
  }

  private static String list(double[] v) {
    return String.join(", ", Arrays.stream(v).mapToObj(BenchReport::fmt).toList());
  }
}
