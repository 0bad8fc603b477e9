package org.volmr.bench;

import java.util.ArrayList;
import java.util.Arrays;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import org.volmr.render.StageTimes.Stage;
import org.volmr.scene.SceneSpec;

/**
 * The bench's Markdown report: the machine and commit, then per case (volume and mode) the
 * median per-frame time over rounds of each runner, the whole orbit's time, the ratio to VTK, the
 * samples per second, and VolMR's time per stage.
 */
final class BenchReport {
  private BenchReport() {}

  /** One case's first frame from VolMR and from VTK ({@code --images}), and their difference. */
  static final class ImagePair {
    final String volume;
    final String mode;
    final String volmr;
    /** VTK's file, or null when VTK was left out. */
    String vtk;
    /** RMSE and largest difference over red, green and blue, 0..1 of full scale; NaN without VTK. */
    double rmse = Double.NaN;
    double maxAbs = Double.NaN;

    ImagePair(String volume, String mode, String volmr) {
      this.volume = volume;
      this.mode = mode;
      this.volmr = volmr;
    }
  }

  /**
   * The report: the tables of times, the stages, the targets of VolMR's whole job over VTK, with
   * {@code limits} the device's sample limit ({@link org.volmr.cl.SampleLimit}) and each kernel's
   * share of it, with {@code images} the first frames beside VTK's; {@code lighting} says how shaded
   * DVR was lit (null without it).
   */
  static String markdown(List<Bench.Row> rows, Bench.Options o, Map<String, String> machine,
      List<org.volmr.cl.SampleLimit.Result> limits, List<ImagePair> images, String lighting) {
    StringBuilder s = new StringBuilder();
    s.append("# Bench: VolMR beside VTK on ").append(machine.getOrDefault("cpu", "an unknown CPU")).append("\n\n");
    s.append("Measured ").append(machine.get("date")).append(", commit ").append(machine.get("commit")).append(".\n\n");
    for (Map.Entry<String, String> e : machine.entrySet()) {
      if (!e.getKey().equals("date") && !e.getKey().equals("commit")) {
        s.append("- ").append(e.getKey()).append(": ").append(e.getValue()).append('\n');
      }
    }
    s.append(String.format(Locale.ROOT, "- settings: %d frames (a 360-degree orbit from view 30,25), %dx%d pixels, "
        + "orthographic, trilinear, step %s voxel(s), bricks of %s, %d round(s) interleaved (local, job, vtk per case), "
        + "VolMR's DVR early ray termination at %s (VTK's fixed-point caster: 0.9922)%n%n",
        o.frames, o.imageSize, o.imageSize, plain(o.step),
        o.bricks.stream().map(String::valueOf).collect(java.util.stream.Collectors.joining(" and ")), o.rounds,
        o.ert == null ? "the default " + new SceneSpec().ertThreshold : o.ert.toString()));
    if (lighting != null) {
      s.append("Shaded DVR (").append(Bench.SHADED).append("): ").append(lighting).append("\n\n");
    }
    s.append("Per frame: the median over rounds of each round's median frame (local and VTK time the first frame "
        + "apart; the job's time per frame is the whole job's, start-up included, over its frames). Orbit: that per-frame "
        + "time times the frame count, plus the first frame where it is timed apart.\n\n");
    s.append("| volume | mode | runner | first frame (s) | per frame (s) | spread (s) | orbit (s) | / VTK | samples/s |\n");
    s.append("|---|---|---|---|---|---|---|---|---|\n");
    Map<String, List<Bench.Row>> byCase = group(rows);
    for (Map.Entry<String, List<Bench.Row>> e : byCase.entrySet()) {
      Map<String, List<Bench.Row>> byRunner = new LinkedHashMap<>();
      for (Bench.Row r : e.getValue()) {
        if (r.runner.endsWith(Bench.PROCESS)) {
          continue; // whole processes: their own table
        }
        byRunner.computeIfAbsent(runnerLabel(r, o), k -> new ArrayList<>()).add(r);
      }
      double vtkOrbit = byRunner.containsKey("vtk") ? orbit(byRunner.get("vtk")) : Double.NaN;
      for (Map.Entry<String, List<Bench.Row>> rr : byRunner.entrySet()) {
        List<Bench.Row> l = rr.getValue();
        Bench.Row first = l.get(0);
        double per = median(l.stream().mapToDouble(Bench.Row::median).toArray());
        double lo = l.stream().mapToDouble(Bench.Row::min).min().orElse(Double.NaN);
        double hi = l.stream().mapToDouble(Bench.Row::max).max().orElse(Double.NaN);
        double orb = orbit(l);
        double samples = l.stream().mapToLong(r -> r.samples).max().orElse(-1);
        s.append("| ").append(first.volume).append(" (").append(first.dims).append(") | ").append(first.mode).append(" | ")
            .append(rr.getKey()).append(" | ").append(fmt(median(l.stream().mapToDouble(r -> r.firstFrame).toArray())))
            .append(" | ").append(fmt(per)).append(" | ").append(fmt(lo)).append(" to ").append(fmt(hi)).append(" | ")
            .append(fmt(orb)).append(" | ").append(Double.isFinite(vtkOrbit) ? fmt(orb / vtkOrbit) : "").append(" | ")
            .append(samples > 0 ? String.format(Locale.ROOT, "%.1f M", samples / first.frames / per / 1e6) : "")
            .append(" |\n");
      }
    }
    s.append("\nVolMR's time per frame by stage (seconds; the job's stages are summed over its tasks, and its *shuffle* is "
        + "the rest of its time: start-up, scheduling, sort, shuffle and merge, and the reducers' encoding of the frames "
        + "when they write them; *write* in the job is the client's part after it; *composite* in the job includes reading "
        + "the merged fragments, and the map tasks' compositing of their own bricks' DVR fragments; *overlap* is kernel time the host did not wait for, spent on its own stages while "
        + "the device cast rays: the stages add up to the frame's time plus the overlap):\n\n| volume | mode | runner |");
    for (Stage st : Stage.values()) {
      s.append(' ').append(st.label()).append(" |");
    }
    s.append(" overlap |\n|---|---|---|");
    for (int i = 0; i <= Stage.values().length; i++) {
      s.append("---|");
    }
    s.append('\n');
    for (List<Bench.Row> m : volmrRuns(byCase, o)) {
      s.append("| ").append(m.get(0).volume).append(" | ").append(m.get(0).mode).append(" | ")
          .append(runnerLabel(m.get(0), o)).append(" |");
      for (Stage st : Stage.values()) {
        double v = median(m.stream().mapToDouble(r -> r.stages[st.ordinal()]).toArray());
        s.append(' ').append(fmt(v)).append(" |");
      }
      s.append(' ').append(fmt(median(m.stream().mapToDouble(r -> r.overlap).toArray()))).append(" |\n");
    }
    processSection(s, byCase, o);
    targetSection(s, byCase, o);
    if (!limits.isEmpty()) {
      limitSection(s, byCase, o, limits);
    }
    if (!images.isEmpty()) {
      imageSection(s, images);
    }
    return s.toString();
  }

