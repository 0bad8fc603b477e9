package org.volmr.volume;

import java.awt.image.ColorModel;
import java.awt.image.DataBuffer;
import java.awt.image.IndexColorModel;
import java.awt.image.Raster;
import java.awt.image.SampleModel;
import java.io.IOException;
import java.nio.file.DirectoryStream;
import java.nio.file.FileSystems;
import java.nio.file.Files;
import java.nio.file.NoSuchFileException;
import java.nio.file.Path;
import java.nio.file.PathMatcher;
import java.util.ArrayList;
import java.util.Comparator;
import java.util.Iterator;
import java.util.List;
import java.util.Locale;
import javax.imageio.ImageIO;
import javax.imageio.ImageReader;
import javax.imageio.ImageTypeSpecifier;
import javax.imageio.stream.ImageInputStream;

/**
 * Reads a stack of 2D greyscale slices, one PNG or TIFF file per z-slice, as a volume: slice
 * {@code k} of the files sorted by name in natural order ({@code slice2 < slice10}) is z = k,
 * image row {@code y} is y and column {@code x} is x. The sample format is honoured as libtiff
 * reads it (TIFF's {@code SampleFormat}: unsigned where absent): 8-bit samples are {@code uint8}
 * or {@code int8}, 16-bit {@code uint16} or {@code int16}, 32-bit {@code uint32}, {@code int32}
 * or {@code float32}, and 16-bit floats widen to {@code float32}; other layouts (colour, palette,
 * fewer than 8 bits, 64-bit floats, untyped samples) are refused.
 *
 * <p>TIFF is read through TwelveMonkeys ImageIO, PNG through the JDK's ImageIO. Opening checks
 * every slice's header (size, sample layout, one image per file) so that a stack whose slices
 * disagree fails at once, naming the first slice that differs; voxels are then decoded one slice
 * at a time as the importer asks for them, so memory holds one slice, not the volume.
 */
public final class ImageStackReader {
  private ImageStackReader() {}

  /**
   * Whether {@code arg} names an image stack: an existing directory, or a file-name pattern
   * holding glob characters ({@code * ? [ {}) in its last component.
   */
  public static boolean isStack(Path arg) {
    if (Files.isDirectory(arg)) {
      return true;
    }
    Path name = arg.getFileName();
    return name != null && isGlob(name.toString());
  }

  private static boolean isGlob(String s) {
    return s.indexOf('*') >= 0 || s.indexOf('?') >= 0 || s.indexOf('[') >= 0 || s.indexOf('{') >= 0;
  }

  /**
   * The slice files of a stack: every regular, non-hidden file of a directory, or the files that
   * match a glob in the last path component ({@code scans/slice_*.tif}), in natural name order.
   *
   * @throws IllegalArgumentException when the directory or pattern holds no file
   * @throws VolumeFormatException when the directory does not exist
   */
  public static List<Path> slices(Path arg) throws IOException {
    Path dir;
    PathMatcher matcher;
    if (Files.isDirectory(arg)) {
      dir = arg;
      matcher = p -> true;
    } else {
      dir = arg.getParent() == null ? Path.of(".") : arg.getParent();
      matcher = FileSystems.getDefault().getPathMatcher("glob:" + arg.getFileName());
      if (!Files.isDirectory(dir)) {
        throw new VolumeFormatException(arg.toString(), "folder " + dir + " not found");
      }
    }
    List<Path> files = new ArrayList<>();
    try (DirectoryStream<Path> ds = Files.newDirectoryStream(dir)) {
      for (Path p : ds) {
        String n = p.getFileName().toString();
        if (!n.startsWith(".") && Files.isRegularFile(p) && matcher.matches(p.getFileName())) {
          files.add(p);
        }
      }
    } catch (NoSuchFileException e) {
      throw new VolumeFormatException(arg.toString(), "folder not found", e);
    } catch (java.nio.file.FileSystemException e) {
      throw RawReader.unreadable(dir, e);
    }
    if (files.isEmpty()) {
      throw new IllegalArgumentException(arg + ": no slice files " + (Files.isDirectory(arg) ? "in the folder" : "match the pattern")
          + " (an image stack is a folder or a glob of PNG or TIFF slices)");
    }
    files.sort(Comparator.comparing((Path p) -> p.getFileName().toString(), NATURAL_ORDER));
    return files;
  }

