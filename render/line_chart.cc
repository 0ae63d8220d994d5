#include "render/line_chart.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "env/core/error.h"
#include "render/bitmap_font.h"
#include "render/chart_drawing.h"
#include "render/output_path.h"
#include "render/png_io.h"

namespace imapsim {

using namespace chart_drawing;

namespace {

// Line-chart specifics; the shared margins and colours are in chart_drawing.h.
constexpr int kSwatchLen = 24;
constexpr int kMarkerRadius = 3;

std::string chart_name(const LineChart& chart) {
  return chart.title.empty() ? std::string("line chart") : "line chart '" + chart.title + "'";
}

std::string series_name(const ChartSeries& s, std::size_t i) {
  return "series " + std::to_string(i) + " ('" + s.label + "')";
}

bool finite_point(const ChartSeries& s, std::size_t i) {
  return std::isfinite(s.x[i]) && std::isfinite(s.y[i]);
}

// Data range padded 5% each side; a single value gets +-5% of itself (or +-1 at zero) so it
// lands in the middle of the axis instead of making the range empty.
std::pair<double, double> padded(double lo, double hi) {
  if (hi > lo) {
    const double pad = 0.05 * (hi - lo);
    return {lo - pad, hi + pad};
  }
  const double pad = lo != 0 ? 0.05 * std::abs(lo) : 1.0;
  return {lo - pad, hi + pad};
}

struct Placed {
  LineChartLayout layout;
  Ticks xt, yt;
};

Placed place(const LineChart& chart) {
  const std::string name = chart_name(chart);
  if (chart.width < 100 || chart.height < 100)
    IMAPSIM_FAIL(name, ": size ", chart.width, "x", chart.height, " is under the minimum 100x100 pixels");
  if (chart.series.empty()) IMAPSIM_FAIL(name, ": has no series");
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  double y_min = x_min, y_max = -x_min;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const ChartSeries& s = chart.series[i];
    if (s.x.size() != s.y.size())
      IMAPSIM_FAIL(name, ": ", series_name(s, i), " has ", s.x.size(), " x values and ", s.y.size(),
                   " y values");
    for (std::size_t j = 0; j < s.x.size(); ++j) {
      if (!finite_point(s, j)) continue;
      x_min = std::min(x_min, s.x[j]), x_max = std::max(x_max, s.x[j]);
      y_min = std::min(y_min, s.y[j]), y_max = std::max(y_max, s.y[j]);
    }
  }
  if (!(x_min <= x_max))
    IMAPSIM_FAIL(name, ": no series has a point with finite x and y (all values NaN or missing)");
  for (const auto& [field, v] : {std::pair{"y_min", chart.y_min}, std::pair{"y_max", chart.y_max}})
    if (v && !std::isfinite(*v)) IMAPSIM_FAIL(name, ": ", field, " is ", *v, ", expected a finite value");

  Placed p;
  LineChartLayout& L = p.layout;
  std::tie(L.x_lo, L.x_hi) = padded(x_min, x_max);
  std::tie(L.y_lo, L.y_hi) = padded(y_min, y_max);
  L.y_lo = chart.y_min.value_or(L.y_lo);
  L.y_hi = chart.y_max.value_or(L.y_hi);
  if (!(L.y_lo < L.y_hi))
    IMAPSIM_FAIL(name, ": y range [", L.y_lo, ", ", L.y_hi, "] is empty (y_min must be below y_max",
                 chart.y_min && !chart.y_max ? " and below the data's maximum" : "",
                 !chart.y_min && chart.y_max ? " and y_max above the data's minimum" : "", ")");
  p.xt = nice_ticks(L.x_lo, L.x_hi);
  p.yt = nice_ticks(L.y_lo, L.y_hi);
  L.x_ticks = p.xt.values;
  L.y_ticks = p.yt.values;

  const int x_label_h = chart.x_label.empty() ? 0 : font::kGlyphHeight + kLabelGap;
  std::vector<std::string> labels;
  for (const ChartSeries& s : chart.series) labels.push_back(s.label);
  const int legend_w = legend_width(labels, kSwatchLen);
  const int legend_h = legend_height(labels.size());

