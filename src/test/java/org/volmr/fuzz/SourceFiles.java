package org.volmr.fuzz;

import static org.volmr.fuzz.FuzzTest.dataStart;
import static org.volmr.fuzz.FuzzTest.indexOf;
import static org.volmr.fuzz.FuzzTest.originals;
import static org.volmr.fuzz.Mutations.EXTREMES;
import static org.volmr.fuzz.Mutations.mutateBytes;
import static org.volmr.fuzz.Mutations.splice;

import java.io.ByteArrayOutputStream;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Base64;
import java.util.List;
import java.util.Random;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import java.util.zip.Deflater;
import org.volmr.fuzz.FuzzTest.Target;
import org.volmr.fuzz.Mutations.Mutation;

/**
 * The fuzzer's MetaImage and VTK image targets: the raw NRRD's 12 x 11 x 10 uint8 voxels as a
 * {@code .mha} with raw and with zlib data, and as a {@code .vti} with base64 binary data and with
 * zlib blocks (of 200 bytes, the last one partial) appended raw; and their mutations (header lines,
 * XML attribute values, bytes of the header or of the data).
 */
final class SourceFiles {
  private SourceFiles() {}

  static final String MHA = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
      + "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 0 0 0\nElementSpacing = 1 1 1\nDimSize = 12 11 10\n"
      + "AnatomicalOrientation = RAI\nElementType = MET_UCHAR\n";
  static final String VTI = "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\""
      + " header_type=\"UInt32\"%s>\n<ImageData WholeExtent=\"0 11 0 10 0 9\" Origin=\"0 0 0\" Spacing=\"1 1 1\""
      + " Direction=\"1 0 0 0 1 0 0 0 1\">\n<Piece Extent=\"0 11 0 10 0 9\">\n<PointData Scalars=\"v\">\n"
      + "<DataArray type=\"UInt8\" Name=\"v\" format=\"%s\"";

  /** Puts the four targets' files (and where the uncompressed ones' data starts) into the fuzzer's maps. */
  static void put(byte[] voxels) {
    byte[] mha = ascii(MHA + "ElementDataFile = LOCAL\n");
    originals.put(Target.MHA_RAW, concat(mha, voxels));
    dataStart.put(Target.MHA_RAW, mha.length);
    byte[] zlib = deflate(voxels, 0, voxels.length);
    originals.put(Target.MHA_ZLIB, concat(ascii(MHA.replace("BinaryData = True\n", "BinaryData = True\nCompressedData = True\n"
        + "CompressedDataSize = " + zlib.length + "\n") + "ElementDataFile = LOCAL\n"), zlib));

    ByteBuffer count = ByteBuffer.allocate(4).order(ByteOrder.LITTLE_ENDIAN).putInt(voxels.length);
    byte[] xml = ascii(String.format(VTI, "", "binary") + ">\n  ");
    originals.put(Target.VTI_BINARY, concat(xml, ascii(Base64.getEncoder().encodeToString(concat(count.array(), voxels))),
        ascii("\n</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n")));
    dataStart.put(Target.VTI_BINARY, xml.length);

    int block = 200;
    int n = (voxels.length + block - 1) / block;
    ByteBuffer h = ByteBuffer.allocate(4 * (3 + n)).order(ByteOrder.LITTLE_ENDIAN).putInt(n).putInt(block)
        .putInt(voxels.length % block);
    ByteArrayOutputStream blocks = new ByteArrayOutputStream();
    for (int i = 0; i < n; i++) {
      byte[] z = deflate(voxels, i * block, Math.min(block, voxels.length - i * block));
      h.putInt(z.length);
      blocks.writeBytes(z);
    }
    originals.put(Target.VTI_ZLIB, concat(ascii(String.format(VTI, " compressor=\"vtkZLibDataCompressor\"", "appended")
        + " offset=\"0\"/>\n</PointData>\n</Piece>\n</ImageData>\n<AppendedData encoding=\"raw\">\n _"), h.array(),
        blocks.toByteArray(), ascii("\n</AppendedData>\n</VTKFile>\n")));
  }

