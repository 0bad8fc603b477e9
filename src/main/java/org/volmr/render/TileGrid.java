package org.volmr.render;

/**
 * The global grid of fixed-size screen tiles every fragment is cut on, so all fragments of a
 * tile meet in one reducer whichever brick made them. Tiles are numbered row-major from the top
 * left; edge tiles are clipped to the image.
 */
public final class TileGrid {
  private final int width;
  private final int height;
  private final int tile;
  private final int tilesX;
  private final int tilesY;

  public TileGrid(int width, int height, int tileSize) {
    if (tileSize < 1) {
      throw new IllegalArgumentException("tile size must be >= 1, got " + tileSize);
    }
    this.width = width;
    this.height = height;
    this.tile = tileSize;
    this.tilesX = (width + tileSize - 1) / tileSize;
    this.tilesY = (height + tileSize - 1) / tileSize;
  }

  public int tileSize() {
    return tile;
  }

  public int tilesX() {
    return tilesX;
  }

  public int tilesY() {
    return tilesY;
  }

  public int tileCount() {
    return tilesX * tilesY;
  }

  public int width() {
    return width;
  }

  public int height() {
    return height;
  }

  /**
   * Copies a finished tile (a value covering exactly {@link #rect} of its tile) into a raw image of
   * this grid's size with {@code channels} interleaved channels.
   */
  public void place(Fragment tile, float[] raw, int channels) {
    int rowFloats = tile.width() * channels;
    for (int y = 0; y < tile.height(); y++) {
      System.arraycopy(tile.data(), y * rowFloats, raw, ((tile.y0() + y) * width + tile.x0()) * channels, rowFloats);
    }
  }

  /** Tile rectangle (x0, y0, w, h), clipped to the image. */
  public int[] rect(int index) {
    int tx = index % tilesX;
    int ty = index / tilesX;
    int x0 = tx * tile;
    int y0 = ty * tile;
    return new int[] {x0, y0, Math.min(tile, width - x0), Math.min(tile, height - y0)};
  }
}
