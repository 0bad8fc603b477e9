package org.volmr.tradeoff;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.Random;
import org.junit.jupiter.api.Test;

/** The metrics on cases whose answers are known in closed form. */
class ImageMetricsTest {
  static float[] random(int n, long seed) {
    Random r = new Random(seed);
    float[] a = new float[n];
    for (int i = 0; i < n; i++) {
      a[i] = r.nextFloat();
    }
    return a;
  }

  @Test
  void identicalImagesHaveNoError() {
    float[] a = random(40 * 30, 1);
    ImageMetrics.Result m = ImageMetrics.compare(a, a.clone(), 40, 30, 1, 1);
    assertEquals(0, m.rmse);
    assertEquals(0, m.maxAbs);
    assertEquals(Double.POSITIVE_INFINITY, m.psnr);
    assertEquals(1, m.ssim, 1e-12);
  }

  @Test
  void constantOffsetGivesThatRmseAndPsnr() {
    float[] a = random(32 * 24 * 3, 2);
    float[] b = new float[a.length];
    for (int i = 0; i < a.length; i++) {
      b[i] = a[i] + 0.125f;
    }
    ImageMetrics.Result m = ImageMetrics.compare(b, a, 32, 24, 3, 2.0);
    assertEquals(0.125, m.rmse, 1e-6);
    assertEquals(0.125, m.maxAbs, 1e-6);
    assertEquals(20 * Math.log10(2.0 / 0.125), m.psnr, 1e-4);
    // the structure is unchanged, only the luminance term drops below 1
    assertTrue(m.ssim < 1 && m.ssim > 0.9, "ssim " + m.ssim);
  }

  @Test
  void rmseAndMaxOfOneOutlier() {
    float[] a = new float[100];
    float[] b = new float[100];
    b[37] = 3;
    assertEquals(Math.sqrt(9.0 / 100), ImageMetrics.rmse(b, a, 10, 10, 1), 1e-12);
    assertEquals(3, ImageMetrics.maxAbs(b, a, 10, 10, 1), 0);
  }

  @Test
  void ssimOfConstantImagesIsTheLuminanceTerm() {
    int w = 20;
    int h = 16;
    float[] a = new float[w * h];
    float[] b = new float[w * h];
    java.util.Arrays.fill(a, 0.2f);
    java.util.Arrays.fill(b, 0.6f);
    double peak = 1;
    double c1 = 1e-4 * peak * peak;
    double x = 0.2f;
    double y = 0.6f;
    double expected = (2 * x * y + c1) / (x * x + y * y + c1);
    assertEquals(expected, ImageMetrics.ssim(a, b, w, h, 1, peak), 1e-9);
  }

  @Test
  void ssimScalesWithPeak() {
    // the same images with values and peak scaled by 100 have the same SSIM: C1 and C2 follow L
    float[] a = random(24 * 24, 3);
    float[] b = random(24 * 24, 4);
    float[] a100 = new float[a.length];
    float[] b100 = new float[b.length];
    for (int i = 0; i < a.length; i++) {
      a100[i] = a[i] * 100;
      b100[i] = b[i] * 100;
    }
    double s1 = ImageMetrics.ssim(a, b, 24, 24, 1, 1);
    double s100 = ImageMetrics.ssim(a100, b100, 24, 24, 1, 100);
    assertEquals(s1, s100, 1e-6);
    assertTrue(Math.abs(s1) < 0.2, "independent noise images are nearly uncorrelated: " + s1);
  }

  @Test
  void ssimOfANegatedImageIsNegative() {
    float[] a = random(30 * 30, 5);
    float[] b = new float[a.length];
    for (int i = 0; i < a.length; i++) {
      b[i] = 1 - a[i];
    }
    double s = ImageMetrics.ssim(a, b, 30, 30, 1, 1);
    assertTrue(s < -0.8, "anti-correlated structure: " + s);
  }

  @Test
  void ssimOfRgbIsTheMeanOfTheChannels() {
    int w = 24;
    int h = 20;
    float[] a = random(w * h * 3, 6);
    float[] b = a.clone();
    float[] g = new float[w * h];
    float[] ga = new float[w * h];
    Random r = new Random(7);
    for (int i = 0; i < w * h; i++) {
      // only green is disturbed
      b[3 * i + 1] = a[3 * i + 1] + 0.3f * (r.nextFloat() - 0.5f);
      g[i] = b[3 * i + 1];
      ga[i] = a[3 * i + 1];
    }
    double green = ImageMetrics.ssim(g, ga, w, h, 1, 1);
    assertTrue(green < 0.99, "green alone " + green);
    assertEquals((1 + green + 1) / 3, ImageMetrics.ssim(b, a, w, h, 3, 1), 1e-9);
  }

  @Test
  void ssimUsesTheGaussianWindowNotAGlobalMean() {
    // left half shifted up, right half down: global means agree, local ones do not
    int w = 40;
    int h = 40;
    float[] a = random(w * h, 8);
    float[] b = a.clone();
    for (int y = 0; y < h; y++) {
      for (int x = 0; x < w; x++) {
        b[y * w + x] += x < w / 2 ? 0.4f : -0.4f;
      }
    }
    assertTrue(ImageMetrics.ssim(b, a, w, h, 1, 1) < 0.9);
  }

  @Test
  void smallImagesUseASmallerWindowAndShapesAreChecked() {
    float[] a = random(5 * 7, 9);
    assertEquals(1, ImageMetrics.ssim(a, a, 5, 7, 1, 1), 1e-12);
    assertThrows(IllegalArgumentException.class, () -> ImageMetrics.rmse(a, new float[3], 5, 7, 1));
    assertThrows(IllegalArgumentException.class, () -> ImageMetrics.ssim(a, a, 5, 7, 1, 0));
  }
}
