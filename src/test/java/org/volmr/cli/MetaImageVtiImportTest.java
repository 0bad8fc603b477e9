package org.volmr.cli;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import com.fasterxml.jackson.databind.ObjectMapper;
import com.fasterxml.jackson.databind.node.ObjectNode;
import java.io.ByteArrayOutputStream;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.List;
import java.util.Set;
import java.util.zip.DeflaterOutputStream;
import java.util.zip.GZIPOutputStream;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.ErrorForm;
import org.volmr.volume.VolumeMeta;

/**
 * The same voxels as NRRD, MetaImage (.mha, .mhd with a gzip data file) and VTK image (.vti, zlib
 * appended) import to the same volume and render the same MIP, byte for byte; the import's
 * refusals are one line with docs/usage.md's exit code and leave no output.
 */
class MetaImageVtiImportTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static byte[] voxels;
  static Path nrrd;

  static final String[] MIP = {"--projection", "mip", "--view", "30,25", "--size", "24x24"};

  @BeforeAll
  static void setUp() throws Exception {
    conf = CliRunner.localConf(tmp);
    nrrd = tmp.resolve("sphere.nrrd");
    CliRunner.run(conf, "generate", "--shape", "noise", "--dims", "12,11,10", "--dtype", "uint16", "--encoding", "raw",
        "--out", nrrd.toString()).ok();
    byte[] all = Files.readAllBytes(nrrd);
    String text = new String(all, StandardCharsets.ISO_8859_1);
    assertTrue(text.contains("spacings: 1.0 1.0 1.0") && text.contains("endian: little"), text.substring(0, 200));
    voxels = Arrays.copyOfRange(all, text.indexOf("\n\n") + 2, all.length);
    assertEquals(12 * 11 * 10 * 2, voxels.length);
  }

  static byte[] deflate(byte[] data, boolean gzip) throws Exception {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    try (var z = gzip ? new GZIPOutputStream(b) : new DeflaterOutputStream(b)) {
      z.write(data);
    }
    return b.toByteArray();
  }

  static byte[] concat(byte[]... parts) {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    for (byte[] p : parts) {
      b.writeBytes(p);
    }
    return b.toByteArray();
  }

  static final String MHA = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
      + "ElementSpacing = 1 1 1\nDimSize = 12 11 10\nElementType = MET_USHORT\n";

  /** A .vti of the voxels: one zlib block of 1000 bytes at a time, appended raw. */
  static byte[] vti(String extraArray) throws Exception {
    ByteArrayOutputStream head = new ByteArrayOutputStream();
    ByteArrayOutputStream blocks = new ByteArrayOutputStream();
    int block = 1000;
    int n = (voxels.length + block - 1) / block;
    ByteBuffer h = ByteBuffer.allocate(4 * (3 + n)).order(ByteOrder.LITTLE_ENDIAN);
    h.putInt(n).putInt(block).putInt(voxels.length % block);
    for (int i = 0; i < n; i++) {
      byte[] z = deflate(Arrays.copyOfRange(voxels, i * block, Math.min(voxels.length, (i + 1) * block)), false);
      h.putInt(z.length);
      blocks.writeBytes(z);
    }
    head.writeBytes(h.array());
    String xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\""
        + " header_type=\"UInt32\" compressor=\"vtkZLibDataCompressor\">\n<ImageData WholeExtent=\"0 11 0 10 0 9\""
        + " Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"0 11 0 10 0 9\">\n<PointData Scalars=\"density\">\n"
        + "<DataArray type=\"UInt16\" Name=\"density\" format=\"appended\" offset=\"0\"/>\n" + extraArray
        + "</PointData>\n</Piece>\n</ImageData>\n<AppendedData encoding=\"raw\">\n _";
    return concat(xml.getBytes(StandardCharsets.US_ASCII), head.toByteArray(), blocks.toByteArray(),
        "\n</AppendedData>\n</VTKFile>\n".getBytes(StandardCharsets.US_ASCII));
  }

  static byte[] mip(Path vol, String name) throws Exception {
    Path out = tmp.resolve("mip-" + name);
    String[] args = new String[MIP.length + 4];
    args[0] = "reference";
    args[1] = vol.toString();
    System.arraycopy(MIP, 0, args, 2, MIP.length);
    args[MIP.length + 2] = "--out";
    args[MIP.length + 3] = out.toString();
    CliRunner.run(conf, args).ok();
    return Files.readAllBytes(out.resolve("frame-00000.pfm"));
  }

  static int imports;

  static Path imported(Path src, String... flags) throws Exception {
    Path vol = tmp.resolve("vol-" + src.getFileName() + "-" + imports++);
    String[] args = new String[6 + flags.length];
    args[0] = "import";
    args[1] = src.toString();
    System.arraycopy(flags, 0, args, 2, flags.length);
    args[2 + flags.length] = "--brick";
    args[3 + flags.length] = "5";
    args[4 + flags.length] = "--out";
    args[5 + flags.length] = vol.toString();
    CliRunner.run(conf, args).ok();
    return vol;
  }

  /** volume.json without its source name and per-brick checksums' context: the volume it describes. */
  static String volume(Path vol) throws Exception {
    ObjectNode n = (ObjectNode) new ObjectMapper().readTree(Files.readString(vol.resolve(VolumeMeta.META_FILE)));
    n.remove("source");
    // the orientation: the NRRD here gives none, MetaImage and VTK images always one (LPS)
    n.remove("affine");
    return n.toString();
  }

  @Test
  void metaImageAndVtiOfTheSameVoxelsImportAndRenderAsTheNrrd() throws Exception {
    Path mha = Files.write(tmp.resolve("same.mha"), concat((MHA + "ElementDataFile = LOCAL\n").getBytes(StandardCharsets.US_ASCII), voxels));
    Files.write(tmp.resolve("same.raw.gz"), deflate(voxels, true));
    Path mhd = Files.writeString(tmp.resolve("same.mhd"), MHA.replace("BinaryData = True\n", "BinaryData = True\nCompressedData = True\n")
        + "ElementDataFile = same.raw.gz\n");
    Path vti = Files.write(tmp.resolve("same.vti"), vti(""));
    Path base = imported(nrrd);
    byte[] want = mip(base, "nrrd");
    String described = volume(base);
    for (Path p : List.of(mha, mhd, vti)) {
      Path vol = imported(p);
      assertEquals(described, volume(vol), p.toString());
      assertArrayEquals(want, mip(vol, p.getFileName().toString()), p + " renders as the NRRD");
    }
    // a MetaImage whose voxels differ renders differently: the comparison can fail
    byte[] other = voxels.clone();
    for (int i = 0; i < other.length; i += 2) {
      other[i + 1] = (byte) (other[i + 1] ^ 0x40);
    }
    Path diff = Files.write(tmp.resolve("other.mha"), concat((MHA + "ElementDataFile = LOCAL\n").getBytes(StandardCharsets.US_ASCII), other));
    assertFalse(Arrays.equals(want, mip(imported(diff), "other")));
  }

  @Test
  void severalArraysNeedArrayAndRefusalsAreOneLineWithNoOutput() throws Exception {
    Path two = Files.write(tmp.resolve("two.vti"), vti("<DataArray type=\"UInt16\" Name=\"copy\" format=\"appended\" offset=\"0\"/>\n"));
    Path out = tmp.resolve("out-two");
    CliRunner.Result r = CliRunner.run(conf, "import", two.toString(), "--brick", "5", "--out", out.toString());
    assertNull(ErrorForm.check(r, "import", Set.of(2), List.of("'density', 'copy'", "--array")), r.describe());
    assertFalse(Files.exists(out));
    Path vol = imported(two, "--array", "copy");
    assertArrayEquals(mip(imported(nrrd), "nrrd2"), mip(vol, "copy"));

    Path mha = Files.write(tmp.resolve("cut.mha"), concat((MHA + "ElementDataFile = LOCAL\n").getBytes(StandardCharsets.US_ASCII),
        Arrays.copyOf(voxels, voxels.length - 100)));
    String[][] cases = {
        {mha.toString(), "1", "truncated"},
        {mha.toString(), "2", "--array applies to VTK images", "--array", "x"},
        {mha.toString(), "2", "--dims applies to raw volumes", "--dims", "1,1,1"},
        {two.toString(), "2", "--spacing applies to raw volumes", "--spacing", "1,1,1"}};
    int i = 0;
    for (String[] c : cases) {
      Path o = tmp.resolve("out-case-" + i++);
      String[] args = new String[6 + c.length - 3];
      args[0] = "import";
      args[1] = c[0];
      System.arraycopy(c, 3, args, 2, c.length - 3);
      args[2 + c.length - 3] = "--brick";
      args[3 + c.length - 3] = "5";
      args[4 + c.length - 3] = "--out";
      args[5 + c.length - 3] = o.toString();
      r = CliRunner.run(conf, args);
      assertNull(ErrorForm.check(r, "import", Set.of(Integer.parseInt(c[1])), List.of(c[2])), String.join(" ", c) + ": "
          + r.describe());
      assertFalse(Files.exists(o), "nothing written: " + String.join(" ", c));
    }
    byte[] z = vti("");
    z[z.length - 40] ^= 0x21; // inside the last zlib block
    Path bad = Files.write(tmp.resolve("bad.vti"), z);
    Path o = tmp.resolve("out-bad");
    r = CliRunner.run(conf, "import", bad.toString(), "--brick", "5", "--out", o.toString());
    assertNull(ErrorForm.check(r, "import", Set.of(1), List.of(bad.toString())), r.describe());
    assertFalse(Files.exists(o));
  }
}
