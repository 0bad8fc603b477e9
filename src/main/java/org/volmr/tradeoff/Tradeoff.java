package org.volmr.tradeoff;

import java.io.IOException;
import java.io.InputStreamReader;
import java.io.OutputStream;
import java.io.OutputStreamWriter;
import java.io.Reader;
import java.io.Writer;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Comparator;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import org.apache.commons.csv.CSVFormat;
import org.apache.commons.csv.CSVParser;
import org.apache.commons.csv.CSVPrinter;
import org.apache.commons.csv.CSVRecord;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.Path;
import org.volmr.local.LocalRenderer;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;

/**
 * The speed/accuracy sweep behind {@code volmr tradeoff}: the settings swept, the reference they
 * are measured against, the measurements, the Pareto front, and the CSV table.
 */
public final class Tradeoff {
  /** The CSV columns, in order. */
  public static final List<String> COLUMNS = List.of("setting", "step", "interpolation", "ert", "scale", "algorithm",
      "sampler", "precision", "integration", "jitter", "voxel_bytes", "time_s", "samples", "rmse", "psnr", "max_abs", "ssim", "pareto");
  /** Steps swept, voxels. */
  public static final double[] STEPS = {2, 1, 0.5, 0.25};
  /** DVR early-termination thresholds swept. */
  public static final double[] ERTS = {1, 0.999, 0.99, 0.95};
  /** 2D scales swept. */
  public static final double[] SCALES = {1, 2};

  private Tradeoff() {}

  /** The knobs of one setting; the rest of the scene is the base scene's. */
  public static final class Setting {
    public final String name;
    public final double step;
    public final String interpolation;
    public final double ert;
    public final double scale;
    public final String algorithm;
    public final String sampler;
    /** Voxel storage precision: {@code stored} (as imported), or requantised to {@code uint16} or {@code uint8}. */
    public final String precision;
    /**
     * DVR classification ({@link org.volmr.scene.TransferFunction#integration}): {@code post} or
     * {@code preintegrated}; null until {@link #add} sets the base scene's.
     */
    public final String integration;
    /** Whether each ray's lattice is jittered ({@link SceneSpec#jitter}); null until {@link #add} sets the base scene's. */
    public final Boolean jitter;

    public Setting(String name, double step, String interpolation, double ert, double scale, String algorithm, String sampler) {
      this(name, step, interpolation, ert, scale, algorithm, sampler, "stored");
    }

    public Setting(String name, double step, String interpolation, double ert, double scale, String algorithm, String sampler,
        String precision) {
      this(name, step, interpolation, ert, scale, algorithm, sampler, precision, null);
    }

    public Setting(String name, double step, String interpolation, double ert, double scale, String algorithm, String sampler,
        String precision, String integration) {
      this(name, step, interpolation, ert, scale, algorithm, sampler, precision, integration, null);
    }

    private Setting(String name, double step, String interpolation, double ert, double scale, String algorithm, String sampler,
        String precision, String integration, Boolean jitter) {
      this.jitter = jitter;
      this.integration = integration;
      this.precision = precision;
      this.name = name;
      this.step = step;
      this.interpolation = interpolation;
      this.ert = ert;
      this.scale = scale;
      this.algorithm = algorithm;
      this.sampler = sampler;
    }

    static Setting of(String name, Scene s) {
      return new Setting(name, s.step, s.interpolation, s.ertThreshold, s.scale, s.algorithm, s.sampler);
    }

    Setting named(String n) {
      return new Setting(n, step, interpolation, ert, scale, algorithm, sampler, precision, integration, jitter);
    }

    /** This setting with DVR classification {@code i}. */
    Setting integrating(String i) {
      return new Setting(name, step, interpolation, ert, scale, algorithm, sampler, precision, i, jitter);
    }

    /** This setting with each ray's lattice jittered or not. */
    Setting jittering(boolean j) {
      return new Setting(name, step, interpolation, ert, scale, algorithm, sampler, precision, integration, j);
    }

