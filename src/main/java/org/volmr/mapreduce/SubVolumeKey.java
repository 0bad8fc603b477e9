package org.volmr.mapreduce;

import java.io.DataInput;
import java.io.DataOutput;
import java.io.IOException;
import org.apache.hadoop.io.WritableComparable;
import org.volmr.render.FrameGeometry;
import org.volmr.scene.Camera;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;

/**
 * Map input key: everything a mapper needs to render one brick for one frame. The fields of
 * Guan's design: the brick offset (owned origin and size, stored origin with ghosts), the screen
 * footprint offset and size, the transform (the frame's camera basis, centre, extent and the
 * sampling lattice t0, dt, whether it is jittered and its seed), the resampling mode, the 3D zoom
 * and 2D scale, and the projection; plus the frame. Orders by (frame, brick).
 */
public final class SubVolumeKey implements WritableComparable<SubVolumeKey> {
  private int frame;
  private int brick;
  private final int[] brickOrigin = new int[3];
  private final int[] brickSize = new int[3];
  private final int[] storedOrigin = new int[3];
  /** x0, y0, w, h in pixels. */
  private final int[] footprint = new int[4];
  /** dir, right, up, centre (3 each), width, height, distance, lattice base, dt, near, far. */
  private final double[] transform = new double[19];
  private Camera.Kind cameraKind = Camera.Kind.ORTHOGRAPHIC;
  private boolean planeCutting;
  private boolean singlePlane;
  /** Whether each ray's lattice is jittered ({@link FrameGeometry#jittered}), and the seed it hashes. */
  private boolean jitter;
  private long jitterSeed;
  private int pixelsX;
  private int pixelsY;
  private Interpolation resampling = Interpolation.TRILINEAR;
  private double zoom = 1;
  private double scale = 1;
  private Projection projection = Projection.MIP;

  public void set(int frame, int brick, int[] origin, int[] size, int[] stored, int[] footprint, FrameGeometry g,
      Interpolation resampling, double zoom, double scale, Projection projection) {
    this.frame = frame;
    this.brick = brick;
    System.arraycopy(origin, 0, brickOrigin, 0, 3);
    System.arraycopy(size, 0, brickSize, 0, 3);
    System.arraycopy(stored, 0, storedOrigin, 0, 3);
    System.arraycopy(footprint, 0, this.footprint, 0, 4);
    Camera c = g.camera();
    System.arraycopy(c.dir(), 0, transform, 0, 3);
    System.arraycopy(c.right(), 0, transform, 3, 3);
    System.arraycopy(c.up(), 0, transform, 6, 3);
    System.arraycopy(c.centre(), 0, transform, 9, 3);
    transform[12] = c.width();
    transform[13] = c.height();
    transform[14] = c.distance();
    transform[15] = g.t0();
    transform[16] = g.dt();
    transform[17] = g.near();
    transform[18] = g.far();
    cameraKind = c.kind();
    planeCutting = g.planeCutting();
    singlePlane = g.singlePlane();
    jitter = g.isJittered();
    jitterSeed = g.jitterSeed();
    pixelsX = c.pixelsX();
    pixelsY = c.pixelsY();
    this.resampling = resampling;
    this.zoom = zoom;
    this.scale = scale;
    this.projection = projection;
  }

  public int frame() {
    return frame;
  }

  public int brick() {
    return brick;
  }

  public int[] brickOrigin() {
    return brickOrigin.clone();
  }

  public int[] brickSize() {
    return brickSize.clone();
  }

  public int[] storedOrigin() {
    return storedOrigin.clone();
  }

  /** Screen footprint (x0, y0, w, h). */
  public int[] footprint() {
    return footprint.clone();
  }

  public Interpolation resampling() {
    return resampling;
  }

  public double zoom() {
    return zoom;
  }

  public double scale() {
    return scale;
  }

  public Projection projection() {
    return projection;
  }

