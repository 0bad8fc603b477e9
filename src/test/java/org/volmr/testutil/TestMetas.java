package org.volmr.testutil;

import org.volmr.volume.BrickGrid;
import org.volmr.volume.BrickInfo;
import org.volmr.volume.VolumeMeta;

/** VolumeMeta for a brick grid without importing any voxels (geometry tests only). */
public final class TestMetas {
  private TestMetas() {}

  /** A float32 volume of {@code dims} with {@code spacing}, cut into bricks of {@code brick}, ghost 1. */
  public static VolumeMeta of(int[] dims, int[] brick, double[] spacing) {
    BrickGrid g = new BrickGrid(dims, brick, 1);
    VolumeMeta m = new VolumeMeta();
    m.source = "geometry-only";
    m.dims = dims.clone();
    m.spacing = spacing.clone();
    m.dtype = "float32";
    m.valueRange = new double[] {0, 1};
    m.brickSize = g.brickSize();
    m.ghost = g.ghost();
    for (int i = 0; i < g.brickCount(); i++) {
      BrickInfo b = new BrickInfo();
      b.index = i;
      b.grid = g.gridCoords(i);
      b.origin = g.origin(i);
      b.size = g.size(i);
      b.storedOrigin = g.storedOrigin(i);
      b.storedSize = g.storedSize(i);
      m.bricks.add(b);
    }
    return m;
  }
}