    /** A copy of {@code base} with this setting's knobs. */
    public Scene apply(Scene base) {
      SceneSpec s = base.toSpec();
      s.step = step;
      s.interpolation = interpolation;
      s.ertThreshold = ert;
      s.scale = scale;
      s.algorithm = algorithm;
      s.sampler = sampler;
      if (jitter != null) {
        s.jitter = jitter;
      }
      if (integration != null && base.projectionMode() == Projection.DVR
          && !integration.equals(base.transferFunctionOrDefault().integrationMode())) {
        org.volmr.scene.TransferFunction tf = base.transferFunctionOrDefault().copy();
        tf.integration = integration;
        s.transferFunction = tf;
      }
      return s.build();
    }

    String key() {
      return step + "/" + interpolation + "/" + ert + "/" + scale + "/" + algorithm + "/" + sampler + "/" + precision + "/"
          + integration + "/" + jitter;
    }

    /** {@code step=..., interpolation=..., scale=..., [ert=...,] algorithm=..., sampler=...}. */
    public String describe(boolean dvr) {
      return "step=" + num(step) + ", interpolation=" + interpolation + ", scale=" + num(scale) + (dvr ? ", ert=" + num(ert) : "")
          + ", algorithm=" + algorithm + ", sampler=" + sampler + ("stored".equals(precision) ? "" : ", precision=" + precision)
          + (dvr && org.volmr.scene.TransferFunction.PREINTEGRATED.equals(integration) ? ", preintegrated" : "")
          + (Boolean.TRUE.equals(jitter) ? ", jitter" : "");
    }
  }

  /** One row of the table. */
  public static final class Measurement {
    public final Setting setting;
    public final double timeS;
    public final long samples;
    public final ImageMetrics.Result metrics;
    public boolean pareto;

    /** Bytes per stored voxel (what requantising saves in storage, transfer and device memory). */
    public int voxelBytes;

    public Measurement(Setting setting, double timeS, long samples, ImageMetrics.Result metrics) {
      this.setting = setting;
      this.timeS = timeS;
      this.samples = samples;
      this.metrics = metrics;
    }
  }

    static String num(double v) {
    return v == Math.rint(v) && Math.abs(v) < 1e15 ? Long.toString((long) v) : Double.toString(v);
  }

  /** Whether the volume's bricks allow cubic sampling for this projection. */
  public static boolean cubicAllowed(Scene base, VolumeMeta meta) {
    return meta.ghost >= (base.projectionMode() == Projection.ISO ? 3 : 2);
  }

  /**
   * The settings swept: the base scene; each knob varied alone around it (step over {@link #STEPS},
   * interpolation nearest/trilinear and cubic when the bricks have the ghosts for it, DVR's
   * early-termination threshold over {@link #ERTS}, 2D scale over {@link #SCALES}, raycast and
   * planecut, buffer and image samplers where the device has images, jitter off and on at the base
   * step and on at each of {@link #STEPS}, but for slices); and four combinations:
   * {@code fastest} (step 2, nearest, scale 2, ERT 0.95), {@code fast} (step 1, trilinear,
   * scale 2), {@code fine-nearest} (step 0.25, nearest) and {@code finest} (step 0.25, cubic when
   * allowed else trilinear, ERT 1). Settings equal to one already listed, and those the scene
   * cannot take (an isosurface with a step above 1 voxel), are left out.
   */
  public static List<Setting> settings(Scene base, VolumeMeta meta, boolean deviceImages) {
    return settings(base, meta, deviceImages, false);
  }

  /**
   * As above; with {@code requantize} also the base requantised to 16 and 8 bits per voxel (those
   * narrower than the stored type): what storing the volume with fewer bits would cost in accuracy.
   */
  public static List<Setting> settings(Scene base, VolumeMeta meta, boolean deviceImages, boolean requantize) {
    List<Setting> list = knobSettings(base, meta, deviceImages);
    if (requantize) {
      Setting b = list.get(0);
      for (org.volmr.volume.DType t : new org.volmr.volume.DType[] {org.volmr.volume.DType.UINT16, org.volmr.volume.DType.UINT8}) {
        if (t.bytes() < meta.dataType().bytes() || (meta.dataType().isFloat() && t.bytes() <= meta.dataType().bytes())) {
          list.add(new Setting("precision=" + t.id(), b.step, b.interpolation, b.ert, b.scale, b.algorithm, b.sampler, t.id(),
              b.integration, b.jitter));
        }
      }
    }
    return list;
  }

