package org.volmr.volume;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Comparator;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.stream.Stream;

/**
 * Opens a DICOM CT or MR series as a volume, as Slicer's and ITK's readers do: files are found
 * recursively (or through a DICOMDIR's records) and grouped by SeriesInstanceUID; where several
 * series are found, none is imported until one is picked by number or UID. Slices (the files of a
 * series, and each frame of a multi-frame file, placed by its per-frame functional groups or a
 * GridFrameOffsetVector) are ordered by the projection of ImagePositionPatient on the slice normal,
 * the cross product of ImageOrientationPatient's row and column directions, never by file name
 * or InstanceNumber; the slice spacing comes from those positions, the in-plane spacing from
 * PixelSpacing. Slices whose gaps differ by more than {@link #GAP_TOLERANCE_MM} mm or
 * {@link #GAP_TOLERANCE} of the gap, whichever is larger, are refused (a missing slice, variable
 * spacing), and so are slices offset across the normal by more than {@link #TILT_TOLERANCE} of
 * their gap (gantry tilt, about 0.57 degrees). Values are RescaleSlope x stored + RescaleIntercept
 * (MONOCHROME1 inverted first): the stored type where no slice rescales, int16 where every value
 * is an integer in its range (Hounsfield units of a CT), float32 otherwise. Colour images and
 * objects without pixel data (structured reports, waveforms, presentation states, plans) are
 * skipped and counted.
 */
public final class DicomSeries {
  /** Gaps may differ from the median gap by this many millimetres (Slicer's scalar-volume epsilon)... */
  public static final double GAP_TOLERANCE_MM = 0.01;
  /** ...or by this fraction of it, whichever is larger (positions are decimal strings of a few digits). */
  public static final double GAP_TOLERANCE = 0.01;
  /** The offset between neighbouring slices may leave the normal by this fraction of the gap (the sine of the angle). */
  public static final double TILT_TOLERANCE = 0.01;

  static final int SOP_CLASS = 0x00080016;
  static final int MODALITY = 0x00080060;
  static final int SERIES_DESCRIPTION = 0x0008103E;
  static final int SERIES_UID = 0x0020000E;
  static final int SERIES_NUMBER = 0x00200011;
  static final int POSITION = 0x00200032;
  static final int ORIENTATION = 0x00200037;
  static final int PIXEL_SPACING = 0x00280030;
  static final int SLICE_THICKNESS = 0x00180050;
  static final int SPACING_BETWEEN_SLICES = 0x00180088;
  static final int SAMPLES = 0x00280002;
  static final int PHOTOMETRIC = 0x00280004;
  static final int FRAMES = 0x00280008;
  static final int ROWS = 0x00280010;
  static final int COLUMNS = 0x00280011;
  static final int BITS_ALLOCATED = 0x00280100;
  static final int BITS_STORED = 0x00280101;
  static final int HIGH_BIT = 0x00280102;
  static final int PIXEL_REPRESENTATION = 0x00280103;
  static final int INTERCEPT = 0x00281052;
  static final int SLOPE = 0x00281053;
  static final int GRID_FRAME_OFFSETS = 0x3004000C;
  static final int SHARED_GROUPS = 0x52009229;
  static final int PER_FRAME_GROUPS = 0x52009230;
  static final int PLANE_POSITION = 0x00209113;
  static final int PLANE_ORIENTATION = 0x00209116;
  static final int PIXEL_MEASURES = 0x00289110;
  static final int VALUE_TRANSFORMATION = 0x00289145;
  static final int DIRECTORY_RECORDS = 0x00041220;
  static final int REFERENCED_FILE = 0x00041500;

  private DicomSeries() {}

