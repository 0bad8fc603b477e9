package org.volmr.cli;

import java.io.IOException;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.Locale;
import org.volmr.store.BrickImporter;
import org.volmr.volume.DType;
import org.volmr.volume.FourDSource;
import org.volmr.volume.ImageStackReader;
import org.volmr.volume.NiftiReader;
import org.volmr.volume.NrrdReader;
import org.volmr.volume.RawReader;
import org.volmr.volume.VolumeSource;
import org.volmr.volume.VolumeSources;

/**
 * What {@code volmr import} reads as the timesteps of a series: several volume files (given, or a
 * quoted glob), in natural order of their paths ({@code t9} before {@code t10}), one timestep each;
 * or one 4-D NIfTI or NRRD file, its timesteps in the file's order. Opens a 4-D file's one at a time, files
 * several at once where the importer asks.
 */
final class SeriesInputs implements BrickImporter.Timesteps, AutoCloseable {
  private final List<Path> files;
  /** The one 4-D file, or null. */
  private final Path fourD;
  private final int count;
  private final int[] rawDims;
  private final DType rawDtype;
  private final double[] rawSpacing;
  private final boolean bigEndian;
  private FourDSource open4d;

  private SeriesInputs(List<Path> files, Path fourD, int count, int[] rawDims, DType rawDtype, double[] rawSpacing,
      boolean bigEndian) {
    this.files = files;
    this.fourD = fourD;
    this.count = count;
    this.rawDims = rawDims;
    this.rawDtype = rawDtype;
    this.rawSpacing = rawSpacing;
    this.bigEndian = bigEndian;
  }

  /** Whether a file name is of a volume format with a header (read as one timestep, or as a 4-D file's timesteps). */
  static boolean isVolumeFile(String name) {
    String n = name.toLowerCase(Locale.ROOT);
    return n.endsWith(".nrrd") || n.endsWith(".nhdr") || n.endsWith(".nii") || n.endsWith(".nii.gz") || n.endsWith(".mha")
        || n.endsWith(".mhd") || n.endsWith(".vti");
  }

  private static boolean isFourDFormat(String name) {
    String n = name.toLowerCase(Locale.ROOT);
    return n.endsWith(".nrrd") || n.endsWith(".nhdr") || n.endsWith(".nii") || n.endsWith(".nii.gz");
  }

  /**
   * The series the inputs form, or null where they are one volume (or an image stack, or DICOM):
   * several files none of which is a slice image; a glob matching volume files (or, given the raw
   * dims and type, files none of which is a slice image); one 4-D file.
   */
  static SeriesInputs of(Path file, List<Path> more, int[] rawDims, DType rawDtype, double[] rawSpacing, boolean bigEndian)
      throws IOException {
    List<Path> all = new ArrayList<>();
    if (more.isEmpty() && ImageStackReader.isStack(file) && !java.nio.file.Files.isDirectory(file)) {
      List<Path> matched = ImageStackReader.slices(file);
      boolean volumes = matched.stream().allMatch(p -> isVolumeFile(String.valueOf(p.getFileName())));
      boolean raw = rawDims != null && rawDtype != null
          && matched.stream().noneMatch(p -> VolumeSources.isImage(String.valueOf(p.getFileName()).toLowerCase(Locale.ROOT)));
      if (!volumes && !raw) {
        return null; // an image stack, read as before
      }
      all.addAll(matched);
    } else if (!more.isEmpty()) {
      all.add(file);
      all.addAll(more);
      if (all.stream().anyMatch(p -> VolumeSources.isImage(String.valueOf(p.getFileName()).toLowerCase(Locale.ROOT))
          || java.nio.file.Files.isDirectory(p))) {
        return null; // image stack slices, or DICOM files and folders
      }
    } else if (isFourDFormat(String.valueOf(file.getFileName()))) {
      try (FourDSource f = open4d(file)) {
        if (f.count() == 1) {
          return null;
        }
        return new SeriesInputs(null, file, f.count(), null, null, null, false);
      }
    } else {
      return null;
    }
    if (all.size() == 1) {
      return null;
    }
    all.sort(java.util.Comparator.comparing(Path::toString, ImageStackReader.NATURAL_ORDER));
    for (int i = 1; i < all.size(); i++) {
      if (all.get(i).equals(all.get(i - 1))) {
        throw new IllegalArgumentException(all.get(i) + ": given twice; each timestep of a series is one file");
      }
    }
    if (all.size() > org.volmr.volume.VolumeMeta.MAX_TIMESTEPS) {
      throw new IllegalArgumentException(all.size() + " files: a series holds at most " + org.volmr.volume.VolumeMeta.MAX_TIMESTEPS
          + " timesteps");
    }
    return new SeriesInputs(all, null, all.size(), rawDims, rawDtype, rawSpacing, bigEndian);
  }

  private static FourDSource open4d(Path file) throws IOException {
    String n = String.valueOf(file.getFileName()).toLowerCase(Locale.ROOT);
    return n.endsWith(".nrrd") || n.endsWith(".nhdr") ? NrrdReader.openTimesteps(file) : NiftiReader.openTimesteps(file);
  }

  @Override
  public int count() {
    return count;
  }

  /** What the series is read from, for messages: the 4-D file, or the first and last file. */
  String describe() {
    return fourD != null ? fourD + " (" + count + " timesteps)" : count + " files, " + files.get(0) + " to "
        + files.get(files.size() - 1);
  }

  /** The inputs read again from the start (a first pass, then the import). */
  SeriesInputs again() throws IOException {
    close();
    return this;
  }

  /** Files are read each on its own (several at once); a 4-D file's timesteps follow each other in one stream. */
  @Override
  public boolean independent() {
    return fourD == null;
  }

  @Override
  public VolumeSource open(int t) throws IOException {
    if (fourD != null) {
      if (t == 0) {
        close();
        open4d = open4d(fourD);
        if (open4d.count() != count) {
          throw new IOException(fourD + ": changed while it was read (" + open4d.count() + " timesteps, " + count + " before)");
        }
      }
      return open4d.next();
    }
    Path f = files.get(t);
    String n = String.valueOf(f.getFileName());
    if (!isVolumeFile(n) && rawDims != null && rawDtype != null) {
      return RawReader.open(f, rawDims, rawDtype, rawSpacing == null ? new double[] {1, 1, 1} : rawSpacing, bigEndian);
    }
    if (isVolumeFile(n) && (rawDims != null || rawDtype != null)) {
      throw new IllegalArgumentException(f + ": --dims and --dtype apply to raw volumes only; this file's header gives its "
          + "size and type");
    }
    return VolumeSources.open(f, null, null, null);
  }

  @Override
  public void close() throws IOException {
    if (open4d != null) {
      FourDSource f = open4d;
      open4d = null;
      f.close();
    }
  }
}