  /** Bytes per voxel a setting stores. */
  public static int voxelBytes(Setting s, VolumeMeta meta) {
    return "stored".equals(s.precision) ? meta.dataType().bytes() : org.volmr.volume.DType.parse(s.precision).bytes();
  }

  private static List<Setting> knobSettings(Scene base, VolumeMeta meta, boolean deviceImages) {
    boolean dvr = base.projectionMode() == Projection.DVR;
    boolean cubic = cubicAllowed(base, meta);
    Setting b = Setting.of("base", base);
    Map<String, Setting> out = new LinkedHashMap<>();
    add(out, b, base, meta);
    for (double st : STEPS) {
      add(out, new Setting("step=" + num(st), st, b.interpolation, b.ert, b.scale, b.algorithm, b.sampler), base, meta);
    }
    List<String> interps = new ArrayList<>(List.of("nearest", "trilinear"));
    if (cubic) {
      interps.add("cubic");
    }
    for (String in : interps) {
      add(out, new Setting("interpolation=" + in, b.step, in, b.ert, b.scale, b.algorithm,
          "cubic".equals(in) ? "buffer" : b.sampler), base, meta);
    }
    if (dvr) {
      for (double e : ERTS) {
        add(out, new Setting("ert=" + num(e), b.step, b.interpolation, e, b.scale, b.algorithm, b.sampler), base, meta);
      }
      // pre-integrated classification at the base step and the steps it allows (at most one voxel;
      // volumes with 2 ghost voxels): the same error at a larger step where the transfer function is sharp
      for (String in : List.of(org.volmr.scene.TransferFunction.POST, org.volmr.scene.TransferFunction.PREINTEGRATED)) {
        add(out, new Setting("integration=" + in, b.step, b.interpolation, b.ert, b.scale, b.algorithm, b.sampler)
            .integrating(in), base, meta);
        for (double st : STEPS) {
          add(out, new Setting("integration=" + in + ",step=" + num(st), st, b.interpolation, b.ert, b.scale, b.algorithm,
              b.sampler).integrating(in), base, meta);
        }
      }
    }
    for (double sc : SCALES) {
      add(out, new Setting("scale=" + num(sc), b.step, b.interpolation, b.ert, sc, b.algorithm, b.sampler), base, meta);
    }
    if (base.projectionMode() != Projection.SLICE) {
      // each ray's lattice offset by a hashed fraction of a step: wood grain at coarse steps turned to noise
      for (boolean j : new boolean[] {false, true}) {
        add(out, new Setting("jitter=" + (j ? "on" : "off"), b.step, b.interpolation, b.ert, b.scale, b.algorithm, b.sampler)
            .jittering(j), base, meta);
      }
      for (double st : STEPS) {
        add(out, new Setting("jitter=on,step=" + num(st), st, b.interpolation, b.ert, b.scale, b.algorithm, b.sampler)
            .jittering(true), base, meta);
      }
    }
    for (String a : List.of("raycast", "planecut")) {
      add(out, new Setting("algorithm=" + a, b.step, b.interpolation, b.ert, b.scale, a, b.sampler), base, meta);
    }
    List<String> samplers = new ArrayList<>(List.of("buffer"));
    if (deviceImages && !"cubic".equals(b.interpolation)) {
      samplers.add("image");
    }
    for (String sm : samplers) {
      add(out, new Setting("sampler=" + sm, b.step, b.interpolation, b.ert, b.scale, b.algorithm, sm), base, meta);
    }
    add(out, new Setting("fastest", 2, "nearest", dvr ? 0.95 : b.ert, 2, b.algorithm, b.sampler), base, meta);
    add(out, new Setting("fast", 1, "trilinear", b.ert, 2, b.algorithm, b.sampler), base, meta);
    add(out, new Setting("fine-nearest", 0.25, "nearest", b.ert, 1, b.algorithm, b.sampler), base, meta);
    add(out, new Setting("finest", 0.25, cubic ? "cubic" : "trilinear", dvr ? 1 : b.ert, 1, b.algorithm,
        cubic ? "buffer" : b.sampler), base, meta);
    return new ArrayList<>(out.values());
  }

