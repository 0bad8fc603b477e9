package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.File;
import java.io.IOException;
import java.io.InputStream;
import java.nio.file.Files;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.TreeSet;
import org.apache.hadoop.conf.Configuration;
import org.apache.hadoop.fs.BlockLocation;
import org.apache.hadoop.fs.FSDataInputStream;
import org.apache.hadoop.fs.FileStatus;
import org.apache.hadoop.fs.FileSystem;
import org.apache.hadoop.fs.FileUtil;
import org.apache.hadoop.fs.Path;
import org.apache.hadoop.hdfs.DistributedFileSystem;
import org.apache.hadoop.hdfs.MiniDFSCluster;
import org.apache.hadoop.mapreduce.InputSplit;
import org.apache.hadoop.mapreduce.Job;
import org.apache.hadoop.util.ToolRunner;
import org.junit.jupiter.api.AfterAll;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.volmr.cli.VolmrTool;
import org.volmr.image.FrameWriter;
import org.volmr.image.PfmReader;
import org.volmr.render.ReferenceRenderer;
import org.volmr.scene.Scene;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.Images;
import org.volmr.store.BrickImporter;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeGenerator;
import org.volmr.volume.VolumeMeta;
import org.volmr.render.RenderKeys;
import org.volmr.store.VolumeStore;
import org.volmr.scene.SceneSpec;

/**
 * The render job on HDFS: one MiniDFSCluster (one datanode) for the class, a volume imported into
 * it with a 64 KiB block size (several blocks), rendered by the local job runner with
 * {@code fs.defaultFS} on HDFS, images read back from HDFS and checked against the reference:
 * nearest MIP exact, trilinear MIP within 1e-5 of the value range, DVR (no early termination)
 * within 1e-5. Also the {@code volmr render} entry point on HDFS paths, and input splits that
 * follow HDFS blocks and carry their hosts.
 */
class MiniDfsRenderIT {
  static final String NAME = "MiniDfsRenderIT";
  static final double MIP_BOUND = 1e-5;
  static final double DVR_BOUND = 1e-5;
  static final long BLOCK_SIZE = 64 * 1024;
  static final int[] DIMS = {40, 36, 44};
  static final int[] BRICK = {16, 16, 16};

  static File baseDir;
  /** The temporary folder made when volmr.test.dir is unset; removed after the class. */
  static File ownTempDir;
  static MiniDFSCluster cluster;
  static FileSystem fs;
  /** Client configuration: default file system on HDFS, local job runner. */
  static Configuration conf;
  static Path volumeDir;
  static VolumeMeta meta;
  static Volume volume;

  @BeforeAll
  static void startClusterAndImport() throws Exception {
    ClAssume.openClAvailable();
    String root = System.getProperty("volmr.test.dir");
    ownTempDir = root == null ? Files.createTempDirectory("volmr-it").toFile() : null;
    File parent = root != null ? new File(root) : ownTempDir;
    baseDir = new File(parent, NAME).getAbsoluteFile();
    FileUtil.fullyDelete(baseDir);
    assertTrue(baseDir.mkdirs() || baseDir.isDirectory(), "cannot create " + baseDir);

    Configuration dfsConf = new Configuration();
    dfsConf.set(MiniDFSCluster.HDFS_MINIDFS_BASEDIR, new File(baseDir, "dfs").getPath());
    // the name node refuses blocks under 1 MiB by default
    dfsConf.setLong("dfs.namenode.fs-limits.min-block-size", 0);
    // set for the client file system itself: SequenceFile.Writer takes the block size of the
    // (cached) FileSystem instance, not of the Configuration handed to the importer
    dfsConf.setLong("dfs.blocksize", BLOCK_SIZE);
    cluster = new MiniDFSCluster.Builder(dfsConf, new File(baseDir, "dfs")).clusterId(NAME).numDataNodes(1).format(true).build();
    cluster.waitActive();
    fs = cluster.getFileSystem();

    conf = new Configuration(dfsConf);
    FileSystem.setDefaultUri(conf, fs.getUri());
    conf.set("mapreduce.framework.name", "local");
    conf.set("hadoop.tmp.dir", new File(baseDir, "tmp").getPath());
    conf.set("mapreduce.cluster.local.dir", new File(baseDir, "mapred-local").getPath());
    // the local runner stages on the local file system, whatever fs.defaultFS says
    conf.set("mapreduce.jobtracker.staging.root.dir", new File(baseDir, "staging").toURI().toString());
    conf.setInt("mapreduce.client.completion.pollinterval", 50);
    conf.setInt(RenderKeys.TILE_SIZE.key(), 16);

    volumeDir = fs.makeQualified(new Path("/volumes/ml"));
    new BrickImporter(conf).importVolume(
        VolumeGenerator.source(VolumeGenerator.Shape.MARSCHNER_LOBB, DIMS, DType.UINT16, 1), BRICK, 1, volumeDir);
    meta = VolumeStore.readMeta(conf, volumeDir);
    volume = VolumeStore.readVolume(conf, volumeDir);
  }