  /**
   * Natural order of names: runs of digits compare by their numeric value ({@code 2 < 10}),
   * everything else character by character; names equal that way (as {@code 7} and {@code 007})
   * fall back to plain string order, so the order is total.
   */
  public static final Comparator<String> NATURAL_ORDER = ImageStackReader::compareNatural;

  private static int compareNatural(String a, String b) {
    int i = 0;
    int j = 0;
    while (i < a.length() && j < b.length()) {
      char ca = a.charAt(i);
      char cb = b.charAt(j);
      if (Character.isDigit(ca) && Character.isDigit(cb)) {
        int ea = digitsEnd(a, i);
        int eb = digitsEnd(b, j);
        String da = stripZeros(a.substring(i, ea));
        String db = stripZeros(b.substring(j, eb));
        int c = da.length() != db.length() ? Integer.compare(da.length(), db.length()) : da.compareTo(db);
        if (c != 0) {
          return c;
        }
        i = ea;
        j = eb;
      } else {
        if (ca != cb) {
          return Character.compare(ca, cb);
        }
        i++;
        j++;
      }
    }
    int c = Integer.compare(a.length() - i, b.length() - j);
    return c != 0 ? c : a.compareTo(b);
  }

  private static int digitsEnd(String s, int from) {
    int e = from;
    while (e < s.length() && Character.isDigit(s.charAt(e))) {
      e++;
    }
    return e;
  }

  private static String stripZeros(String digits) {
    int k = 0;
    while (k < digits.length() - 1 && digits.charAt(k) == '0') {
      k++;
    }
    return digits.substring(k);
  }

  /**
   * Opens the stack a folder or glob names (see {@link #slices}).
   *
   * @param spacing voxel spacing x, y, z, or {@code null} for 1, 1, 1
   */
  public static VolumeSource open(Path arg, double[] spacing) throws IOException {
    return open(arg.toString(), slices(arg), spacing);
  }

  /**
   * Opens the given slice files, in the given order, as a stack named {@code name}.
   *
   * @throws IllegalArgumentException for bad spacing or no files, and naming the first slice that
   *     is not a PNG or TIFF image, has an unsupported sample layout, or differs from the first
   *     slice in size or type, and how
   * @throws VolumeFormatException naming a slice that is missing or cannot be decoded
   */
  public static VolumeSource open(String name, List<Path> files, double[] spacing) throws IOException {
    if (files.isEmpty()) {
      throw new IllegalArgumentException(name + ": an image stack needs at least one slice file");
    }
    double[] s = spacing == null ? new double[] {1, 1, 1} : RawReader.checkSpacing(name, spacing);
    // registers plug-ins on the context class loader too (the job jar's lib/ under `hadoop jar`)
    ImageIO.scanForPlugins();
    Layout first = null;
    Path firstFile = null;
    for (Path f : files) {
      Layout l = header(f);
      if (first == null) {
        first = l;
        firstFile = f;
      } else if (!l.equals(first)) {
        throw new IllegalArgumentException(f + ": slice is " + l + " but the first slice " + firstFile.getFileName()
            + " is " + first + ": every slice of a stack must have the same size and sample type");
      }
    }
    return new StackSource(name, List.copyOf(files), first, s);
  }

  /** What every slice must share: size and voxel type (PNG and TIFF slices may mix). */
  private static final class Layout {
    final int width;
    final int height;
    final DType dtype;

    Layout(int width, int height, DType dtype) {
      this.width = width;
      this.height = height;
      this.dtype = dtype;
    }

    @Override
    public boolean equals(Object o) {
      return o instanceof Layout && ((Layout) o).width == width && ((Layout) o).height == height
          && ((Layout) o).dtype == dtype;
    }

    @Override
    public int hashCode() {
      return (width * 31 + height) * 31 + dtype.hashCode();
    }

    @Override
    public String toString() {
      return width + "x" + height + " " + dtype;
    }
  }

  /** Opens {@code f} with the ImageIO reader its content calls for; the caller disposes it. */
  private static ImageReader reader(Path f, ImageInputStream in) throws IOException {
    Iterator<ImageReader> it = ImageIO.getImageReaders(in);
    while (it.hasNext()) {
      ImageReader r = it.next();
      String format = r.getFormatName().toLowerCase(Locale.ROOT);
      if (format.equals("png") || format.startsWith("tif")) {
        r.setInput(in, false, true);
        return r;
      }
    }
    throw new IllegalArgumentException(f + ": not a PNG or TIFF image (an image stack holds one PNG or TIFF slice per file)");
  }