  private static void add(Map<String, Setting> out, Setting s, Scene base, VolumeMeta meta) {
    if (s.integration == null) {
      s = s.integrating(base.projectionMode() == Projection.DVR ? base.transferFunctionOrDefault().integrationMode()
          : org.volmr.scene.TransferFunction.POST);
    }
    if (s.jitter == null) {
      s = s.jittering(base.jitters());
    }
    if (out.containsKey(s.key())) {
      return;
    }
    try {
      s.apply(base).requireServable(meta);
    } catch (IllegalArgumentException e) {
      return;
    }
    out.put(s.key(), s);
  }

  /**
   * The reference scene: {@code base} at its output size with the step {@code fineStep}, cubic
   * sampling when the bricks have the ghosts for it (trilinear otherwise), no early termination,
   * no 2D scale, ray casting, no jitter, DVR post-classified.
   */
  public static Scene referenceScene(Scene base, VolumeMeta meta, double fineStep) {
    if (base.readsLabels()) {
      throw new IllegalArgumentException("--labels, --mask-labels and --iso-labels: tradeoff and --error-budget measure "
          + "renders of the intensities only; leave the labels out");
    }
    SceneSpec r = base.toSpec();
    int[] out = base.outputSize(meta);
    r.width = out[0];
    r.height = out[1];
    r.step = fineStep;
    r.interpolation = cubicAllowed(base, meta) ? "cubic" : "trilinear";
    r.ertThreshold = 1;
    r.scale = 1;
    r.algorithm = "raycast";
    r.sampler = "buffer";
    r.jitter = false;
    if (base.preIntegrated()) {
      // post-classified at the fine step: the reference every setting is measured against, whatever its classification
      org.volmr.scene.TransferFunction tf = base.transferFunctionOrDefault().copy();
      tf.integration = null;
      r.transferFunction = tf;
    }
    return r.build();
  }

  /** The reference's finished image of frame {@code frame} (double precision, plain Java). */
  public static float[] reference(Volume volume, VolumeMeta meta, Scene refScene, int frame) {
    return new ReferenceRenderer(volume, meta, refScene).render(frame);
  }

  /**
   * The peak value the errors are measured against: 1 for DVR colour and isosurface shading, the
   * reference image's range for ray sums, the volume's value range for the other projections.
   */
  public static double peak(Scene scene, VolumeMeta meta, float[] reference) {
    Projection p = scene.projectionMode();
    double peak;
    if (p == Projection.DVR || p == Projection.ISO) {
      peak = 1;
    } else if (p == Projection.SUM) {
      double lo = Double.POSITIVE_INFINITY;
      double hi = Double.NEGATIVE_INFINITY;
      for (float v : reference) {
        lo = Math.min(lo, v);
        hi = Math.max(hi, v);
      }
      peak = hi - lo;
    } else {
      peak = meta.valueRange[1] - meta.valueRange[0];
    }
    return peak > 0 ? peak : 1;
  }

  /**
   * Renders {@code setting} over {@code base} once to warm up, then {@code repeats} times, each
   * timed with {@link System#nanoTime} (render, compositing and scaling up to the output size);
   * the time is the median, the error that of the last image against {@code reference}.
   */
  public static Measurement measure(LocalRenderer r, Scene base, Setting setting, float[] reference, double peak,
      int repeats, int tileSize) throws IOException {
    Scene s = setting.apply(base);
    if (!"stored".equals(setting.precision)) {
      r = r.requantized(org.volmr.volume.DType.parse(setting.precision));
    }
    int[] out = s.outputSize(r.meta());
    LocalRenderer.Frame f = r.renderFrame(s, 0, tileSize);
    float[] img = r.finishAtOutputSize(s, f);
    double[] times = new double[repeats];
    for (int i = 0; i < repeats; i++) {
      long t = System.nanoTime();
      f = r.renderFrame(s, 0, tileSize);
      img = r.finishAtOutputSize(s, f);
      times[i] = (System.nanoTime() - t) / 1e9;
    }
    Arrays.sort(times);
    double median = repeats % 2 == 1 ? times[repeats / 2] : 0.5 * (times[repeats / 2 - 1] + times[repeats / 2]);
    int ch = s.projectionMode().finishedChannels();
    Measurement m = new Measurement(setting, median, f.samplesTaken, ImageMetrics.compare(img, reference, out[0], out[1], ch, peak));
    m.voxelBytes = voxelBytes(setting, r.meta());
    return m;
  }

