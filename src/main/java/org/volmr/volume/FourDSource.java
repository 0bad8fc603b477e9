package org.volmr.volume;

import java.io.Closeable;
import java.io.IOException;

/**
 * The timesteps of one file read in order from its one stream: a 4-D NIfTI ({@code dim[0]} 4) or
 * NRRD ({@code dimension 4}) whose slowest axis is time, or a 3-D file as a series of one. Each
 * timestep is a {@link VolumeSource} of the 3-D dims that reads the next {@code dims[2]} z-slices;
 * closing a timestep leaves the stream open, closing this closes it.
 */
public final class FourDSource implements Closeable {
  private final VolumeSource whole;
  private final int[] dims;
  private final int count;
  private int next;
  private int readInCurrent;
  /** A series of one handed its own source out, which its caller now owns. */
  private boolean handedOver;

  /**
   * @param whole the file's voxels as one 3-D source of {@code dims[2] * count} z-slices, every
   *     timestep's slices after the previous one's
   */
  FourDSource(VolumeSource whole, int[] dims, int count) {
    this.whole = whole;
    this.dims = dims.clone();
    this.count = count;
  }

  /** A 3-D source as a series of one. */
  public static FourDSource of(VolumeSource volume) {
    return new FourDSource(volume, volume.dims(), 1);
  }

  /** Timesteps in the file. */
  public int count() {
    return count;
  }

  /** Voxel counts of each timestep. */
  public int[] dims() {
    return dims.clone();
  }

  /**
   * The next timestep, its slices after the previous timestep's (which must have been read
   * whole). A series of one gives the file's own source, named as it, which the caller then
   * closes.
   */
  public VolumeSource next() {
    if (next >= count) {
      throw new IllegalStateException(whole.name() + ": all " + count + " timesteps were read");
    }
    if (next > 0 && readInCurrent != dims[2]) {
      throw new IllegalStateException(whole.name() + ": timestep " + (next - 1) + " was not read whole");
    }
    int t = next++;
    readInCurrent = 0;
    if (count == 1) {
      handedOver = true; // the caller closes it
      return whole;
    }
    return new Timestep(whole.name() + ", timestep " + t, t);
  }

  @Override
  public void close() throws IOException {
    if (!handedOver) {
      whole.close();
    }
  }

  /** One timestep's view of the stream. */
  private final class Timestep implements VolumeSource {
    private final String name;
    private final int t;

    Timestep(String name, int t) {
      this.name = name;
      this.t = t;
    }

    @Override
    public int[] dims() {
      return dims.clone();
    }

    @Override
    public double[] spacing() {
      return whole.spacing();
    }

    @Override
    public DType dtype() {
      return whole.dtype();
    }

    @Override
    public String name() {
      return name;
    }

    @Override
    public void readSlices(int nz, byte[] dst, int offset) throws IOException {
      if (nz < 0 || nz > dims[2] - readInCurrent) {
        throw new IllegalArgumentException(name + ": asked for " + nz + " z-slices at slice " + readInCurrent
            + " of a timestep with " + dims[2]);
      }
      whole.readSlices(nz, dst, offset);
      readInCurrent += nz;
    }

    @Override
    public java.util.List<String> warnings() {
      return t == 0 ? whole.warnings() : java.util.List.of();
    }

    @Override
    public SourceOrientation orientation() {
      return whole.orientation();
    }

    @Override
    public Affine affine() {
      return whole.affine();
    }

    @Override
    public void close() {
      // the stream belongs to the file's FourDSource
    }
  }
}
