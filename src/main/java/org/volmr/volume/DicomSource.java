package org.volmr.volume;

import java.io.IOException;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Comparator;
import java.util.List;
import java.util.Locale;

/**
 * A DICOM series ({@link DicomSeries#open}) read one slice at a time, in the order of the slice
 * normal: opening checks the geometry (one orientation and pixel spacing, even gaps, no gantry
 * tilt) and chooses the delivered type; each {@link #readSlices} decodes one file or frame.
 */
public final class DicomSource implements VolumeSource {
  private final String name;
  private final List<DicomSeries.Slice> slices;
  private final DicomPixels.Layout layout;
  private final boolean invert;
  private final int[] dims;
  private final double[] spacing;
  private final DType dtype;
  private final PatientGeometry geometry;
  private final Affine affine;
  private final String summary;
  private final List<String> warnings = new ArrayList<>();
  private final double[] values;
  private int next;
  private boolean closed;

  DicomSource(String name, DicomSeries.Series s, int number, List<DicomSeries.Slice> slices, DicomPixels.Layout layout,
      boolean invert, String skipped) throws IOException {
    this.name = name;
    this.layout = layout;
    this.invert = invert;
    this.values = new double[layout.rows * layout.cols];
    DicomSeries.Slice first = slices.get(0);
    double[] iop = first.orientation;
    if (iop == null || first.position == null) {
      if (slices.size() > 1) {
        DicomSeries.Slice bad = slices.stream().filter(x -> x.position == null || x.orientation == null).findFirst().orElse(first);
        throw new BadContentException(bad.file.file.toString(), "has no " + (bad.position == null ? "ImagePositionPatient "
            + "(0020,0032)" : "ImageOrientationPatient (0020,0037)") + ": the slices of the series cannot be placed or "
            + "ordered");
      }
      iop = iop == null ? new double[] {1, 0, 0, 0, 1, 0} : iop;
      warnings.add(first.file.file + ": no " + (first.position == null ? "ImagePositionPatient" : "ImageOrientationPatient")
          + "; the slice is placed at the origin");
    }
    double[] n = DicomSeries.normal(iop);
    for (DicomSeries.Slice sl : slices) {
      if (sl.orientation == null || sl.position == null) {
        sl.along = 0;
        continue;
      }
      for (int i = 0; i < 6; i++) {
        if (Math.abs(sl.orientation[i] - iop[i]) > 1e-3) {
          throw new BadContentException(sl.file.file.toString(), "ImageOrientationPatient "
              + Arrays.toString(sl.orientation) + " differs from " + first.label() + "'s " + Arrays.toString(iop)
              + ": the slices of a volume must share one orientation");
        }
      }
      sl.along = DicomSeries.dot(sl.position, 0, n, 0);
    }
    List<DicomSeries.Slice> sorted = new ArrayList<>(slices);
    sorted.sort(Comparator.comparingDouble((DicomSeries.Slice x) -> x.along));
    this.slices = sorted;
    double dz = geometryCheck(sorted, n);
    double[] ps = first.pixelSpacing;
    for (DicomSeries.Slice sl : sorted) {
      if (ps != null && sl.pixelSpacing != null && (Math.abs(sl.pixelSpacing[0] - ps[0]) > 1e-4 * ps[0]
          || Math.abs(sl.pixelSpacing[1] - ps[1]) > 1e-4 * ps[1])) {
        throw new BadContentException(sl.file.file.toString(), "PixelSpacing " + Arrays.toString(sl.pixelSpacing)
            + " differs from " + first.label() + "'s " + Arrays.toString(ps) + ": the slices of a volume must share it");
      }
    }
    if (ps == null) {
      ps = new double[] {1, 1};
      warnings.add(first.file.file + ": no PixelSpacing (0028,0030); 1 mm between pixels assumed");
    }
    if (sorted.size() == 1) {
      double[] t = DicomSeries.numbers(first.file.data, DicomSeries.SLICE_THICKNESS, "SliceThickness", first.file.file);
      dz = t != null && t[0] > 0 ? t[0] : 1;
    }
    this.dims = new int[] {layout.cols, layout.rows, sorted.size()};
    this.spacing = new double[] {ps[1], ps[0], dz};
    Spacing.checkHeader(name, "PixelSpacing and slice positions give spacing " + Spacing.list(spacing), spacing);
    DicomSeries.Slice o = sorted.get(0);
    this.geometry = new PatientGeometry(new double[][] {{iop[0], iop[1], iop[2]}, {iop[3], iop[4], iop[5]}, n},
        o.position == null ? new double[3] : o.position, spacing);
    this.affine = first.orientation == null || first.position == null ? null : Affine.of(name, "ImageOrientationPatient and ImagePositionPatient", new double[][] {geometry.axis(0),
        geometry.axis(1), geometry.axis(2)}, geometry.origin(), true);
    this.dtype = chooseType();
    DicomObject d = s.first();
    String modality = d.string(DicomSeries.MODALITY);
    String desc = d.string(DicomSeries.SERIES_DESCRIPTION);
    this.summary = "DICOM series " + number + " " + s.uid + " (" + (modality == null ? "?" : modality)
        + (desc == null ? "" : " '" + desc + "'") + "): " + sorted.size() + " slice" + (sorted.size() == 1 ? "" : "s")
        + " of " + layout.cols + "x" + layout.rows + ", spacing " + String.format(Locale.ROOT, "%.6g x %.6g x %.6g mm",
            spacing[0], spacing[1], spacing[2]) + ", " + dtype + (skipped.isEmpty() ? "" : "; " + skipped);
  }

