package org.volmr.scene;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.ObjectMapper;
import java.io.InputStream;
import java.util.ArrayList;
import java.util.List;
import java.util.TreeSet;
import javax.xml.parsers.DocumentBuilderFactory;
import org.junit.jupiter.api.Test;
import org.w3c.dom.Element;
import org.w3c.dom.NodeList;

/**
 * The presets taken from 3D Slicer against Slicer's own numbers: {@code slicer-presets.xml} in the
 * test resources is Slicer's Modules/Loadable/VolumeRendering/Resources/presets.xml as of commit
 * 1a889b0d8d (2016; its 25 presets' numbers are unchanged in later versions, which add six more
 * presets and an editor range), read here with the JDK's XML parser, on its own, and compared with
 * each preset's resource JSON number by number: every colour and scalar-opacity node, every
 * gradient-opacity node, the shade flag, ambient, diffuse, specular and specular power, the unit
 * distance of one world unit; and the transfer function as VolMR evaluates it against Slicer's
 * piecewise-linear functions between and beyond the nodes.
 */
class SlicerPresetsTest {
  private static final String XML = "/org/volmr/scene/slicer-presets.xml";
  private static final ObjectMapper JSON = new ObjectMapper();

  /** Slicer's nodes of one flat list {@code "N x0 y0 ..."}: rows of {@code width} numbers. */
  private static List<double[]> nodes(String flat, int width, String what) {
    String[] t = flat.trim().split("\\s+");
    int n = Integer.parseInt(t[0]);
    assertEquals(n, t.length - 1, what + ": the count heads the list");
    assertEquals(0, n % width, what);
    List<double[]> out = new ArrayList<>();
    for (int i = 1; i < t.length; i += width) {
      double[] row = new double[width];
      for (int k = 0; k < width; k++) {
        row[k] = Double.parseDouble(t[i + k]);
      }
      out.add(row);
    }
    return out;
  }

  /** A Slicer function at x, clamped beyond its ends, linear between nodes, the last node where several share x. */
  private static double[] slicerAt(List<double[]> fn, double x) {
    int w = fn.get(0).length;
    double[] first = fn.get(0);
    double[] last = fn.get(fn.size() - 1);
    if (x < first[0]) {
      return java.util.Arrays.copyOfRange(first, 1, w);
    }
    if (x >= last[0]) {
      return java.util.Arrays.copyOfRange(last, 1, w);
    }
    int j = 0;
    while (fn.get(j + 1)[0] <= x) {
      j++;
    }
    double[] a = fn.get(j);
    double[] b = fn.get(j + 1);
    double t = (x - a[0]) / (b[0] - a[0]);
    double[] out = new double[w - 1];
    for (int k = 1; k < w; k++) {
      out[k - 1] = a[k] + (b[k] - a[k]) * t;
    }
    return out;
  }

  private static List<double[]> at(List<double[]> fn, double x) {
    return fn.stream().filter(r -> r[0] == x).toList();
  }

  private static List<Element> slicerPresets() throws Exception {
    try (InputStream in = SlicerPresetsTest.class.getResourceAsStream(XML)) {
      assertNotNull(in, XML);
      NodeList l = DocumentBuilderFactory.newInstance().newDocumentBuilder().parse(in).getElementsByTagName("VolumeProperty");
      List<Element> out = new ArrayList<>();
      for (int i = 0; i < l.getLength(); i++) {
        out.add((Element) l.item(i));
      }
      return out;
    }
  }

  private static JsonNode resource(String name) throws Exception {
    try (InputStream in = SlicerPresetsTest.class.getResourceAsStream("/org/volmr/scene/presets/" + name + ".json")) {
      assertNotNull(in, name + ".json");
      return JSON.readTree(in);
    }
  }

