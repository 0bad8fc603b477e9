package org.volmr.fuzz;

import static org.volmr.fuzz.FuzzTest.conf;
import static org.volmr.fuzz.FuzzTest.pfm;
import static org.volmr.fuzz.FuzzTest.run;
import static org.volmr.fuzz.Oracle.CONTENT;
import static org.volmr.fuzz.Oracle.EITHER;
import static org.volmr.fuzz.Oracle.refused;

import com.fasterxml.jackson.databind.JsonNode;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.HashMap;
import java.util.Locale;
import java.util.Map;
import java.util.Random;
import org.volmr.fuzz.Oracle.Outcome;
import org.volmr.image.PfmReader;
import org.volmr.testutil.CliRunner;
import org.volmr.store.VolumeStore;
import org.volmr.volume.VolumeMeta;

/**
 * The fuzzer's targets at the edges of what the readers let in, each with an oracle that a wrong
 * image fails: values computed here, as numpy would (a float32 cast that saturates at FLT_MAX; a
 * signed TIFF sample as two's complement), compared with the reference renderer's MIP and MinIP
 * along +z with nearest sampling, on the pixels that a volume of ones of the same shape covers.
 *
 * <ul>
 *   <li>{@code EXTREME_VALUES}: NRRD {@code double}/{@code float} and NIfTI float64/float32 volumes
 *       scaled to 1e-45, 1e-38, 1e19, 1e21, 3e38, FLT_MAX, 1e40 or 1e300, or holding one such voxel
 *       among values in [0, 1); a refusal is allowed only where a value is beyond float32
 *       (|v| > FLT_MAX, or non-zero and cast to 0);
 *   <li>{@code SPACING}: the raw NRRD's {@code spacings} or a raw file's {@code --spacing},
 *       isotropic powers of two (the image must equal spacing 1's), anisotropic ratios up to 1e9
 *       and degenerate values (0, negative, NaN, infinities, 1e-300, 1e300, 1e-320) that must be
 *       refused with exit 2 or, where teem reads them (nan unknown, negative a flipped axis),
 *       imported with a warning naming the spacing; a render must not be blank;
 *   <li>{@code IMAGE_STACK}: TIFF slices with SampleFormat 2 (int8, int16) or 1 (uint8) and 1-bit
 *       greyscale PNG slices; a signed stack must import as signed values;
 *   <li>{@code REPEATED_FIELD}: a NRRD header with one field given twice, which teem (the
 *       format's own reader) refuses, so must VolMR, naming the field, with exit 2;
 *   <li>{@code KEYFRAMES}, {@code SWEEP}: mutated keyframe files and {@code --sweep} values: a
 *       render has as many frames as the list or {@code --frames} says, finite; a non-finite sweep
 *       value or a fractional frame must be refused with exit 2.
 * </ul>
 */
final class EdgeTargets {
  enum Edge { EXTREME_VALUES, SPACING, IMAGE_STACK, REPEATED_FIELD, KEYFRAMES, SWEEP }

  static final double[] MAGNITUDES = {1e-45, 1e-38, 1e19, 1e21, 3e38, Float.MAX_VALUE, 1e40, 1e300};
  static final String[] AXIS_VIEW = {"--view", "+z", "--interpolation", "nearest", "--size", "16x16"};
  static final String[] DEGENERATE = {"0", "-1", "-0.5", "nan", "NaN", "Infinity", "inf", "-inf", "1e-300", "1e300", "1e-320"};
  static final String[] SWEEP_VALUES = {"0.2", "0.5", "0.8", "1e308", "-1e308", "NaN", "Infinity", "-Infinity", "0", "-1"};
  /** The volumes' shapes (a few, so the pixels each covers are rendered once a run). */
  static final int[][] SHAPES = {{2, 3, 4}, {5, 4, 3}, {3, 5, 2}, {4, 4, 4}, {6, 2, 3}};
  /** The hit pixels of each shape: MIP of a volume of ones (1 inside, anything else outside). */
  static final Map<String, float[]> masks = new HashMap<>();

  private EdgeTargets() {}