  /** Whether {@code p} looks like DICOM input: a DICOMDIR, a {@code .dcm} file, a file with the DICM marker, or a folder holding one. */
  public static boolean isDicom(Path p) throws IOException {
    if (Files.isDirectory(p)) {
      try (Stream<Path> s = Files.walk(p, 8)) {
        return s.filter(Files::isRegularFile).filter(f -> !f.getFileName().toString().startsWith(".")).limit(64)
            .anyMatch(DicomSeries::isDicomFile);
      } catch (java.io.UncheckedIOException e) {
        return false;
      }
    }
    return Files.isRegularFile(p) && isDicomFile(p);
  }

  private static boolean isDicomFile(Path f) {
    String n = f.getFileName().toString().toLowerCase(Locale.ROOT);
    if (n.equals("dicomdir") || n.endsWith(".dcm") || n.endsWith(".dicom")) {
      return true;
    }
    byte[] head = new byte[132];
    try (java.io.InputStream in = Files.newInputStream(f)) {
      return DicomParser.hasMarker(head, in.readNBytes(head, 0, 132));
    } catch (IOException e) {
      return false;
    }
  }

  /** One slice: a file, or one frame of a multi-frame file. */
  static final class Slice {
    final DicomParser.Parsed file;
    final int frame;
    final int frames;
    double[] position;
    double[] orientation;
    double[] pixelSpacing;
    double slope = 1;
    double intercept;
    double along;

    Slice(DicomParser.Parsed file, int frame, int frames) {
      this.file = file;
      this.frame = frame;
      this.frames = frames;
    }

    String label() {
      return file.file.getFileName() + (frames > 1 ? " frame " + (frame + 1) : "");
    }
  }

  /** The image files of one SeriesInstanceUID. */
  static final class Series {
    final String uid;
    final List<DicomParser.Parsed> files = new ArrayList<>();

    Series(String uid) {
      this.uid = uid;
    }

    DicomObject first() {
      return files.get(0).data;
    }

    int slices() {
      int n = 0;
      for (DicomParser.Parsed p : files) {
        n += frameCount(p);
      }
      return n;
    }

    String describe(int number) {
      DicomObject d = first();
      String desc = d.string(SERIES_DESCRIPTION);
      return number + ") " + uid + " " + (d.string(MODALITY) == null ? "?" : d.string(MODALITY))
          + (desc == null ? "" : " '" + desc + "'") + ", " + slices() + " slice" + (slices() == 1 ? "" : "s") + " of "
          + d.uint16(COLUMNS, 0) + "x" + d.uint16(ROWS, 0);
    }
  }

  static int frameCount(DicomParser.Parsed p) {
    String s = p.data.string(FRAMES);
    if (s == null) {
      return 1;
    }
    try {
      int n = Integer.parseInt(s.trim());
      return Math.max(n, 1);
    } catch (NumberFormatException e) {
      return -1;
    }
  }

