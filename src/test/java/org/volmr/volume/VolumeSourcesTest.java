package org.volmr.volume;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

class VolumeSourcesTest {
  @TempDir
  Path dir;

  @Test
  void dispatchesByExtension() throws IOException {
    Path nrrd = dir.resolve("a.NRRD");
    NrrdWriter.write(nrrd, new int[] {2, 1, 1}, new double[] {1, 1, 1}, DType.INT16, false,
        (z, dst) -> DType.INT16.put(dst, 1, -4));
    // raw parameters are ignored for formats with a header
    try (VolumeSource src = VolumeSources.open(nrrd, new int[] {9, 9, 9}, DType.UINT8, null)) {
      assertSame(DType.INT16, src.dtype());
      assertArrayEquals(new int[] {2, 1, 1}, src.dims());
    }
    Path raw = dir.resolve("a.bin");
    Files.write(raw, new byte[] {1, 2, 3, 4, 5, 6});
    try (VolumeSource src = VolumeSources.open(raw, new int[] {3, 2, 1}, DType.UINT8, new double[] {1, 2, 3})) {
      assertArrayEquals(new double[] {1, 2, 3}, src.spacing());
      assertArrayEquals(new byte[] {1, 2, 3, 4, 5, 6}, VolumeFiles.readAll(src));
    }
    Path nii = dir.resolve("b.nii.gz");
    Files.write(nii, new byte[] {1, 2, 3});
    IOException e = assertThrows(IOException.class, () -> VolumeSources.open(nii, null, null, null));
    assertTrue(e.getMessage().startsWith(nii.toString()), e.getMessage());
    assertTrue(e.getMessage().contains("NIfTI"), e.getMessage());
  }

  @Test
  void unknownFormatWithoutRawParametersSaysWhatIsNeeded() throws IOException {
    Path raw = dir.resolve("c.dat");
    Files.write(raw, new byte[8]);
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> VolumeSources.open(raw, null, null, null));
    assertTrue(e.getMessage().startsWith(raw.toString()), e.getMessage());
    assertTrue(e.getMessage().contains(".nrrd") && e.getMessage().contains(".nii.gz")
        && e.getMessage().contains("--dims") && e.getMessage().contains("--dtype"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class,
        () -> VolumeSources.open(raw, new int[] {2, 2, 2}, null, null));
    assertTrue(e.getMessage().contains("--dtype is missing"), e.getMessage());
  }
}