  @AfterAll
  static void stopCluster() {
    if (cluster != null) {
      cluster.shutdown(true);
      cluster = null;
    }
    if (ownTempDir != null) {
      FileUtil.fullyDelete(ownTempDir);
    }
  }

  @Test
  void importWritesABrickedVolumeIntoHdfs() throws Exception {
    assertTrue(fs instanceof DistributedFileSystem, "cluster file system is HDFS");
    assertEquals("hdfs", volumeDir.toUri().getScheme());
    Path json = new Path(volumeDir, VolumeMeta.META_FILE);
    Path bricks = new Path(volumeDir, VolumeMeta.BRICKS_FILE);
    assertTrue(isFile(json), json + " exists in HDFS");
    assertTrue(isFile(bricks), bricks + " exists in HDFS");
    List<String> names = new ArrayList<>();
    for (FileStatus st : fs.listStatus(volumeDir)) {
      names.add(st.getPath().getName());
    }
    names.sort(null);
    assertEquals(List.of(VolumeMeta.BRICKS_FILE, VolumeMeta.CELLS_FILE, VolumeMeta.META_FILE), names, "nothing but the volume is left");

    FileStatus st = fs.getFileStatus(bricks);
    assertEquals(BLOCK_SIZE, st.getBlockSize(), "bricks file written with the importer's block size");
    assertTrue(fs.getFileBlockLocations(st, 0, st.getLen()).length >= 3, "bricks file spans several blocks");
    BrickInfo last = meta.bricks.get(meta.bricks.size() - 1);
    assertEquals(st.getLen(), last.offset + last.length, "volume.json offsets cover the whole bricks file");
    assertEquals(27, meta.bricks.size());
    assertArrayEquals(DIMS, volume.dims());
    // the generator's values, read back through HDFS
    for (int[] p : new int[][] {{0, 0, 0}, {39, 35, 43}, {17, 5, 30}, {16, 16, 16}}) {
      double expected = VolumeGenerator.toStored(VolumeGenerator.value(VolumeGenerator.Shape.MARSCHNER_LOBB, DIMS, 1, p[0], p[1], p[2]), DType.UINT16);
      assertEquals(expected, volume.get(p[0], p[1], p[2]), 0.0, "voxel " + Arrays.toString(p));
    }
  }

