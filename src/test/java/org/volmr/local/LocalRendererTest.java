package org.volmr.local;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.file.Path;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.volmr.cl.ClObjects;
import org.volmr.render.RenderKeys;
import org.volmr.render.RenderPlan;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.store.StoreKeys;
import org.volmr.store.VolumeStore;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.CliRunner;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeFormatException;
import org.volmr.volume.VolumeMeta;
import org.volmr.testutil.Corrupt;

/**
 * The local driver runs the job's pipeline: the plan's culling (it reads exactly the bricks the
 * job reads, and the image does not change), CRC32C-checked reads through the store's one brick
 * reader, and a requantised view that renders exactly what a requantising import renders.
 */
class LocalRendererTest {
  @TempDir
  static Path tmp;

  static Configuration conf;
  static Path nrrd;
  static org.apache.hadoop.fs.Path vol;
  static VolumeMeta meta;

  @BeforeAll
  static void volume() throws Exception {
    ClAssume.openClAvailable();
    conf = CliRunner.localConf(tmp);
    nrrd = tmp.resolve("ml.nrrd");
    CliRunner.run(conf, "generate", "--shape", "marschner-lobb", "--dims", "33,30,28", "--dtype", "float32", "--out",
        nrrd.toString()).ok();
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--ghost", "2", "--out", tmp.resolve("vol").toString()).ok();
    vol = new org.apache.hadoop.fs.Path(tmp.resolve("vol").toUri());
    meta = VolumeStore.readMeta(conf, vol);
  }

  static Scene zoomedIso() {
    SceneSpec s = new SceneSpec();
    s.projection = "iso";
    s.iso = 0.75;
    s.view = "30,20";
    s.zoom = 2.5;
    s.width = 40;
    s.height = 36;
    return s.build();
  }

  @Test
  void readsOnlyThePlansBricksAndCullingLeavesTheImageAsItWas() throws Exception {
    Scene s = zoomedIso();
    LocalRenderer.Frame culled = new LocalRenderer(conf, vol).renderFrame(s, 0, 16);
    int planned = new RenderPlan(s, meta, true).bricks(0).size();
    assertEquals(planned, culled.bricksRead, "the plan's bricks and no others");
    assertTrue(planned < meta.bricks.size(), "zoom and the iso value cull some of the " + meta.bricks.size() + " bricks");
    Configuration all = new Configuration(conf);
    all.setBoolean(RenderKeys.CULL.key(), false);
    LocalRenderer.Frame full = new LocalRenderer(all, vol).renderFrame(s, 0, 16);
    assertEquals(meta.bricks.size(), full.bricksRead);
    assertArrayEquals(full.raw, culled.raw, "culling never changes the image");
    assertTrue(org.volmr.testutil.Images.spread(full.raw) > 0, "the surface is in view");
  }

  static Scene orbit(String mode) {
    SceneSpec s = new SceneSpec();
    s.projection = mode;
    s.view = "30,20";
    s.frames = 4;
    s.orbit = 100;
    s.width = 40;
    s.height = 36;
    if (mode.equals("iso")) {
      s.iso = 0.75;
    }
    return s.build();
  }

  @Test
  void aSequenceKeepsBricksOnTheDeviceAndMakesTheImagesRenderFrameMakes() throws Exception {
    // the kernels as they are (three may cast at once); packets that test cells once a brick renders
    // twice per upload (the sequence's resident kernels are told the scene's 4 frames, renderFrame's
    // 1); one ray per work-item (GPUs); one kernel at a time; no streaming
    String[][] kernelSettings = {{}, {org.volmr.cl.ClKeys.PACKET_SKIP_RENDERS.key(), "2"}, {org.volmr.cl.ClKeys.PACKET.key(), "0"},
        {RenderKeys.KERNELS_AT_ONCE.key(), "1"}, {RenderKeys.STREAMING.key(), "false"}};
    for (String[] ks : kernelSettings) {
      Configuration k = new Configuration(conf);
      if (ks.length > 0) {
        k.set(ks[0], ks[1]);
      }
      sequenceMatchesRenderFrame(k, String.join("=", ks));
    }
  }

