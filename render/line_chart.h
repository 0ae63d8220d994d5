#pragma once
// Line charts as PNG figures, e.g. the planner convergence plot (reward per CEM iteration,
// ILF-MPC vs IBR-MPC). Drawn on the CPU into an RgbImage: a chart is a few hundred pixels of
// lines, markers and 5x7 bitmap text, so there is no reason to need a GL context (OSMesa) or
// a plotting library the Debian dependency list does not have.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "env/draw/frame_renderer.h"
#include "render/style.h"

namespace imapsim {

struct ChartSeries {
  std::string label;
  Rgb colour;
  // Points in drawing order (not sorted). A point whose x or y is not finite (NaN, inf) is
  // skipped and breaks the line there: the gap shows the missing value.
  std::vector<double> x, y;
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<ChartSeries> series;
  int width = 800, height = 500;  // pixels, each at least 100
  // Fixed y range; each one left empty comes from the data (padded 5%). Points outside the
  // range are clipped at the plot area's edge.
  std::optional<double> y_min, y_max;
};

// A distinct colour for series `index` (matplotlib's tab10 order, repeating after 10).
Rgb chart_colour(std::size_t index);

// Pixel rectangle, edges inclusive.
struct ChartRect {
  int left = 0, top = 0, right = -1, bottom = -1;
  bool contains(int col, int row) const { return col >= left && col <= right && row >= top && row <= bottom; }
};

// Where draw_line_chart puts things, so callers and tests can find them without guessing.
struct LineChartLayout {
  ChartRect plot;                      // inside the axes; data lines are clipped to it
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;  // data values at plot.left/right, bottom/top
  std::vector<double> x_ticks, y_ticks;
  ChartRect legend;                    // the legend box (right of the plot, or below it)
  std::vector<ChartRect> legend_swatches, legend_labels;  // one each per series
};

// 4 to 6 evenly spaced "nice" values (step 1, 2 or 5 x 10^k, else 2.5, 4, 1.5, 3, 6 or 8 x 10^k)
// inside [lo, hi]. Contract error unless lo < hi, both finite.
std::vector<double> chart_ticks(double lo, double hi);

// Checks the chart and computes its layout. Throws Error (naming the chart title and the series
// label / index) when there are no series, a series has x.size() != y.size(), no point has a
// finite x and y, width or height is under 100, y_min/y_max are not finite or not increasing,
// or the labels leave no room for the plot.
LineChartLayout layout_line_chart(const LineChart& chart);

// White background, light grid at the ticks, axes with numeric tick labels, title (font 2x),
// axis labels (the y label reads bottom to top), a legend with each series' colour and label,
// 2 px polylines and a filled marker at each point. Text wider than the image is clipped.
// Throws as layout_line_chart.
RgbImage draw_line_chart(const LineChart& chart);

// Draws the chart (so a bad chart throws before anything touches the disk), then writes it as
// PNG: refuses to overwrite an existing file unless `force`, creates missing parent folders.
void write_line_chart_png(const std::filesystem::path& path, const LineChart& chart, bool force);

}  // namespace imapsim