  /**
   * Opens the series the inputs hold.
   *
   * @param inputs folders (searched recursively), DICOMDIR files and DICOM files
   * @param pick the series' number in the listing (1, 2, ...) or its SeriesInstanceUID; null when the
   *     inputs must hold one series
   * @throws IllegalArgumentException listing the series when several are found and none is picked,
   *     or naming the pick that matches none
   * @throws BadContentException for a series VolMR refuses (geometry, undecodable transfer syntax)
   * @throws VolumeFormatException for a file that is not DICOM or cannot be parsed
   */
  public static DicomSource open(List<Path> inputs, String pick) throws IOException {
    String name = inputs.size() == 1 ? inputs.get(0).toString() : inputs.size() + " inputs from " + inputs.get(0);
    List<Path> files = new ArrayList<>();
    for (Path in : inputs) {
      collect(in, files);
    }
    int notDicom = 0;
    int colour = 0;
    int nonImage = 0;
    Map<String, Series> series = new LinkedHashMap<>();
    for (Path f : files) {
      DicomParser.Parsed p = DicomParser.parse(f);
      if (p == null) {
        if (inputs.contains(f)) {
          throw new VolumeFormatException(f.toString(), "not a DICOM file: no DICM marker after the 128-byte preamble and no "
              + "data set at its start");
        }
        notDicom++;
        continue;
      }
      if (p.data.has(DIRECTORY_RECORDS)) {
        continue; // a DICOMDIR named among files: its files are named too
      }
      String photometric = p.data.string(PHOTOMETRIC);
      if (!p.hasPixels()) {
        nonImage++;
        continue;
      }
      int bits = p.data.uint16(BITS_ALLOCATED, 0);
      if (p.data.uint16(SAMPLES, 1) != 1 || photometric == null
          || !(photometric.equals("MONOCHROME1") || photometric.equals("MONOCHROME2"))) {
        colour++;
        continue;
      }
      if (bits != 8 && bits != 16 && bits != 32) {
        nonImage++; // 1-bit segmentations and overlays: no CT or MR slices
        continue;
      }
      String uid = p.data.string(SERIES_UID);
      series.computeIfAbsent(uid == null ? "(no SeriesInstanceUID)" : uid, Series::new).files.add(p);
    }
    String skipped = skipped(notDicom, colour, nonImage);
    if (series.isEmpty()) {
      throw new BadContentException(name, "no greyscale CT or MR image found" + (skipped.isEmpty() ? " (no DICOM file)"
          : " (" + skipped + ")") + "; name the folder or files of an image series");
    }
    List<Series> list = new ArrayList<>(series.values());
    list.sort(Comparator.comparingInt((Series s) -> seriesNumber(s)).thenComparing(s -> s.uid));
    Series chosen = choose(name, list, pick);
    return build(name, chosen, list.indexOf(chosen) + 1, skipped);
  }

  private static int seriesNumber(Series s) {
    try {
      String n = s.first().string(SERIES_NUMBER);
      return n == null ? Integer.MAX_VALUE : Integer.parseInt(n.trim());
    } catch (NumberFormatException e) {
      return Integer.MAX_VALUE;
    }
  }

  private static String skipped(int notDicom, int colour, int nonImage) {
    List<String> parts = new ArrayList<>();
    if (colour > 0) {
      parts.add(colour + " colour image" + (colour == 1 ? "" : "s"));
    }
    if (nonImage > 0) {
      parts.add(nonImage + " non-image object" + (nonImage == 1 ? "" : "s") + " (reports, waveforms, presentation states, "
          + "segmentations)");
    }
    if (notDicom > 0) {
      parts.add(notDicom + " file" + (notDicom == 1 ? "" : "s") + " that " + (notDicom == 1 ? "is" : "are") + " not DICOM");
    }
    return parts.isEmpty() ? "" : "skipped " + String.join(", ", parts);
  }

  private static Series choose(String name, List<Series> list, String pick) {
    StringBuilder listing = new StringBuilder();
    for (int i = 0; i < list.size(); i++) {
      listing.append(i == 0 ? "" : "; ").append(list.get(i).describe(i + 1));
    }
    if (pick == null) {
      if (list.size() == 1) {
        return list.get(0);
      }
      List<String> lines = new ArrayList<>();
      for (int i = 0; i < list.size(); i++) {
        lines.add(list.get(i).describe(i + 1));
      }
      throw new SeveralSeries(name, lines);
    }
    for (Series s : list) {
      if (s.uid.equals(pick.trim())) {
        return s;
      }
    }
    if (pick.trim().matches("[0-9]{1,9}")) {
      int k = Integer.parseInt(pick.trim());
      if (k >= 1 && k <= list.size()) {
        return list.get(k - 1);
      }
    }
    throw new IllegalArgumentException("--series " + pick + ": no such series in " + name + "; it holds " + listing);
  }

  /**
   * Several series and none picked: the message lists them (number, UID, modality, description,
   * slices, size) where they fit on one line, else says they are listed apart ({@link #lines}).
   */
  public static final class SeveralSeries extends IllegalArgumentException {
    private static final long serialVersionUID = 1L;
    /** Listings longer than this go on lines of their own. */
    static final int ONE_LINE = 480;
    private final transient List<String> lines;

