package org.volmr.volume;

import java.io.IOException;
import java.nio.file.Path;
import java.util.Locale;

/** Opens a source volume of any understood format, chosen by the file name. */
public final class VolumeSources {
  private VolumeSources() {}

  /**
   * Opens {@code file}: {@code .nrrd} and {@code .nhdr} as NRRD, {@code .nii} and {@code .nii.gz}
   * as NIfTI-1, {@code .mha} and {@code .mhd} as MetaImage, {@code .vti} as a VTK XML image
   * (case-insensitive); DICOM ({@link DicomSeries#isDicom}: a DICOMDIR, a DICOM file or a
   * folder holding DICOM files) as the one series it holds; a folder, a glob ({@code slices/*.tif}) or one {@code .png},
   * {@code .tif} or {@code .tiff} file as an image stack ({@link ImageStackReader}, spacing
   * {@code rawSpacing}); any other name as a headerless little-endian raw volume, which needs
   * {@code rawDims} and {@code rawDtype}. The raw dims and dtype are not used for the other formats,
   * whose headers say the same ({@code volmr import} refuses them there).
   *
   * @param rawDims voxel counts x, y, z of a raw volume, or {@code null}
   * @param rawDtype voxel type of a raw volume, or {@code null}
   * @param rawSpacing spacing x, y, z of a raw volume, or {@code null} for 1, 1, 1
   * @throws IllegalArgumentException naming the file when it is not NRRD or NIfTI and the raw
   *     dims or dtype are missing
   * @throws IOException (mostly {@link VolumeFormatException}) when the file cannot be read as
   *     its format
   */
  public static VolumeSource open(Path file, int[] rawDims, DType rawDtype, double[] rawSpacing)
      throws IOException {
    return open(file, rawDims, rawDtype, rawSpacing, null);
  }

  /**
   * As {@link #open(Path, int[], DType, double[])}, also {@code .mha} and {@code .mhd} as MetaImage
   * and {@code .vti} as a VTK XML image, whose point-data array {@code array} is read ({@code null}:
   * the only one).
   */
  public static VolumeSource open(Path file, int[] rawDims, DType rawDtype, double[] rawSpacing, String array)
      throws IOException {
    Path fileName = file.getFileName();
    String n = fileName == null ? "" : fileName.toString().toLowerCase(Locale.ROOT);
    if (n.endsWith(".nrrd") || n.endsWith(".nhdr")) {
      return NrrdReader.open(file);
    }
    if (n.endsWith(".nii") || n.endsWith(".nii.gz")) {
      return NiftiReader.open(file);
    }
    if (n.endsWith(".mha") || n.endsWith(".mhd")) {
      return MetaImageReader.open(file);
    }
    if (n.endsWith(".vti")) {
      return VtiReader.open(file, array);
    }
    if (DicomSeries.isDicom(file)) {
      return DicomSeries.open(java.util.List.of(file), null);
    }
    if (ImageStackReader.isStack(file)) {
      return ImageStackReader.open(file, rawSpacing);
    }
    if (isImage(n)) {
      return ImageStackReader.open(file.toString(), java.util.List.of(file), rawSpacing);
    }
    if (rawDims == null || rawDtype == null) {
      throw new IllegalArgumentException(file + ": not a recognised volume format (.nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd, .vti, a folder or glob of PNG/TIFF slices);"
          + " reading it as headerless raw needs --dims X,Y,Z and --dtype"
          + (rawDims == null && rawDtype == null ? "" : rawDims == null ? " (--dims is missing)"
              : " (--dtype is missing)"));
    }
    return RawReader.open(file, rawDims, rawDtype, rawSpacing, false);
  }

  /** Whether a (lower-case) file name is a slice image: {@code .png}, {@code .tif}, {@code .tiff}. */
  public static boolean isImage(String lowerCaseName) {
    return lowerCaseName.endsWith(".png") || lowerCaseName.endsWith(".tif") || lowerCaseName.endsWith(".tiff");
  }
}
