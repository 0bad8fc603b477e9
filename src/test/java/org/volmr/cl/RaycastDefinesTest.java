package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.Set;
import java.util.TreeSet;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import java.util.stream.Stream;
import org.junit.jupiter.api.Test;
import org.volmr.render.KernelSpec;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.scene.Shading;
import org.volmr.volume.DType;

/**
 * The ray-casting program's {@code -D} options are listed in one place, {@link RaycastDefines}:
 * the source (raycast.cl with its pieces, as the device gets it) reads exactly the options listed,
 * the host builds with exactly those, and the source is whole: every piece included once, and a
 * missing piece fails naming it. No device needed.
 */
class RaycastDefinesTest {
  static final Pattern IDENT = Pattern.compile("\\b[A-Za-z_][A-Za-z0-9_]*\\b");
  static final Pattern OPTION = Pattern.compile("-D\\s+([A-Za-z_][A-Za-z0-9_]*)");
  static final Path PIECES = Path.of("src/main/native/kernels/raycast");

  static Set<String> listed() {
    Set<String> names = new TreeSet<>();
    RaycastDefines.OPTIONS.keySet().forEach(o -> names.add(RaycastDefines.name(o)));
    return names;
  }

  /** The source without comments and string literals, continuation lines joined. */
  static String code(String src) {
    return src.replaceAll("(?s)/\\*.*?\\*/", " ").replaceAll("//[^\\n]*", " ").replaceAll("\"[^\"\\n]*\"", "\"\"")
        .replace("\\\n", " ");
  }

  @Test
  void theSourceReadsExactlyTheListedOptions() {
    String code = code(ClContext.loadKernel("raycast.cl"));
    Set<String> defined = new TreeSet<>();
    Set<String> read = new TreeSet<>();
    for (String line : code.split("\n")) {
      String t = line.strip();
      Matcher d = Pattern.compile("#\\s*define\\s+([A-Za-z_][A-Za-z0-9_]*)").matcher(t);
      if (d.lookingAt()) {
        defined.add(d.group(1));
      }
      // what the conditionals test, and the option-like names the code uses as values (ISO_AMBIENT, VOLMR_CELL)
      boolean conditional = t.matches("#\\s*(if|ifdef|ifndef|elif)\\b.*");
      Matcher m = IDENT.matcher(conditional ? t.replaceFirst("#\\s*\\w+", "") : t);
      while (m.find()) {
        String id = m.group();
        if (conditional && !id.equals("defined") || id.startsWith("VOLMR_") || id.startsWith("ISO_")) {
          read.add(id);
        }
      }
    }
    read.removeAll(defined);
    assertEquals(listed(), read, "options the source reads (not defined in it) vs RaycastDefines.OPTIONS");
  }

  @Test
  void theHostBuildsWithExactlyTheListedOptions() {
    List<String> builds = new ArrayList<>();
    double[][] tf = {{0, 0, 0, 0, 0}, {1, 1, 1, 1, 1}};
    for (Projection p : Projection.values()) {
      for (Interpolation i : Interpolation.values()) {
        for (int flags = 0; flags < 512; flags++) {
          boolean image = (flags & 1) != 0;
          boolean perRay = (flags & 2) != 0;
          boolean safe = (flags & 4) != 0;
          boolean preInt = (flags & 8) != 0;
          boolean skip = (flags & 16) != 0;
          boolean fp64 = (flags & 32) != 0;
          boolean shade = (flags & 64) != 0;
          boolean gradientOpacity = (flags & 128) != 0;
          float[] labels = (flags & 256) != 0 ? new float[] {1, 0, 0, 1} : null;
          Shading shading = new Shading(shade, 0.1, 0.7, 0.2, 10, 0, 0, 0, gradientOpacity ? new double[][] {{0, 1}} : null);
          KernelSpec spec = new KernelSpec(p, i, tf, 1, 0.999, 1, perRay, 0.5, new double[] {1, 1, 1}, image, 1, safe, 1,
              preInt, new double[] {0, 1}, shading, labels);
          for (int tile : new int[] {0, 8}) {
            builds.add(RaycastProgram.options(spec, fp64, tile, skip));
          }
        }
      }
    }
    builds.add(RaycastProgram.packetOptions(8));
    builds.add(RaycastProgram.packetOptions(16));
    builds.add(RaycastProgram.skipBlockOptions(8));
    builds.add(RaycastProgram.PREFETCH_OPTION);
    builds.add(RaycastProgram.ONE_PASS_OPTION);
    for (DType t : new DType[] {DType.UINT8, DType.INT8, DType.UINT16, DType.INT16}) {
      builds.add(RaycastProgram.storedVoxelOptions(t));
      builds.add(SampleLimit.options(t, true));
    }
    builds.add(SampleLimit.options(DType.FLOAT32, false));
    Set<String> built = new TreeSet<>();
    for (String b : builds) {
      Matcher m = OPTION.matcher(b);
      while (m.find()) {
        built.add(m.group(1));
      }
    }
    assertEquals(listed(), built, "options the host builds with vs RaycastDefines.OPTIONS");
  }