  private static ImageInputStream stream(Path f) throws IOException {
    // not found, a directory, permission denied: said as such, before the image decoder sees the file
    RawReader.openFile(f).close();
    ImageInputStream in = ImageIO.createImageInputStream(f.toFile());
    if (in == null) {
      throw new VolumeFormatException(f.toString(), "cannot be opened as an image; check that it is a PNG or TIFF file");
    }
    return in;
  }

  /** Reads and checks the header of one slice. */
  private static Layout header(Path f) throws IOException {
    int pages;
    int width;
    int height;
    ImageTypeSpecifier type;
    SampleFormat format;
    try (ImageInputStream in = stream(f)) {
      ImageReader r = reader(f, in);
      try {
        pages = r.getNumImages(true);
        width = r.getWidth(0);
        height = r.getHeight(0);
        type = r.getRawImageType(0);
        if (type == null) {
          type = r.getImageTypes(0).next();
        }
        format = SampleFormat.of(r);
      } catch (IOException | RuntimeException e) {
        throw unreadable(f, r, e);
      } finally {
        r.dispose();
      }
    }
    if (pages != 1) {
      throw new IllegalArgumentException(f + ": holds " + pages + " images; an image stack has one slice per file");
    }
    return new Layout(width, height, sampleType(f, type.getSampleModel(), type.getColorModel(), format));
  }

  /** A slice the decoder refuses: an unsupported TIFF SampleFormat and bit depth is a layout fault, named so. */
  private static IOException unreadable(Path f, ImageReader r, Exception e) {
    String m = String.valueOf(e.getMessage());
    if (m.startsWith("Unsupported BitsPerSample for SampleFormat")) {
      throw new IllegalArgumentException(f + ": has a sample format and bit depth that do not go together (" + m
          + "); VolMR reads " + TAKES + " slices");
    }
    String format;
    try {
      format = r.getFormatName();
    } catch (IOException formatUnknown) {
      format = "PNG or TIFF";
    }
    return new VolumeFormatException(f.toString(), "unreadable " + format + " image: " + m
        + "; re-save it as an uncompressed greyscale PNG or TIFF", e);
  }

  /** The slice layouts read, for messages. */
  private static final String TAKES = "one-channel greyscale 8-bit (unsigned or signed), 16-bit (unsigned or signed), "
      + "32-bit (unsigned, signed or float) or 16-bit float";

  /**
   * A slice's bits per sample and how to interpret them, from the image's standard metadata: TIFF's
   * {@code SampleFormat} (1 unsigned, 2 signed, 3 IEEE float; libtiff's default, unsigned, where
   * the tag is absent), PNG's greyscale (unsigned) or palette.
   */
  private static final class SampleFormat {
    /** {@code UnsignedIntegral}, {@code SignedIntegral}, {@code Real}, {@code Index}, or another value; null when unknown. */
    final String kind;
    /** Bits per sample as stored in the file (a 16-bit float TIFF decodes to 32-bit floats), or 0 when unknown. */
    final int bits;

    SampleFormat(String kind, int bits) {
      this.kind = kind;
      this.bits = bits;
    }

    static SampleFormat of(ImageReader r) throws IOException {
      javax.imageio.metadata.IIOMetadata m = r.getImageMetadata(0);
      if (m == null || !m.isStandardMetadataFormatSupported()) {
        return new SampleFormat(null, 0);
      }
      org.w3c.dom.Node root = m.getAsTree(javax.imageio.metadata.IIOMetadataFormatImpl.standardMetadataFormatName);
      String kind = null;
      int bits = 0;
      for (org.w3c.dom.Node n = root.getFirstChild(); n != null; n = n.getNextSibling()) {
        if (!n.getNodeName().equals("Data")) {
          continue;
        }
        for (org.w3c.dom.Node d = n.getFirstChild(); d != null; d = d.getNextSibling()) {
          org.w3c.dom.Node v = d.getAttributes() == null ? null : d.getAttributes().getNamedItem("value");
          if (v == null) {
            continue;
          }
          if (d.getNodeName().equals("SampleFormat")) {
            kind = v.getNodeValue().trim();
          } else if (d.getNodeName().equals("BitsPerSample")) {
            try {
              bits = Integer.parseInt(v.getNodeValue().trim().split("\\s+")[0]);
            } catch (NumberFormatException e) {
              bits = 0;
            }
          }
        }
      }
      return new SampleFormat(kind, bits);
    }