  /** The frame's camera. */
  public Camera camera() {
    double[] t = transform;
    return new Camera(cameraKind, new double[] {t[0], t[1], t[2]}, new double[] {t[3], t[4], t[5]},
        new double[] {t[6], t[7], t[8]}, new double[] {t[9], t[10], t[11]}, t[12], t[13], pixelsX, pixelsY, t[14]);
  }

  /** The frame's sampling lattice over a volume with this voxel spacing. */
  public FrameGeometry geometry(double[] spacing) {
    FrameGeometry g = new FrameGeometry(camera(), spacing, transform[16], transform[15], planeCutting, transform[17],
        transform[18], singlePlane);
    return jitter ? g.jittered(frame, jitterSeed) : g;
  }

  @Override
  public void write(DataOutput out) throws IOException {
    out.writeInt(frame);
    out.writeInt(brick);
    for (int v : brickOrigin) {
      out.writeInt(v);
    }
    for (int v : brickSize) {
      out.writeInt(v);
    }
    for (int v : storedOrigin) {
      out.writeInt(v);
    }
    for (int v : footprint) {
      out.writeInt(v);
    }
    for (double v : transform) {
      out.writeDouble(v);
    }
    out.writeInt(pixelsX);
    out.writeInt(pixelsY);
    out.writeByte(resampling.ordinal());
    out.writeDouble(zoom);
    out.writeDouble(scale);
    out.writeByte(projection.ordinal());
    out.writeByte(cameraKind.ordinal());
    out.writeBoolean(planeCutting);
    out.writeBoolean(singlePlane);
    out.writeBoolean(jitter);
    out.writeLong(jitterSeed);
  }

  @Override
  public void readFields(DataInput in) throws IOException {
    frame = in.readInt();
    brick = in.readInt();
    for (int a = 0; a < 3; a++) {
      brickOrigin[a] = in.readInt();
    }
    for (int a = 0; a < 3; a++) {
      brickSize[a] = in.readInt();
    }
    for (int a = 0; a < 3; a++) {
      storedOrigin[a] = in.readInt();
    }
    for (int a = 0; a < 4; a++) {
      footprint[a] = in.readInt();
    }
    for (int a = 0; a < transform.length; a++) {
      transform[a] = in.readDouble();
    }
    pixelsX = in.readInt();
    pixelsY = in.readInt();
    resampling = Interpolation.values()[in.readByte()];
    zoom = in.readDouble();
    scale = in.readDouble();
    projection = Projection.values()[in.readByte()];
    cameraKind = Camera.Kind.values()[in.readByte()];
    planeCutting = in.readBoolean();
    singlePlane = in.readBoolean();
    jitter = in.readBoolean();
    jitterSeed = in.readLong();
  }

  @Override
  public int compareTo(SubVolumeKey o) {
    int c = Integer.compare(frame, o.frame);
    return c != 0 ? c : Integer.compare(brick, o.brick);
  }

  @Override
  public boolean equals(Object o) {
    if (!(o instanceof SubVolumeKey)) {
      return false;
    }
    SubVolumeKey k = (SubVolumeKey) o;
    return frame == k.frame && brick == k.brick && java.util.Arrays.equals(transform, k.transform)
        && java.util.Arrays.equals(footprint, k.footprint) && resampling == k.resampling && projection == k.projection
        && zoom == k.zoom && scale == k.scale && cameraKind == k.cameraKind && planeCutting == k.planeCutting && singlePlane == k.singlePlane
        && jitter == k.jitter && jitterSeed == k.jitterSeed && pixelsX == k.pixelsX && pixelsY == k.pixelsY
        && java.util.Arrays.equals(brickOrigin, k.brickOrigin) && java.util.Arrays.equals(brickSize, k.brickSize)
        && java.util.Arrays.equals(storedOrigin, k.storedOrigin);
  }

  @Override
  public int hashCode() {
    return frame * 31 + brick;
  }

  @Override
  public String toString() {
    return "frame " + frame + " brick " + brick;
  }
}