  @Test
  void onlyPacketVariantsPrefetchAndOnlyWhenAsked() {
    double[][] tf = {{0, 0, 0, 0, 0}, {1, 1, 1, 1, 1}};
    KernelSpec spec = new KernelSpec(Projection.DVR, Interpolation.TRILINEAR, tf, 1, 0.999, 1, false, 0.5,
        new double[] {1, 1, 1}, false, 1, false, 1);
    int[] dims = {66, 66, 66};
    RaycastProgram packets = new RaycastProgram(null, spec, true, 0, true, 16);
    assertFalse(packets.variantOptions(null, true, dims).contains("VOLMR_PREFETCH"), "off unless asked");
    packets.prefetch(true);
    for (DType t : new DType[] {null, DType.UINT8, DType.INT16}) {
      for (boolean skip : new boolean[] {true, false}) {
        String o = packets.variantOptions(t, skip, dims);
        assertTrue(o.contains("VOLMR_PACKET=16") && o.endsWith(RaycastProgram.PREFETCH_OPTION), o);
      }
    }
    RaycastProgram oneRay = new RaycastProgram(null, spec, true, 0, true, 0);
    oneRay.prefetch(true);
    assertFalse(oneRay.variantOptions(null, true, dims).contains("VOLMR_PREFETCH"), "one ray per work-item: no packets to prefetch for");
    int[] huge = {2048, 1024, 1024};
    assertFalse(packets.variantOptions(null, false, huge).contains("VOLMR_PREFETCH"), "a brick of 2^31 voxels takes the scalar kernel");
    packets.prefetch(false);
    assertFalse(packets.variantOptions(null, false, dims).contains("VOLMR_PREFETCH"));
  }

  @Test
  void onlyMipAndMinipPacketsThatSkipTakeOnePassAndOnlyWhenAsked() {
    int[] dims = {66, 66, 66};
    for (Projection p : Projection.values()) {
      double[][] tf = {{0, 0, 0, 0, 0}, {1, 1, 1, 1, 1}};
      KernelSpec spec = new KernelSpec(p, Interpolation.TRILINEAR, tf, 1, 0.999, 1, false, 0.5,
          new double[] {1, 1, 1}, false, 1, false, 1);
      RaycastProgram packets = new RaycastProgram(null, spec, true, 0, true, 16);
      boolean extreme = p == Projection.MIP || p == Projection.MINIP;
      assertEquals(extreme, packets.variantOptions(null, true, dims).contains(RaycastProgram.ONE_PASS_OPTION), p + ": one pass by default");
      packets.boundPass(true);
      assertFalse(packets.variantOptions(null, true, dims).contains("VOLMR_SKIP_ONE_PASS"), p + ": a bound pass when asked");
      packets.boundPass(false);
      for (DType t : new DType[] {null, DType.UINT8}) {
        assertEquals(extreme, packets.variantOptions(t, true, dims).contains(RaycastProgram.ONE_PASS_OPTION), p + " " + t + " skipping");
        assertFalse(packets.variantOptions(t, false, dims).contains("VOLMR_SKIP_ONE_PASS"), p + " " + t + ": no cells, no passes");
      }
      int[] huge = {2048, 1024, 1024};
      assertFalse(packets.variantOptions(null, true, huge).contains("VOLMR_SKIP_ONE_PASS"), p + ": the scalar kernel has no packets");
      RaycastProgram oneRay = new RaycastProgram(null, spec, true, 0, true, 0);
      assertFalse(oneRay.variantOptions(null, true, dims).contains("VOLMR_SKIP_ONE_PASS"), p + ": one ray per work-item");
    }
  }

  @Test
  void everyPieceIsIncludedOnceAndTheProgramIsOneText() throws IOException {
    String src = ClContext.loadKernel("raycast.cl");
    assertFalse(src.matches("(?s).*(^|\\n)\\s*#\\s*include.*"), "an #include left for the compiler");
    List<Path> pieces;
    try (Stream<Path> s = Files.list(PIECES)) {
      pieces = s.filter(f -> f.toString().endsWith(".cl")).sorted().toList();
    }
    assertTrue(pieces.size() >= 5, "pieces: " + pieces);
    StringBuilder includers = new StringBuilder(Files.readString(PIECES.resolveSibling("raycast.cl")));
    for (Path p : pieces) {
      includers.append(Files.readString(p));
    }
    Matcher include = Pattern.compile("#include \"raycast/([^\"]+)\"").matcher(includers);
    while (include.find()) {
      assertTrue(Files.exists(PIECES.resolve(include.group(1))), include.group() + ": no such piece in " + PIECES);
    }
    for (Path p : pieces) {
      String line = "#include \"raycast/" + p.getFileName() + "\"";
      int first = includers.indexOf(line);
      assertTrue(first >= 0, p + " is included nowhere");
      assertEquals(-1, includers.indexOf(line, first + 1), p + " is included twice");
      // its text is in the program, where its include stood
      String body = Files.readString(p);
      assertTrue(src.contains(body), p + " is not in the program as it is");
    }
  }

  @Test
  void aMissingPieceFailsNamingItAndItsIncluder() {
    ClException missing = assertThrows(ClException.class, () -> ClContext.loadKernel("missing-piece.cl"));
    assertEquals("kernel org/volmr/kernels/raycast/no-such-piece.cl (included by missing-piece.cl) not found on the "
        + "classpath (is the jar complete?)", missing.getMessage());
    ClException loop = assertThrows(ClException.class, () -> ClContext.loadKernel("includes-itself.cl"));
    assertTrue(loop.getMessage().contains("includes-itself.cl includes itself"), loop.getMessage());
  }
}