  /**
   * A Morton store on HDFS (blocks of 128 KiB: a 2x2x2 box of these bricks is 86 kB): its file-block splits
   * are runs of whole aligned boxes, never sharing a box, each with the hosts of the block holding most of it.
   */
  @Test
  void mortonSplitsAreWholeBoxesWithTheHostsOfTheirBlocks() throws Exception {
    Path dir = fs.makeQualified(new Path("/volumes/ml-morton"));
    Configuration c = new Configuration(conf);
    c.setLong("dfs.blocksize", 2 * BLOCK_SIZE);
    VolumeMeta m = new BrickImporter(c).withBrickOrder(org.volmr.volume.BrickOrder.MORTON).importVolume(
        VolumeGenerator.source(VolumeGenerator.Shape.MARSCHNER_LOBB, DIMS, DType.UINT16, 1), BRICK, 1, dir);
    FileStatus st = fs.getFileStatus(new Path(dir, VolumeMeta.BRICKS_FILE));
    assertEquals(2 * BLOCK_SIZE, st.getBlockSize());
    BlockLocation[] blocks = fs.getFileBlockLocations(st, 0, st.getLen());
    List<InputSplit> splits = splits(dir, 0);
    assertTrue(splits.size() >= 2, "several splits: " + splits.size());
    int[] seq = m.storageSequence();
    int r = 0;
    long previousBox = -1;
    for (InputSplit is : splits) {
      BrickSplit s = (BrickSplit) is;
      int[] idx = s.bricks();
      BrickInfo first = m.bricks.get(idx[0]);
      BrickInfo lastB = m.bricks.get(idx[idx.length - 1]);
      for (int b : idx) {
        assertEquals(seq[r++], b, "every brick once, in record order");
      }
      long box = org.volmr.volume.BrickOrder.morton(first.grid[0], first.grid[1], first.grid[2]) >>> 3;
      assertTrue(box != previousBox, "split " + s + " starts inside the previous split's 2x2x2 box");
      previousBox = org.volmr.volume.BrickOrder.morton(lastB.grid[0], lastB.grid[1], lastB.grid[2]) >>> 3;
      assertTrue(s.getLength() <= org.volmr.volume.SplitRuns.limit(2 * BLOCK_SIZE), "split " + s + " within a block and a quarter");
      assertArrayEquals(sorted(mostOverlapping(blocks, s.getStart(), s.getStart() + s.getLength()).getHosts()),
          sorted(s.getLocations()), "split " + s + " carries the hosts of the block holding most of its bytes");
    }
    assertEquals(seq.length, r, "all bricks appear");
  }

  @Test
  void splitsFollowHdfsBlocksAndCarryTheirHosts() throws Exception {
    Path bricks = new Path(volumeDir, VolumeMeta.BRICKS_FILE);
    FileStatus st = fs.getFileStatus(bricks);
    BlockLocation[] blocks = fs.getFileBlockLocations(st, 0, st.getLen());
    long blockSize = st.getBlockSize();
    TreeSet<Long> startBlocks = new TreeSet<>();
    for (BrickInfo b : meta.bricks) {
      startBlocks.add(b.offset / blockSize);
    }
    assertTrue(startBlocks.size() >= 3, "brick records start in several blocks: " + startBlocks);

    List<InputSplit> splits = splits(0);
    assertEquals(startBlocks.size(), splits.size(), "one split per block that brick records start in");
    List<Integer> seen = new ArrayList<>();
    for (InputSplit is : splits) {
      BrickSplit s = (BrickSplit) is;
      int[] idx = s.bricks();
      assertTrue(idx.length > 0, "split " + s + " holds bricks");
      BrickInfo first = meta.bricks.get(idx[0]);
      BrickInfo lastB = meta.bricks.get(idx[idx.length - 1]);
      long block = first.offset / blockSize;
      for (int b : idx) {
        assertEquals(block, meta.bricks.get(b).offset / blockSize, "brick " + b + " of split " + s + " starts in its block");
        seen.add(b);
      }
      assertEquals(fs.makeQualified(bricks), fs.makeQualified(s.getPath()), "split reads the bricks file");
      assertEquals(first.offset, s.getStart(), "split starts at its first brick's record");
      assertEquals(lastB.offset + lastB.length - first.offset, s.getLength(), "split ends after its last brick's record");
      String[] hosts = s.getLocations();
      assertTrue(hosts.length > 0, "split " + s + " carries block hosts");
      assertArrayEquals(sorted(mostOverlapping(blocks, s.getStart(), s.getStart() + s.getLength()).getHosts()), sorted(hosts),
          "split " + s + " carries the hosts of the block holding most of its bytes");
    }
    List<Integer> all = new ArrayList<>();
    for (int i = 0; i < meta.bricks.size(); i++) {
      all.add(i);
    }
    assertEquals(all, seen, "every brick in exactly one split, in file order");

    List<InputSplit> fixed = splits(4);
    assertEquals((meta.bricks.size() + 3) / 4, fixed.size(), "bricks-per-split=4");
    for (InputSplit is : fixed) {
      assertTrue(is.getLocations().length > 0, "split " + is + " carries block hosts");
    }
  }

