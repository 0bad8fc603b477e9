package org.volmr.render;

import org.volmr.scene.LabelTable;

import org.volmr.scene.Camera;
import org.volmr.scene.Interpolation;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.scene.TransferFunction;
import org.volmr.volume.Volume;
import org.volmr.volume.VolumeMeta;

/**
 * The ground truth: plain Java, double precision, the whole volume at once, on the same lattice
 * ({@link FrameGeometry}) and with the same conventions as the OpenCL kernels. No Hadoop.
 */
public final class ReferenceRenderer {
  private Volume volume;
  private final VolumeMeta meta;
  private final Scene scene;
  private float[] isoMargins;
  private boolean preTable;
  /** The volume's label map (owned voxels, x fastest, unsigned 16-bit), or null. */
  private short[] labels;

  public ReferenceRenderer(Volume volume, VolumeMeta meta, Scene scene) {
    this.volume = volume;
    this.meta = meta;
    this.scene = scene;
  }

  /**
   * Pre-integrated DVR through the kernels' table ({@link PreIntegration#tabled}), interpolated in
   * double, instead of each segment's exact integrals: the reference for the kernels' own
   * arithmetic, apart from the table's resolution. Returns this.
   */
  public ReferenceRenderer withPreIntegrationTable() {
    this.preTable = true;
    return this;
  }

  /**
   * The volume's label map ({@link org.volmr.store.VolumeStore#readLabels}), which scenes with
   * labels ({@link Scene#packedLabels}) need; returns this.
   */
  public ReferenceRenderer withLabels(short[] labelMap) {
    this.labels = labelMap;
    int[] isoSet = scene.isoLabelSet();
    if (isoSet != null && labelMap != null) {
      // the isosurface of labels is the isosurface at 0.5 of their indicator
      float[] ind = new float[labelMap.length];
      BrickRenderer.indicator(labelMap, labelMap.length, isoSet, ind);
      this.volume = new Volume(volume.dims(), volume.spacing(), ind);
    }
    return this;
  }

  /** The label of the voxel nearest voxel coordinates (x, y, z), clamped to the volume as every sample is. */
  public int labelAt(double x, double y, double z) {
    int nx = volume.dim(0);
    int ny = volume.dim(1);
    int nz = volume.dim(2);
    return labels[nearest(x, nx) + nx * (nearest(y, ny) + ny * nearest(z, nz))] & 0xffff;
  }

  /** Raw image of one frame (see {@link Compositing}): W*H*channels, row-major, row 0 at the top. */
  public float[] renderRaw(int frame) {
    return renderRaw(frame, null);
  }