  static Outcome edgeCase(Edge e, Random r, Path dir) throws Exception {
    return switch (e) {
      case EXTREME_VALUES -> extremeValues(r, dir);
      case SPACING -> spacing(r, dir);
      case IMAGE_STACK -> imageStack(r, dir);
      case REPEATED_FIELD -> repeatedField(r, dir);
      case KEYFRAMES -> keyframes(r, dir);
      case SWEEP -> sweep(r, dir);
    };
  }

  // ---- extreme values ----

  static Outcome extremeValues(Random r, Path dir) throws Exception {
    int[] dims = SHAPES[r.nextInt(SHAPES.length)];
    int n = dims[0] * dims[1] * dims[2];
    boolean float64 = r.nextInt(3) != 0;
    boolean nifti = r.nextBoolean();
    double mag = MAGNITUDES[r.nextInt(float64 ? MAGNITUDES.length : 6)];
    boolean outlier = r.nextBoolean();
    double sign = r.nextInt(4) == 0 ? -1 : 1;
    double[] v = new double[n];
    for (int i = 0; i < n; i++) {
      v[i] = sign * (outlier ? r.nextDouble() : mag * (0.5 + 0.5 * r.nextDouble()));
    }
    if (outlier) {
      v[r.nextInt(n)] = sign * mag;
    }
    boolean representable = true;
    for (int i = 0; i < n; i++) {
      if (!float64) {
        v[i] = (float) v[i];
      }
      representable &= Math.abs(v[i]) <= Float.MAX_VALUE && (v[i] == 0 || (float) v[i] != 0);
    }
    String what = (nifti ? "NIfTI " : "NRRD ") + (float64 ? "float64" : "float32") + " " + String.join("x",
        "" + dims[0], "" + dims[1], "" + dims[2]) + (outlier ? ", one voxel of " : ", all near ") + sign * mag;
    Path src = dir.resolve(nifti ? "in.nii" : "in.nrrd");
    Files.write(src, nifti ? EdgeInputs.nifti(dims, v, float64) : EdgeInputs.nrrd(dims, v, float64, ""));
    Path vol = dir.resolve("vol");
    CliRunner.Result imp = CliRunner.run(conf, "import", src.toString(), "--brick", "4", "--out", vol.toString());
    if (imp.exit != 0) {
      Outcome o = refused(imp, vol, what, "import", representable ? Oracle.DATA : EITHER, src.toString());
      return o.failure() != null || !representable ? o : new Outcome(null, "refused a volume float32 holds: " + what);
    }
    double lo = Double.POSITIVE_INFINITY;
    double hi = Double.NEGATIVE_INFINITY;
    for (double x : v) {
      lo = Math.min(lo, float32(x));
      hi = Math.max(hi, float32(x));
    }
    String projection = new String[] {"mip", "minip", "average"}[r.nextInt(3)];
    return axisOracle(vol, dir, dims, projection, lo, hi, what, representable);
  }

  /** numpy's {@code np.float32(x)} with saturation at FLT_MAX instead of infinity (docs/accuracy.md). */
  static double float32(double x) {
    return Math.abs(x) > Float.MAX_VALUE ? Math.copySign(Float.MAX_VALUE, x) : (float) x;
  }

  /**
   * Renders {@code vol} along +z (nearest) and checks every pixel is finite and every hit pixel
   * lies in [lo, hi]; a MIP's largest hit pixel must be {@code hi}, a MinIP's smallest {@code lo}.
   */
  static Outcome axisOracle(Path vol, Path dir, int[] dims, String projection, double lo, double hi, String what,
      boolean refusable) throws Exception {
    Path out = dir.resolve("ref-" + projection);
    CliRunner.Result ref = run(vol, out, concat(new String[] {"--projection", projection}, AXIS_VIEW));
    if (ref.exit != 0) {
      Outcome o = refused(ref, out, what + ", " + projection, "reference", refusable ? EITHER : Oracle.DATA,
          vol.toString());
      return o.failure() != null || refusable ? o : new Outcome(null, "render refused a volume float32 holds: " + what);
    }
    float[] px = pfm(out, 0).data;
    float[] mask = mask(dims, dir);
    double tol = Math.max(Math.abs(lo), Math.abs(hi)) * 2e-6 + 2 * Float.MIN_VALUE;
    double top = Double.NEGATIVE_INFINITY;
    double bottom = Double.POSITIVE_INFINITY;
    int hits = 0;
    for (int i = 0; i < px.length; i++) {
      if (!Float.isFinite(px[i])) {
        return new Outcome(null, "non-finite pixel " + px[i] + " (" + projection + "): " + what);
      }
      if (mask[i] == 1) {
        hits++;
        top = Math.max(top, px[i]);
        bottom = Math.min(bottom, px[i]);
      }
    }
    String range = String.format(Locale.ROOT, " (%s: hit pixels %g..%g, values %g..%g)", projection, bottom, top, lo, hi);
    if (hits == 0 || bottom < lo - tol || top > hi + tol) {
      return new Outcome(null, "pixels outside the voxels' range" + range + ": " + what);
    }
    if ((projection.equals("mip") && Math.abs(top - hi) > tol) || (projection.equals("minip") && Math.abs(bottom - lo) > tol)) {
      return new Outcome(null, "wrong extreme" + range + ": " + what);
    }
    return new Outcome("exit 0, " + projection + " agrees with the voxels", null);
  }