    boolean signed() {
      return "SignedIntegral".equals(kind);
    }

    boolean real() {
      return "Real".equals(kind);
    }
  }

  /**
   * The voxel type of a one-band greyscale slice, honouring its sample format as libtiff does
   * (signed, unsigned, IEEE float), or an IllegalArgumentException saying why it is not one VolMR
   * reads.
   *
   * @param cm the colour model, or {@code null} for a decoded raster
   */
  private static DType sampleType(Path f, SampleModel sm, ColorModel cm, SampleFormat format) {
    int decodedBits = sm.getSampleSize(0);
    int bits = format.bits > 0 ? format.bits : decodedBits;
    if (sm.getNumBands() != 1) {
      throw new IllegalArgumentException(f + ": has " + sm.getNumBands() + " channels (colour or alpha); VolMR reads "
          + TAKES + " slices; convert it to one greyscale channel");
    }
    if (bits < 8) {
      throw new IllegalArgumentException(f + ": has " + bits + "-bit samples (" + (bits == 1 ? "a bilevel image" : "packed greyscale")
          + "); VolMR reads " + TAKES + " slices; convert it to 8-bit greyscale");
    }
    if (cm instanceof IndexColorModel || "Index".equals(format.kind)) {
      throw new IllegalArgumentException(f + ": is a palette (indexed colour) image; VolMR reads " + TAKES
          + " slices; convert it to greyscale");
    }
    if (format.kind != null && !format.signed() && !format.real() && !"UnsignedIntegral".equals(format.kind)) {
      throw new IllegalArgumentException(f + ": has samples of format '" + format.kind + "' (neither unsigned, signed nor "
          + "float); VolMR reads " + TAKES + " slices");
    }
    int type = sm.getDataType();
    boolean integer = type == DataBuffer.TYPE_BYTE || type == DataBuffer.TYPE_USHORT || type == DataBuffer.TYPE_SHORT
        || type == DataBuffer.TYPE_INT;
    if (integer && !format.real() && decodedBits == bits) {
      // the stored bits are copied as they are; the sample format says how they read
      switch (bits) {
        case 8:
          return format.signed() ? DType.INT8 : DType.UINT8;
        case 16:
          return format.signed() ? DType.INT16 : DType.UINT16;
        case 32:
          return format.signed() ? DType.INT32 : DType.UINT32;
        default:
          break;
      }
    }
    if (type == DataBuffer.TYPE_FLOAT && decodedBits == 32 && (bits == 32 || bits == 16) && (format.kind == null || format.real())) {
      return DType.FLOAT32; // 16-bit floats widen to 32 exactly
    }
    throw new IllegalArgumentException(f + ": has " + bits + "-bit " + (format.kind == null ? dataTypeName(type)
        : format.signed() ? "signed integer" : format.real() ? "float" : "unsigned integer") + " samples; VolMR reads "
        + TAKES + " slices" + (format.real() && bits == 64 ? "; convert it to 32-bit float" : ""));
  }

  private static String dataTypeName(int type) {
    switch (type) {
      case DataBuffer.TYPE_BYTE:
        return "byte";
      case DataBuffer.TYPE_USHORT:
        return "unsigned short";
      case DataBuffer.TYPE_SHORT:
        return "signed short";
      case DataBuffer.TYPE_INT:
        return "integer";
      case DataBuffer.TYPE_FLOAT:
        return "float";
      case DataBuffer.TYPE_DOUBLE:
        return "double";
      default:
        return "unknown";
    }
  }

  /** Decodes one slice file per {@link #readSlices} slice. */
  private static final class StackSource implements VolumeSource {
    private final String name;
    private final List<Path> files;
    private final Layout layout;
    private final double[] spacing;
    private int next;
    private boolean closed;

    StackSource(String name, List<Path> files, Layout layout, double[] spacing) throws VolumeFormatException {
      this.name = name;
      this.files = files;
      this.layout = layout;
      this.spacing = spacing.clone();
      long slice = (long) layout.width * layout.height * layout.dtype.bytes();
      if (slice > Integer.MAX_VALUE - 8) {
        throw new VolumeFormatException(name, "one slice of " + layout.width + "x" + layout.height + " voxels is " + slice
            + " bytes, more than a Java array holds");
      }
    }

    @Override
    public int[] dims() {
      return new int[] {layout.width, layout.height, files.size()};
    }

