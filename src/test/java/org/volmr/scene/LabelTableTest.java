package org.volmr.scene;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayInputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.Test;

/** Label tables: the JSON form read strictly, mricron's .lut/.txt pair on the real AAL files, and the mixing rule. */
class LabelTableTest {
  static final Path AAL_LUT = Paths.get("/usr/share/mricron/templates/aal.nii.lut");
  static final Path AAL_TXT = Paths.get("/usr/share/mricron/templates/aal.nii.txt");

  static LabelTable json(String s) throws Exception {
    return LabelTable.readJson(new ByteArrayInputStream(s.getBytes(StandardCharsets.UTF_8)), "t.json");
  }

  static String fault(String s) {
    return assertThrows(IllegalArgumentException.class, () -> json(s)).getMessage();
  }

  @Test
  void jsonTableReadWithDefaultsAndPacked() throws Exception {
    LabelTable t = json("{\"labels\": [{\"label\": 3, \"name\": \"x\", \"color\": [1, 0.5, 0], \"opacity\": 0.25},"
        + " {\"label\": 1, \"color\": [0, 0, 1], \"visible\": false}]}");
    assertEquals(2, t.labels.size());
    assertEquals(1.0, t.labels.get(1).opacity);
    assertTrue(t.labels.get(0).visible);
    float[] p = t.packed();
    assertEquals(16, p.length);
    assertArrayEquals(new float[] {0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, -1, 1, 0.5f, 0, 0.25f}, p);
    // the rule: visible label colour x TF opacity x label opacity; hidden transparent; unlisted: the TF
    double[] rgba = {0.2, 0.3, 0.4, 0.8};
    LabelTable.apply(p, 3, rgba);
    assertArrayEquals(new double[] {1, 0.5, 0, 0.8 * 0.25f}, rgba, 1e-9);
    rgba = new double[] {0.2, 0.3, 0.4, 0.8};
    LabelTable.apply(p, 1, rgba);
    assertEquals(0, rgba[3]);
    for (int unlisted : new int[] {0, 2, 4, 60000}) {
      rgba = new double[] {0.2, 0.3, 0.4, 0.8};
      LabelTable.apply(p, unlisted, rgba);
      assertArrayEquals(new double[] {0.2, 0.3, 0.4, 0.8}, rgba, 0);
    }
  }

  @Test
  void jsonFaultsNameTheEntryAndField() {
    assertTrue(fault("{\"labels\": []}").contains("labels must hold at least one"));
    assertTrue(fault("{\"labels\": [{\"label\": 70000, \"color\": [0, 0, 0]}]}").contains("labels[0].label must be an integer 0..65535"));
    assertTrue(fault("{\"labels\": [{\"label\": 2, \"color\": [0, 0]}]}").contains("labels[0].color must be [r, g, b]"));
    assertTrue(fault("{\"labels\": [{\"label\": 2, \"color\": [0, 0, 2]}]}").contains("components must lie in [0, 1]"));
    assertTrue(fault("{\"labels\": [{\"label\": 2, \"color\": [0, 0, 0], \"opacity\": -1}]}").contains("labels[0].opacity"));
    assertTrue(fault("{\"labels\": [{\"label\": 2, \"color\": [0, 0, 0]}, {\"label\": 2, \"color\": [0, 0, 0]}]}")
        .contains("labels[1].label 2 is given twice"));
    String unknown = fault("{\"labels\": [{\"label\": 2, \"colour\": [0, 0, 0]}]}");
    assertTrue(unknown.startsWith("t.json"), unknown);
    assertTrue(unknown.contains("colour"), unknown);
    assertTrue(fault("{\"labels\": [{\"label\": 2.5, \"color\": [0, 0, 0]}]}").startsWith("t.json"));
  }

  @Test
  void mricronPairOnTheRealAalFiles() throws Exception {
    Assumptions.assumeTrue(Files.isReadable(AAL_LUT) && Files.isReadable(AAL_TXT),
        AAL_LUT + " not installed (Debian package mricron-data; scripts/setup --test installs it)");
    byte[] lut = Files.readAllBytes(AAL_LUT);
    LabelTable t = LabelTable.mricron(lut, AAL_LUT.toString(), Files.readAllBytes(AAL_TXT), AAL_TXT.toString());
    // aal.nii.txt names labels 1..116; label 0 is the hidden background
    assertEquals(117, t.labels.size());
    assertEquals(0, t.labels.get(0).label);
    assertFalse(t.labels.get(0).visible);
    assertEquals("Precentral_L", t.labels.get(1).name);
    assertEquals("Vermis_10", t.labels.get(116).name);
    assertEquals(116, t.labels.get(116).label);
    // the .lut is planar: reds, greens, blues of labels 0..255
    for (LabelTable.Entry e : t.labels) {
      assertArrayEquals(new double[] {(lut[e.label] & 0xff) / 255.0, (lut[256 + e.label] & 0xff) / 255.0,
          (lut[512 + e.label] & 0xff) / 255.0}, e.color, 0);
    }
    assertArrayEquals(new double[] {204 / 255.0, 204 / 255.0, 204 / 255.0}, t.labels.get(1).color, 0);
    // the .lut alone: labels 1..255
    assertEquals(256, LabelTable.mricron(lut, "x.lut", null, null).labels.size());
  }

  @Test
  void mricronFaultsNameTheFileAndLine() {
    byte[] lut = new byte[768];
    assertTrue(assertThrows(IllegalArgumentException.class, () -> LabelTable.mricron(new byte[700], "a.lut", null, null))
        .getMessage().startsWith("a.lut: is 700 bytes, expected mricron's colour table of 768"));
    String m = assertThrows(IllegalArgumentException.class, () -> LabelTable.mricron(lut, "a.lut",
        "1 One\r\n\r\nx Two\r\n".getBytes(StandardCharsets.US_ASCII), "a.txt")).getMessage();
    assertTrue(m.startsWith("a.txt: line 3 starts with 'x'"), m);
    m = assertThrows(IllegalArgumentException.class, () -> LabelTable.mricron(lut, "a.lut",
        "1 One\n300 Big\n".getBytes(StandardCharsets.US_ASCII), "a.txt")).getMessage();
    assertTrue(m.contains("line 2: label 300 lies outside the colour table's 0..255"), m);
    m = assertThrows(IllegalArgumentException.class, () -> LabelTable.mricron(lut, "a.lut",
        "1 One\n1\tAgain\n".getBytes(StandardCharsets.US_ASCII), "a.txt")).getMessage();
    assertTrue(m.contains("line 2: label 1 is named twice"), m);
    // tabs and a third column, as JHU's and AAL's files have
    LabelTable t = LabelTable.mricron(lut, "a.lut", "0\tUnclassified\r\n5\tFive 2001\r\n".getBytes(StandardCharsets.US_ASCII),
        "a.txt");
    assertEquals(2, t.labels.size());
    assertEquals("Five", t.labels.get(1).name);
    assertEquals("Unclassified", t.labels.get(0).name);
  }
}