  @Test
  void all25SlicerPresetsArePresetsUnderTheirNamesInLowerCase() throws Exception {
    List<String> want = List.of("CT-AAA", "CT-AAA2", "CT-Bone", "CT-Bones", "CT-Cardiac", "CT-Cardiac2", "CT-Cardiac3",
        "CT-Chest-Contrast-Enhanced", "CT-Chest-Vessels", "CT-Coronary-Arteries", "CT-Coronary-Arteries-2",
        "CT-Coronary-Arteries-3", "CT-Cropped-Volume-Bone", "CT-Fat", "CT-Liver-Vasculature", "CT-Lung", "CT-MIP",
        "CT-Muscle", "CT-Pulmonary-Arteries", "CT-Soft-Tissue", "MR-Angio", "MR-Default", "MR-MIP", "MR-T2-Brain",
        "DTI-FA-Brain");
    assertEquals(want, slicerPresets().stream().map(e -> e.getAttribute("name")).toList(), "the 25 of presets.xml");
    for (String s : want) {
      String name = s.toLowerCase(java.util.Locale.ROOT);
      assertTrue(TransferPresets.exists(name), name);
      TransferPresets.Preset p = TransferPresets.all().stream().filter(q -> q.name.equals(name)).findFirst().get();
      assertEquals("Slicer " + s, p.source, name);
      assertEquals(s.startsWith("CT-") ? "Hounsfield" : s.startsWith("DTI-FA") ? "FA" : "value", p.units, name);
    }
  }

  @Test
  void everyNumberIsSlicers() throws Exception {
    int checked = 0;
    for (Element e : slicerPresets()) {
      String s = e.getAttribute("name");
      String name = s.toLowerCase(java.util.Locale.ROOT);
      JsonNode j = resource(name);
      assertEquals("1", e.getAttribute("interpolation"), s + ": linear, as VolMR's default trilinear sampling");
      assertEquals("value", j.get("space").asText(), name);
      assertEquals(1.0, j.get("scalarOpacityUnitDistance").doubleValue(), 0, name + ": vtkVolumeProperty's default, 1 mm");
      assertFalse(j.has("unitDistance"), name);
      assertEquals("1".equals(e.getAttribute("shade")), j.get("shade").booleanValue(), name + ": shade");
      assertTrue(List.of("0", "1").contains(e.getAttribute("shade")), s);
      for (String k : List.of("ambient", "diffuse", "specular", "specularPower")) {
        assertEquals(Double.parseDouble(e.getAttribute(k)), j.get("shading").get(k).doubleValue(), 0, name + ": " + k);
      }
      assertEquals(4, j.get("shading").size(), name + ": shading holds the four coefficients");

      List<double[]> gradient = nodes(e.getAttribute("gradientOpacity"), 2, s + " gradientOpacity");
      JsonNode g = j.get("gradientOpacity");
      assertEquals(gradient.size(), g.size(), name + ": gradient opacity points");
      for (int i = 0; i < gradient.size(); i++) {
        assertEquals(gradient.get(i)[0], g.get(i).get("magnitude").doubleValue(), 0, name + ": gradientOpacity[" + i + "]");
        assertEquals(gradient.get(i)[1], g.get(i).get("opacity").doubleValue(), 0, name + ": gradientOpacity[" + i + "]");
      }

      List<double[]> color = nodes(e.getAttribute("colorTransfer"), 4, s + " colorTransfer");
      List<double[]> opacity = nodes(e.getAttribute("scalarOpacity"), 2, s + " scalarOpacity");
      JsonNode pts = j.get("points");
      TreeSet<Double> xs = new TreeSet<>();
      color.forEach(r -> xs.add(r[0]));
      opacity.forEach(r -> xs.add(r[0]));
      TreeSet<Double> values = new TreeSet<>();
      pts.forEach(p -> values.add(p.get("value").doubleValue()));
      assertEquals(xs, values, name + ": the points lie at the colour and opacity nodes, no others");
      int i = 0;
      for (double x : xs) {
        List<double[]> c = at(color, x);
        List<double[]> o = at(opacity, x);
        int k = Math.max(c.size(), o.size());
        for (int n = 0; n < k; n++, i++) {
          JsonNode p = pts.get(i);
          String where = name + ": points[" + i + "] at " + x;
          assertEquals(x, p.get("value").doubleValue(), 0, where);
          double[] rgb = c.isEmpty() ? slicerAt(color, x) : java.util.Arrays.copyOfRange(c.get(Math.min(n, c.size() - 1)), 1, 4);
          double a = o.isEmpty() ? slicerAt(opacity, x)[0] : o.get(Math.min(n, o.size() - 1))[1];
          double tol = c.isEmpty() ? 1e-12 : 0;
          for (int ch = 0; ch < 3; ch++) {
            assertEquals(rgb[ch], p.get("color").get(ch).doubleValue(), tol, where + ": colour " + ch);
          }
          assertEquals(a, p.get("opacity").doubleValue(), o.isEmpty() ? 1e-12 : 0, where + ": opacity");
          checked++;
        }
      }
      assertEquals(i, pts.size(), name + ": as many points as nodes at each value");
    }
    assertTrue(checked >= 150, "points checked: " + checked);
  }