  /**
   * As {@link #renderRaw(int)}, but only the pixels where {@code only} is true (row-major, one per
   * pixel) are rendered; the others are left 0. Null renders them all.
   */
  public float[] renderRaw(int frame, boolean[] only) {
    FrameGeometry lattice = new FrameGeometry(scene, frame, meta);
    Camera cam = lattice.camera();
    Projection proj = scene.projectionMode();
    Interpolation interp = scene.interpolationMode();
    int w = cam.pixelsX();
    int h = cam.pixelsY();
    int ch = proj.channels();
    float[] out = new float[w * h * ch];
    double[] lo = Scene.boxLo(meta);
    double[] hi = Scene.boxHi(meta);
    double[] sp = meta.spacing;
    double[] d = cam.dir();
    double[] o = new double[3];
    long[] range = new long[2];
    double[][] tf = proj == Projection.DVR ? scene.transferPoints(meta, frame) : null;
    float[] labelTable = scene.packedLabels();
    if (scene.readsLabels() && labels == null) {
      throw new IllegalStateException("a scene with labels needs the volume's label map (withLabels)");
    }
    double ratio = proj == Projection.DVR ? scene.opacityRatio(meta) : 0;
    PreIntegration pre = null;
    if (scene.preIntegrated()) {
      pre = new PreIntegration(tf);
      if (preTable) {
        pre = pre.tabled(meta.valueRange[0], meta.valueRange[1]);
      }
    }
    double[] rgba = new double[4];
    org.volmr.scene.Shading shading = scene.shadingFor(meta, frame);
    boolean gradient = proj == Projection.DVR && shading.needsGradient();
    double[] light = shading.lightDirection(cam);
    double[] halfway = shading.halfway(cam);
    double[] gr = new double[3];
    double[] qs = new double[3];
    double iso = scene.isoValue(meta, frame);
    // raw average and sum hold sums scaled as the kernels scale them (see Compositing.sumScale)
    double sumScale = Compositing.sumScale(scene, meta);
    double[] f = cam.dir();
    double[] chord = new double[2];
    double[] edge = new double[2];
    KeptRegion region = KeptRegion.of(scene, meta);
    if (proj == Projection.ISO) {
      isoMargins = new float[w * h];
    }
    for (int row = 0; row < h; row++) {
      for (int col = 0; col < w; col++) {
        int pix = row * w + col;
        if (only != null && !only[pix]) {
          continue;
        }
        FrameGeometry g = lattice.ray(col, row); // the ray's own lattice where jittered
        cam.rayOrigin(col, row, o);
        cam.rayDirection(col, row, d);
        // the samples and chord in the region kept (the volume's box, cut by a crop box and clip planes)
        int cut = region != null ? g.keptCut(o, d, region, range, chord) : g.rangeAndChord(o, d, lo, hi, range, chord);
        boolean hit = (cut & 1) != 0;
        boolean chordOk = (cut & 2) != 0;
        // a chord without a lattice sample takes one at its midpoint, weighted by its length (FrameGeometry.shortChord)
        boolean mid = g.shortChord(cut);
        double tMid = mid ? FrameGeometry.midpoint(chord) : 0;
        // the end samples of an integral stand for the chord's partial segments (FrameGeometry.edgeWeights)
        edge[0] = edge[1] = 0;
        if (mid) {
          hit = true;
          range[0] = 0;
          range[1] = 1;
          if (proj.integrates()) {
            g.shortChordWeights(d, chord, edge);
          }
        } else if (hit && proj.integrates() && chordOk) {
          g.edgeWeights(d, range, chord, edge);
        }
        if (proj == Projection.ISO) {
          double depth = Double.POSITIVE_INFINITY;
          double shade = 0;
          double margin = Double.POSITIVE_INFINITY;
          if (hit) {
            double prev = 0;
            boolean havePrev = false;
            double[] q = new double[3];
            for (long k = range[0]; k < range[1]; k++) {
              double t = mid ? tMid : g.t(d, k);
              for (int a = 0; a < 3; a++) {
                q[a] = (o[a] + t * d[a]) / sp[a];
              }
              double v = sample(interp, q[0], q[1], q[2]);
              margin = Math.min(margin, Math.abs(v - iso));
              if (v >= iso && (!havePrev || prev < iso)) {
                double idx = havePrev ? -1 + (iso - prev) / (v - prev) : 0;
                double c = d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
                depth = (t + idx * g.step(d)) * c;
                shade = isoShade(interp, q, sp, d);
                break;
              }
              prev = v;
              havePrev = true;
            }
          }
          out[2 * pix] = (float) depth;
          out[2 * pix + 1] = (float) shade;
          isoMargins[pix] = (float) margin;
        } else if (proj != Projection.DVR) {
          double m = proj == Projection.MIP ? Double.NEGATIVE_INFINITY : proj == Projection.MINIP ? Double.POSITIVE_INFINITY : 0;
          double n = 0;
          if (hit) {
            for (long k = range[0]; k < range[1]; k++) {
              double t = mid ? tMid : g.t(d, k);
              double qx = (o[0] + t * d[0]) / sp[0];
              double qy = (o[1] + t * d[1]) / sp[1];
              double qz = (o[2] + t * d[2]) / sp[2];
              if (labelTable != null && !LabelTable.inSet(labelTable, labelAt(qx, qy, qz))) {
                // --mask-labels: a sample whose label is outside the set does not count
                continue;
              }
              double v = sample(interp, qx, qy, qz);
              if (proj == Projection.MIP) {
                m = Math.max(m, v);
              } else if (proj == Projection.MINIP) {
                m = Math.min(m, v);
              } else {
                double wk = weight(k, range, edge);
                m += wk * v;
                n += wk;
              }
            }
          }
          if (proj.channels() == 2) {
            out[2 * pix] = (float) (m * sumScale);
            out[2 * pix + 1] = (float) n;
          } else {
            out[pix] = (float) (proj == Projection.SUM ? m * g.step(d) * sumScale : m);
          }
        } else {
          double cr = 0;
          double cg = 0;
          double cb = 0;
          double ca = 0;
          if (hit && pre != null) {
            // pre-integrated: the entry segment, the segments between consecutive samples, the exit one
            double thick = ratio * g.step(d) / g.dt();
            double prev = 0;
            double[] seg = new double[4];
            for (long k = range[0]; k <= range[1] && ca < scene.ertThreshold; k++) {
              double a;
              double b;
              double len;
              if (k == range[1]) {
                a = b = prev;
                len = edge[1] + 0.5;
              } else {
                double t = mid ? tMid : g.t(d, k);
                b = sample(interp, (o[0] + t * d[0]) / sp[0], (o[1] + t * d[1]) / sp[1], (o[2] + t * d[2]) / sp[2]);
                a = k == range[0] ? b : prev;
                len = k == range[0] ? edge[0] + 0.5 : 1;
                prev = b;
              }
              pre.segment(a, b, seg);
              if (seg[3] > 0 && len > 0) {
                double alpha = -Math.expm1(-thick * len * seg[3]);
                double tr = 1 - ca;
                cr += tr * alpha * seg[0] / seg[3];
                cg += tr * alpha * seg[1] / seg[3];
                cb += tr * alpha * seg[2] / seg[3];
                ca += tr * alpha;
              }
            }
          } else if (hit) {
            for (long k = range[0]; k < range[1]; k++) {
              double t = mid ? tMid : g.t(d, k);
              for (int a = 0; a < 3; a++) {
                qs[a] = (o[a] + t * d[a]) / sp[a];
              }
              double v = sample(interp, qs[0], qs[1], qs[2]);
              TransferFunction.evaluate(tf, v, rgba);
              if (labelTable != null) {
                // the nearest voxel's label colours the sample (LabelTable's rule)
                LabelTable.apply(labelTable, labelAt(qs[0], qs[1], qs[2]), rgba);
              }
              if (gradient && rgba[3] > 0) {
                // shading and gradient opacity (org.volmr.scene.Shading): only where the sample has opacity
                gradient(interp, qs, sp, gr);
                rgba[3] *= shading.gradientOpacity(Math.sqrt(gr[0] * gr[0] + gr[1] * gr[1] + gr[2] * gr[2]));
                if (shading.shade) {
                  shading.light(rgba, gr, light, halfway);
                }
              }
              double a = correctOpacity(rgba[3], ratio * g.step(d) / g.dt() * weight(k, range, edge));
              double tr = 1 - ca;
              cr += tr * rgba[0] * a;
              cg += tr * rgba[1] * a;
              cb += tr * rgba[2] * a;
              ca += tr * a;
              if (ca >= scene.ertThreshold) {
                break;
              }
            }
          }
          out[4 * pix] = (float) cr;
          out[4 * pix + 1] = (float) cg;
          out[4 * pix + 2] = (float) cb;
          out[4 * pix + 3] = (float) ca;
        }
      }
    }
    return out;
  }

