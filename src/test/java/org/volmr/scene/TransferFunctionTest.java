package org.volmr.scene;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayInputStream;
import java.io.IOException;
import java.io.InputStream;
import java.math.BigDecimal;
import java.math.MathContext;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.render.ReferenceRenderer;

/** Transfer-function files, evaluation, and the opacity correction of DESIGN.md invariant 4. */
class TransferFunctionTest {
  @TempDir
  Path dir;

  private TransferFunction readFile(String json) throws IOException {
    Path f = dir.resolve("tf.json");
    Files.writeString(f, json);
    try (InputStream in = Files.newInputStream(f)) {
      return TransferFunction.read(in, f.toString());
    }
  }

  private static TransferFunction readString(String json) throws IOException {
    return TransferFunction.read(new ByteArrayInputStream(json.getBytes(StandardCharsets.UTF_8)), "tf.json");
  }

  @Test
  void parsesAFile() throws IOException {
    TransferFunction tf = readFile("{\"space\": \"normalized\", \"unitDistance\": 2.5, \"points\": ["
        + "{\"value\": 0, \"color\": [0, 0.5, 1], \"opacity\": 0},"
        + "{\"value\": 0.25, \"color\": [1, 1, 1], \"opacity\": 0.75}]}");
    assertEquals("normalized", tf.space);
    assertEquals(2.5, tf.unitDistance);
    assertEquals(2, tf.points.size());
    assertEquals(0.25, tf.points.get(1).value);
    assertArrayEquals(new double[] {0, 0.5, 1}, tf.points.get(0).color);
    assertEquals(0.75, tf.points.get(1).opacity);
    double[][] pts = tf.resolve(-50, 150);
    assertArrayEquals(new double[] {-50, 0, 0.5, 1, 0}, pts[0]);
    assertArrayEquals(new double[] {0, 1, 1, 1, 0.75}, pts[1], 1e-12, "normalized values span the value range");
  }

  @Test
  void defaultsWhenFieldsAreOmitted() throws IOException {
    TransferFunction tf = readString("{\"points\": [{\"value\": 10, \"color\": [1, 0, 0], \"opacity\": 1}]}");
    assertEquals("value", tf.space);
    assertEquals(1.0, tf.unitDistance);
    assertArrayEquals(new double[] {10, 1, 0, 0, 1}, tf.resolve(-1e9, 1e9)[0], "value space ignores the range");
  }

