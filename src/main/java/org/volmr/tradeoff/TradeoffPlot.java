package org.volmr.tradeoff;

import java.awt.BasicStroke;
import java.awt.Color;
import java.awt.Font;
import java.io.IOException;
import java.io.OutputStream;
import java.util.List;
import org.jfree.chart.ChartUtils;
import org.jfree.chart.JFreeChart;
import org.jfree.chart.annotations.XYTextAnnotation;
import org.jfree.chart.axis.LogAxis;
import org.jfree.chart.axis.NumberAxis;
import org.jfree.chart.plot.XYPlot;
import org.jfree.chart.renderer.xy.XYLineAndShapeRenderer;
import org.jfree.chart.ui.TextAnchor;
import org.jfree.data.xy.XYSeries;
import org.jfree.data.xy.XYSeriesCollection;

/**
 * The tradeoff scatter plot (JFreeChart, headless): every setting as a point at (time, RMSE) on
 * a log RMSE axis, labelled with its name, and the Pareto front as a second series joined by a
 * line. Settings with RMSE 0 cannot sit on a log axis and are left out of the plot (not the table).
 */
final class TradeoffPlot {
  static final int WIDTH = 1000;
  static final int HEIGHT = 700;

  private TradeoffPlot() {}

  static void write(OutputStream os, List<Tradeoff.Measurement> rows, String title) throws IOException {
    System.setProperty("java.awt.headless", "true");
    XYSeries all = new XYSeries("settings", false, true);
    XYSeries front = new XYSeries("Pareto front", false, true);
    for (Tradeoff.Measurement m : rows) {
      if (m.metrics.rmse > 0) {
        all.add(m.timeS, m.metrics.rmse);
      }
    }
    for (Tradeoff.Measurement m : Tradeoff.front(rows)) {
      if (m.metrics.rmse > 0) {
        front.add(m.timeS, m.metrics.rmse);
      }
    }
    XYSeriesCollection data = new XYSeriesCollection();
    data.addSeries(all);
    data.addSeries(front);
    NumberAxis x = new NumberAxis("time per render (s, median)");
    x.setAutoRangeIncludesZero(true);
    LogAxis y = new LogAxis("RMSE against the reference (image units)");
    y.setSmallestValue(1e-12);
    y.setNumberFormatOverride(new java.text.DecimalFormat("0.0##E0"));
    XYLineAndShapeRenderer r = new XYLineAndShapeRenderer();
    r.setSeriesLinesVisible(0, false);
    r.setSeriesShapesVisible(0, true);
    r.setSeriesPaint(0, new Color(40, 90, 180));
    r.setSeriesLinesVisible(1, true);
    r.setSeriesShapesVisible(1, true);
    r.setSeriesPaint(1, new Color(210, 60, 30));
    r.setSeriesStroke(1, new BasicStroke(2f));
    XYPlot plot = new XYPlot(data, x, y, r);
    plot.setBackgroundPaint(Color.WHITE);
    plot.setDomainGridlinePaint(Color.LIGHT_GRAY);
    plot.setRangeGridlinePaint(Color.LIGHT_GRAY);
    Font font = new Font(Font.SANS_SERIF, Font.PLAIN, 10);
    for (Tradeoff.Measurement m : rows) {
      if (m.metrics.rmse > 0) {
        XYTextAnnotation a = new XYTextAnnotation(" " + m.setting.name, m.timeS, m.metrics.rmse);
        a.setFont(font);
        a.setTextAnchor(TextAnchor.BOTTOM_LEFT);
        plot.addAnnotation(a);
      }
    }
    JFreeChart chart = new JFreeChart(title, JFreeChart.DEFAULT_TITLE_FONT, plot, true);
    chart.setBackgroundPaint(Color.WHITE);
    ChartUtils.writeChartAsPNG(os, chart, WIDTH, HEIGHT);
  }
}