  /** Marks the rows no other row beats on both time and RMSE (strictly faster and strictly more accurate). */
  public static void markPareto(List<Measurement> rows) {
    for (Measurement m : rows) {
      m.pareto = true;
      for (Measurement o : rows) {
        if (o != m && o.timeS < m.timeS && o.metrics.rmse < m.metrics.rmse) {
          m.pareto = false;
          break;
        }
      }
    }
  }

  /** Writes the table ({@link #COLUMNS}); {@code ert} is empty for projections other than DVR. */
  public static void writeCsv(OutputStream os, List<Measurement> rows, boolean dvr) throws IOException {
    Writer w = new OutputStreamWriter(os, StandardCharsets.UTF_8);
    try (CSVPrinter p = new CSVPrinter(w, CSVFormat.DEFAULT.builder().setHeader(COLUMNS.toArray(new String[0])).build())) {
      for (Measurement m : rows) {
        Setting s = m.setting;
        p.printRecord(s.name, num(s.step), s.interpolation, dvr ? num(s.ert) : "", num(s.scale), s.algorithm, s.sampler,
            s.precision, dvr ? s.integration : "", s.jitter, m.voxelBytes,
            fmt(m.timeS), m.samples, fmt(m.metrics.rmse), fmt(m.metrics.psnr),
            fmt(m.metrics.maxAbs), fmt(m.metrics.ssim), m.pareto);
      }
    }
  }

  /** Shortest text that reads back as the same double, so the table holds exactly what was compared. */
  private static String fmt(double v) {
    return Double.isInfinite(v) ? (v > 0 ? "inf" : "-inf") : Double.toString(v);
  }

  /** Reads a table written by {@link #writeCsv}: one map of column to text per row, columns checked. */
  public static List<Map<String, String>> readCsv(java.io.InputStream in) throws IOException {
    Reader r = new InputStreamReader(in, StandardCharsets.UTF_8);
    try (CSVParser p = CSVFormat.DEFAULT.builder().setHeader().setSkipHeaderRecord(true).build().parse(r)) {
      if (!p.getHeaderNames().equals(COLUMNS)) {
        throw new IOException("tradeoff.csv has columns " + p.getHeaderNames() + ", expected " + COLUMNS);
      }
      List<Map<String, String>> rows = new ArrayList<>();
      for (CSVRecord rec : p) {
        rows.add(new LinkedHashMap<>(rec.toMap()));
      }
      return rows;
    }
  }

  /** Parses a number column ({@code inf} included). */
  public static double number(String text) {
    switch (text) {
      case "inf":
        return Double.POSITIVE_INFINITY;
      case "-inf":
        return Double.NEGATIVE_INFINITY;
      default:
        return Double.parseDouble(text);
    }
  }

  /** Writes the scatter plot of RMSE (log axis) against time as a PNG. */
  public static void writePlot(FileSystem fs, Path file, List<Measurement> rows, String title) throws IOException {
    try (OutputStream os = fs.create(file, false)) {
      TradeoffPlot.write(os, rows, title);
    }
  }

  /** The rows of the Pareto front in order of time. */
  public static List<Measurement> front(List<Measurement> rows) {
    List<Measurement> f = new ArrayList<>();
    for (Measurement m : rows) {
      if (m.pareto) {
        f.add(m);
      }
    }
    f.sort(Comparator.comparingDouble((Measurement m) -> m.timeS).thenComparingDouble(m -> m.metrics.rmse));
    return f;
  }
}