    @Override
    public double[] spacing() {
      return spacing.clone();
    }

    @Override
    public DType dtype() {
      return layout.dtype;
    }

    @Override
    public String name() {
      return name;
    }

    @Override
    public void readSlices(int nz, byte[] dst, int offset) throws IOException {
      if (closed) {
        throw new IOException(name + ": source is closed");
      }
      if (nz < 0 || nz > files.size() - next) {
        throw new IllegalArgumentException(name + ": asked for " + nz + " z-slices at slice " + next + " of a stack of "
            + files.size());
      }
      int sliceBytes = layout.width * layout.height * layout.dtype.bytes();
      if (offset < 0 || (long) offset + (long) nz * sliceBytes > dst.length) {
        throw new IllegalArgumentException(name + ": " + nz + " slices of " + sliceBytes + " bytes do not fit at offset "
            + offset + " of a " + dst.length + "-byte array");
      }
      for (int k = 0; k < nz; k++) {
        decode(files.get(next), dst, offset + k * sliceBytes);
        next++;
      }
    }

    /** Decodes one slice into {@code dst} at {@code at}, little-endian, x fastest. */
    private void decode(Path f, byte[] dst, int at) throws IOException {
      Raster raster;
      SampleFormat format;
      try (ImageInputStream in = stream(f)) {
        ImageReader r = reader(f, in);
        try {
          raster = r.canReadRaster() ? r.readRaster(0, null) : r.read(0).getRaster();
          format = SampleFormat.of(r);
        } catch (IOException | RuntimeException e) {
          throw unreadable(f, r, e);
        } finally {
          r.dispose();
        }
      }
      // the header check refused palettes; the decoded samples must agree with the header
      Layout l = new Layout(raster.getWidth(), raster.getHeight(), sampleType(f, raster.getSampleModel(), null, format));
      if (!l.equals(layout)) {
        throw new VolumeFormatException(f.toString(), "decoded as " + l + " but the stack's slices are " + layout);
      }
      int w = layout.width;
      int h = layout.height;
      int x0 = raster.getMinX();
      int y0 = raster.getMinY();
      switch (layout.dtype) {
        case UINT8:
        case INT8: {
          int[] row = new int[w];
          for (int y = 0; y < h; y++) {
            raster.getSamples(x0, y0 + y, w, 1, 0, row);
            int o = at + y * w;
            for (int x = 0; x < w; x++) {
              dst[o + x] = (byte) row[x];
            }
          }
          break;
        }
        case UINT16:
        case INT16: {
          int[] row = new int[w];
          for (int y = 0; y < h; y++) {
            raster.getSamples(x0, y0 + y, w, 1, 0, row);
            int o = at + 2 * y * w;
            for (int x = 0; x < w; x++) {
              dst[o + 2 * x] = (byte) row[x];
              dst[o + 2 * x + 1] = (byte) (row[x] >>> 8);
            }
          }
          break;
        }
        case UINT32:
        case INT32: {
          int[] row = new int[w];
          for (int y = 0; y < h; y++) {
            raster.getSamples(x0, y0 + y, w, 1, 0, row);
            int o = at + 4 * y * w;
            for (int x = 0; x < w; x++) {
              dst[o + 4 * x] = (byte) row[x];
              dst[o + 4 * x + 1] = (byte) (row[x] >>> 8);
              dst[o + 4 * x + 2] = (byte) (row[x] >>> 16);
              dst[o + 4 * x + 3] = (byte) (row[x] >>> 24);
            }
          }
          break;
        }
        case FLOAT32: {
          float[] row = new float[w];
          for (int y = 0; y < h; y++) {
            raster.getSamples(x0, y0 + y, w, 1, 0, row);
            int o = at + 4 * y * w;
            for (int x = 0; x < w; x++) {
              int bits = Float.floatToRawIntBits(row[x]);
              dst[o + 4 * x] = (byte) bits;
              dst[o + 4 * x + 1] = (byte) (bits >>> 8);
              dst[o + 4 * x + 2] = (byte) (bits >>> 16);
              dst[o + 4 * x + 3] = (byte) (bits >>> 24);
            }
          }
          break;
        }
        default:
          throw new IllegalStateException("unsupported slice type " + layout.dtype);
      }
    }

    @Override
    public void close() {
      closed = true;
    }

    @Override
    public String toString() {
      return name + " (" + files.size() + " slices of " + layout + ")";
    }
  }
}