    SeveralSeries(String name, List<String> lines) {
      super(name + ": holds " + lines.size() + " series; pick one with --series N or --series UID: "
          + (String.join("; ", lines).length() <= ONE_LINE ? String.join("; ", lines) : "they are listed above"));
      this.lines = List.copyOf(lines);
    }

    /** The series, one line each; empty when the message holds them. */
    public List<String> lines() {
      return getMessage().endsWith("listed above") ? lines : List.of();
    }
  }

  /** The files of one input: a folder's, recursively, in name order; a DICOMDIR's records; or the file. */
  private static void collect(Path in, List<Path> into) throws IOException {
    if (Files.isDirectory(in)) {
      try (Stream<Path> s = Files.walk(in)) {
        // a DICOMDIR in a folder indexes files the search finds anyway
        s.filter(Files::isRegularFile).filter(f -> !f.getFileName().toString().startsWith("."))
            .filter(f -> !f.getFileName().toString().toUpperCase(Locale.ROOT).startsWith("DICOMDIR")).sorted().forEach(into::add);
      } catch (java.io.UncheckedIOException e) {
        throw new VolumeFormatException(in.toString(), "folder cannot be searched (" + e.getCause().getMessage() + ")", e);
      }
      return;
    }
    DicomParser.Parsed p = in.getFileName().toString().equalsIgnoreCase("DICOMDIR") ? DicomParser.parse(in) : null;
    if (p == null || !p.data.has(DIRECTORY_RECORDS)) {
      into.add(in);
      return;
    }
    Path base = in.toAbsolutePath().getParent();
    for (DicomObject record : p.data.items(DIRECTORY_RECORDS)) {
      String ref = record.string(REFERENCED_FILE);
      if (ref == null) {
        continue;
      }
      Path f = base;
      for (String part : ref.split("\\\\")) {
        f = f.resolve(part.trim());
      }
      if (!Files.isRegularFile(f)) {
        throw new VolumeFormatException(in.toString(), "lists " + ref + " but " + f + " is not there; copy the whole "
            + "folder the DICOMDIR describes");
      }
      into.add(f);
    }
  }

  /** A number list of a tag, or a one-line fault naming it. */
  static double[] numbers(DicomObject d, int tag, String what, Path file) throws BadContentException {
    try {
      return d == null ? null : d.numbers(tag);
    } catch (NumberFormatException e) {
      throw new BadContentException(file.toString(), what + " " + DicomObject.tagName(tag) + " is not a list of numbers: "
          + org.volmr.config.Echo.quote(d.string(tag)));
    }
  }

  /** A value of a frame's functional group (per-frame, then shared), else of the data set itself. */
  private static double[] frameValue(DicomParser.Parsed p, int frame, int group, int tag, String what) throws BadContentException {
    List<DicomObject> perFrame = p.data.items(PER_FRAME_GROUPS);
    DicomObject[] places = {frame < perFrame.size() ? perFrame.get(frame).item(group) : null,
        p.data.item(SHARED_GROUPS) == null ? null : p.data.item(SHARED_GROUPS).item(group), p.data};
    for (DicomObject d : places) {
      double[] v = numbers(d, tag, what, p.file);
      if (v != null) {
        return v;
      }
    }
    return null;
  }

