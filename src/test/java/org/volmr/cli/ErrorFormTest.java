package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.Set;
import java.util.stream.Stream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.MethodSource;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.ErrorForm;
import org.volmr.volume.VolumeMeta;

/**
 * The form of every error (docs/usage.md, "Exit codes"), checked by {@link ErrorForm#check} on a
 * list of probe cases: the bad inputs of {@link BadInputTest} and one case for each defect of the
 * edges that ends in an error (repeated and degenerate header fields, bad sweeps and keyframe lists,
 * a requantisation range of zero width, a data file that is a folder, a volume.json whose brick
 * count overflows, scene files that do not parse). Each must exit with its code from the table,
 * print exactly one {@code volmr CMD: error: } line naming the file or option, and name no Java or
 * library class or feature. The fuzzer ({@code org.volmr.fuzz.FuzzTest}) checks its refusals with
 * the same {@link ErrorForm#check}.
 */
class ErrorFormTest {
  @TempDir
  static Path tmp;
  static Configuration conf;
  static Path nrrd;
  static Path volume;

  /** One probe: a name, the command line, the exit codes the table allows, what the line must name. */
  record Probe(String name, String[] args, Set<Integer> exits, List<String> names) {
    @Override
    public String toString() {
      return name;
    }
  }

  @BeforeAll
  static void inputs() throws Exception {
    conf = CliRunner.localConf(tmp);
    nrrd = tmp.resolve("good.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "12,11,10", "--encoding", "raw", "--out", nrrd.toString())
        .ok();
    volume = tmp.resolve("good-vol");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--out", volume.toString()).ok();
  }

  static final Set<Integer> DATA = Set.of(1);
  static final Set<Integer> CONTENT = Set.of(2);

  static Stream<Probe> probes() throws Exception {
    List<Probe> p = new ArrayList<>();
    String vol = volume.toString();
    // ---- BadInputTest's cases ----
    Path missing = tmp.resolve("no-such.nrrd");
    p.add(probe("missing input file", DATA, missing.toString(), "import", missing.toString(), "--brick", "8"));
    Path cut = write("cut.nrrd", cut(Files.readAllBytes(nrrd), 123));
    p.add(probe("truncated raw NRRD", DATA, cut.toString(), "import", cut.toString(), "--brick", "8"));
    Path complex = write("complex.nrrd", nrrdBytes("type: complex\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
        + "endian: little\n", 64));
    p.add(probe("NRRD of an unknown type", CONTENT, complex.toString(), "import", complex.toString(), "--brick", "8"));
    Path raw = write("short.raw", new byte[10 * 10 * 10 * 2 - 1]);
    p.add(probe("raw file smaller than --dims and --dtype", DATA, raw.toString(), "import", raw.toString(), "--dims",
        "10,10,10", "--dtype", "uint16", "--brick", "8"));
    p.add(probe("unknown --dtype", CONTENT, "dtype", "import", raw.toString(), "--dims", "4,4,4", "--dtype", "foo",
        "--brick", "8"));
    Path existing = Files.createDirectories(tmp.resolve("existing"));
    p.add(new Probe("--out exists (import)", new String[] {"import", nrrd.toString(), "--brick", "8", "--out",
        existing.toString()}, CONTENT, List.of(existing.toString())));
    p.add(new Probe("--out exists (render)", new String[] {"reference", vol, "--out", existing.toString()}, CONTENT,
        List.of(existing.toString())));
    p.add(probe("unknown --projection", CONTENT, "projection", "reference", vol, "--projection", "xray"));
    for (String size : new String[] {"64", "64y64", "0x64", "64x-1", "ax64"}) {
      p.add(probe("--size " + size, CONTENT, "--size", "reference", vol, "--size", size));
    }
    Path noBricks = copyVolume("no-bricks");
    Files.delete(noBricks.resolve(VolumeMeta.BRICKS_FILE));
    Files.deleteIfExists(noBricks.resolve("." + VolumeMeta.BRICKS_FILE + ".crc"));
    p.add(probe("bricks.seq removed", DATA, VolumeMeta.BRICKS_FILE, "reference", noBricks.toString()));
    // ---- the defects at the edges that end in an error ----
    Path twice = write("twice.nrrd", nrrdBytes("type: uint8\ndimension: 3\nsizes: 2 2 2\nsizes: 2 2 1\nencoding: raw\n", 8));
    p.add(probe("NRRD field given twice", CONTENT, "sizes", "import", twice.toString(), "--brick", "8"));
    Path dot = write("dot.nrrd", nrrdBytes("type: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: .\n", 0));
    p.add(probe("NRRD data file that is a folder", Set.of(1, 2), dot.toString(), "import", dot.toString(), "--brick", "8"));
    p.add(probe("--requantize --range of zero width", CONTENT, "--range", "import", nrrd.toString(), "--brick", "8",
        "--requantize", "uint8", "--range", "5,5"));
    p.add(probe("--sweep NaN", CONTENT, "--sweep", "reference", vol, "--projection", "iso", "--frames", "2", "--sweep",
        "iso:NaN:0.5"));
    p.add(probe("--sweep Infinity", CONTENT, "--sweep", "reference", vol, "--projection", "iso", "--frames", "2",
        "--sweep", "iso:0.2:Infinity"));
    Path emptyKeys = write("empty-keys.json", "[]".getBytes(StandardCharsets.UTF_8));
    p.add(probe("empty keyframe list", CONTENT, emptyKeys.toString(), "reference", vol, "--keyframes", emptyKeys.toString()));
    Path noFrame = write("no-frame-keys.json", "[{\"eye\": [40, 30, 20]}, {\"frame\": 2, \"eye\": [-30, 40, 25]}]"
        .getBytes(StandardCharsets.UTF_8));
    p.add(probe("keyframe without a frame", CONTENT, noFrame.toString(), "reference", vol, "--keyframes", noFrame.toString()));
    p.add(probe("--sweep window with LO above HI", CONTENT, "--sweep", "reference", vol, "--frames", "2", "--sweep",
        "window:1e308,100:0,200"));
    Path nanScene = write("nan-scene.json", "{\"projection\": \"mip\", \"zoom\": NaN}".getBytes(StandardCharsets.UTF_8));
    p.add(probe("scene with NaN", CONTENT, nanScene.toString(), "reference", vol, "--scene", nanScene.toString()));
    Path brokenScene = write("broken-scene.json", "{\"projection\": \"mip\",".getBytes(StandardCharsets.UTF_8));
    p.add(probe("scene that does not parse", CONTENT, brokenScene.toString(), "reference", vol, "--scene",
        brokenScene.toString()));
    Path fracScene = write("frac-scene.json", "{\"projection\": \"mip\", \"width\": 12.7, \"height\": 8}"
        .getBytes(StandardCharsets.UTF_8));
    p.add(probe("scene width 12.7", CONTENT, "width", "reference", vol, "--scene", fracScene.toString()));
    // the render-work bound names where a value came from: the flag, or the file and field (found by the fuzzer)
    Path longStep = write("long-step-scene.json", "{\"step\": 4097}".getBytes(StandardCharsets.UTF_8));
    p.add(probe("scene step longer than every ray", CONTENT, longStep + ": field step", "reference", vol, "--scene",
        longStep.toString()));
    p.add(probe("--step over a scene's step, longer than every ray", CONTENT, "--step", "reference", vol, "--scene",
        longStep.toString(), "--step", "65536"));
    Path farKey = write("far-eye-keys.json", "[{\"frame\": 0, \"eye\": [99999999999, 30, 20]}, {\"frame\": 2, "
        .concat("\"eye\": [-30, 40, 25]}]").getBytes(StandardCharsets.UTF_8));
    p.add(probe("keyframe eye 1e11 from its centre", CONTENT, farKey + ": keyframes[0]", "reference", vol, "--keyframes",
        farKey.toString()));
    Path overflowKey = write("overflow-eye-keys.json", "[{\"frame\": 0, \"eye\": [40, 30, 20]}, {\"frame\": 1, "
        .concat("\"eye\": [-30, 1e308, 25], \"center\": [6, -1e308, 5]}]").getBytes(StandardCharsets.UTF_8));
    p.add(probe("keyframe eye whose distance overflows", CONTENT, overflowKey + ": keyframes[1]", "reference", vol,
        "--keyframes", overflowKey.toString()));
    // nan (unknown, as teem reads it) and a negative spacing (a flipped axis) import with a warning
    for (String s : new String[] {"Infinity", "0", "1e-300"}) {
      Path f = write("spacings-" + s + ".nrrd", nrrdBytes("type: uint8\ndimension: 3\nsizes: 2 2 2\nspacings: 1 " + s
          + " 1\nencoding: raw\n", 8));
      p.add(probe("NRRD spacings " + s, CONTENT, "spacing", "import", f.toString(), "--brick", "8"));
    }
    Path dangling = tmp.resolve("dangling-out");
    Files.createSymbolicLink(dangling, tmp.resolve("no-such-target"));
    p.add(new Probe("--out a dangling link", new String[] {"reference", vol, "--out", dangling.toString()}, CONTENT,
        List.of(dangling.toString())));
    Path colon = tmp.resolve("out-12:30");
    p.add(new Probe("--out with a ':'", new String[] {"import", nrrd.toString(), "--brick", "8", "--out",
        colon.toString()}, CONTENT, List.of(colon.toString())));
    Path folder = Files.createDirectories(tmp.resolve("folder.nrrd"));
    p.add(probe("input that is a folder", Set.of(1, 2), folder.toString(), "import", folder.toString(), "--brick", "8"));
    Path huge = copyVolume("huge-dims");
    Path meta = huge.resolve(VolumeMeta.META_FILE);
    Files.writeString(meta, Files.readString(meta).replaceFirst("\"dims\"\\s*:\\s*\\[[^]]*]",
        "\"dims\" : [ 2000000000, 2000000000, 2000000000 ]"));
    Files.deleteIfExists(huge.resolve("." + VolumeMeta.META_FILE + ".crc"));
    p.add(probe("volume.json brick count beyond int", DATA, VolumeMeta.META_FILE, "reference", huge.toString()));
    // ---- labels ----
    Path shortLabels = tmp.resolve("short-labels.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "12,11,9", "--encoding", "raw", "--out",
        shortLabels.toString()).ok();
    p.add(probe("--labels on another grid", CONTENT, shortLabels.toString(), "import", nrrd.toString(), "--labels",
        shortLabels.toString(), "--brick", "8"));
    Path floatLabels = tmp.resolve("float-labels.nrrd");
    CliRunner.run(conf, "generate", "--shape", "sphere", "--dims", "12,11,10", "--dtype", "float32", "--encoding", "raw",
        "--out", floatLabels.toString()).ok();
    p.add(probe("--labels holding fractions", CONTENT, floatLabels.toString(), "import", nrrd.toString(), "--labels",
        floatLabels.toString(), "--brick", "8"));
    Path badTable = write("bad-table.json", "{\"labels\": [{\"label\": -1, \"color\": [0, 0, 0]}]}"
        .getBytes(StandardCharsets.UTF_8));
    p.add(probe("label table with a negative label", CONTENT, badTable.toString(), "reference", vol, "--projection", "dvr",
        "--labels", badTable.toString()));
    Path goodTable = write("good-table.json", "{\"labels\": [{\"label\": 1, \"color\": [0, 0, 0]}]}"
        .getBytes(StandardCharsets.UTF_8));
    p.add(probe("--labels on a volume without labels", CONTENT, "--labels", "reference", vol, "--projection", "dvr",
        "--labels", goodTable.toString()));
    p.add(probe("--mask-labels not a number", CONTENT, "--mask-labels", "reference", vol, "--mask-labels", "a"));
    p.add(probe("--iso-labels beyond 65535", CONTENT, "--iso-labels", "reference", vol, "--iso-labels", "65536"));
    return p.stream();
  }

  @ParameterizedTest(name = "{0}")
  @MethodSource("probes")
  void everyErrorHasTheForm(Probe probe) throws Exception {
    String[] args = probe.args;
    if (!List.of(args).contains("--out")) {
      args = java.util.Arrays.copyOf(args, args.length + 2);
      args[args.length - 2] = "--out";
      args[args.length - 1] = tmp.resolve("out-" + Math.abs(probe.name.hashCode())).toString();
    }
    Path out = Path.of(args[List.of(args).indexOf("--out") + 1]);
    boolean existed = Files.exists(out);
    CliRunner.Result r = CliRunner.run(conf, args);
    assertNull(ErrorForm.check(r, args[0], probe.exits, probe.names), probe.name);
    String line = r.errLines().get(r.errLines().size() - 1);
    assertFalse(line.matches(".*-\\d+ bricks.*"), "no overflowed count: " + line);
    assertTrue(existed || !Files.exists(out), out + " is not left after a failure");
  }

  @org.junit.jupiter.api.Test
  void theFormCheckRefusesWhatItMust() {
    // a wrong check would pass everything: each fault of the form is caught
    CliRunner.Result ok = new CliRunner.Result(2, "", "volmr import: error: a.nrrd: sizes 'x': expected 3 sizes\n", "import");
    assertNull(ErrorForm.check(ok, "import", CONTENT, List.of("a.nrrd")));
    String[] bad = {"volmr import: error: a.nrrd: com.fasterxml.jackson.core.JsonParseException: x\n",
        "volmr import: error: a.nrrd: Index -1 out of bounds for length 0\n",
        "volmr import: error: a.nrrd: JsonReadFeature.ALLOW_NON_NUMERIC_NUMBERS\n",
        "volmr import: error: one\nvolmr import: error: two\n", "volmr render: error: a.nrrd: x\n",
        "volmr import: error: x: java.net.URISyntaxException: y\n", "volmr import: error: b.nrrd: wrong\n"};
    for (String err : bad) {
      CliRunner.Result r = new CliRunner.Result(2, "", err, "import");
      assertTrue(ErrorForm.check(r, "import", CONTENT, List.of("a.nrrd")) != null, err);
    }
    assertTrue(ErrorForm.check(ok, "import", DATA, List.of("a.nrrd")) != null, "exit 2 where the table says 1");
  }

  static Probe probe(String name, Set<Integer> exits, String mustName, String... args) {
    return new Probe(name, args, exits, List.of(mustName));
  }

  static Path write(String name, byte[] b) throws Exception {
    return Files.write(tmp.resolve(name), b);
  }

  static byte[] cut(byte[] b, int n) {
    return java.util.Arrays.copyOf(b, b.length - n);
  }

  static byte[] nrrdBytes(String fields, int dataBytes) {
    byte[] h = ("NRRD0004\n" + fields + "\n").getBytes(StandardCharsets.US_ASCII);
    return java.util.Arrays.copyOf(h, h.length + dataBytes);
  }

  static Path copyVolume(String name) throws Exception {
    Path d = Files.createDirectories(tmp.resolve(name));
    try (Stream<Path> s = Files.list(volume)) {
      for (Path f : (Iterable<Path>) s::iterator) {
        Files.copy(f, d.resolve(f.getFileName()));
      }
    }
    return d;
  }
}