  /** Length weight, in steps, of lattice sample k of a ray whose samples in the volume are {@code range}. */
  private static double weight(long k, long[] range, double[] edge) {
    return 1 + (k == range[0] ? edge[0] : 0) + (k == range[1] - 1 ? edge[1] : 0);
  }

  /**
   * The gradient at voxel coordinates q into {@code gr}, value units per world unit: central
   * differences of the interpolated field one voxel each way ({@link org.volmr.scene.Shading#GRADIENT_H}),
   * samples beyond the faces clamped as every sample is.
   */
  private void gradient(Interpolation interp, double[] q, double[] sp, double[] gr) {
    for (int a = 0; a < 3; a++) {
      double[] p1 = q.clone();
      double[] p0 = q.clone();
      p1[a] += 1;
      p0[a] -= 1;
      gr[a] = (sample(interp, p1[0], p1[1], p1[2]) - sample(interp, p0[0], p0[1], p0[2])) / (2 * sp[a]);
    }
  }

  /** Headlight shading from the central-difference gradient (one voxel each way) at voxel coordinates q. */
  private double isoShade(Interpolation interp, double[] q, double[] sp, double[] d) {
    double[] gr = new double[3];
    gradient(interp, q, sp, gr);
    double gn = Math.sqrt(gr[0] * gr[0] + gr[1] * gr[1] + gr[2] * gr[2]);
    double c = gn > 0 ? Math.min(1, Math.abs(gr[0] * d[0] + gr[1] * d[1] + gr[2] * d[2]) / gn) : 1;
    return LightModel.shade(c);
  }

  /**
   * After an isosurface render: per pixel, the smallest |sample - iso| met up to the hit. Where it
   * is within float rounding of 0 the hit is ambiguous (float and double may pick different samples).
   */
  public float[] isoMargins() {
    return isoMargins;
  }

