package org.volmr.volume;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.Locale;

/**
 * Writes small DICOM files for tests: explicit VR little endian (or implicit VR, or RLE) with the
 * preamble and meta group, elements in the order they are added, sequences of undefined length.
 */
public final class DicomTestWriter {
  private final ByteArrayOutputStream body = new ByteArrayOutputStream();
  private final boolean implicit;

  public DicomTestWriter() {
    this(false);
  }

  public DicomTestWriter(boolean implicit) {
    this.implicit = implicit;
  }

  private void header(int tag, String vr, long len) {
    u16(body, tag >>> 16);
    u16(body, tag & 0xffff);
    if (implicit) {
      u32(body, len);
    } else if (vr.equals("OB") || vr.equals("OW") || vr.equals("SQ") || vr.equals("UN") || vr.equals("UT")) {
      body.writeBytes(vr.getBytes(StandardCharsets.US_ASCII));
      u16(body, 0);
      u32(body, len);
    } else {
      body.writeBytes(vr.getBytes(StandardCharsets.US_ASCII));
      u16(body, (int) len);
    }
  }

  /** A string value, padded to even length (UI with a NUL, others with a space). */
  public DicomTestWriter str(int tag, String vr, String value) {
    byte[] b = value.getBytes(StandardCharsets.ISO_8859_1);
    int len = b.length + (b.length % 2);
    header(tag, vr, len);
    body.writeBytes(b);
    if (b.length % 2 == 1) {
      body.write(vr.equals("UI") ? 0 : ' ');
    }
    return this;
  }

  /** Decimal strings, backslash-separated. */
  public DicomTestWriter ds(int tag, double... values) {
    StringBuilder s = new StringBuilder();
    for (double v : values) {
      s.append(s.length() == 0 ? "" : "\\").append(String.format(Locale.ROOT, "%.10g", v).replaceAll("0+$", "0"));
    }
    return str(tag, "DS", s.toString());
  }

  public DicomTestWriter us(int tag, int value) {
    header(tag, "US", 2);
    u16(body, value);
    return this;
  }

  /** A sequence of the given items, of undefined length. */
  public DicomTestWriter seq(int tag, List<DicomTestWriter> items) {
    header(tag, "SQ", 0xFFFFFFFFL);
    for (DicomTestWriter it : items) {
      u16(body, 0xFFFE);
      u16(body, 0xE000);
      u32(body, 0xFFFFFFFFL);
      body.writeBytes(it.body.toByteArray());
      u16(body, 0xFFFE);
      u16(body, 0xE00D);
      u32(body, 0);
    }
    u16(body, 0xFFFE);
    u16(body, 0xE0DD);
    u32(body, 0);
    return this;
  }

  /** Native 16-bit pixel data. */
  public DicomTestWriter pixels16(short[] px) {
    header(DicomParser.PIXEL_DATA, "OW", 2L * px.length);
    for (short v : px) {
      u16(body, v & 0xffff);
    }
    return this;
  }

  /** Encapsulated pixel data: an empty offset table and one fragment per frame. */
  public DicomTestWriter encapsulated(byte[]... frames) {
    header(DicomParser.PIXEL_DATA, "OB", 0xFFFFFFFFL);
    u16(body, 0xFFFE);
    u16(body, 0xE000);
    u32(body, 0);
    for (byte[] f : frames) {
      u16(body, 0xFFFE);
      u16(body, 0xE000);
      u32(body, f.length + (f.length % 2));
      body.writeBytes(f);
      if (f.length % 2 == 1) {
        body.write(0);
      }
    }
    u16(body, 0xFFFE);
    u16(body, 0xE0DD);
    u32(body, 0);
    return this;
  }

  /** Writes the preamble, {@code DICM}, the meta group naming {@code transferSyntax}, and the data set. */
  public void write(Path file, String transferSyntax) throws IOException {
    ByteArrayOutputStream out = new ByteArrayOutputStream();
    out.write(new byte[128]);
    out.writeBytes("DICM".getBytes(StandardCharsets.US_ASCII));
    DicomTestWriter meta = new DicomTestWriter(false);
    meta.str(0x00020010, "UI", transferSyntax);
    byte[] m = meta.body.toByteArray();
    DicomTestWriter group = new DicomTestWriter(false);
    group.header(0x00020000, "UL", 4);
    u32(group.body, m.length);
    out.writeBytes(group.body.toByteArray());
    out.writeBytes(m);
    out.writeBytes(body.toByteArray());
    Files.createDirectories(file.toAbsolutePath().getParent());
    Files.write(file, out.toByteArray());
  }

  private static void u16(ByteArrayOutputStream o, int v) {
    o.write(v & 0xff);
    o.write((v >>> 8) & 0xff);
  }

  private static void u32(ByteArrayOutputStream o, long v) {
    u16(o, (int) (v & 0xffff));
    u16(o, (int) ((v >>> 16) & 0xffff));
  }
}
