package org.volmr.render;

import java.util.Locale;
import org.volmr.config.ConfigKey;
import org.volmr.scene.Camera;
import org.volmr.scene.Projection;
import org.volmr.scene.Scene;
import org.volmr.volume.VolumeMeta;

/**
 * The work a render asks for, bounded before it starts: the lattice samples along one ray, in one
 * frame and in the whole job, computed from the volume's dims and spacing, the step and the image
 * size ({@link RenderKeys#MAX_SAMPLES_PER_RAY}, {@link RenderKeys#MAX_SAMPLES_PER_FRAME},
 * {@link RenderKeys#MAX_SAMPLES_PER_JOB}); a step longer than every ray's path through the volume
 * (no ray would take a lattice sample, only its chord's midpoint); and a volume too small or too large in world units
 * for the cameras' double arithmetic. Each fails with one line naming the spacing or the step and
 * the remedy. The counts are upper bounds of what the lattice holds: a ray takes at most
 * {@code floor(chord / dt) + 1} samples, where the chord is the longest path through the volume's
 * box along the ray's direction (orthographic: {@code min over axes of extent / |dir|}; perspective
 * and look-at rays: the box's diagonal); an orthographic frame takes at most the box's volume over a
 * pixel's area and the step, plus one sample a ray.
 */
public final class RenderWork {
  /**
   * The smallest spacing a render takes, world units: below it the rays, which start at least one
   * world unit from the volume's centre, lose the precision of a sample position (a 32^3 volume of
   * spacing 1e-12 renders 2e-5 off, of 1e-15 1e-2 off, of 1e-20 blank).
   */
  public static final double MIN_SPACING = 1e-9;
  /**
   * The largest extent of a volume, world units (dims x spacing along an axis): the cameras square
   * world distances, which overflow past about 1e154 (a volume of spacing 1e300 rendered blank).
   */
  public static final double MAX_EXTENT = 1e150;
  /**
   * The farthest an eye may be from the point it looks at, in voxels of the smallest spacing: rays
   * start at the eye (or on its plane), so a sample position rounds to about this distance times
   * 2^-53, here 5e-7 voxel (an eye 1e20 world units away lost the image).
   */
  public static final double MAX_EYE_VOXELS = 0x1p32;

  private RenderWork() {}

  /** The bounds of a job, read from the configuration. */
  public static final class Limits {
    final long perRay;
    final long perFrame;
    final long perJob;

    public Limits(long perRay, long perFrame, long perJob) {
      this.perRay = perRay;
      this.perFrame = perFrame;
      this.perJob = perJob;
    }

    /** The limits {@code conf} sets, checked. */
    public static Limits of(ConfigKey.Lookup conf) {
      return new Limits(RenderKeys.MAX_SAMPLES_PER_RAY.getLong(conf, 1, Integer.MAX_VALUE),
          RenderKeys.MAX_SAMPLES_PER_FRAME.getLong(conf, 1, Long.MAX_VALUE),
          RenderKeys.MAX_SAMPLES_PER_JOB.getLong(conf, 1, Long.MAX_VALUE));
    }
  }

  /**
   * Checks that {@code meta} can serve {@code scene} ({@link Scene#requireServable}) and that the
   * render's work lies within the limits {@code conf} sets; returns the upper bound of the job's
   * lattice samples.
   *
   * @throws IllegalArgumentException one line naming the spacing or the step and the remedy
   */
  public static double require(Scene scene, VolumeMeta meta, ConfigKey.Lookup conf) {
    scene.requireServable(meta);
    KeptRegion.require(scene, meta);
    return require(scene, meta, Limits.of(conf));
  }