  /** The hit pixels of a volume of {@code dims} at spacing 1 along +z: a MIP of ones, computed once a shape. */
  static float[] mask(int[] dims, Path dir) throws Exception {
    String key = dims[0] + "x" + dims[1] + "x" + dims[2];
    synchronized (masks) {
      float[] m = masks.get(key);
      if (m == null) {
        double[] ones = new double[dims[0] * dims[1] * dims[2]];
        java.util.Arrays.fill(ones, 1);
        Path src = dir.resolve("ones.nrrd");
        Files.write(src, EdgeInputs.nrrd(dims, ones, false, ""));
        Path vol = dir.resolve("ones-vol");
        CliRunner.run(conf, "import", src.toString(), "--brick", "4", "--out", vol.toString()).ok();
        Path out = dir.resolve("ones-ref");
        run(vol, out, concat(new String[] {"--projection", "mip"}, AXIS_VIEW)).ok();
        m = pfm(out, 0).data;
        masks.put(key, m);
      }
      return m;
    }
  }

  // ---- spacing ----

  static Outcome spacing(Random r, Path dir) throws Exception {
    int[] dims = SPACING_DIMS;
    double[] v = SPACING_VOXELS;
    String[] s = {"1", "1", "1"};
    int kind = r.nextInt(3);
    boolean iso = kind == 0;
    if (iso) {
      String p = "" + Math.scalb(1.0, r.nextInt(61) - 30);
      s = new String[] {p, p, p};
    } else if (kind == 1) {
      s[r.nextInt(3)] = "1e" + (r.nextInt(19) - 9);
    } else {
      s[r.nextInt(3)] = DEGENERATE[r.nextInt(DEGENERATE.length)];
    }
    boolean raw = r.nextBoolean();
    String what = (raw ? "--spacing " : "NRRD spacings ") + String.join(",", s);
    Path src;
    String[] extra;
    if (raw) {
      src = dir.resolve("in.raw");
      byte[] b = new byte[v.length];
      for (int i = 0; i < v.length; i++) {
        b[i] = (byte) v[i];
      }
      Files.write(src, b);
      extra = new String[] {"--dims", "6,5,4", "--dtype", "uint8", "--spacing", String.join(",", s)};
    } else {
      src = dir.resolve("in.nrrd");
      Files.write(src, EdgeInputs.nrrd(dims, v, false, "spacings: " + String.join(" ", s) + "\n"));
      extra = new String[0];
    }
    boolean degenerate = kind == 2;
    Path vol = dir.resolve("vol");
    CliRunner.Result imp = CliRunner.run(conf, concat(new String[] {"import", src.toString(), "--brick", "4", "--out",
        vol.toString()}, extra));
    if (imp.exit != 0) {
      return refused(imp, vol, what, "import", CONTENT, raw ? "--spacing" : "spacing");
    }
    if (degenerate && imp.errLines().stream().noneMatch(l -> l.startsWith("volmr: warning: ") && l.contains("spacing"))) {
      // teem reads nan as unknown and a negative spacing as a flipped axis: imported with a warning, never silently
      return new Outcome(null, "imported a degenerate spacing without a word: " + what + " (volume.json spacing "
          + Mutations.JSON.readTree(Files.readString(vol.resolve(VolumeMeta.META_FILE))).get("spacing") + ")");
    }
    Path out = dir.resolve("ref");
    CliRunner.Result ref = run(vol, out, "--projection", "mip", "--view", "30,25", "--size", "16x16");
    if (ref.exit != 0) {
      // a render whose work is bounded refuses before it starts, naming the spacing or step
      return refused(ref, out, what, "reference", CONTENT, "spacing", "--step");
    }
    PfmReader img = pfm(out, 0);
    float top = 0;
    for (float x : img.data) {
      if (!Float.isFinite(x)) {
        return new Outcome(null, "non-finite pixel: " + what);
      }
      top = Math.max(top, x);
    }
    // unless one axis is over 10 times the others (a needle thinner than a pixel of a 16x16 frame),
    // the volume covers pixels: its MIP is not blank
    double[] sp = VolumeStore.readMeta(conf, new org.apache.hadoop.fs.Path(vol.toUri())).spacing.clone();
    java.util.Arrays.sort(sp);
    if (top == 0 && sp[2] <= 10 * sp[1]) {
      return new Outcome(null, "blank image with exit 0: " + what);
    }
    if (iso) {
      // an isotropic spacing scales the scene and its camera alike: the same image as spacing 1
      float[] base = spacingOne(dir);
      for (int i = 0; i < base.length; i++) {
        if (Math.abs(base[i] - img.data[i]) > 1e-3f * Math.max(1, Math.abs(base[i]))) {
          return new Outcome(null, "isotropic spacing changed the image at pixel " + i + " (" + img.data[i] + " against "
              + base[i] + "): " + what);
        }
      }
      return new Outcome("exit 0, isotropic spacing, same image", null);
    }
    return new Outcome("exit 0, " + (degenerate ? "degenerate spacing with a warning" : "anisotropic spacing")
        + ", finite and not blank", null);
  }