  private static void assertRefused(String json, String... fragments) {
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> readString(json), json);
    for (String f : fragments) {
      assertTrue(e.getMessage().contains(f), "'" + e.getMessage() + "' names " + f);
    }
    assertTrue(e.getMessage().startsWith("tf.json: "), e.getMessage());
  }

  @Test
  void invalidFieldsAreNamed() {
    String p0 = "{\"value\": 0, \"color\": [0, 0, 0], \"opacity\": 0}";
    assertRefused("{\"points\": [" + p0 + ", {\"value\": 1, \"color\": [0, 0, 0], \"opacity\": 1.5}]}",
        "points[1].opacity", "1.5");
    assertRefused("{\"points\": [" + p0 + ", {\"value\": 1, \"color\": [0, 0, 0], \"opacity\": -0.1}]}",
        "points[1].opacity");
    assertRefused("{\"points\": [" + p0 + ", {\"value\": 2, \"color\": [0, 0, 0], \"opacity\": 0},"
        + " {\"value\": 1, \"color\": [0, 0, 0], \"opacity\": 0}]}", "points[2].value", "below");
    assertRefused("{\"points\": [{\"value\": 0, \"color\": [0, 0], \"opacity\": 0}]}", "points[0].color");
    assertRefused("{\"points\": [{\"value\": 0, \"opacity\": 0}]}", "points[0].color");
    assertRefused("{\"points\": [" + p0 + ", {\"value\": 1, \"color\": [0, 1.01, 0], \"opacity\": 0}]}",
        "points[1].color", "1.01");
    assertRefused("{\"space\": \"log\", \"points\": [" + p0 + "]}", "space", "log");
    assertRefused("{\"unitDistance\": 0, \"points\": [" + p0 + "]}", "unitDistance");
    assertRefused("{\"unitDistance\": -2, \"points\": [" + p0 + "]}", "unitDistance");
    assertRefused("{\"points\": []}", "points");
    assertRefused("{\"points\": null}", "points");
  }

  @Test
  void nonFiniteValueIsNamed() {
    TransferFunction tf = new TransferFunction();
    tf.points.add(new TransferFunction.Point(0, 0, 0, 0, 0));
    tf.points.add(new TransferFunction.Point(Double.NaN, 0, 0, 0, 0));
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> tf.validate("my.tf"));
    assertTrue(e.getMessage().contains("my.tf: points[1].value"), e.getMessage());
  }

  @Test
  void malformedFileIsABadParameterNamingItTheLineAndTheField() throws IOException {
    Path f = dir.resolve("broken.json");
    Files.writeString(f, "{\"points\": [");
    try (InputStream in = Files.newInputStream(f)) {
      IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> TransferFunction.read(in, f.toString()));
      assertEquals(f + ": line 1, column 13: the file ends before the JSON value is complete", e.getMessage());
    }
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> readString("{\"points\": \"many\"}"));
    assertTrue(e.getMessage().startsWith("tf.json: line 1, column 12: field 'points': expected an array"), e.getMessage());
    // the point's index is named, and a non-number is refused as such, never converted
    e = assertThrows(IllegalArgumentException.class, () -> readString("{\"points\": [{\"value\": 0, \"color\": [0, 0, 0], "
        + "\"opacity\": 0}, {\"value\": 1, \"color\": [0, \"1\", 0], \"opacity\": 0}]}"));
    assertTrue(e.getMessage().endsWith("field 'points[1].color[1]': expected a number, found a string"), e.getMessage());
  }

  @Test
  void defaultRampIsValid() {
    TransferFunction tf = TransferFunction.defaultRamp();
    tf.validate("default");
    assertEquals("normalized", tf.space);
    double[] rgba = new double[4];
    TransferFunction.evaluate(tf.resolve(0, 100), 10, rgba);
    assertEquals(0, rgba[3], "transparent below 20%");
    TransferFunction.evaluate(tf.resolve(0, 100), 100, rgba);
    assertArrayEquals(new double[] {1, 1, 1, 0.3}, rgba);
  }

  @Test
  void evaluateInterpolatesAndClamps() {
    double[][] pts = {
      {0, 0.0, 0.2, 1.0, 0.0},
      {10, 1.0, 0.4, 0.0, 0.5},
      {20, 0.5, 0.4, 0.5, 1.0},
    };
    double[] rgba = new double[4];
    double[][] cases = {
      {-1e300, 0.0, 0.2, 1.0, 0.0},
      {-5, 0.0, 0.2, 1.0, 0.0},
      {0, 0.0, 0.2, 1.0, 0.0},
      {2.5, 0.25, 0.25, 0.75, 0.125},
      {5, 0.5, 0.3, 0.5, 0.25},
      {10, 1.0, 0.4, 0.0, 0.5},
      {12.5, 0.875, 0.4, 0.125, 0.625},
      {20, 0.5, 0.4, 0.5, 1.0},
      {21, 0.5, 0.4, 0.5, 1.0},
      {1e300, 0.5, 0.4, 0.5, 1.0},
    };
    for (double[] c : cases) {
      TransferFunction.evaluate(pts, c[0], rgba);
      assertArrayEquals(new double[] {c[1], c[2], c[3], c[4]}, rgba, 1e-15, "at " + c[0]);
    }
    // a single point is constant everywhere
    double[][] one = {{3, 0.1, 0.2, 0.3, 0.4}};
    for (double v : new double[] {-7, 3, 8}) {
      TransferFunction.evaluate(one, v, rgba);
      assertArrayEquals(new double[] {0.1, 0.2, 0.3, 0.4}, rgba, 0.0);
    }
    // two points at one value make a step: continuous from each side
    double[][] step = {{0, 0, 0, 0, 0}, {5, 0, 0, 0, 0.2}, {5, 0, 0, 0, 0.8}, {10, 0, 0, 0, 1}};
    TransferFunction.evaluate(step, 5 - 1e-9, rgba);
    assertEquals(0.2, rgba[3], 1e-9);
    TransferFunction.evaluate(step, 5 + 1e-9, rgba);
    assertEquals(0.8, rgba[3], 1e-9);
    TransferFunction.evaluate(step, 7.5, rgba);
    assertEquals(0.9, rgba[3], 1e-15);
  }

  // ---- opacity correction -------------------------------------------------------------------

  private static final MathContext MC = new MathContext(50);

  /** 1 - (1 - a)^r to 50 digits, from the series of log1p and expm1 (for small a). */
  private static double exactCorrection(double a, double r) {
    BigDecimal x = new BigDecimal(a);
    // ln(1 - a) = -(a + a^2/2 + a^3/3 + ...)
    BigDecimal log = BigDecimal.ZERO;
    BigDecimal pow = x;
    for (int n = 1; n < 60; n++) {
      log = log.subtract(pow.divide(BigDecimal.valueOf(n), MC), MC);
      pow = pow.multiply(x, MC);
    }
    BigDecimal y = log.multiply(new BigDecimal(r), MC);
    // 1 - e^y = -(y + y^2/2! + y^3/3! + ...)
    BigDecimal sum = BigDecimal.ZERO;
    BigDecimal term = y;
    for (int n = 1; n < 60; n++) {
      sum = sum.add(term, MC);
      term = term.multiply(y, MC).divide(BigDecimal.valueOf(n + 1), MC);
    }
    return sum.negate().doubleValue();
  }

  @Test
  void correctionEndpointsAreExact() {
    for (double r : new double[] {1e-4, 0.01, 0.5, 1, 2, 100, 1e6}) {
      assertEquals(1.0, ReferenceRenderer.correctOpacity(1, r), "a = 1, r = " + r);
      assertEquals(0.0, ReferenceRenderer.correctOpacity(0, r), "a = 0, r = " + r);
      assertEquals(1.0, ReferenceRenderer.correctOpacity(1.5, r), "a > 1 clamps");
      assertEquals(0.0, ReferenceRenderer.correctOpacity(-0.5, r), "a < 0 clamps");
    }
  }

  @Test
  void correctionMatchesThePowerLawForModerateValues() {
    for (double a : new double[] {0.01, 0.1, 0.3, 0.5, 0.9, 0.99}) {
      for (double r : new double[] {0.1, 0.25, 0.5, 1, 2, 3.7, 10}) {
        double expected = 1 - Math.pow(1 - a, r);
        assertEquals(expected, ReferenceRenderer.correctOpacity(a, r), 1e-14, "a = " + a + " r = " + r);
      }
      assertEquals(a, ReferenceRenderer.correctOpacity(a, 1), Math.ulp(a) * 2, "r = 1 keeps a");
    }
    // two half steps give the opacity of one whole step
    double a = 0.37;
    double h = ReferenceRenderer.correctOpacity(a, 0.5);
    assertEquals(a, 1 - (1 - h) * (1 - h), 1e-15);
  }

  @Test
  void correctionIsStableForTinyOpacity() {
    double a = 1e-7;
    double prev = 0;
    int steps = 0;
    for (double e = -4; e <= 2 + 1e-9; e += 0.05) {
      double r = Math.pow(10, e);
      double got = ReferenceRenderer.correctOpacity(a, r);
      double exact = exactCorrection(a, r);
      assertTrue(got > 0 && got < 1, "a = 1e-7, r = " + r + ": " + got);
      assertEquals(exact, got, 1e-14 * exact, "a = 1e-7, r = " + r + ": relative error vs a 50-digit series");
      assertTrue(got > prev, "monotone in r at r = " + r);
      prev = got;
      steps++;
    }
    assertEquals(121, steps);
    // a naive 1 - pow(1 - a, r) loses about 5 digits at r = 1e-4: the test would see it
    double naive = 1 - Math.pow(1 - a, 1e-4);
    double exact = exactCorrection(a, 1e-4);
    assertTrue(Math.abs(naive - exact) > 1e-10 * exact, "the tolerance above separates the stable form from the naive one");
  }

  @Test
  void correctionIsMonotoneInOpacity() {
    for (double r : new double[] {1e-4, 0.3, 1, 7, 100}) {
      double prev = 0;
      for (int i = 1; i <= 1000; i++) {
        double a = i / 1000.0;
        double c = ReferenceRenderer.correctOpacity(a, r);
        assertTrue(c >= prev && c <= 1 && Double.isFinite(c), "r = " + r + " a = " + a + ": " + c + " after " + prev);
        prev = c;
      }
    }
    // extremes stay finite and ordered
    assertTrue(ReferenceRenderer.correctOpacity(1e-300, 1e-4) > 0);
    assertEquals(1.0, ReferenceRenderer.correctOpacity(1 - 1e-16, 100), 1e-300);
  }

  /**
   * The kernel's float points ({@link TransferFunction#forFloats}): ordinary points are handed over
   * as they are (so images keep their bits); points beyond float's range, spans beyond FLT_MAX,
   * subnormal points closer than float's spacing and jumps give, at every float value tried, the
   * function of the double points, with every value a float within its range and spans within FLT_MAX.
   */
  @Test
  void floatPointsKeepTheFunctionAtEveryFloat() {
    double[][] ordinary = TransferFunction.defaultRamp().resolve(0, 255);
    assertTrue(ordinary == TransferFunction.forFloats(ordinary), "ordinary points are passed through");
    double[][][] cases = {
      {{-1e308, 0, 0, 1, 0}, {0, 1, 0.5, 0, 0.2}, {1e308, 1, 1, 1, 1}},
      TransferFunction.defaultRamp().resolve(-1e308, 1e308),
      {{-3e38, 0, 0, 0, 0}, {3e38, 1, 1, 1, 1}},
      TransferFunction.defaultRamp().resolve(-Float.MIN_VALUE, Float.MIN_VALUE),
      {{2e-45, 0, 0, 0, 0}, {2e-45, 1, 1, 1, 1}, {5e-45, 0.5, 0.5, 0.5, 0.5}},
      {{-1, 0, 0, 0, 0}, {1, 0.2, 0.2, 0.2, 0.2}, {1, 1, 1, 1, 1}, {1e300, 0, 0, 0, 1}},
    };
    float[] probes = {-Float.MAX_VALUE, -1e38f, -1, -Float.MIN_VALUE, 0, Float.MIN_VALUE, 2 * Float.MIN_VALUE,
        3 * Float.MIN_VALUE, 4 * Float.MIN_VALUE, 1e-40f, Math.nextDown(1f), 1, Math.nextUp(1f), 1e38f, 3e38f, Float.MAX_VALUE};
    double[] want = new double[4];
    double[] got = new double[4];
    for (double[][] pts : cases) {
      double[][] f = TransferFunction.forFloats(pts);
      for (int i = 0; i < f.length; i++) {
        assertEquals((double) (float) f[i][0], f[i][0], 0, "node " + i + " is a float");
        assertTrue(i == 0 || (f[i][0] >= f[i - 1][0] && f[i][0] - f[i - 1][0] <= Float.MAX_VALUE), "nodes ordered, spans within FLT_MAX");
      }
      for (float v : probes) {
        TransferFunction.evaluate(pts, v, want);
        TransferFunction.evaluate(f, v, got);
        assertArrayEquals(want, got, 1e-9, java.util.Arrays.deepToString(pts) + " at " + v);
      }
    }
    // a window of +-1e308 resolves to finite points (it gave NaN and infinities)
    for (double[] p : TransferFunction.defaultRamp().resolve(-1e308, 1e308)) {
      assertTrue(Double.isFinite(p[0]), "finite point " + p[0]);
    }
  }
}