  @Test
  void nearestMipFromHdfsEqualsReference() throws Exception {
    SceneSpec s = scene("mip", "nearest", "30,20");
    float[] ref = new ReferenceRenderer(volume, meta, s.build()).render(0);
    float[] img = renderOnHdfs("mip-nearest", s.build(), 2);
    assertTrue(Images.spread(ref) > 1000, "reference image has structure");
    assertEquals(0, Images.countDiff(ref, img), "nearest MIP from HDFS differs from the reference");
  }

  @Test
  void trilinearMipFromHdfsWithinBound() throws Exception {
    SceneSpec s = scene("mip", "trilinear", "-115,35");
    float[] ref = new ReferenceRenderer(volume, meta, s.build()).render(0);
    float[] img = renderOnHdfs("mip-trilinear", s.build(), 3);
    double range = meta.valueRange[1] - meta.valueRange[0];
    double err = Images.maxAbsDiff(ref, img);
    assertTrue(Images.spread(ref) > 1000, "reference image has structure");
    assertTrue(err <= MIP_BOUND * range, "trilinear MIP error " + err + " > " + MIP_BOUND * range);
  }

  @Test
  void dvrFromHdfsWithinBound() throws Exception {
    SceneSpec s = scene("dvr", "trilinear", "200,-40");
    s.ertThreshold = 1.0;
    float[] ref = new ReferenceRenderer(volume, meta, s.build()).render(0);
    float[] img = renderOnHdfs("dvr", s.build(), 2);
    double err = Images.maxAbsDiff(ref, img);
    assertTrue(Images.spread(ref) > 0.05, "reference image has structure");
    assertTrue(err <= DVR_BOUND, "DVR error " + err + " > " + DVR_BOUND);
  }

  /**
   * A frame the reducers write in bands on HDFS (forced with volmr.reduce.write-bands on a small frame) is joined by the
   * name node (concat: the render's fact says so, and the bands' parts are gone), and decodes to the pixels, its PFM to
   * the bytes, of the same frame assembled by the client.
   */
  @Test
  void bandsOnHdfsAreJoinedByConcatIntoTheClientsPixels() throws Exception {
    Scene scene = scene("dvr", "trilinear", "30,20").build();
    Configuration c = new Configuration(conf);
    c.set(JobKeys.REDUCE_WRITE_FRAMES.key(), "false");
    c.set(JobKeys.REDUCE_WRITE_BANDS.key(), "false");
    Path client = fs.makeQualified(new Path("/renders/bands-client"));
    RenderJob.run(c, volumeDir, scene, client, 3);
    c.set(JobKeys.REDUCE_WRITE_BANDS.key(), "true");
    Path banded = fs.makeQualified(new Path("/renders/bands"));
    Job job = RenderJob.run(c, volumeDir, scene, banded, 3);
    assertEquals("by the reducers in bands, joined by the file system", RenderJob.framesWritten(job));
    assertComplete(banded);
    int[] size = scene.imageSize(meta);
    java.awt.image.Raster a;
    java.awt.image.Raster b;
    try (InputStream in = fs.open(new Path(client, FrameWriter.stem(0) + ".png"))) {
      a = javax.imageio.ImageIO.read(in).getRaster();
    }
    try (InputStream in = fs.open(new Path(banded, FrameWriter.stem(0) + ".png"))) {
      b = javax.imageio.ImageIO.read(in).getRaster();
    }
    assertArrayEquals(a.getPixels(0, 0, size[0], size[1], (int[]) null), b.getPixels(0, 0, size[0], size[1], (int[]) null),
        "PNG pixels");
    assertArrayEquals(readPfm(new Path(client, FrameWriter.stem(0) + ".pfm")).data,
        readPfm(new Path(banded, FrameWriter.stem(0) + ".pfm")).data, "PFM");
    for (FileStatus st : fs.listStatus(banded)) {
      String n = st.getPath().getName();
      assertFalse(n.startsWith("band-") || n.endsWith(".join") || n.endsWith(".tail"),
          "part left: " + st.getPath());
    }
  }