  private static DicomSource build(String name, Series s, int number, String skipped) throws IOException {
    DicomParser.Parsed f0 = s.files.get(0);
    DicomObject d0 = f0.data;
    DicomPixels.Layout layout = layout(f0);
    String photometric = d0.string(PHOTOMETRIC);
    List<Slice> slices = new ArrayList<>();
    for (DicomParser.Parsed p : s.files) {
      String why = DicomPixels.decodable(p.transferSyntax, p.data.uint16(BITS_ALLOCATED, 0));
      if (why != null) {
        throw new BadContentException(p.file.toString(), why + "; convert the series to an uncompressed transfer syntax "
            + "(for example with dcmdjpeg or gdcmconv --raw) and import that");
      }
      DicomPixels.Layout l = layout(p);
      if (l.rows != layout.rows || l.cols != layout.cols || l.bitsAllocated != layout.bitsAllocated
          || l.bitsStored != layout.bitsStored || l.signed != layout.signed || !photometric.equals(p.data.string(PHOTOMETRIC))) {
        throw new BadContentException(p.file.toString(), "is " + l.cols + "x" + l.rows + ", " + l.bitsStored + " of "
            + l.bitsAllocated + " bits " + (l.signed ? "signed" : "unsigned") + " " + p.data.string(PHOTOMETRIC) + " but "
            + f0.file.getFileName() + " of the same series is " + layout.cols + "x" + layout.rows + ", " + layout.bitsStored
            + " of " + layout.bitsAllocated + " bits " + (layout.signed ? "signed" : "unsigned") + " " + photometric
            + ": the slices of a volume must agree");
      }
      int frames = frameCount(p);
      if (frames < 1) {
        throw new BadContentException(p.file.toString(), "NumberOfFrames (0028,0008) is not a whole number: "
            + org.volmr.config.Echo.quote(p.data.string(FRAMES)));
      }
      // the pixel data must hold every frame before a slice is made for each
      if (p.fragments == null ? p.pixelLength < frames * l.frameBytes() : p.fragments.size() < frames) {
        throw new VolumeFormatException(p.file.toString(), "truncated DICOM pixel data: NumberOfFrames is " + frames + " but the "
            + "pixel data hold " + (p.fragments == null ? p.pixelLength + " bytes, " + frames * l.frameBytes() + " needed"
            : p.fragments.size() + " fragments"));
      }
      double[] gridOffsets = numbers(p.data, GRID_FRAME_OFFSETS, "GridFrameOffsetVector", p.file);
      boolean perFrame = p.data.items(PER_FRAME_GROUPS).size() >= frames && frames > 1;
      for (int k = 0; k < frames; k++) {
        Slice sl = new Slice(p, k, frames);
        sl.position = frameValue(p, k, PLANE_POSITION, POSITION, "ImagePositionPatient");
        sl.orientation = frameValue(p, k, PLANE_ORIENTATION, ORIENTATION, "ImageOrientationPatient");
        sl.pixelSpacing = frameValue(p, k, PIXEL_MEASURES, PIXEL_SPACING, "PixelSpacing");
        double[] slope = frameValue(p, k, VALUE_TRANSFORMATION, SLOPE, "RescaleSlope");
        double[] intercept = frameValue(p, k, VALUE_TRANSFORMATION, INTERCEPT, "RescaleIntercept");
        sl.slope = slope == null ? 1 : slope[0];
        sl.intercept = intercept == null ? 0 : intercept[0];
        if (sl.slope == 0) {
          throw new BadContentException(p.file.toString(), "RescaleSlope (0028,1053) is 0: every voxel would be the intercept");
        }
        check(sl, p.file);
        if (frames > 1 && !perFrame && sl.position != null && sl.orientation != null) {
          // a multi-frame image without per-frame positions: frames stacked along the normal
          double[] n = normal(sl.orientation);
          double offset;
          if (gridOffsets != null && gridOffsets.length == frames) {
            offset = gridOffsets[k];
          } else {
            double[] sbs = numbers(p.data, SPACING_BETWEEN_SLICES, "SpacingBetweenSlices", p.file);
            if (sbs == null || !(sbs[0] > 0)) {
              throw new BadContentException(p.file.toString(), "holds " + frames + " frames but gives no position for each "
                  + "(no per-frame functional groups, GridFrameOffsetVector or SpacingBetweenSlices): their order and spacing "
                  + "are unknown");
            }
            offset = k * sbs[0];
          }
          sl.position = new double[] {sl.position[0] + offset * n[0], sl.position[1] + offset * n[1],
              sl.position[2] + offset * n[2]};
        }
        slices.add(sl);
      }
    }
    return new DicomSource(name, s, number, slices, layout, photometric.equals("MONOCHROME1"), skipped);
  }