  /** As {@link #require(Scene, VolumeMeta, ConfigKey.Lookup)} with the limits given. */
  public static double require(Scene scene, VolumeMeta meta, Limits limits) {
    requireWorldSize(meta);
    boolean slice = scene.projectionMode() == Projection.SLICE;
    int[] size = scene.imageSize(meta);
    double rays = (double) size[0] * size[1];
    double dt = scene.worldStep(meta);
    double[] lo = Scene.boxLo(meta);
    double[] hi = Scene.boxHi(meta);
    double[] extent = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
    double diagonal = Math.sqrt(extent[0] * extent[0] + extent[1] * extent[1] + extent[2] * extent[2]);
    double job = 0;
    for (int f = 0; f < scene.frames; f++) {
      Camera c = scene.camera(f, meta);
      requireSomethingSampled(c, scene, lo, hi, f);
      if (slice) {
        // one plane: one sample a ray, whatever the step
        requireNearEye(c, scene, meta, f);
        job += rays;
        continue;
      }
      boolean parallel = c.kind() == Camera.Kind.ORTHOGRAPHIC;
      double chord = parallel ? chord(c.dir(), extent) : diagonal;
      if (dt > chord) {
        throw new IllegalArgumentException(String.format(Locale.ROOT, "%s voxels (%s world units) is longer than "
            + "every ray's path through the volume (at most %s world units%s), so no ray would take more than one sample "
            + "(its chord's midpoint): use a %s of at most %s", given(scene, "step", scene.step), num(dt), num(chord), at(scene, f),
            stepName(scene), num(chord / meta.minSpacing())));
      }
      double perRay = Math.floor(chord / dt) + 1;
      if (perRay > limits.perRay) {
        throw new IllegalArgumentException(String.format(Locale.ROOT, "%s samples along one ray%s (a path of %s world "
            + "units at a step of %s voxels of the smallest spacing, %s), more than volmr.render.max-samples-per-ray "
            + "allows (%d): use a larger %s (at least %s)%s", num(perRay), at(scene, f), num(chord), num(scene.step),
            num(meta.minSpacing()), limits.perRay, stepName(scene), num(chord / (limits.perRay - 1.0) / meta.minSpacing()),
            anisotropy(meta)));
      }
      double frame = rays * perRay;
      if (parallel) {
        double pixelArea = (c.width() / c.pixelsX()) * (c.height() / c.pixelsY());
        frame = Math.min(frame, extent[0] * extent[1] * extent[2] / pixelArea / dt + rays);
      }
      if (frame > limits.perFrame) {
        throw new IllegalArgumentException(String.format(Locale.ROOT, "up to %s samples in one frame%s (%dx%d rays of up "
            + "to %s samples at a step of %s voxels), more than volmr.render.max-samples-per-frame allows (%d): use a "
            + "larger %s, a smaller --size or a larger --scale%s", num(frame), at(scene, f), size[0], size[1],
            num(perRay), num(scene.step), limits.perFrame, stepName(scene), anisotropy(meta)));
      }
      requireNearEye(c, scene, meta, f);
      job += frame;
    }
    if (job > limits.perJob) {
      throw new IllegalArgumentException(String.format(Locale.ROOT, "up to %s samples over %d frames, more than "
          + "volmr.render.max-samples-per-job allows (%d): use fewer --frames, a larger --step or a smaller --size (or "
          + "raise the limit with -D volmr.render.max-samples-per-job=N)", num(job), scene.frames, limits.perJob));
    }
    return job;
  }

  /**
   * Checks the volume's size in world units: the smallest spacing at least {@link #MIN_SPACING}, every
   * extent at most {@link #MAX_EXTENT}.
   */
  static void requireWorldSize(VolumeMeta meta) {
    double[] sp = meta.spacing;
    String spacing = num(sp[0]) + "," + num(sp[1]) + "," + num(sp[2]);
    if (!(meta.minSpacing() >= MIN_SPACING)) {
      throw new IllegalArgumentException("the volume's spacing " + spacing + " is below " + num(MIN_SPACING)
          + " world units, too small for the cameras' arithmetic: import it again with the spacing in smaller units "
          + "(a larger --spacing)");
    }
    for (int a = 0; a < 3; a++) {
      if (!(meta.dims[a] * sp[a] <= MAX_EXTENT)) {
        throw new IllegalArgumentException("the volume's spacing " + spacing + " makes it " + num(meta.dims[a] * sp[a])
            + " world units across, more than the " + num(MAX_EXTENT) + " the cameras' arithmetic holds: import it "
            + "again with the spacing in larger units (a smaller --spacing)");
      }
    }
  }