  private void sequenceMatchesRenderFrame(Configuration conf, String kernelSetting) throws Exception {
    for (String mode : new String[] {"mip", "dvr", "iso"}) {
      Scene scene = orbit(mode);
      LocalRenderer plain = new LocalRenderer(conf, vol);
      LocalRenderer.Frame[] expected = new LocalRenderer.Frame[scene.frames];
      java.util.Set<Integer> planned = new java.util.HashSet<>();
      RenderPlan plan = new RenderPlan(scene, meta, true);
      for (int f = 0; f < scene.frames; f++) {
        expected[f] = plain.renderFrame(scene, f, 16);
        plan.bricks(f).forEach(b -> planned.add(b.index));
      }
      assertTrue(org.volmr.testutil.Images.spread(expected[0].raw) > 0, mode + ": something in view");
      // every brick resident, none, and some: about 40 kB a brick here, so 1 MiB keeps about a third of the plan's
      for (int mib : new int[] {1024, 0, 1}) {
        Configuration c = new Configuration(conf);
        c.setInt(RenderKeys.RESIDENT_MIB.key(), mib);
        ClObjects.Kind mem = ClObjects.Kind.MEM;
        long memBefore = ClObjects.live(mem);
        try (LocalRenderer.Sequence q = new LocalRenderer(c, vol).sequence(scene, 16)) {
          // frames in any order, one twice
          for (int f : new int[] {0, 1, 2, 3, 1}) {
            LocalRenderer.Frame got = q.render(f);
            String what = mode + " " + kernelSetting + ", " + mib + " MiB resident, frame " + f;
            assertArrayEquals(expected[f].raw, got.raw, what + ": the image renderFrame makes, bit for bit");
            assertEquals(expected[f].samplesTaken, got.samplesTaken, what + ": samples of this frame alone");
            assertEquals(expected[f].latticeSamples, got.latticeSamples, what);
            assertEquals(expected[f].bricksRead, got.bricksRead, what);
            assertEquals(expected[f].fragments, got.fragments, what);
          }
          if (mib == 1024) {
            assertEquals(planned.size(), q.residentBricks(), mode + ": every brick the orbit needs stays");
          } else if (mib == 0) {
            assertEquals(0, q.residentBricks(), mode);
          } else {
            assertTrue(q.residentBricks() > 0 && q.residentBricks() < planned.size(),
                mode + ": some of the " + planned.size() + " bricks stay, not all: " + q.residentBricks());
            assertTrue(q.residentBytes() <= 1 << 20, mode + ": within the budget");
          }
          assertTrue(ClObjects.live(mem) > memBefore, "the resident bricks hold device buffers");
        }
        assertEquals(memBefore, ClObjects.live(mem), mode + ", " + mib + " MiB: closing the sequence releases every buffer");
      }
    }
  }

  @Test
  void aCorruptBrickFailsNamingItUnlessChecksAreOff() throws Exception {
    Path copy = tmp.resolve("corrupt");
    CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--ghost", "2", "--out", copy.toString()).ok();
    org.apache.hadoop.fs.Path dir = new org.apache.hadoop.fs.Path(copy.toUri());
    // flip one voxel byte in the middle of the record of a brick every view needs (the centre brick)
    int[] c = meta.grid().counts();
    int centre = meta.grid().index(c[0] / 2, c[1] / 2, c[2] / 2);
    Corrupt.flipVoxelByte(copy, meta, meta.bricks.get(centre), 0x40);
    SceneSpec s = new SceneSpec();
    s.view = "+z";
    VolumeFormatException e = assertThrows(VolumeFormatException.class,
        () -> new LocalRenderer(conf, dir).renderFrame(s.build(), 0, 16));
    assertTrue(e.getMessage().contains("brick " + centre) && e.getMessage().contains("CRC32C")
        && e.getMessage().contains(meta.bricksFile), e.getMessage());
    Configuration unchecked = new Configuration(conf);
    unchecked.setBoolean(StoreKeys.VERIFY_CHECKSUMS.key(), false);
    assertEquals(new RenderPlan(s.build(), meta, true).bricks(0).size(),
        new LocalRenderer(unchecked, dir).renderFrame(s.build(), 0, 16).bricksRead, "with checks off the render goes on");
  }

  /** The trade-off precision knob and import --requantize share one rule: the same bytes on screen. */
  @Test
  void requantisedViewRendersWhatARequantisingImportRenders() throws Exception {
    for (String type : new String[] {"uint8", "uint16"}) {
      Path q = tmp.resolve("q-" + type);
      CliRunner.run(conf, "import", nrrd.toString(), "--brick", "8", "--ghost", "2", "--requantize", type, "--out",
          q.toString()).ok();
      LocalRenderer imported = new LocalRenderer(conf, new org.apache.hadoop.fs.Path(q.toUri()));
      LocalRenderer view = new LocalRenderer(conf, vol).requantized(DType.parse(type));
      assertEquals(imported.meta().valueScale, view.meta().valueScale, type + " scale");
      assertEquals(imported.meta().valueOffset, view.meta().valueOffset, type + " offset");
      for (BrickInfo b : imported.meta().bricks) {
        BrickInfo v = view.meta().bricks.get(b.index);
        assertEquals(b.min, v.min, type + " brick " + b.index + " min");
        assertEquals(b.max, v.max, type + " brick " + b.index + " max");
      }
      for (String p : new String[] {"mip", "dvr", "iso"}) {
        SceneSpec s = new SceneSpec();
        s.projection = p;
        s.view = "35,25";
        s.width = 30;
        s.height = 30;
        if ("iso".equals(p)) {
          s.iso = 0.5;
        }
        float[] a = imported.renderFrame(s.build(), 0, 16).raw;
        float[] b = view.renderFrame(s.build(), 0, 16).raw;
        assertArrayEquals(a, b, type + " " + p + ": the requantised view equals the requantised import");
      }
    }
  }
}
