package org.volmr.scene;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.ArrayList;
import java.util.List;
import org.junit.jupiter.api.Test;

/** The built-in transfer functions: each loads and is valid, units are explicit, CT presets in Hounsfield units. */
class TransferPresetsTest {
  @Test
  void everyPresetLoadsWithItsDeclaredUnitsAndSource() {
    List<String> names = new ArrayList<>();
    for (TransferPresets.Preset p : TransferPresets.all()) {
      names.add(p.name);
      TransferFunction tf = TransferPresets.get(p.name);
      tf.validate(p.name);
      assertTrue(List.of("Hounsfield", "value", "FA", "normalized").contains(p.units), p.name + ": units " + p.units);
      assertEquals("normalized".equals(p.units) ? "normalized" : "value", tf.space, p.name + ": space matches the declared units");
      assertEquals(p.name.startsWith("ct-"), "Hounsfield".equals(p.units), p.name + ": CT presets in Hounsfield units");
      assertEquals(p.name.startsWith("mri-"), "normalized".equals(p.units), p.name + ": the mri-* presets normalized");
      assertTrue(p.source.startsWith("Slicer "), p.name + ": " + p.source);
      assertFalse(p.description.isBlank(), p.name);
      if ("normalized".equals(tf.space)) {
        for (TransferFunction.Point q : tf.points) {
          assertTrue(q.value >= 0 && q.value <= 1, p.name + ": normalized value " + q.value + " outside 0..1");
        }
      }
    }
    assertTrue(names.containsAll(List.of("ct-bone", "ct-soft-tissue", "ct-lung", "mri-brain", "mri-angio", "mri-default")),
        names.toString());
    assertEquals(names.size(), names.stream().distinct().count(), "names are unique");
    assertEquals(28, names.size(), "Slicer's 25 and the three mri-*");
  }

  @Test
  void theIndexListsExactlyThePresetResources() throws Exception {
    java.net.URL dir = TransferPresets.class.getResource("/org/volmr/scene/presets/");
    java.util.Set<String> files = new java.util.TreeSet<>();
    try (java.util.stream.Stream<java.nio.file.Path> l = java.nio.file.Files.list(java.nio.file.Path.of(dir.toURI()))) {
      l.map(f -> f.getFileName().toString()).filter(f -> !f.equals("index.json")).forEach(files::add);
    }
    java.util.Set<String> listed = new java.util.TreeSet<>();
    TransferPresets.all().forEach(p -> listed.add(p.name + ".json"));
    assertEquals(files, listed, "index.json names every preset resource and no other");
  }

  @Test
  void theMriPresetsStayUnlitScalarFunctionsInVoxelUnitDistances() {
    for (String n : List.of("mri-brain", "mri-default", "mri-angio")) {
      TransferFunction tf = TransferPresets.get(n);
      assertEquals(null, tf.shade, n);
      assertEquals(null, tf.shading, n);
      assertEquals(null, tf.gradientOpacity, n);
      assertEquals(null, tf.scalarOpacityUnitDistance, n);
      assertEquals(1.0, tf.unitDistance, n);
      assertFalse(TransferPresets.shades(n), n);
    }
    assertTrue(TransferPresets.shades("ct-bone"));
    assertFalse(TransferPresets.shades("ct-soft-tissue"), "Slicer's CT-Soft-Tissue has shade 0");
  }

  @Test
  void ctBoneMakesBoneOpaqueAndAirTransparent() {
    double[][] pts = TransferPresets.get("ct-bone").resolve(-1024, 3071);
    double[] rgba = new double[4];
    TransferFunction.evaluate(pts, -1000, rgba);
    assertEquals(0, rgba[3], 0, "air (-1000 HU) is transparent");
    TransferFunction.evaluate(pts, 0, rgba);
    assertTrue(rgba[3] < 0.02, "water (0 HU) nearly transparent: " + rgba[3]);
    TransferFunction.evaluate(pts, 1000, rgba);
    assertTrue(rgba[3] > 0.7, "cortical bone (1000 HU) opaque: " + rgba[3]);
    // Slicer's CT-Bone control point at 641.385 HU, opacity 0.715686, colour (0.905882, 0.815686, 0.552941)
    TransferFunction.evaluate(pts, 641.385, rgba);
    assertEquals(0.715686, rgba[3], 1e-9);
    assertEquals(0.905882, rgba[0], 1e-9);
    // value units: the volume's range does not move a CT preset
    double[][] other = TransferPresets.get("ct-bone").resolve(0, 1);
    TransferFunction.evaluate(other, 1000, rgba);
    assertTrue(rgba[3] > 0.7);
  }

  @Test
  void ctLungShowsOnlyLungParenchyma() {
    double[][] pts = TransferPresets.get("ct-lung").resolve(-1024, 3071);
    double[] rgba = new double[4];
    TransferFunction.evaluate(pts, -500, rgba);
    assertEquals(0.15, rgba[3], 1e-9, "lung (-500 HU)");
    TransferFunction.evaluate(pts, -1000, rgba);
    assertEquals(0, rgba[3], 0, "air");
    TransferFunction.evaluate(pts, 40, rgba);
    assertEquals(0, rgba[3], 0, "soft tissue");
  }

  @Test
  void mriPresetsFollowTheVolumesValueRange() {
    double[] rgba = new double[4];
    double[][] a = TransferPresets.get("mri-angio").resolve(0, 255);
    double[][] b = TransferPresets.get("mri-angio").resolve(0, 1000);
    TransferFunction.evaluate(a, 200.873, rgba);
    assertEquals(0.732143, rgba[3], 1e-5, "Slicer's MR-Angio point at 200.873 on an 8-bit range");
    TransferFunction.evaluate(b, 200.873 / 255 * 1000, rgba);
    assertEquals(0.732143, rgba[3], 1e-5, "the same fraction of a larger range");
    TransferFunction.evaluate(a, 100, rgba);
    assertEquals(0, rgba[3], 0, "dark tissue transparent");
  }

  @Test
  void unknownNameListsThePresets() {
    assertFalse(TransferPresets.exists("ct-bonez"));
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> TransferPresets.get("ct-bonez"));
    assertTrue(e.getMessage().contains("'ct-bonez'") && e.getMessage().contains("ct-bone, ct-bones, ct-cardiac"), e.getMessage());
  }
}
