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
  void everyPresetLoadsWithItsDeclaredUnitsAndADescriptionNamingItsSource() {
    List<String> names = new ArrayList<>();
    for (TransferPresets.Preset p : TransferPresets.all()) {
      names.add(p.name);
      TransferFunction tf = TransferPresets.get(p.name);
      tf.validate(p.name);
      String want = "Hounsfield".equals(p.units) ? "value" : "normalized";
      assertTrue("Hounsfield".equals(p.units) || "normalized".equals(p.units), p.name + ": units " + p.units);
      assertEquals(want, tf.space, p.name + ": space matches the declared units");
      assertEquals(p.name.startsWith("ct-"), "value".equals(tf.space), p.name + ": CT in Hounsfield units, MRI normalized");
      assertTrue(p.description.contains("Slicer") && p.description.contains("presets.xml"), p.name + ": " + p.description);
      if ("normalized".equals(tf.space)) {
        for (TransferFunction.Point q : tf.points) {
          assertTrue(q.value >= 0 && q.value <= 1, p.name + ": normalized value " + q.value + " outside 0..1");
        }
      }
    }
    assertTrue(names.containsAll(List.of("ct-bone", "ct-soft-tissue", "ct-lung", "mri-brain", "mri-angio")), names.toString());
    assertEquals(names.size(), names.stream().distinct().count(), "names are unique");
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
    assertFalse(TransferPresets.exists("ct-bones"));
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> TransferPresets.get("ct-bones"));
    assertTrue(e.getMessage().contains("'ct-bones'") && e.getMessage().contains("ct-bone, ct-soft-tissue"), e.getMessage());
  }
}