  @Test
  void eachPresetLoadsAndEvaluatesAsSlicersFunctions() throws Exception {
    for (Element e : slicerPresets()) {
      String s = e.getAttribute("name");
      String name = s.toLowerCase(java.util.Locale.ROOT);
      TransferFunction tf = TransferPresets.get(name);
      tf.validate(name);
      assertEquals("1".equals(e.getAttribute("shade")), tf.shade, name);
      assertEquals(Double.parseDouble(e.getAttribute("ambient")), tf.shading.ambient, 0, name);
      assertEquals(Double.parseDouble(e.getAttribute("diffuse")), tf.shading.diffuse, 0, name);
      assertEquals(Double.parseDouble(e.getAttribute("specular")), tf.shading.specular, 0, name);
      assertEquals(Double.parseDouble(e.getAttribute("specularPower")), tf.shading.specularPower, 0, name);
      List<double[]> gradient = nodes(e.getAttribute("gradientOpacity"), 2, s);
      List<TransferFunction.GradientPoint> g = tf.gradientOpacity;
      assertEquals(gradient.size(), g.size(), name);
      for (int i = 0; i < g.size(); i++) {
        assertEquals(gradient.get(i)[0], g.get(i).magnitude, 0, name);
        assertEquals(gradient.get(i)[1], g.get(i).opacity, 0, name);
      }
      List<double[]> color = nodes(e.getAttribute("colorTransfer"), 4, s);
      List<double[]> opacity = nodes(e.getAttribute("scalarOpacity"), 2, s);
      TreeSet<Double> xs = new TreeSet<>();
      color.forEach(r -> xs.add(r[0]));
      opacity.forEach(r -> xs.add(r[0]));
      List<Double> probes = new ArrayList<>(List.of(xs.first() - 100, xs.last() + 100));
      Double prev = null;
      for (double x : xs) {
        probes.add(x);
        if (prev != null) {
          probes.add(prev + 0.25 * (x - prev));
          probes.add(0.5 * (prev + x));
        }
        prev = x;
      }
      double[][] pts = tf.resolve(-1e4, 1e4);
      double[] rgba = new double[4];
      for (double x : probes) {
        TransferFunction.evaluate(pts, x, rgba);
        double[] c = slicerAt(color, x);
        for (int ch = 0; ch < 3; ch++) {
          assertEquals(c[ch], rgba[ch], 1e-9, name + " at " + x + ": colour " + ch);
        }
        assertEquals(slicerAt(opacity, x)[0], rgba[3], 1e-9, name + " at " + x + ": opacity");
      }
      // one world unit: at spacing 0.5 a step of one voxel is half a unit distance, at spacing 2 two
      assertEquals(0.5, tf.opacityRatio(1, 0.5), 0, name);
      assertEquals(2, tf.opacityRatio(1, 2), 0, name);
    }
  }
}