  /**
   * The target for VolMR's whole job over VTK's orbit: noise's MIP and DVR at most 0.5 (issue 8),
   * every other case at most 1.0, shaded DVR on every volume included (issue 26).
   */
  static double target(String volume, String mode) {
    return volume.startsWith("noise-") && !Bench.SHADED.equals(mode) ? 0.5 : 1.0;
  }

  /**
   * Each job row's orbit over VTK's against its {@link #target}, met or missed by how much, and
   * the stage that took most of the job's frame (the first thing limiting it).
   */
  private static void targetSection(StringBuilder s, Map<String, List<Bench.Row>> byCase, Bench.Options o) {
    StringBuilder t = new StringBuilder();
    for (List<Bench.Row> l : byCase.values()) {
      List<Bench.Row> vtk = l.stream().filter(r -> r.runner.equals("vtk")).toList();
      if (vtk.isEmpty()) {
        continue;
      }
      double vtkOrbit = orbit(vtk);
      for (List<Bench.Row> m : volmrRuns(Map.of("", l), o)) {
        Bench.Row first = m.get(0);
        if (!first.runner.equals("job")) {
          continue;
        }
        double ratio = orbit(m) / vtkOrbit;
        double target = target(first.volume, first.mode);
        Stage most = Stage.READ;
        double[] st = new double[Stage.values().length];
        for (Stage x : Stage.values()) {
          st[x.ordinal()] = median(m.stream().mapToDouble(r -> r.stages[x.ordinal()]).toArray());
          if (st[x.ordinal()] > st[most.ordinal()]) {
            most = x;
          }
        }
        t.append("| ").append(first.volume).append(" | ").append(first.mode).append(" | ").append(runnerLabel(first, o))
            .append(" | ").append(fmt(ratio)).append(" | <= ").append(fmt(target)).append(" | ")
            .append(!Double.isFinite(ratio) ? "" : ratio <= target ? "met" : "missed by " + fmt(ratio - target))
            .append(" | ").append(most.label()).append(' ').append(fmt(st[most.ordinal()])).append(" s of ")
            .append(fmt(median(m.stream().mapToDouble(Bench.Row::median).toArray()))).append(" |\n");
      }
    }
    if (t.length() > 0) {
      s.append("\nTargets: VolMR's whole job over VTK's orbit (issue 8: noise's MIP and DVR at most 0.5, the others 1.0; "
          + "issue 26: shaded DVR at most 1.0 on every volume), the figure written whether met or not, and the stage that "
          + "took most of the job's frame:\n\n| volume | mode | runner | job / VTK | target | | largest stage (s a frame) |\n"
          + "|---|---|---|---|---|---|---|\n").append(t);
    }
  }