  /** Final image of one frame (see {@link Compositing#finish}). */
  public float[] render(int frame) {
    return render(frame, null);
  }

  /** Final image of the pixels {@code only} names ({@link #renderRaw(int, boolean[])}); the other pixels' values mean nothing. */
  public float[] render(int frame, boolean[] only) {
    int[] size = scene.imageSize(meta);
    if (only != null && only.length != size[0] * size[1]) {
      throw new IllegalArgumentException("pixel mask holds " + only.length + " entries for a " + size[0] + "x" + size[1] + " image");
    }
    return Compositing.finish(scene.projectionMode(), renderRaw(frame, only), size[0] * size[1], scene, meta);
  }

  /** Opacity of a sample {@code ratio} unit distances thick: {@code 1 - (1 - a)^ratio}, stably. */
  public static double correctOpacity(double a, double ratio) {
    if (a <= 0) {
      return 0;
    }
    if (a >= 1) {
      return 1;
    }
    if (ratio == 1) {
      return a;
    }
    return -Math.expm1(ratio * Math.log1p(-a));
  }

  /** The volume's value at voxel coordinates (x, y, z), voxel centres at integers. */
  public double sample(Interpolation interp, double x, double y, double z) {
    int nx = volume.dim(0);
    int ny = volume.dim(1);
    int nz = volume.dim(2);
    if (interp == Interpolation.NEAREST) {
      return volume.get(nearest(x, nx), nearest(y, ny), nearest(z, nz));
    }
    double cx = clamp(x, nx);
    double cy = clamp(y, ny);
    double cz = clamp(z, nz);
    if (interp == Interpolation.CUBIC) {
      return cubic(cx, cy, cz, nx, ny, nz);
    }
    int x0 = (int) Math.floor(cx);
    int y0 = (int) Math.floor(cy);
    int z0 = (int) Math.floor(cz);
    int x1 = Math.min(x0 + 1, nx - 1);
    int y1 = Math.min(y0 + 1, ny - 1);
    int z1 = Math.min(z0 + 1, nz - 1);
    double fx = cx - x0;
    double fy = cy - y0;
    double fz = cz - z0;
    double c00 = lerp(volume.get(x0, y0, z0), volume.get(x1, y0, z0), fx);
    double c10 = lerp(volume.get(x0, y1, z0), volume.get(x1, y1, z0), fx);
    double c01 = lerp(volume.get(x0, y0, z1), volume.get(x1, y0, z1), fx);
    double c11 = lerp(volume.get(x0, y1, z1), volume.get(x1, y1, z1), fx);
    return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
  }

  private double cubic(double cx, double cy, double cz, int nx, int ny, int nz) {
    int x0 = (int) Math.floor(cx);
    int y0 = (int) Math.floor(cy);
    int z0 = (int) Math.floor(cz);
    double[] wx = catmullRom(cx - x0);
    double[] wy = catmullRom(cy - y0);
    double[] wz = catmullRom(cz - z0);
    double acc = 0;
    for (int k = 0; k < 4; k++) {
      int zz = Math.max(0, Math.min(nz - 1, z0 - 1 + k));
      double plane = 0;
      for (int j = 0; j < 4; j++) {
        int yy = Math.max(0, Math.min(ny - 1, y0 - 1 + j));
        double row = 0;
        for (int i = 0; i < 4; i++) {
          row += wx[i] * volume.get(Math.max(0, Math.min(nx - 1, x0 - 1 + i)), yy, zz);
        }
        plane += wy[j] * row;
      }
      acc += wz[k] * plane;
    }
    // Catmull-Rom overshoots its taps; past float's range the kernels saturate, and so does this
    return Math.max(-Float.MAX_VALUE, Math.min(Float.MAX_VALUE, acc));
  }

  /** Catmull-Rom weights of the taps at -1, 0, 1, 2 for fraction t. */
  static double[] catmullRom(double t) {
    double t2 = t * t;
    double t3 = t2 * t;
    return new double[] {0.5 * (-t3 + 2 * t2 - t), 0.5 * (3 * t3 - 5 * t2 + 2), 0.5 * (-3 * t3 + 4 * t2 + t), 0.5 * (t3 - t2)};
  }

  private static int nearest(double q, int n) {
    long i = (long) Math.floor(q + 0.5);
    return (int) Math.max(0, Math.min(n - 1, i));
  }

  private static double clamp(double q, int n) {
    return Math.max(0, Math.min(n - 1, q));
  }

  private static double lerp(double a, double b, double t) {
    return a + (b - a) * t;
  }
}