  /** Refuses uneven gaps, shared positions and gantry tilt; returns the slice spacing. */
  private static double geometryCheck(List<DicomSeries.Slice> sorted, double[] n) throws BadContentException {
    int m = sorted.size();
    if (m < 2) {
      return 1;
    }
    double[] gaps = new double[m - 1];
    for (int i = 0; i + 1 < m; i++) {
      gaps[i] = sorted.get(i + 1).along - sorted.get(i).along;
    }
    double[] g = gaps.clone();
    Arrays.sort(g);
    double median = g[g.length / 2];
    for (int i = 0; i + 1 < m; i++) {
      DicomSeries.Slice a = sorted.get(i);
      DicomSeries.Slice b = sorted.get(i + 1);
      if (gaps[i] <= DicomSeries.GAP_TOLERANCE_MM) {
        throw new BadContentException(a.file.file.toString(), "slices " + a.label() + " and " + b.label() + " lie "
            + DicomSeries.mm(gaps[i]) + " apart along the slice normal (the same position): a series of several volumes (echoes, "
            + "phases, times) cannot be imported as one; split it by those");
      }
      double tol = Math.max(DicomSeries.GAP_TOLERANCE_MM, DicomSeries.GAP_TOLERANCE * median);
      if (Math.abs(gaps[i] - median) > tol) {
        throw new BadContentException(a.file.file.toString(), "slices " + a.label() + " and " + b.label() + " are "
            + DicomSeries.mm(gaps[i]) + " apart where the series' slices are " + DicomSeries.mm(median) + " apart (a missing slice or uneven "
            + "spacing, beyond " + DicomSeries.mm(tol) + "): VolMR imports evenly spaced slices only");
      }
      double[] v = {b.position[0] - a.position[0], b.position[1] - a.position[1], b.position[2] - a.position[2]};
      double along = DicomSeries.dot(v, 0, n, 0);
      double[] across = {v[0] - along * n[0], v[1] - along * n[1], v[2] - along * n[2]};
      double off = Math.sqrt(DicomSeries.dot(across, 0, across, 0));
      if (off > DicomSeries.TILT_TOLERANCE * Math.abs(along) && off > DicomSeries.GAP_TOLERANCE_MM) {
        double angle = Math.toDegrees(Math.atan2(off, Math.abs(along)));
        throw new BadContentException(a.file.file.toString(), "slices " + a.label() + " and " + b.label() + " are offset "
            + String.format(Locale.ROOT, "%.3g degrees", angle) + " from the slice normal (gantry tilt): VolMR imports "
            + "slices stacked along their normal only; resample the series to an untilted grid first");
      }
    }
    return (sorted.get(m - 1).along - sorted.get(0).along) / (m - 1);
  }

