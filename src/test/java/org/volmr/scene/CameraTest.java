package org.volmr.scene;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.SplittableRandom;
import org.junit.jupiter.api.Test;

/** The camera conventions documented on {@link Camera#frame} and {@link ViewSpec}. */
class CameraTest {
  private static final double[] LO = {-0.5, -0.5, -0.5};

  private static double[] hi(int[] dims, double[] sp) {
    return new double[] {(dims[0] - 0.5) * sp[0], (dims[1] - 0.5) * sp[1], (dims[2] - 0.5) * sp[2]};
  }

  private static double[] lo(double[] sp) {
    return new double[] {-0.5 * sp[0], -0.5 * sp[1], -0.5 * sp[2]};
  }

  private static double dot(double[] a, double[] b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  }

  @Test
  void viewSpecDirections() {
    assertArrayEquals(new double[] {1, 0, 0}, ViewSpec.of(0, 0).direction(), 0.0);
    assertArrayEquals(new double[] {0, 1, 0}, ViewSpec.of(90, 0).direction(), 0.0);
    assertArrayEquals(new double[] {0, 0, 1}, ViewSpec.of(0, 90).direction(), 0.0);
    assertArrayEquals(new double[] {-1, 0, 0}, ViewSpec.parse("-x").direction(), 0.0);
    assertArrayEquals(new double[] {0, -1, 0}, ViewSpec.parse("-y").direction(), 0.0);
    assertArrayEquals(new double[] {0, 0, -1}, ViewSpec.parse("-z").direction(), 0.0);
    assertArrayEquals(ViewSpec.of(0, 0).direction(), ViewSpec.parse("+x").direction(), 0.0);
    assertArrayEquals(ViewSpec.of(450, 0).direction(), ViewSpec.parse("+y").direction(), 0.0);
    assertArrayEquals(ViewSpec.of(-90, 0).direction(), ViewSpec.parse("-y").direction(), 0.0);
    double az = 37;
    double el = -21;
    double[] d = ViewSpec.parse(az + "," + el).direction();
    double ce = Math.cos(Math.toRadians(el));
    assertArrayEquals(new double[] {ce * Math.cos(Math.toRadians(az)), ce * Math.sin(Math.toRadians(az)),
        Math.sin(Math.toRadians(el))}, d, 1e-15);
  }