  @Test
  void cliRendersHdfsVolumeIntoHdfs() throws Exception {
    Path out = fs.makeQualified(new Path("/renders/cli-mip"));
    int rc = ToolRunner.run(new Configuration(conf), new VolmrTool(),
        new String[] {"render", volumeDir.toString(), "--projection", "mip", "--out", out.toString()});
    assertEquals(0, rc, "volmr render exit code");
    assertComplete(out);
    Path png = new Path(out, FrameWriter.stem(0) + ".png");
    try (FSDataInputStream in = fs.open(png)) {
      byte[] magic = new byte[8];
      in.readFully(magic);
      assertArrayEquals(new byte[] {(byte) 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}, magic, png + " is a PNG");
    }
    // the CLI defaults: +z view, trilinear, step 0.5
    SceneSpec s = new SceneSpec();
    s.projection = "mip";
    float[] ref = new ReferenceRenderer(volume, meta, s.build()).render(0);
    PfmReader pfm = readPfm(new Path(out, FrameWriter.stem(0) + ".pfm"));
    int[] size = s.build().imageSize(meta);
    assertEquals(size[0], pfm.width);
    assertEquals(size[1], pfm.height);
    assertEquals(1, pfm.channels);
    double range = meta.valueRange[1] - meta.valueRange[0];
    double err = Images.maxAbsDiff(ref, pfm.data);
    assertTrue(err <= MIP_BOUND * range, "CLI MIP error " + err + " > " + MIP_BOUND * range);
  }

  /**
   * A series on HDFS imported by the import job (its tasks copy each file from HDFS) and rendered in
   * one job: each timestep's voxels are its file's, and its frame is the frame of that timestep
   * rendered alone from the store.
   */
  @Test
  void importJobBricksASeriesOnHdfsAndItsTimestepsRender() throws Exception {
    int[] dims = {20, 16, 12};
    java.nio.file.Path local = Files.createTempDirectory(baseDir.toPath(), "series-src");
    for (int t = 0; t < 3; t++) {
      java.nio.file.Path f = local.resolve("t" + (t + 1) + ".nrrd");
      org.volmr.testutil.SeriesFiles.nrrd(f, dims, t);
      fs.copyFromLocalFile(new Path(f.toUri()), fs.makeQualified(new Path("/series-src/" + f.getFileName())));
    }
    Path store = fs.makeQualified(new Path("/volumes/series"));
    int rc = ToolRunner.run(new Configuration(conf), new VolmrTool(), new String[] {"import", "--job",
        fs.makeQualified(new Path("/series-src/t*.nrrd")).toString(), "--brick", "8", "--out", store.toString()});
    assertEquals(0, rc, "volmr import --job exit code");
    VolumeMeta top = VolumeStore.readMeta(conf, store);
    assertEquals(3, top.timestepCount());
    for (int t = 0; t < 3; t++) {
      assertTrue(top.timesteps.get(t).source.endsWith("/series-src/t" + (t + 1) + ".nrrd"), top.timesteps.get(t).source);
      float[] got = VolumeStore.readVolume(conf, VolumeStore.timestepDir(store, t), VolumeStore.readTimestep(conf, store, top, t))
          .data();
      for (int i = 0; i < got.length; i++) {
        int x = i % dims[0];
        int y = (i / dims[0]) % dims[1];
        int z = i / (dims[0] * dims[1]);
        assertEquals(org.volmr.testutil.SeriesFiles.value(dims, t, x, y, z), got[i], "timestep " + t + " voxel " + i);
      }
    }
    Path movie = fs.makeQualified(new Path("/renders/series"));
    rc = ToolRunner.run(new Configuration(conf), new VolmrTool(), new String[] {"render", store.toString(), "--projection",
        "mip", "--timesteps", "all", "--value-range", "per-timestep", "--out", movie.toString()});
    assertEquals(0, rc, "volmr render --timesteps exit code");
    Path alone = fs.makeQualified(new Path("/renders/series-t2"));
    rc = ToolRunner.run(new Configuration(conf), new VolmrTool(), new String[] {"render",
        VolumeStore.timestepDir(store, 2).toString(), "--projection", "mip", "--out", alone.toString()});
    assertEquals(0, rc, "volmr render of timestep 2 alone");
    assertArrayEquals(readPfm(new Path(alone, FrameWriter.stem(0) + ".pfm")).data,
        readPfm(new Path(movie, FrameWriter.stem(2) + ".pfm")).data, "frame 2 is timestep 2 alone");
    // every timestep in one split: its task reads the three timesteps' bricks files from HDFS in turn
    Path together = fs.makeQualified(new Path("/renders/series-k3"));
    rc = ToolRunner.run(new Configuration(conf), new VolmrTool(), new String[] {"-D", JobKeys.TIMESTEPS_PER_SPLIT.key() + "=3",
        "render", store.toString(), "--projection", "mip", "--timesteps", "all", "--value-range", "per-timestep", "--out",
        together.toString()});
    assertEquals(0, rc, "volmr render --timesteps, three timesteps a split");
    for (int f = 0; f < 3; f++) {
      assertArrayEquals(readPfm(new Path(movie, FrameWriter.stem(f) + ".pfm")).data,
          readPfm(new Path(together, FrameWriter.stem(f) + ".pfm")).data, "frame " + f + " whatever the timesteps a split");
    }
  }