  /**
   * Whole process against whole process: {@code volmr render}'s wall time (a new JVM, the whole
   * orbit, PNG frames written) beside VTK's whole Python process (start, {@code import vtk}, reading
   * the same NRRD file, every frame), medians over rounds, and the import apart.
   */
  private static void processSection(StringBuilder s, Map<String, List<Bench.Row>> byCase, Bench.Options o) {
    StringBuilder t = new StringBuilder();
    for (List<Bench.Row> l : byCase.values()) {
      List<Bench.Row> vtk = l.stream().filter(r -> r.runner.equals("vtk " + Bench.PROCESS)).toList();
      double vtkWall = median(vtk.stream().mapToDouble(r -> r.wall).toArray());
      for (int brick : o.bricks) {
        List<Bench.Row> m = l.stream().filter(r -> r.runner.equals("volmr " + Bench.PROCESS) && r.brick == brick).toList();
        if (m.isEmpty()) {
          continue;
        }
        double wall = median(m.stream().mapToDouble(r -> r.wall).toArray());
        double imp = median(m.stream().mapToDouble(r -> r.importWall).toArray());
        Bench.Row first = m.get(0);
        t.append("| ").append(first.volume).append(" (").append(first.dims).append(") | ").append(first.mode).append(" | ")
            .append(brick).append(" | ").append(fmt(imp)).append(" | ").append(fmt(wall)).append(" | ").append(fmt(vtkWall))
            .append(" | ").append(fmt(wall / vtkWall)).append(" |\n");
      }
    }
    if (t.length() > 0) {
      s.append("\nWhole process against whole process: `volmr render` of the whole orbit as a user runs it (a new JVM, "
          + "the job on the configured runner, the frames written as PNG) from the volume `volmr import` made of a raw NRRD "
          + "file (its wall time apart, once per volume and brick edge), beside VTK's whole Python process (Python's start, "
          + "`import vtk`, reading the same NRRD file, the first frame and the rest); the synthetic volumes' generation "
          + "left out of both; medians over rounds, seconds:\n\n| volume | mode | brick | volmr import | volmr render | "
          + "VTK process | render / VTK |\n|---|---|---|---|---|---|---|\n").append(t);
    }
  }

  /** The first frames beside VTK's: the files and the RMSE of red, green and blue. */
  private static void imageSection(StringBuilder s, List<ImagePair> images) {
    s.append("\nFirst frames (`--images`): VolMR's in-process path and VTK's caster, the same scene; RMSE and largest "
        + "difference over red, green and blue in 0..1 of full scale (8-bit PNGs):\n\n| volume | mode | VolMR | VTK | RMSE | "
        + "largest difference |\n|---|---|---|---|---|---|\n");
    for (ImagePair p : images) {
      s.append("| ").append(p.volume).append(" | ").append(p.mode).append(" | ").append(p.volmr).append(" | ")
          .append(p.vtk == null ? "" : p.vtk).append(" | ")
          .append(Double.isFinite(p.rmse) ? String.format(Locale.ROOT, "%.4f", p.rmse) : "").append(" | ")
          .append(Double.isFinite(p.maxAbs) ? String.format(Locale.ROOT, "%.3f", p.maxAbs) : "").append(" |\n");
    }
  }