  private static void check(Slice sl, Path file) throws BadContentException {
    if (sl.position != null && sl.position.length != 3) {
      throw new BadContentException(file.toString(), "ImagePositionPatient (0020,0032) has " + sl.position.length
          + " values, expected 3");
    }
    if (sl.orientation != null) {
      if (sl.orientation.length != 6) {
        throw new BadContentException(file.toString(), "ImageOrientationPatient (0020,0037) has " + sl.orientation.length
            + " values, expected 6");
      }
      double[] n = cross(sl.orientation);
      double r = Math.sqrt(dot(sl.orientation, 0, sl.orientation, 0));
      double c = Math.sqrt(dot(sl.orientation, 3, sl.orientation, 3));
      if (Math.abs(r - 1) > 0.01 || Math.abs(c - 1) > 0.01 || Math.abs(Math.sqrt(dot(n, 0, n, 0)) - 1) > 0.01) {
        throw new BadContentException(file.toString(), "ImageOrientationPatient (0020,0037) "
            + Arrays.toString(sl.orientation) + " is not two perpendicular unit vectors");
      }
    }
    if (sl.pixelSpacing != null && (sl.pixelSpacing.length != 2 || !(sl.pixelSpacing[0] > 0) || !(sl.pixelSpacing[1] > 0))) {
      throw new BadContentException(file.toString(), "PixelSpacing (0028,0030) " + Arrays.toString(sl.pixelSpacing)
          + " is not two positive numbers");
    }
    if (!Double.isFinite(sl.slope) || !Double.isFinite(sl.intercept)) {
      throw new BadContentException(file.toString(), "RescaleSlope or RescaleIntercept is not finite");
    }
  }

  private static DicomPixels.Layout layout(DicomParser.Parsed p) throws BadContentException {
    DicomObject d = p.data;
    int rows = d.uint16(ROWS, 0);
    int cols = d.uint16(COLUMNS, 0);
    int alloc = d.uint16(BITS_ALLOCATED, 0);
    int stored = d.uint16(BITS_STORED, alloc);
    int high = d.uint16(HIGH_BIT, stored - 1);
    int rep = d.uint16(PIXEL_REPRESENTATION, 0);
    if (rows < 1 || cols < 1) {
      throw new BadContentException(p.file.toString(), "Rows and Columns (0028,0010-0011) are " + rows + " and " + cols
          + ": an image needs at least one of each");
    }
    if (stored < 1 || stored > alloc || high < stored - 1 || high >= alloc || rep > 1) {
      throw new BadContentException(p.file.toString(), "BitsStored " + stored + ", HighBit " + high + ", BitsAllocated " + alloc
          + " and PixelRepresentation " + rep + " do not go together");
    }
    if ((long) rows * cols * (alloc / 8) > Integer.MAX_VALUE - 8) {
      throw new BadContentException(p.file.toString(), "a " + cols + "x" + rows + " slice is more than VolMR reads in one piece");
    }
    return new DicomPixels.Layout(rows, cols, alloc, stored, high, rep == 1);
  }

  static double[] normal(double[] iop) {
    double[] n = cross(iop);
    double len = Math.sqrt(dot(n, 0, n, 0));
    return new double[] {n[0] / len, n[1] / len, n[2] / len};
  }

  private static double[] cross(double[] iop) {
    return new double[] {iop[1] * iop[5] - iop[2] * iop[4], iop[2] * iop[3] - iop[0] * iop[5], iop[0] * iop[4] - iop[1] * iop[3]};
  }

  static double dot(double[] a, int ao, double[] b, int bo) {
    return a[ao] * b[bo] + a[ao + 1] * b[bo + 1] + a[ao + 2] * b[bo + 2];
  }

  static String mm(double v) {
    return String.format(Locale.ROOT, "%.4g mm", v);
  }
}