  static final int[] SPACING_DIMS = {6, 5, 4};
  /** The spacing target's voxels: uint8 values, fixed, so the image at spacing 1 is rendered once. */
  static final double[] SPACING_VOXELS = new Random(6).ints(6 * 5 * 4, 0, 256).asDoubleStream().toArray();
  static float[] spacingOneImage;

  /** The MIP at view 30,25 of the spacing target's voxels at spacing 1. */
  static synchronized float[] spacingOne(Path dir) throws Exception {
    if (spacingOneImage == null) {
      Path one = dir.resolve("one.nrrd");
      Files.write(one, EdgeInputs.nrrd(SPACING_DIMS, SPACING_VOXELS, false, ""));
      Path oneVol = dir.resolve("one-vol");
      CliRunner.run(conf, "import", one.toString(), "--brick", "4", "--out", oneVol.toString()).ok();
      Path oneOut = dir.resolve("one-ref");
      run(oneVol, oneOut, "--projection", "mip", "--view", "30,25", "--size", "16x16").ok();
      spacingOneImage = pfm(oneOut, 0).data;
    }
    return spacingOneImage;
  }

  // ---- image stacks ----

  static Outcome imageStack(Random r, Path dir) throws Exception {
    int[] shape = SHAPES[r.nextInt(SHAPES.length)];
    int w = shape[0];
    int h = shape[1];
    int nz = shape[2];
    int kind = r.nextInt(4); // 0 int8 TIFF, 1 int16 TIFF, 2 uint8 TIFF, 3 1-bit PNG
    String[] names = {"int8 TIFF (SampleFormat 2)", "int16 TIFF (SampleFormat 2)", "uint8 TIFF", "1-bit PNG"};
    Path stack = Files.createDirectories(dir.resolve("stack"));
    double lo = Double.POSITIVE_INFINITY;
    double hi = Double.NEGATIVE_INFINITY;
    for (int z = 0; z < nz; z++) {
      int[] s = new int[w * h];
      boolean[] bits = new boolean[w * h];
      for (int i = 0; i < s.length; i++) {
        s[i] = switch (kind) {
          case 0 -> r.nextInt(256) - 128;
          case 1 -> r.nextInt(65536) - 32768;
          case 2 -> r.nextInt(256);
          default -> r.nextInt(2);
        };
        bits[i] = s[i] == 1;
        lo = Math.min(lo, s[i]);
        hi = Math.max(hi, s[i]);
      }
      Path f = stack.resolve(String.format("s%02d.%s", z, kind == 3 ? "png" : "tif"));
      Files.write(f, kind == 3 ? EdgeInputs.png1(w, h, bits)
          : EdgeInputs.tiff(w, h, kind == 1 ? 16 : 8, kind == 2 ? 1 : 2, s));
    }
    String what = names[kind] + " stack " + w + "x" + h + "x" + nz + ", values " + lo + ".." + hi;
    Path vol = dir.resolve("vol");
    CliRunner.Result imp = CliRunner.run(conf, "import", stack.toString(), "--brick", "4", "--out", vol.toString());
    if (imp.exit != 0) {
      Outcome o = refused(imp, vol, what, "import", CONTENT, stack.toString());
      if (o.failure() == null && kind == 2) {
        return new Outcome(null, "refused an unsigned 8-bit stack: " + what);
      }
      if (o.failure() == null && kind == 3 && !imp.err.contains("1-bit")) {
        return new Outcome(null, "refused a 1-bit stack without saying it is 1-bit: " + what + ": " + imp.err.strip());
      }
      return o;
    }
    JsonNode meta = Mutations.JSON.readTree(Files.readString(vol.resolve(VolumeMeta.META_FILE)));
    if (kind <= 1 && meta.get("dtype").asText().startsWith("uint")) {
      return new Outcome(null, "signed samples imported as " + meta.get("dtype").asText() + ": " + what);
    }
    if (kind == 3) {
      // a set bit is 1 (PIL's and numpy's reading) or the type's maximum (white): one of the two, consistently
      double top = meta.get("valueRange").get(1).asDouble();
      if (hi > 0 && top != 1 && top != 255) {
        return new Outcome(null, "1-bit stack's set bits read as " + top + ": " + what);
      }
      double k = hi > 0 ? top : 1;
      lo *= k;
      hi *= k;
    }
    return axisOracle(vol, dir, new int[] {w, h, nz}, r.nextBoolean() ? "mip" : "minip", lo, hi, what, false);
  }