  /**
   * The limit for a trilinear sample, and each VolMR row's kernel rate (samples evaluated over
   * kernel seconds) as a share of the limit for its voxel type.
   */
  private static void limitSection(StringBuilder s, Map<String, List<Bench.Row>> byCase, Bench.Options o,
      List<org.volmr.cl.SampleLimit.Result> limits) {
    s.append("\nThis device's limit for a trilinear sample: raycast.cl's packet sampler stepping parallel rays straight "
        + "through one brick and keeping a maximum, nothing else (org.volmr.cl.SampleLimit):\n\n| voxels | samples/s |\n|---|---|\n");
    for (org.volmr.cl.SampleLimit.Result r : limits) {
      s.append("| ").append(r.type.id()).append(String.format(Locale.ROOT, " | %.1f M |%n", r.samplesPerSecond() / 1e6));
    }
    s.append("\nKernel rates (samples evaluated over kernel seconds; streaming overlaps part of the kernel with the host's "
        + "stages) against that limit:\n\n| volume | mode | runner | kernel samples/s | of the limit |\n|---|---|---|---|---|\n");
    for (List<Bench.Row> m : volmrRuns(byCase, o)) {
      Bench.Row first = m.get(0);
      double kernel = median(m.stream().mapToDouble(r -> r.stages[Stage.KERNEL.ordinal()]).toArray());
      double samples = m.stream().mapToLong(r -> r.samples).max().orElse(-1) / (double) first.frames;
      org.volmr.cl.SampleLimit.Result lim = limits.stream().filter(r -> r.type.id().equals(first.dtype)).findFirst()
          .orElse(limits.get(0));
      if (!(kernel > 0) || !(samples > 0)) {
        continue;
      }
      double rate = samples / kernel;
      s.append("| ").append(first.volume).append(" | ").append(first.mode).append(" | ").append(runnerLabel(first, o))
          .append(String.format(Locale.ROOT, " | %.1f M | %.0f%% of %s |%n", rate / 1e6, 100 * rate / lim.samplesPerSecond(),
              lim.type.id()));
    }
  }

  /** VolMR's rows (local, then job, per brick edge) of each case, in report order, each over its rounds. */
  private static List<List<Bench.Row>> volmrRuns(Map<String, List<Bench.Row>> byCase, Bench.Options o) {
    List<List<Bench.Row>> runs = new ArrayList<>();
    for (List<Bench.Row> l : byCase.values()) {
      for (String runner : new String[] {"local", "job"}) {
        for (int brick : o.bricks) {
          List<Bench.Row> m = l.stream().filter(r -> r.runner.equals(runner) && r.brick == brick).toList();
          if (!m.isEmpty()) {
            runs.add(m);
          }
        }
      }
    }
    return runs;
  }

  /** The runner as the tables name it: with its brick edge when the bench ran several. */
  static String runnerLabel(Bench.Row r, Bench.Options o) {
    return r.brick > 0 && o.bricks.size() > 1 ? r.runner + " b" + r.brick : r.runner;
  }

  /** Rows by case (volume, mode), in first-seen order. */
  private static Map<String, List<Bench.Row>> group(List<Bench.Row> rows) {
    Map<String, List<Bench.Row>> m = new LinkedHashMap<>();
    for (Bench.Row r : rows) {
      m.computeIfAbsent(r.volume + "/" + r.mode, k -> new ArrayList<>()).add(r);
    }
    return m;
  }

  /** Whole-orbit seconds: per-frame median times frames, plus the first frame where timed apart. */
  private static double orbit(List<Bench.Row> l) {
    double per = median(l.stream().mapToDouble(Bench.Row::median).toArray());
    double first = median(l.stream().mapToDouble(r -> r.firstFrame).toArray());
    Bench.Row r = l.get(0);
    return Double.isFinite(first) ? first + per * (r.frames - 1) : per * r.frames;
  }

  /** A number as written, without trailing zeros: 0.1, 10, 0.25. */
  static String plain(double v) {
    return new java.math.BigDecimal(Double.toString(v)).stripTrailingZeros().toPlainString();
  }

  static double median(double[] v) {
    double[] s = Arrays.stream(v).filter(Double::isFinite).sorted().toArray();
    int n = s.length;
    return n == 0 ? Double.NaN : n % 2 == 1 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
  }

  static String fmt(double v) {
    return Double.isFinite(v) ? String.format(Locale.ROOT, v >= 100 ? "%.0f" : v >= 10 ? "%.1f" : v >= 1 ? "%.2f" : "%.3f", v)
        : "";
  }
}