  static Mutation mutate(Target t, Random r) {
    byte[] o = originals.get(t);
    int pick = r.nextInt(10);
    switch (t) {
      case MHA_RAW, MHA_ZLIB -> {
        int h = indexOf(o, ascii("LOCAL\n")) + 6;
        if (pick < 3) {
          return headerLine(r, o, h);
        }
        return pick < 5 ? mutateBytes(r, o, 0, h) : mutateBytes(r, o, t == Target.MHA_RAW && pick < 7 ? 0 : h, o.length);
      }
      default -> {
        int xmlEnd = t == Target.VTI_BINARY ? dataStart.get(t) : indexOf(o, ascii(" _")) + 2;
        if (pick < 3) {
          return attribute(r, o, xmlEnd);
        }
        return pick < 5 ? mutateBytes(r, o, 0, xmlEnd) : mutateBytes(r, o, xmlEnd, o.length);
      }
    }
  }

  /** A MetaImage header line removed, duplicated, or one of its values made extreme. */
  static Mutation headerLine(Random r, byte[] in, int headerEnd) {
    List<String> lines = new ArrayList<>(Arrays.asList(new String(in, 0, headerEnd, StandardCharsets.ISO_8859_1)
        .split("\n", -1)));
    int i = r.nextInt(lines.size() - 1); // the last is the split's empty tail
    Mutation m = new Mutation();
    String line = lines.get(i);
    switch (r.nextInt(3)) {
      case 0 -> {
        m.what = "remove header line '" + line + "'";
        lines.remove(i);
      }
      case 1 -> {
        m.what = "duplicate header line '" + line + "'";
        lines.add(i, line);
      }
      default -> {
        int eq = line.indexOf('=');
        String[] values = line.substring(eq + 1).trim().split(" ");
        values[r.nextInt(values.length)] = EXTREMES[r.nextInt(EXTREMES.length)];
        String edited = line.substring(0, eq + 1) + " " + String.join(" ", values);
        m.what = "header line '" + line + "' -> '" + edited + "'";
        lines.set(i, edited);
      }
    }
    m.bytes = splice(in, 0, headerEnd, String.join("\n", lines).getBytes(StandardCharsets.ISO_8859_1));
    return m;
  }

  private static final Pattern ATTRIBUTE = Pattern.compile("(\\w+)=\"([^\"]*)\"");

  /** One XML attribute's value (a token of it) made extreme or removed. */
  static Mutation attribute(Random r, byte[] in, int xmlEnd) {
    String xml = new String(in, 0, xmlEnd, StandardCharsets.ISO_8859_1);
    Matcher a = ATTRIBUTE.matcher(xml);
    List<int[]> found = new ArrayList<>();
    while (a.find()) {
      found.add(new int[] {a.start(), a.end(), a.start(2), a.end(2)});
    }
    int[] f = found.get(r.nextInt(found.size()));
    String value = xml.substring(f[2], f[3]);
    Mutation m = new Mutation();
    String edited;
    if (r.nextInt(4) == 0) {
      edited = xml.substring(0, f[0]) + xml.substring(f[1]);
      m.what = "remove attribute " + xml.substring(f[0], f[1]);
    } else {
      String[] tokens = value.split(" ", -1);
      tokens[r.nextInt(tokens.length)] = EXTREMES[r.nextInt(EXTREMES.length)];
      edited = xml.substring(0, f[2]) + String.join(" ", tokens) + xml.substring(f[3]);
      m.what = "attribute " + xml.substring(f[0], f[1]) + " -> '" + String.join(" ", tokens) + "'";
    }
    m.bytes = splice(in, 0, xmlEnd, edited.getBytes(StandardCharsets.ISO_8859_1));
    return m;
  }

  static byte[] deflate(byte[] data, int from, int len) {
    Deflater d = new Deflater();
    d.setInput(data, from, len);
    d.finish();
    byte[] buf = new byte[len * 2 + 64];
    int k = d.deflate(buf);
    d.end();
    return Arrays.copyOf(buf, k);
  }

  static byte[] ascii(String s) {
    return s.getBytes(StandardCharsets.ISO_8859_1);
  }

  static byte[] concat(byte[]... parts) {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    for (byte[] p : parts) {
      b.writeBytes(p);
    }
    return b.toByteArray();
  }
}
