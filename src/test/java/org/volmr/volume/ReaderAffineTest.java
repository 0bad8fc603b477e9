package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;

import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * The patient's orientation (RAS) each LPS reader records: DICOM, MetaImage and VTK images, x and y
 * negated (NIfTI and NRRD: PatientViewTest).
 */
class ReaderAffineTest {
  @TempDir
  Path dir;

  static Affine affine(Path f) throws Exception {
    try (VolumeSource s = VolumeSources.open(f, null, null, null, null)) {
      return s.affine();
    }
  }

  @Test
  void dicomOblique() throws Exception {
    double c = Math.cos(Math.toRadians(30));
    double s = Math.sin(Math.toRadians(30));
    Path f = dir.resolve("a.dcm");
    new DicomTestWriter().str(0x00080060, "CS", "CT").str(0x0020000E, "UI", "1.2.826.0.1.3680043.2.7")
        .str(0x00180088, "DS", "2").str(0x00200032, "DS", "10\\-20\\30")
        .str(0x00200037, "DS", c + "\\" + s + "\\0\\" + -s + "\\" + c + "\\0")
        .us(0x00280002, 1).str(0x00280004, "CS", "MONOCHROME2").str(0x00280008, "IS", "3").us(0x00280010, 2)
        .us(0x00280011, 2).str(0x00280030, "DS", "1\\1").us(0x00280100, 16).us(0x00280101, 16).us(0x00280102, 15)
        .us(0x00280103, 0).pixels16(new short[12]).write(f, "1.2.840.10008.1.2.1");
    Affine a = affine(f);
    assertArrayEquals(new double[] {-c, -s, 0}, a.directions[0], 1e-9, "row direction, LPS x and y negated");
    assertArrayEquals(new double[] {s, -c, 0}, a.directions[1], 1e-9);
    assertArrayEquals(new double[] {0, 0, 1}, a.directions[2], 1e-9);
    assertArrayEquals(new double[] {-10, 20, 30}, a.origin, 1e-9);
    assertEquals("LPS, oblique 30 degrees", a.describe());
  }

  @Test
  void metaImageTransformMatrixIsLps() throws Exception {
    Path f = dir.resolve("o.mha");
    byte[] h = ("ObjectType = Image\nNDims = 3\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = 10 20 30\n"
        + "DimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n").getBytes(StandardCharsets.US_ASCII);
    byte[] all = java.util.Arrays.copyOf(h, h.length + 8);
    Files.write(f, all);
    Affine a = affine(f);
    assertArrayEquals(new double[][] {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}, a.directions);
    assertArrayEquals(new double[] {-10, -20, 30}, a.origin);
    assertEquals("PRS", a.describe());
    Path plain = dir.resolve("p.mha");
    Files.write(plain, java.util.Arrays.copyOf(("ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
        + "ElementDataFile = LOCAL\n").getBytes(StandardCharsets.US_ASCII), 93 + 8));
    assertEquals("LPS", affine(plain).describe(), "no matrix: ITK's identity, in LPS");
  }

  @Test
  void vtiDirectionIsLps() throws Exception {
    Path f = dir.resolve("a.vti");
    Files.writeString(f, "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 1 0 1 0 1\" Origin=\"1 2 3\" Spacing=\"1 1 1\""
        + " Direction=\"0 -1 0 1 0 0 0 0 1\"><Piece Extent=\"0 1 0 1 0 1\"><PointData>"
        + "<DataArray type=\"UInt8\" Name=\"s\" format=\"ascii\">0 1 2 3 4 5 6 7</DataArray></PointData></Piece>"
        + "</ImageData></VTKFile>");
    Affine a = affine(f);
    assertArrayEquals(new double[][] {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}, a.directions, "the matrix's columns, x and y negated");
    assertArrayEquals(new double[] {-1, -2, 3}, a.origin);
  }
}
