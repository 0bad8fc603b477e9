package org.volmr.volume;

/**
 * A regular grid of bricks over a volume. Brick (i, j, k) owns voxels
 * {@code [i*B, min((i+1)*B, dim))} along each axis (edge bricks may be smaller: B need not divide
 * the dims) and stores {@code ghost} extra voxels on each side, clamped to the volume.
 * Brick indices run x fastest: {@code index = i + nx * (j + ny * k)}.
 */
public final class BrickGrid {
  /**
   * Most bricks a volume has: their entries must fit the largest volume.json VolMR reads
   * ({@link StrictJson#MAX_VOLUME_JSON_BYTES}: at most about 600 bytes an entry with every number
   * at its longest, checked by BrickGridTest; 2048^3 in bricks of 32 is 262,144).
   */
  public static final int MAX_BRICKS = 400_000;

  private final int[] dims;
  private final int[] brick;
  private final int ghost;
  private final int[] counts;

  public BrickGrid(int[] dims, int[] brickSize, int ghost) {
    if (dims.length != 3 || brickSize.length != 3) {
      throw new IllegalArgumentException("dims and brick size need 3 components");
    }
    if (ghost < 0) {
      throw new IllegalArgumentException("ghost width must be >= 0, got " + ghost);
    }
    this.dims = dims.clone();
    this.brick = new int[3];
    this.counts = new int[3];
    for (int a = 0; a < 3; a++) {
      if (dims[a] < 1) {
        throw new IllegalArgumentException("volume dims must be >= 1, got " + dims[a] + " along axis " + "xyz".charAt(a));
      }
      if (brickSize[a] < 1) {
        throw new IllegalArgumentException("brick size must be >= 1, got " + brickSize[a]);
      }
      brick[a] = Math.min(brickSize[a], dims[a]);
      counts[a] = (int) (((long) dims[a] + brick[a] - 1) / brick[a]);
    }
    // three counts near 2^31 overflow even a long (2^93): their product as a double decides, exactly below 2^53
    double count = (double) counts[0] * counts[1] * counts[2];
    if (count > MAX_BRICKS) {
      throw new IllegalArgumentException("too many bricks: dims " + dims[0] + "x" + dims[1] + "x" + dims[2] + " in bricks of "
          + brick[0] + "x" + brick[1] + "x" + brick[2] + " make " + String.format(java.util.Locale.ROOT,
          count < 1e15 ? "%.0f" : "%.3g", count) + " bricks (" + counts[0] + "x" + counts[1] + "x" + counts[2]
          + "), more than the " + MAX_BRICKS + " one volume.json holds; use a larger brick size");
    }
    this.ghost = ghost;
  }

  public BrickGrid(int[] dims, int brickSize, int ghost) {
    this(dims, new int[] {brickSize, brickSize, brickSize}, ghost);
  }

  public int[] dims() {
    return dims.clone();
  }

  /** Brick size per axis, clamped to the dims. */
  public int[] brickSize() {
    return brick.clone();
  }

  public int ghost() {
    return ghost;
  }

  /** Bricks per axis. */
  public int[] counts() {
    return counts.clone();
  }

  public int brickCount() {
    return counts[0] * counts[1] * counts[2];
  }

  public int index(int i, int j, int k) {
    return i + counts[0] * (j + counts[1] * k);
  }

  /** Grid coordinates (i, j, k) of a brick index. */
  public int[] gridCoords(int index) {
    checkIndex(index);
    int i = index % counts[0];
    int j = (index / counts[0]) % counts[1];
    int k = index / (counts[0] * counts[1]);
    return new int[] {i, j, k};
  }

  /** First voxel the brick owns, per axis. */
  public int[] origin(int index) {
    int[] g = gridCoords(index);
    return new int[] {g[0] * brick[0], g[1] * brick[1], g[2] * brick[2]};
  }

  /** Voxels the brick owns, per axis. */
  public int[] size(int index) {
    int[] o = origin(index);
    return new int[] {
      Math.min(brick[0], dims[0] - o[0]), Math.min(brick[1], dims[1] - o[1]), Math.min(brick[2], dims[2] - o[2])
    };
  }

  /** First stored voxel (owned region widened by the ghost width, clamped to the volume). */
  public int[] storedOrigin(int index) {
    int[] o = origin(index);
    return new int[] {Math.max(0, o[0] - ghost), Math.max(0, o[1] - ghost), Math.max(0, o[2] - ghost)};
  }

  /** Stored voxels per axis. */
  public int[] storedSize(int index) {
    int[] o = origin(index);
    int[] s = size(index);
    int[] so = storedOrigin(index);
    int[] r = new int[3];
    for (int a = 0; a < 3; a++) {
      r[a] = Math.min(dims[a], o[a] + s[a] + ghost) - so[a];
    }
    return r;
  }

  private void checkIndex(int index) {
    if (index < 0 || index >= brickCount()) {
      throw new IllegalArgumentException("brick index " + index + " outside 0.." + (brickCount() - 1));
    }
  }
}