  private static SceneSpec scene(String projection, String interpolation, String view) {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.interpolation = interpolation;
    s.view = view;
    s.width = 45;
    s.height = 38;
    s.step = 0.7;
    return s;
  }

  /** Renders on the local runner from and into HDFS; checks the output directory; returns frame 0 from its PFM. */
  private static float[] renderOnHdfs(String name, Scene scene, int reducers) throws Exception {
    Path out = fs.makeQualified(new Path("/renders/" + name));
    assertEquals("hdfs", out.toUri().getScheme());
    Job job = RenderJob.run(new Configuration(conf), volumeDir, scene, out, reducers);
    assertTrue(job.isSuccessful(), "job succeeded");
    assertEquals(meta.bricks.size(), job.getCounters().findCounter(RenderCounters.BRICKS_READ).getValue(), "bricks read");
    assertComplete(out);
    PfmReader pfm = readPfm(new Path(out, FrameWriter.stem(0) + ".pfm"));
    int[] size = scene.imageSize(meta);
    assertEquals(size[0], pfm.width);
    assertEquals(size[1], pfm.height);
    assertEquals("mip".equals(scene.projection) ? 1 : 3, pfm.channels);
    return pfm.data;
  }

  /** _SUCCESS and frame 0 (PNG, PFM) are in HDFS; the reducers' tiles are gone. */
  private static void assertComplete(Path out) throws IOException {
    assertTrue(isFile(new Path(out, FrameWriter.SUCCESS)), out + "/_SUCCESS exists");
    assertFalse(fs.exists(new Path(out, RenderJob.TILES_DIR)), out + "/" + RenderJob.TILES_DIR + " is removed");
    assertTrue(isFile(new Path(out, FrameWriter.stem(0) + ".png")), "PNG written");
    assertTrue(isFile(new Path(out, FrameWriter.stem(0) + ".pfm")), "PFM written");
    for (FileStatus st : fs.listStatus(out)) {
      assertFalse(st.getPath().getName().endsWith(".tmp"), "temporary file left: " + st.getPath());
    }
  }

  private static boolean isFile(Path p) throws IOException {
    return fs.exists(p) && fs.getFileStatus(p).isFile();
  }

  private static PfmReader readPfm(Path p) throws IOException {
    try (InputStream in = fs.open(p)) {
      return PfmReader.read(in, p.toString());
    }
  }

  private static List<InputSplit> splits(int perSplit) throws Exception {
    return splits(volumeDir, perSplit);
  }

  private static List<InputSplit> splits(Path dir, int perSplit) throws Exception {
    Configuration c = new Configuration(conf);
    VolumeInputFormat.setVolumeDir(c, dir);
    c.setInt(JobKeys.BRICKS_PER_SPLIT.key(), perSplit);
    return new VolumeInputFormat().getSplits(Job.getInstance(c));
  }

  private static BlockLocation mostOverlapping(BlockLocation[] blocks, long start, long end) {
    BlockLocation best = null;
    long bestOverlap = -1;
    for (BlockLocation b : blocks) {
      long overlap = Math.min(end, b.getOffset() + b.getLength()) - Math.max(start, b.getOffset());
      if (overlap > bestOverlap) {
        bestOverlap = overlap;
        best = b;
      }
    }
    return best;
  }

  private static String[] sorted(String[] a) {
    String[] c = a.clone();
    Arrays.sort(c);
    return c;
  }
}