  // ---- repeated header fields ----

  static Outcome repeatedField(Random r, Path dir) throws Exception {
    String[][] fields = {{"type", "float", "double"}, {"dimension", "3", "3"}, {"sizes", "3 3 3", "3 3 2"},
        {"spacings", "1 1 1", "2 2 2"}, {"encoding", "raw", "raw"}, {"endian", "little", "big"}};
    String[] f = fields[r.nextInt(fields.length)];
    String second = f[1 + r.nextInt(2)];
    double[] v = new double[27];
    for (int i = 0; i < v.length; i++) {
      v[i] = r.nextInt(100);
    }
    String head = new String(EdgeInputs.nrrd(new int[] {3, 3, 3}, v, false, "spacings: 1 1 1\n"), StandardCharsets.ISO_8859_1);
    String line = f[0] + ": ";
    int at = head.indexOf("\n" + line) + 1;
    int end = head.indexOf('\n', at) + 1;
    String edited = head.substring(0, end) + line + second + "\n" + head.substring(end);
    String what = "NRRD field '" + f[0] + "' given twice (then '" + second + "')";
    Path src = dir.resolve("in.nrrd");
    Files.write(src, edited.getBytes(StandardCharsets.ISO_8859_1));
    Path vol = dir.resolve("vol");
    CliRunner.Result imp = CliRunner.run(conf, "import", src.toString(), "--brick", "4", "--out", vol.toString());
    if (imp.exit == 0) {
      return new Outcome(null, "imported a header teem refuses: " + what);
    }
    return refused(imp, vol, what, "import", CONTENT, f[0]);
  }

  // ---- keyframes and sweeps ----

  static final String KEYFRAMES = "[{\"frame\": 0, \"eye\": [40, 30, 20]}, {\"frame\": 2, \"eye\": [-30, 40, 25], "
      + "\"center\": [6, 5.5, 5], \"up\": [0, 0, 1]}]";