  @Test
  void badViewsAreRefused() {
    for (String bad : new String[] {"sideways", "1,2,3", "0,91", "0,-90.5", "a,b", "", "NaN,0", "Infinity,0"}) {
      IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> ViewSpec.parse(bad), bad);
      assertTrue(e.getMessage().contains("view") && e.getMessage().contains("'" + bad + "'"), e.getMessage());
    }
  }

  @Test
  void axisViewConventions() {
    // view, right, up as documented: +z has right = +x, up = -y; +x has right = -y, up = +z
    Object[][] table = {
      {"+z", new double[] {1, 0, 0}, new double[] {0, -1, 0}},
      {"-z", new double[] {-1, 0, 0}, new double[] {0, -1, 0}},
      {"+x", new double[] {0, -1, 0}, new double[] {0, 0, 1}},
      {"-x", new double[] {0, 1, 0}, new double[] {0, 0, 1}},
      {"+y", new double[] {1, 0, 0}, new double[] {0, 0, 1}},
      {"-y", new double[] {-1, 0, 0}, new double[] {0, 0, 1}},
    };
    for (Object[] row : table) {
      ViewSpec v = ViewSpec.parse((String) row[0]);
      Camera c = Camera.frame(v, LO, new double[] {9.5, 7.5, 5.5}, 10, 10, 1);
      assertArrayEquals(v.direction(), c.dir(), 0.0, row[0] + " dir");
      assertArrayEquals((double[]) row[1], c.right(), 0.0, row[0] + " right");
      assertArrayEquals((double[]) row[2], c.up(), 0.0, row[0] + " up");
    }
    // looking along z the azimuth turns the image: up = (sin az, -cos az, 0)
    Camera c = Camera.frame(ViewSpec.of(90, 90), LO, new double[] {9.5, 7.5, 5.5}, 10, 10, 1);
    assertArrayEquals(new double[] {1, 0, 0}, c.up(), 0.0);
    assertArrayEquals(new double[] {0, 1, 0}, c.right(), 0.0);
  }

  @Test
  void axisViewsFrameTheBoxAndDefaultToItsVoxelCounts() {
    int[] dims = {10, 8, 6};
    double[] sp = {0.5, 1.5, 2};
    String[] views = {"+z", "-z", "+x", "-x", "+y", "-y"};
    int[][] sizes = {{10, 8}, {10, 8}, {8, 6}, {8, 6}, {10, 6}, {10, 6}};
    for (int i = 0; i < views.length; i++) {
      ViewSpec v = ViewSpec.parse(views[i]);
      assertArrayEquals(sizes[i], Camera.defaultSize(v, dims), views[i]);
      Camera c = Camera.frame(v, lo(sp), hi(dims, sp), sizes[i][0], sizes[i][1], 1);
      int ra = axis(c.right());
      int ua = axis(c.up());
      assertEquals(dims[ra] * sp[ra], c.width(), 1e-12, views[i] + " width spans the box");
      assertEquals(dims[ua] * sp[ua], c.height(), 1e-12, views[i] + " height spans the box");
      assertArrayEquals(new double[] {(dims[0] - 1) * sp[0] / 2, (dims[1] - 1) * sp[1] / 2, (dims[2] - 1) * sp[2] / 2},
          c.centre(), 1e-12, "looks at the box centre");
      Camera z = Camera.frame(v, lo(sp), hi(dims, sp), sizes[i][0], sizes[i][1], 2);
      assertEquals(c.width() / 2, z.width(), 1e-12, "zoom 2 halves the extent");
    }
  }

  private static int axis(double[] v) {
    for (int a = 0; a < 3; a++) {
      if (Math.abs(v[a]) == 1) {
        return a;
      }
    }
    throw new AssertionError("not an axis vector");
  }

  @Test
  void axisViewPixelCentresProjectOntoVoxelCentres() {
    double[][] spacings = {{1, 1, 1}, {0.5, 2, 0.25}, {0.7, 1.3, 2.9}, {0.1, 0.3, 3.7}};
    int[] dims = {9, 6, 7};
    for (double[] sp : spacings) {
      for (String vs : new String[] {"+z", "-z", "+x", "-x", "+y", "-y"}) {
        ViewSpec v = ViewSpec.parse(vs);
        int[] px = Camera.defaultSize(v, dims);
        Camera c = Camera.frame(v, lo(sp), hi(dims, sp), px[0], px[1], 1);
        int ra = axis(c.right());
        int ua = axis(c.up());
        double[] o = new double[3];
        for (int row = 0; row < px[1]; row++) {
          for (int col = 0; col < px[0]; col++) {
            c.rayOrigin(col, row, o);
            // columns grow along right, rows against up (row 0 at the top)
            int i = c.right()[ra] > 0 ? col : dims[ra] - 1 - col;
            int j = c.up()[ua] > 0 ? dims[ua] - 1 - row : row;
            String at = vs + " spacing " + java.util.Arrays.toString(sp) + " pixel (" + col + "," + row + ")";
            assertEquals(i * sp[ra], o[ra], Math.ulp(dims[ra] * sp[ra]) * 4, at + " lies on voxel " + i);
            assertEquals(j * sp[ua], o[ua], Math.ulp(dims[ua] * sp[ua]) * 4, at + " lies on voxel " + j);
            if (sp[0] == 1 || sp[0] == 0.5) {
              // dyadic spacings: exactly on the voxel centre
              assertEquals(i * sp[ra], o[ra], 0.0, at);
              assertEquals(j * sp[ua], o[ua], 0.0, at);
            }
          }
        }
      }
    }
  }

  @Test
  void frameIsRightHandedAndOrthonormal() {
    SplittableRandom r = new SplittableRandom(12);
    double[] z = {0, 0, 1};
    for (int i = 0; i < 2000; i++) {
      ViewSpec v = i < 8 ? ViewSpec.of(90 * i, i < 4 ? 90 : -90) : ViewSpec.of(r.nextDouble() * 720 - 360, r.nextDouble() * 180 - 90);
      Camera c = Camera.frame(v, LO, new double[] {20, 10, 30}, 1 + r.nextInt(100), 1 + r.nextInt(100), 1);
      double[] d = c.dir();
      double[] rt = c.right();
      double[] up = c.up();
      String at = "view " + v;
      assertEquals(1, dot(d, d), 1e-12, at);
      assertEquals(1, dot(rt, rt), 1e-12, at);
      assertEquals(1, dot(up, up), 1e-12, at);
      assertEquals(0, dot(d, rt), 1e-12, at);
      assertEquals(0, dot(d, up), 1e-12, at);
      assertEquals(0, dot(rt, up), 1e-12, at);
      double[] x = Camera.cross(d, up);
      assertArrayEquals(x, rt, 1e-12, at + ": right = dir x up");
      if (Math.abs(d[2]) < 1 - 1e-9) {
        assertTrue(dot(up, z) > 0, at + ": up leans towards +z");
        assertEquals(0, dot(rt, z), 1e-12, at + ": right is horizontal");
      }
    }
  }

  @Test
  void obliqueViewsHaveSquarePixelsAndFrameTheBoundingSphere() {
    SplittableRandom r = new SplittableRandom(13);
    double[] hi = {30.5, 12.5, 20.5};
    double radius = 0.5 * Math.sqrt(31 * 31 + 13 * 13 + 21 * 21);
    for (int i = 0; i < 200; i++) {
      ViewSpec v = ViewSpec.of(1 + r.nextDouble() * 88, 1 + r.nextDouble() * 88);
      int w = 1 + r.nextInt(200);
      int h = 1 + r.nextInt(200);
      Camera c = Camera.frame(v, LO, hi, w, h, 1);
      assertEquals(c.width() / w, c.height() / h, 1e-12, "square pixels");
      assertEquals(2 * radius, Math.min(c.width(), c.height()), 1e-9, "the shorter side spans the sphere");
      // the whole box lies in front of the ray origins
      for (int k = 0; k < 8; k++) {
        double[] p = {(k & 1) == 0 ? LO[0] : hi[0], (k & 2) == 0 ? LO[1] : hi[1], (k & 4) == 0 ? LO[2] : hi[2]};
        assertTrue(c.depth(p) > 0, "box corner behind the rays' origin plane");
      }
    }
  }

  @Test
  void projectInvertsRayOrigin() {
    SplittableRandom r = new SplittableRandom(14);
    double[] o = new double[3];
    double[] pr = new double[2];
    for (int i = 0; i < 300; i++) {
      ViewSpec v = ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 180 - 90);
      int w = 1 + r.nextInt(300);
      int h = 1 + r.nextInt(300);
      Camera c = Camera.frame(v, LO, new double[] {1 + 50 * r.nextDouble(), 1 + 50 * r.nextDouble(), 1 + 50 * r.nextDouble()},
          w, h, 0.3 + 3 * r.nextDouble());
      for (int k = 0; k < 10; k++) {
        int col = r.nextInt(w);
        int row = r.nextInt(h);
        c.rayOrigin(col, row, o);
        c.project(o, pr);
        assertEquals(col, pr[0], 1e-9, v + " column");
        assertEquals(row, pr[1], 1e-9, v + " row");
        // every point of the ray projects to the same pixel
        double t = 100 * r.nextDouble();
        double[] d = c.dir();
        c.project(new double[] {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]}, pr);
        assertEquals(col, pr[0], 1e-9);
        assertEquals(row, pr[1], 1e-9);
        assertEquals(t, c.depth(new double[] {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]}), 1e-9);
      }
    }
  }

  /** The orthographic origins' column, row and eye terms add up to rayOrigin's origin, bit for bit. */
  @Test
  void rayOriginTermsAddUpToRayOrigin() {
    SplittableRandom r = new SplittableRandom(15);
    double[] o = new double[3];
    int pixels = 0;
    for (int i = 0; i < 200; i++) {
      ViewSpec v = ViewSpec.of(r.nextDouble() * 360, r.nextDouble() * 180 - 90);
      int w = 1 + r.nextInt(300);
      int h = 1 + r.nextInt(300);
      Camera c = Camera.frame(v, new double[] {-1e3 * r.nextDouble(), 0, 3}, new double[] {1 + 50 * r.nextDouble(),
          1 + 50 * r.nextDouble(), 4 + 1e4 * r.nextDouble()}, w, h, 0.3 + 3 * r.nextDouble());
      int col0 = r.nextInt(w);
      int row0 = r.nextInt(h);
      int cols = 1 + r.nextInt(w - col0);
      int rows = 1 + r.nextInt(h - row0);
      double[] colTerms = new double[3 * cols];
      double[] rowTerms = new double[3 * rows];
      double[] back = new double[3];
      c.rayOriginTerms(col0, cols, row0, rows, colTerms, rowTerms, back);
      for (int k = 0; k < 20; k++) {
        int col = r.nextInt(cols);
        int row = r.nextInt(rows);
        c.rayOrigin(col0 + col, row0 + row, o);
        for (int a = 0; a < 3; a++) {
          assertEquals(Double.doubleToRawLongBits(o[a]),
              Double.doubleToRawLongBits((colTerms[3 * col + a] + rowTerms[3 * row + a]) - back[a]), v + " pixel (" + (col0 + col)
                  + ", " + (row0 + row) + ") axis " + a);
        }
        pixels++;
      }
    }
    assertEquals(4000, pixels);
    Camera p = Camera.perspective(ViewSpec.of(30, 20), 40, LO, new double[] {5, 5, 5}, 8, 8, 1);
    assertThrows(IllegalStateException.class, () -> p.rayOriginTerms(0, 1, 0, 1, new double[3], new double[3], new double[3]));
  }

  @Test
  void badCamerasAreRefused() {
    assertThrows(IllegalArgumentException.class, () -> Camera.frame(ViewSpec.parse("+z"), LO, LO.clone(), 0, 4, 1));
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
        () -> Camera.frame(ViewSpec.parse("+z"), LO, new double[] {1, 1, 1}, 4, 4, 0));
    assertTrue(e.getMessage().contains("zoom"), e.getMessage());
    e = assertThrows(IllegalArgumentException.class, () -> new Camera(new double[] {0, 0, 1}, new double[] {1, 0, 0},
        new double[] {0, -1, 0}, new double[3], 1, Double.NaN, 4, 4, 1));
    assertTrue(e.getMessage().contains("extent"), e.getMessage());
  }
}
