#pragma once
// Grouped bar charts with error bars as PNG figures, e.g. a metric per scenario group with one
// bar per planner and its confidence interval. Drawn on the CPU like the line chart
// (line_chart.h), with the same font, margins, colours (chart_colour) and ticks (chart_ticks).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "env/draw/frame_renderer.h"
#include "render/line_chart.h"  // ChartRect, chart_colour, chart_ticks
#include "render/style.h"

namespace imapsim {

// One colour, one bar per category.
struct BarSeries {
  std::string label;
  Rgb colour;
  // One value per category (size == categories.size()); NaN draws no bar there (a gap).
  std::vector<double> value;
  // Error bar ends: both empty, or both one per category. Where lo, hi or the value is NaN that
  // bar has no error bar. lo need not be below the value (e.g. an interval around a median),
  // but must not be above hi.
  std::vector<double> lo, hi;
};

struct BarChart {
  std::string title, y_label;
  std::vector<std::string> categories;  // groups along x, labels drawn under the axis
  std::vector<BarSeries> series;        // bars within each group, side by side, in this order
  int width = 900, height = 500;        // pixels, each at least 100
  // Fixed y range; each one left empty comes from the data (values and error bar ends), with 0
  // always included so bars keep their baseline, padded 5% on the sides away from 0. Bars and
  // error bars outside the range are clipped at the plot area's edge.
  std::optional<double> y_min, y_max;
};

// Where draw_bar_chart puts things, so callers and tests can find them without guessing.
struct BarChartLayout {
  ChartRect plot;                 // inside the axes; bars and error bars are clipped to it
  double y_lo = 0, y_hi = 1;      // data values at plot.bottom and plot.top
  std::vector<double> y_ticks;
  // [series][category]: the bar's pixels, from the value's row to the row of 0 (clipped to the
  // plot). An empty rect (right < left) where the value is NaN or the bar lies wholly outside
  // the y range.
  std::vector<std::vector<ChartRect>> bars;
  ChartRect legend;               // the legend box (right of the plot, or below it)
  std::vector<ChartRect> legend_swatches, legend_labels;  // one each per series
  // One per category: where its (possibly shortened) label is drawn, inside its group's slot;
  // empty when not even one character fits.
  std::vector<ChartRect> category_labels;
};

// Checks the chart and computes its layout. Throws Error naming the chart title (and the series
// label / index, the field and the category where one is at fault) when there are no categories
// or no series, a series' value, lo or hi has the wrong size or only one of lo / hi is given, a
// value or error bar end is infinite, lo > hi, no value is finite, width or height is under 100,
// y_min/y_max are not finite or not increasing, or the labels leave no room for the plot or
// for a pixel per bar.
BarChartLayout layout_bar_chart(const BarChart& chart);

// White background, light grid at the y ticks, axes with y tick labels and a tick under each
// group, a line at 0 when the range has both signs, title (font 2x), y label (reading bottom to
// top), category labels (shortened with ".." to fit their group), a legend with each series'
// colour and label, the bars filled in their series' colour and dark grey error bars (2 px wide,
// with caps) over them. Throws as layout_bar_chart.
RgbImage draw_bar_chart(const BarChart& chart);

// Draws the chart (so a bad chart throws before anything touches the disk), then writes it as
// PNG: refuses to overwrite an existing file unless `force`, creates missing parent folders.
void write_bar_chart_png(const std::filesystem::path& path, const BarChart& chart, bool force);

}  // namespace imapsim
