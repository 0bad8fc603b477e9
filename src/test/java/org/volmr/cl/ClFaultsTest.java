package org.volmr.cl;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.Map;
import org.jocl.CL;
import org.jocl.CLException;
import org.jocl.cl_program;
import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.volmr.render.BrickRenderer;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.ClAssume;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.Brick;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.DType;
import org.volmr.volume.VolumeMeta;

/**
 * OpenCL faults in one line naming the device and the remedy: no device of the asked type or
 * platform, a kernel that does not build (the log's first error line), the device out of memory
 * (made deterministic by the {@code volmr.cl.max-device-memory} cap, checked before OpenCL is
 * called) and an OpenCL call failing for lack of memory; no object is left behind by a failure.
 */
class ClFaultsTest {
  static ClContext cl;

  @BeforeAll
  static void open() {
    ClAssume.openClAvailable();
    cl = ClContext.shared("", "auto");
  }

  private static void assertOneLine(String msg) {
    assertNotNull(msg);
    assertFalse(msg.contains("\n") || msg.contains("\r"), "one line: " + msg);
  }

  @Test
  void noDeviceOfTheAskedTypeListsWhatExistsAndTheRemedy() {
    // PoCL has no accelerator; skip where the machine has one
    ClException e;
    try {
      ClContext.open("", "accelerator").close();
      Assumptions.abort("this machine has an OpenCL accelerator");
      return;
    } catch (ClException x) {
      e = x;
    }
    assertOneLine(e.getMessage());
    assertTrue(e.getMessage().startsWith("no OpenCL device of type 'accelerator'"), e.getMessage());
    assertTrue(e.getMessage().contains("platform '" + cl.platformName() + "'"), "names the platforms found: " + e.getMessage());
    assertTrue(e.getMessage().contains("'" + cl.deviceName() + "'"), "names the devices found: " + e.getMessage());
    assertTrue(e.getMessage().contains("-D volmr.cl.device-type=auto"), "gives the remedy: " + e.getMessage());

    ClException p = assertThrows(ClException.class, () -> ClContext.open("no-such-vendor", "auto").close());
    assertOneLine(p.getMessage());
    assertTrue(p.getMessage().contains("matching 'no-such-vendor'") && p.getMessage().contains("-D volmr.cl.platform="),
        p.getMessage());
  }

  @Test
  void aKernelThatDoesNotBuildGivesOneLineWithTheFirstErrorLine() {
    long programs = ClObjects.live(ClObjects.Kind.PROGRAM);
    String src = "__kernel void k(__global float* a) {\n  a[0] = 1.0f;\n  a[1] = undefined_name;\n}\n";
    ClException e = assertThrows(ClException.class, () -> cl.build("broken.cl", src, "-cl-std=CL1.2"));
    assertOneLine(e.getMessage());
    assertTrue(e.getMessage().startsWith("building kernel broken.cl with '-cl-std=CL1.2' failed on " + cl.label()), e.getMessage());
    assertTrue(e.getMessage().contains("undefined_name") && e.getMessage().toLowerCase().contains("error"),
        "the log's first error line: " + e.getMessage());
    assertNotNull(e.buildLog(), "the whole log is kept");
    assertTrue(e.buildLog().contains("undefined_name"), e.buildLog());
    assertEquals(programs, ClObjects.live(ClObjects.Kind.PROGRAM), "the failed program is released");

    ClException o = assertThrows(ClException.class, () -> cl.build("ok.cl", "__kernel void k(__global float* a) { a[0] = X; }",
        "-D X=1.0f -cl-no-such-option"));
    assertOneLine(o.getMessage());
    assertTrue(o.getMessage().contains("'-D X=1.0f -cl-no-such-option' failed on " + cl.label()), o.getMessage());
    assertEquals(programs, ClObjects.live(ClObjects.Kind.PROGRAM), "the failed program is released");

    // the same source and options build: the failure above was the option's
    cl_program ok = cl.build("ok.cl", "__kernel void k(__global float* a) { a[0] = X; }", "-D X=1.0f");
    ClContext.releaseProgram(ok);
  }

  @Test
  void theLogsFirstErrorLineIsPicked() {
    assertEquals("<source>:3:10: error: use of undeclared identifier 'q'",
        ClContext.firstErrorLine("\n  <source>:2:1: warning: unused\n<source>:3:10: error: use of undeclared identifier 'q'\n a = q;\n"));
    assertEquals("first line", ClContext.firstErrorLine("\n first line\nsecond\n"));
    assertEquals("", ClContext.firstErrorLine(""));
  }

  /** A float32 volume of 4x3x2 bricks of 8^3 voxels (10^3 stored with ghosts inside) and a MIP scene of it. */
  static VolumeMeta meta() {
    return TestMetas.of(new int[] {32, 24, 16}, new int[] {8, 8, 8}, new double[] {1, 1, 1});
  }