  L.plot.left = plot_left(p.yt, chart.y_label);
  L.plot.top = kPad + title_height(chart.title);
  int bottom_margin = kPad + x_label_h + font::kGlyphHeight + kTickGap + kTickLen + 1;
  L.plot.bottom = chart.height - 1 - bottom_margin;
  // A legend that does not fit right of the plot goes below the x label.
  if (legend_fits_right(legend_w, legend_h, chart.width, L.plot.bottom - L.plot.top + 1)) {
    L.legend = {chart.width - kPad - legend_w, L.plot.top, chart.width - kPad - 1, L.plot.top + legend_h - 1};
    L.plot.right = L.legend.left - kLegendGap;
  } else {
    L.legend = {L.plot.left, chart.height - kPad - legend_h, L.plot.left + legend_w - 1, chart.height - kPad - 1};
    bottom_margin += legend_h + kLabelGap;
    L.plot.bottom = chart.height - 1 - bottom_margin;
    L.plot.right = chart.width - 1 - 2 * kPad;  // room for half of the last x tick label
  }
  if (L.plot.right - L.plot.left + 1 < kMinPlot || L.plot.bottom - L.plot.top + 1 < kMinPlot)
    IMAPSIM_FAIL(name, ": size ", chart.width, "x", chart.height, " leaves a plot area of ",
                 L.plot.right - L.plot.left + 1, "x", L.plot.bottom - L.plot.top + 1,
                 " pixels after title, labels and legend; make the chart larger or the labels shorter");
  place_legend_rows(L.legend, labels, kSwatchLen, L.legend_swatches, L.legend_labels);
  return p;
}

struct Pt {
  double col, row;
};

Pt to_pixel(const LineChartLayout& L, double x, double y) {
  return {L.plot.left + (x - L.x_lo) / (L.x_hi - L.x_lo) * (L.plot.right - L.plot.left),
          L.plot.bottom - (y - L.y_lo) / (L.y_hi - L.y_lo) * (L.plot.bottom - L.plot.top)};
}

// Liang-Barsky: clips segment a-b to the rectangle; false when nothing of it is inside.
bool clip(Pt& a, Pt& b, double x0, double y0, double x1, double y1) {
  double t0 = 0, t1 = 1;
  const double dx = b.col - a.col, dy = b.row - a.row;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.col - x0, x1 - a.col, a.row - y0, y1 - a.row};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  const Pt a0 = a;
  a = {a0.col + t0 * dx, a0.row + t0 * dy};
  b = {a0.col + t1 * dx, a0.row + t1 * dy};
  return true;
}

// A 2 px line: the floating-point form of Bresenham's algorithm (one step per pixel along the
// major axis) with a 2-pixel pen across the minor axis, on the two pixels nearest the exact
// line. Hard-edged rather than anti-aliased (Wu), so every line pixel has exactly the series
// colour, which is what a reader of the PNG (and the tests) can rely on.
void draw_segment(Canvas& cv, const ChartRect& clip_rect, Pt a, Pt b, Rgb c) {
  if (!clip(a, b, clip_rect.left - 0.5, clip_rect.top - 0.5, clip_rect.right + 0.5, clip_rect.bottom + 0.5)) return;
  auto put = [&](int col, int row) {
    if (clip_rect.contains(col, row)) cv.set(col, row, c);
  };
  const double dx = b.col - a.col, dy = b.row - a.row;
  const bool x_major = std::abs(dx) >= std::abs(dy);
  const double a_major = x_major ? a.col : a.row, b_major = x_major ? b.col : b.row;
  const double a_minor = x_major ? a.row : a.col, d_minor = x_major ? dy : dx;
  const double d_major = b_major - a_major;
  const int m0 = static_cast<int>(std::lround(std::min(a_major, b_major)));
  const int m1 = static_cast<int>(std::lround(std::max(a_major, b_major)));
  for (int m = m0; m <= m1; ++m) {
    const double t = d_major == 0 ? 0 : std::clamp((m - a_major) / d_major, 0.0, 1.0);
    const int n = static_cast<int>(std::floor(a_minor + t * d_minor));
    if (x_major) put(m, n), put(m, n + 1);
    else put(n, m), put(n + 1, m);
  }
}

void draw_marker(Canvas& cv, const ChartRect& clip_rect, Pt p, Rgb c) {
  const int cx = static_cast<int>(std::lround(p.col)), cy = static_cast<int>(std::lround(p.row));
  for (int dy = -kMarkerRadius; dy <= kMarkerRadius; ++dy)
    for (int dx = -kMarkerRadius; dx <= kMarkerRadius; ++dx)
      if (dx * dx + dy * dy <= kMarkerRadius * kMarkerRadius + 1 && clip_rect.contains(cx + dx, cy + dy))
        cv.set(cx + dx, cy + dy, c);
}

}  // namespace