  /**
   * Checks that frame {@code f} samples some of the volume: the clipping range {@code [near, far)}
   * meets the depths of the volume's box, and a slice's plane (unless swept) cuts it; else the
   * frame would be blank.
   */
  private static void requireSomethingSampled(Camera c, Scene scene, double[] lo, double[] hi, int f) {
    double min = Double.POSITIVE_INFINITY;
    double max = Double.NEGATIVE_INFINITY;
    double[] p = new double[3];
    for (int k = 0; k < 8; k++) {
      p[0] = (k & 1) == 0 ? lo[0] : hi[0];
      p[1] = (k & 2) == 0 ? lo[1] : hi[1];
      p[2] = (k & 4) == 0 ? lo[2] : hi[2];
      double d = c.depth(p);
      min = Math.min(min, d);
      max = Math.max(max, d);
    }
    if (scene.near >= max || scene.farDepth() <= min) {
      throw new IllegalArgumentException(String.format(Locale.ROOT, "%s and %s clip away the whole volume%s, "
          + "whose depths from the eye lie in [%s, %s]: give a range that meets it", given(scene, "near", scene.near),
          scene.far == null ? "--far (none)" : given(scene, "far", scene.far), at(scene, f), num(min), num(max)));
    }
    if (scene.projectionMode() == Projection.SLICE && !"slice".equals(scene.sweepParameter())) {
      double plane = c.distance() + scene.sliceOffset(f);
      if (plane < min || plane > max) {
        throw new IllegalArgumentException(String.format(Locale.ROOT, "%s puts the plane outside the volume%s, "
            + "so the image would be blank: give an offset from the centre between %s and %s",
            given(scene, "slice", scene.sliceOffset(f)),
            at(scene, f), num(min - c.distance()), num(max - c.distance())));
      }
    }
  }

  /**
   * Checks that frame {@code f}'s eye lies within {@link #MAX_EYE_VOXELS} of the point it looks at;
   * an eye given in a file (a scene's eye, a key camera) is named by the file and field.
   */
  private static void requireNearEye(Camera c, Scene scene, VolumeMeta meta, int f) {
    if (!(c.distance() <= MAX_EYE_VOXELS * meta.minSpacing())) {
      String origin = scene.eyeOrigin(f);
      boolean flag = origin != null && origin.startsWith("--");
      throw new IllegalArgumentException(String.format(Locale.ROOT, "%sthe eye%s is %s world units from the point looked "
          + "at, more than the 2^32 voxels (%s world units) within which rays keep their sample positions: %s",
          origin == null || flag ? "" : origin + ": ", at(scene, f), num(c.distance()),
          num(MAX_EYE_VOXELS * meta.minSpacing()), origin == null
              ? "import the volume again with less anisotropic --spacing (it has " + num(meta.spacing[0]) + ","
                  + num(meta.spacing[1]) + "," + num(meta.spacing[2]) + ")"
              : "move " + (flag ? "--eye" : "the eye") + " closer (an orthographic view looks the same from any "
                  + "distance; --zoom magnifies)"));
    }
  }

  /**
   * A scene's value as a message gives it, named by {@link Scene#origin}: {@code --step 64} for a
   * flag, {@code scene.json: field step: 64} for a file's field.
   */
  private static String given(Scene scene, String field, double value) {
    return scene.origin(field) + (scene.fromFlag(field) ? " " : ": ") + num(value);
  }

  /** The step as a remedy names it: {@code --step}, or {@code step (scene.json: field step)}. */
  private static String stepName(Scene scene) {
    return scene.fromFlag("step") ? "--step" : "step (" + scene.origin("step") + ")";
  }

  /** The longest path through a box of {@code extent} along the unit direction {@code d}. */
  static double chord(double[] d, double[] extent) {
    double c = Double.POSITIVE_INFINITY;
    for (int a = 0; a < 3; a++) {
      if (d[a] != 0) {
        c = Math.min(c, extent[a] / Math.abs(d[a]));
      }
    }
    return c;
  }

  private static String at(Scene scene, int frame) {
    return scene.frames == 1 ? "" : " in frame " + frame;
  }

  /** The remedy for a very anisotropic volume: its spacing, the step's unit, is the smallest axis's. */
  private static String anisotropy(VolumeMeta meta) {
    double[] sp = meta.spacing;
    double max = Math.max(sp[0], Math.max(sp[1], sp[2]));
    if (max <= 16 * meta.minSpacing()) {
      return "";
    }
    return ", or import the volume again with less anisotropic --spacing (it has " + num(sp[0]) + "," + num(sp[1]) + ","
        + num(sp[2]) + "; the step counts voxels of the smallest)";
  }

  /** A count or length, short: integers below 1e15 as integers, else three significant digits. */
  static String num(double v) {
    if (v == Math.rint(v) && Math.abs(v) < 1e15) {
      return Long.toString((long) v);
    }
    String[] g = String.format(Locale.ROOT, "%.3g", v).split("e");
    String mantissa = g[0].contains(".") ? g[0].replaceAll("\\.?0+$", "") : g[0];
    return g.length == 1 ? mantissa : mantissa + "e" + Integer.parseInt(g[1]);
  }
}