  static Brick brick(VolumeMeta meta, int index, long seed) {
    BrickInfo b = meta.bricks.get(index);
    int n = b.storedSize[0] * b.storedSize[1] * b.storedSize[2];
    byte[] data = new byte[4 * n];
    java.nio.ByteBuffer buf = java.nio.ByteBuffer.wrap(data).order(java.nio.ByteOrder.LITTLE_ENDIAN);
    java.util.Random r = new java.util.Random(seed + index);
    for (int i = 0; i < n; i++) {
      buf.putFloat(r.nextFloat());
    }
    return new Brick(index, DType.FLOAT32, b.storedSize, data);
  }

  static Scene scene(String projection, int size) {
    SceneSpec s = new SceneSpec();
    s.projection = projection;
    s.view = "30,20";
    s.width = size;
    s.height = size;
    s.step = 0.7;
    return s.build();
  }

  @Test
  void theDeviceMemoryCapFailsTheBrickUploadInOneLineBeforeOpenClIsCalled() {
    VolumeMeta meta = meta();
    Map<ClObjects.Kind, Long> before = ClObjects.snapshot();
    int index = 5;
    BrickInfo b = meta.bricks.get(index);
    long brickBytes = 4L * b.storedSize[0] * b.storedSize[1] * b.storedSize[2];
    try (BrickRenderer r = new BrickRenderer(new ClKernels(cl, true, true, brickBytes - 1), scene("mip", 24), meta, 16)) {
      ClException e = assertThrows(ClException.class, () -> r.loadBrick(brick(meta, index, 1)));
      assertOneLine(e.getMessage());
      String dims = b.storedSize[0] + "x" + b.storedSize[1] + "x" + b.storedSize[2];
      assertTrue(e.getMessage().startsWith(cl.label() + " ran out of memory allocating " + ClContext.bytes(brickBytes)
          + " for brick 5 (" + dims + " voxels) ("), e.getMessage());
      assertTrue(e.getMessage().contains("limit " + ClContext.bytes(brickBytes - 1) + " (volmr.cl.max-device-memory)"), e.getMessage());
      assertTrue(e.getMessage().contains("import with a smaller --brick"), "the remedy: " + e.getMessage());
      assertEquals(null, e.getCause(), "refused before OpenCL was called");
    }
    assertEquals(before, ClObjects.snapshot(), "nothing left on the device after the failure");
  }

  @Test
  void theDeviceMemoryCapFailsTheRayBuffersInOneLine() throws Exception {
    VolumeMeta meta = meta();
    int index = 0;
    BrickInfo b = meta.bricks.get(index);
    long brickBytes = 4L * b.storedSize[0] * b.storedSize[1] * b.storedSize[2];
    // room for the brick and its skipping cells, none for the rays
    try (BrickRenderer r = new BrickRenderer(new ClKernels(cl, true, true, brickBytes + 64), scene("mip", 24), meta, 16)) {
      r.loadBrick(brick(meta, index, 2));
      ClException e = assertThrows(ClException.class, () -> r.render(0, b, (f, t, k, frag) -> { }));
      assertOneLine(e.getMessage());
      assertTrue(e.getMessage().startsWith(cl.label() + " ran out of memory allocating "), e.getMessage());
      assertTrue(e.getMessage().contains(" rays of brick 0 ("), e.getMessage());
    }
  }

  @Test
  void anOpenClCallOutOfMemoryBecomesOneLineWithTheRemedy() {
    for (int status : new int[] {CL.CL_MEM_OBJECT_ALLOCATION_FAILURE, CL.CL_OUT_OF_RESOURCES}) {
      ClException e = cl.failure(new CLException("clEnqueueWriteBuffer failed\nmore", status), "uploading brick 7");
      assertOneLine(e.getMessage());
      assertEquals(cl.label() + " ran out of memory uploading brick 7 (" + CL.stringFor_errorCode(status) + "): "
          + cl.memoryRemedy(), e.getMessage());
    }
    ClException other = cl.failure(new CLException("CL_INVALID_KERNEL_ARGS\nstack", CL.CL_INVALID_KERNEL_ARGS), "rendering");
    assertEquals(cl.label() + " failed rendering: CL_INVALID_KERNEL_ARGS", other.getMessage());
  }

  @Test
  void aNegativeOrMalformedCapIsABadParameter() {
    IllegalArgumentException neg = assertThrows(IllegalArgumentException.class,
        () -> ClKeys.maxDeviceMemory(k -> "volmr.cl.max-device-memory".equals(k) ? "-1" : null));
    assertTrue(neg.getMessage().startsWith("volmr.cl.max-device-memory"), neg.getMessage());
    IllegalArgumentException bad = assertThrows(IllegalArgumentException.class,
        () -> ClKeys.maxDeviceMemory(k -> "volmr.cl.max-device-memory".equals(k) ? "1G" : null));
    assertTrue(bad.getMessage().contains("'1G'"), bad.getMessage());
    assertEquals(0, ClKeys.maxDeviceMemory(k -> null));
  }
}