Rgb chart_colour(std::size_t index) {
  static constexpr Rgb kTab10[] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                                   {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127},
                                   {188, 189, 34},  {23, 190, 207}};
  return kTab10[index % 10];
}

std::vector<double> chart_ticks(double lo, double hi) { return nice_ticks(lo, hi).values; }

LineChartLayout layout_line_chart(const LineChart& chart) { return place(chart).layout; }

RgbImage draw_line_chart(const LineChart& chart) {
  const Placed p = place(chart);
  const LineChartLayout& L = p.layout;
  RgbImage img = blank_image(chart.width, chart.height);
  Canvas cv{img};
  const ChartRect& P = L.plot;

  // Grid and axes: the frame sits one pixel outside the plot area so clipped data never hides it.
  std::vector<int> x_cols, y_rows;
  for (double v : L.x_ticks) x_cols.push_back(static_cast<int>(std::lround(to_pixel(L, v, L.y_lo).col)));
  for (double v : L.y_ticks) y_rows.push_back(static_cast<int>(std::lround(to_pixel(L, L.x_lo, v).row)));
  for (int c : x_cols) cv.fill({c, P.top, c, P.bottom}, kGrid);
  draw_grid_rows_and_frame(cv, P, y_rows);

  // Tick marks and labels. An x label that would touch the previous one is left out (its tick
  // stays): at small widths every other label is still readable, all of them overlapping are not.
  int prev_right = std::numeric_limits<int>::min();
  for (std::size_t i = 0; i < x_cols.size(); ++i) {
    const int c = x_cols[i];
    cv.fill({c, P.bottom + 2, c, P.bottom + 1 + kTickLen}, kInk);
    const std::string s = tick_label(L.x_ticks[i], p.xt.decimals);
    const int w = font::text_width(s);
    const int left = clamp_left(c - w / 2, w, chart.width);
    if (left <= prev_right + font::kGlyphAdvance) continue;
    cv.text(left, P.bottom + 2 + kTickLen + kTickGap, s, 1, kInk);
    prev_right = left + w - 1;
  }
  draw_y_tick_labels(cv, P, y_rows, p.yt);

  // Data: lines first, then markers on top, series in order (later series drawn over earlier).
  for (const ChartSeries& s : chart.series) {
    for (std::size_t j = 1; j < s.x.size(); ++j)
      if (finite_point(s, j - 1) && finite_point(s, j))
        draw_segment(cv, P, to_pixel(L, s.x[j - 1], s.y[j - 1]), to_pixel(L, s.x[j], s.y[j]), s.colour);
    for (std::size_t j = 0; j < s.x.size(); ++j)
      if (finite_point(s, j)) draw_marker(cv, P, to_pixel(L, s.x[j], s.y[j]), s.colour);
  }

  // Title (2x) centred over the plot, axis labels centred on their axes.
  draw_title(cv, P, chart.title);
  const int mid_col = (P.left + P.right) / 2;
  if (!chart.x_label.empty()) {
    const int w = font::text_width(chart.x_label);
    cv.text(clamp_left(mid_col - w / 2, w, chart.width),
            P.bottom + 2 + kTickLen + kTickGap + font::kGlyphHeight + kLabelGap, chart.x_label, 1, kInk);
  }
  draw_y_label(cv, P, chart.y_label);

  // Legend: a framed box, per series a short line with a marker in its colour, then the label.
  draw_legend_box(cv, L.legend);
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const ChartRect& sw = L.legend_swatches[i];
    const double mid = (sw.top + sw.bottom) / 2.0;
    draw_segment(cv, sw, {static_cast<double>(sw.left), mid - 0.5}, {static_cast<double>(sw.right), mid - 0.5},
                 chart.series[i].colour);
    draw_marker(cv, sw, {(sw.left + sw.right) / 2.0, mid}, chart.series[i].colour);
    cv.text(L.legend_labels[i].left, L.legend_labels[i].top, chart.series[i].label, 1, kInk);
  }
  return img;
}

void write_line_chart_png(const std::filesystem::path& path, const LineChart& chart, bool force) {
  const RgbImage img = draw_line_chart(chart);
  prepare_output_file(path, force);
  write_png(path, img);
}

}  // namespace imapsim