  static Outcome keyframes(Random r, Path dir) throws Exception {
    byte[] base = KEYFRAMES.getBytes(StandardCharsets.UTF_8);
    Mutations.Mutation m = null;
    // a frame number in the thousands is a long render, not a new input: drawn again (up to 5 times)
    for (int tries = 0; tries < 5 && (m == null || largeFrame(m.bytes)); tries++) {
      int pick = r.nextInt(10);
      m = pick < 4 ? Mutations.extremeNumber(r, base) : pick < 8 ? Mutations.mutateJson(r, base)
          : Mutations.mutateBytes(r, base, 0, base.length);
    }
    if (largeFrame(m.bytes)) {
      return new Outcome("skipped, frame number too large to render quickly", null);
    }
    Path f = dir.resolve("keys.json");
    Files.write(f, m.bytes);
    Path out = dir.resolve("out");
    CliRunner.Result res = run(FuzzTest.baseVolume, out, "--keyframes", f.toString(), "--projection", "mip", "--size", "8x8");
    if (res.exit != 0) {
      return refused(res, out, m.what, "reference", CONTENT, f.toString());
    }
    JsonNode list;
    try {
      list = Mutations.JSON.readTree(m.bytes);
    } catch (java.io.IOException e) {
      return new Outcome(null, "rendered a keyframe file that is not JSON: " + m.what);
    }
    int last = -1;
    for (JsonNode k : list) {
      JsonNode fr = k.get("frame");
      if (fr == null || !fr.isNumber() || fr.doubleValue() != Math.rint(fr.doubleValue())) {
        return new Outcome(null, "rendered keyframe 'frame' " + fr + " (not a whole number): " + m.what);
      }
      last = Math.max(last, fr.intValue());
    }
    return frames(out, last + 1, m.what, "keyframes");
  }

  static boolean largeFrame(byte[] json) {
    java.util.regex.Matcher mm = java.util.regex.Pattern.compile("\"frame\":\\s*(-?[0-9.eE+]+)")
        .matcher(new String(json, StandardCharsets.UTF_8));
    while (mm.find()) {
      try {
        if (Math.abs(Double.parseDouble(mm.group(1))) > 64) {
          return true;
        }
      } catch (NumberFormatException e) {
        // not a number: the case goes on and must be refused
      }
    }
    return false;
  }

  static Outcome sweep(Random r, Path dir) throws Exception {
    String param = new String[] {"iso", "slice", "window"}[r.nextInt(3)];
    String a = SWEEP_VALUES[r.nextInt(SWEEP_VALUES.length)];
    String b = SWEEP_VALUES[r.nextInt(SWEEP_VALUES.length)];
    String text = param.equals("window") ? "window:" + a + ",100:" + b + ",200" : param + ":" + a + ":" + b;
    String projection = param.equals("window") ? "mip" : param;
    int frames = 1 + r.nextInt(3);
    String what = "--sweep " + text + " --frames " + frames;
    Path out = dir.resolve("out");
    CliRunner.Result res = run(FuzzTest.baseVolume, out, "--sweep", text, "--frames", "" + frames, "--projection",
        projection, "--size", "8x8");
    boolean finite = Double.isFinite(Double.parseDouble(a)) && Double.isFinite(Double.parseDouble(b));
    if (res.exit != 0) {
      return refused(res, out, what, "reference", CONTENT, "--sweep");
    }
    if (!finite) {
      return new Outcome(null, "rendered a non-finite sweep value: " + what);
    }
    return frames(out, frames, what, "sweep");
  }

  /** A render of {@code n} frames, each finite. */
  static Outcome frames(Path out, int n, String what, String kind) throws Exception {
    try (var s = Files.list(out)) {
      long got = s.filter(p -> p.getFileName().toString().matches("frame-\\d{5}\\.pfm")).count();
      if (got != n) {
        return new Outcome(null, got + " frames, expected " + n + ": " + what);
      }
    }
    for (int i = 0; i < n; i++) {
      for (float x : pfm(out, i).data) {
        if (!Float.isFinite(x)) {
          return new Outcome(null, "non-finite pixel in frame " + i + ": " + what);
        }
      }
    }
    return new Outcome("exit 0, " + kind + ": " + n + " finite frames", null);
  }

  static String[] concat(String[] a, String[] b) {
    String[] c = java.util.Arrays.copyOf(a, a.length + b.length);
    System.arraycopy(b, 0, c, a.length, b.length);
    return c;
  }
}