  /**
   * The delivered type: the stored one where no slice rescales; int16 where every slope and
   * intercept is an integer and the values fit (found from the stored range, else by a first
   * pass over the slices); float32 otherwise.
   */
  private DType chooseType() throws IOException {
    boolean identity = true;
    boolean integral = true;
    for (DicomSeries.Slice sl : slices) {
      identity &= sl.slope == 1 && sl.intercept == 0;
      integral &= sl.slope == Math.rint(sl.slope) && sl.intercept == Math.rint(sl.intercept);
    }
    if (identity) {
      switch (layout.bitsAllocated) {
        case 8:
          return layout.signed ? DType.INT8 : DType.UINT8;
        case 16:
          return layout.signed ? DType.INT16 : DType.UINT16;
        default:
          return layout.signed ? DType.INT32 : DType.UINT32;
      }
    }
    if (!integral) {
      return DType.FLOAT32;
    }
    double lo = layout.signed ? -Math.pow(2, layout.bitsStored - 1) : 0;
    double hi = layout.signed ? Math.pow(2, layout.bitsStored - 1) - 1 : Math.pow(2, layout.bitsStored) - 1;
    if (fitsInt16(lo, hi)) {
      return DType.INT16;
    }
    // the stored range is wider than the values: look at the values themselves
    for (DicomSeries.Slice sl : slices) {
      DicomPixels.read(sl.file, layout, sl.frame, sl.frames, values);
      double min = Double.POSITIVE_INFINITY;
      double max = Double.NEGATIVE_INFINITY;
      for (double v : values) {
        min = Math.min(min, v);
        max = Math.max(max, v);
      }
      if (invert) {
        double a = invert(min);
        min = invert(max);
        max = a;
      }
      double p = sl.slope * min + sl.intercept;
      double q = sl.slope * max + sl.intercept;
      if (!fitsInt16(Math.min(p, q), Math.max(p, q))) {
        return DType.FLOAT32;
      }
    }
    return DType.INT16;
  }

  private static boolean fitsInt16(double lo, double hi) {
    return lo >= Short.MIN_VALUE && hi <= Short.MAX_VALUE;
  }

  private double invert(double v) {
    return layout.signed ? -1 - v : Math.pow(2, layout.bitsStored) - 1 - v;
  }

  /**
   * The series' {@link #geometry} in RAS (DICOM's LPS with x and y negated); {@code null} (unknown)
   * for a single slice without ImagePositionPatient or ImageOrientationPatient.
   */
  @Override
  public Affine affine() {
    return affine;
  }

  /** Where the volume lies in the patient (LPS). */
  public PatientGeometry geometry() {
    return geometry;
  }

  /** One line: the series, its slice count, size, spacing and type, and what was skipped. */
  public String summary() {
    return summary;
  }

  @Override
  public int[] dims() {
    return dims.clone();
  }

  @Override
  public double[] spacing() {
    return spacing.clone();
  }

  @Override
  public DType dtype() {
    return dtype;
  }

  @Override
  public String name() {
    return name;
  }

  @Override
  public List<String> warnings() {
    return List.copyOf(warnings);
  }

  @Override
  public void readSlices(int nz, byte[] dst, int offset) throws IOException {
    if (closed) {
      throw new IOException(name + ": source is closed");
    }
    if (nz < 0 || nz > slices.size() - next) {
      throw new IllegalArgumentException(name + ": asked for " + nz + " z-slices at slice " + next + " of " + slices.size());
    }
    int n = layout.rows * layout.cols;
    if (offset % dtype.bytes() != 0 || offset < 0 || (long) offset + (long) nz * n * dtype.bytes() > dst.length) {
      throw new IllegalArgumentException(name + ": " + nz + " slices do not fit at offset " + offset + " of a " + dst.length
          + "-byte array");
    }
    for (int k = 0; k < nz; k++) {
      DicomSeries.Slice sl = slices.get(next);
      DicomPixels.read(sl.file, layout, sl.frame, sl.frames, values);
      int base = offset / dtype.bytes() + k * n;
      for (int i = 0; i < n; i++) {
        double v = invert ? invert(values[i]) : values[i];
        dtype.put(dst, base + i, sl.slope * v + sl.intercept);
      }
      next++;
    }
  }

  @Override
  public void close() {
    closed = true;
  }
}
