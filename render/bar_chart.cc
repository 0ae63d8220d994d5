#include "render/bar_chart.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "env/core/error.h"
#include "render/bitmap_font.h"
#include "render/chart_drawing.h"
#include "render/output_path.h"
#include "render/png_io.h"

namespace imapsim {

using namespace chart_drawing;

namespace {

// Darker than every tab10 colour and lighter than the axes' ink, so an error bar reads over
// any bar and is not taken for an axis or grid line.
constexpr Rgb kErrorBar{68, 68, 68};
// Bar-chart specifics; the shared margins and colours are in chart_drawing.h.
constexpr int kSwatchLen = 14;       // a small filled box, like the bars it stands for
constexpr double kGroupFill = 0.8;   // of a category's slot taken by its bars; the rest separates groups
constexpr int kCategoryGap = 3;      // least margin each side of a category label within its slot
constexpr int kCapHalfMin = 2, kCapHalfMax = 6;  // error bar cap reach beyond its 2 px line

std::string chart_name(const BarChart& chart) {
  return chart.title.empty() ? std::string("bar chart") : "bar chart '" + chart.title + "'";
}

std::string series_name(const BarSeries& s, std::size_t i) {
  return "series " + std::to_string(i) + " ('" + s.label + "')";
}

bool has_error_bar(const BarSeries& s, std::size_t j) {
  return !s.lo.empty() && std::isfinite(s.value[j]) && std::isfinite(s.lo[j]) && std::isfinite(s.hi[j]);
}

void check_series(const BarChart& chart, const std::string& name, std::size_t i) {
  const BarSeries& s = chart.series[i];
  const std::size_t n = chart.categories.size();
  const std::string who = name + ": " + series_name(s, i);
  if (s.value.size() != n) IMAPSIM_FAIL(who, " has ", s.value.size(), " values for ", n, " categories");
  if (s.lo.empty() != s.hi.empty())
    IMAPSIM_FAIL(who, " has ", s.lo.size(), " lo and ", s.hi.size(),
                 " hi values; give both error bar ends or neither");
  if (!s.lo.empty() && (s.lo.size() != n || s.hi.size() != n))
    IMAPSIM_FAIL(who, " has ", s.lo.size(), " lo and ", s.hi.size(), " hi values for ", n, " categories");
  for (const auto& [field, values] : {std::pair{"value", &s.value}, std::pair{"lo", &s.lo}, std::pair{"hi", &s.hi}})
    for (std::size_t j = 0; j < values->size(); ++j)
      if (std::isinf((*values)[j]))
        IMAPSIM_FAIL(who, " ", field, "[", j, "] (category '", chart.categories[j], "') is ", (*values)[j],
                     ", expected a finite value or NaN");
  for (std::size_t j = 0; j < s.lo.size(); ++j)
    if (s.lo[j] > s.hi[j])
      IMAPSIM_FAIL(who, " lo[", j, "] = ", s.lo[j], " is above hi[", j, "] = ", s.hi[j], " (category '",
                   chart.categories[j], "')");
}

// The data range with 0 in it, so every bar has its baseline in view, padded 5% on each side
// away from 0: a bar chart's bars should stand on the axis, not float above it.
std::pair<double, double> auto_range(double lo, double hi) {
  lo = std::min(lo, 0.0), hi = std::max(hi, 0.0);
  if (lo == hi) hi = 1;  // all values 0: any range with 0 at the bottom shows that
  const double pad = 0.05 * (hi - lo);
  return {lo < 0 ? lo - pad : lo, hi > 0 ? hi + pad : hi};
}

// The label shortened to at most `avail` pixels: cut, with ".." to show the cut when there is
// room for it and a character.
std::string fit_label(const std::string& s, int avail) {
  if (font::text_width(s) <= avail) return s;
  const int fit = std::max(0, (avail + 1) / font::kGlyphAdvance);  // characters that fit
  if (fit < 3) return s.substr(0, fit);
  std::string cut = s.substr(0, fit - 2);
  while (!cut.empty() && cut.back() == ' ') cut.pop_back();
  return cut + "..";
}

struct Placed {
  BarChartLayout layout;
  Ticks yt;
  std::vector<std::string> category_text;  // as drawn, maybe shortened
  std::vector<int> category_cols;          // the tick under each group's centre
  // [series][category]: the bar's columns over the plot's full height, also where the bar
  // itself is empty, so an error bar reaching into the range has its place.
  std::vector<std::vector<ChartRect>> columns;
};

double row_of(const BarChartLayout& L, double y) {
  return L.plot.bottom - (y - L.y_lo) / (L.y_hi - L.y_lo) * (L.plot.bottom - L.plot.top);
}

// Rounded to a pixel row, first kept a few rows outside the plot so that a value far outside
// the range neither overflows int nor lands inside after clipping.
int pixel_row(const BarChartLayout& L, double y) {
  return static_cast<int>(std::lround(std::clamp(row_of(L, y), L.plot.top - 2.0, L.plot.bottom + 2.0)));
}

ChartRect bar_rect(const BarChartLayout& L, double value, int left, int right) {
  if (!std::isfinite(value)) return {};
  ChartRect r{left, pixel_row(L, std::max(value, 0.0)), right, pixel_row(L, std::min(value, 0.0))};
  r.top = std::max(r.top, L.plot.top);
  r.bottom = std::min(r.bottom, L.plot.bottom);
  return r.top <= r.bottom ? r : ChartRect{};
}

Placed place(const BarChart& chart) {
  const std::string name = chart_name(chart);
  if (chart.width < 100 || chart.height < 100)
    IMAPSIM_FAIL(name, ": size ", chart.width, "x", chart.height, " is under the minimum 100x100 pixels");
  if (chart.categories.empty()) IMAPSIM_FAIL(name, ": has no categories");
  if (chart.series.empty()) IMAPSIM_FAIL(name, ": has no series");
  double d_min = std::numeric_limits<double>::infinity(), d_max = -d_min;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    check_series(chart, name, i);
    const BarSeries& s = chart.series[i];
    for (std::size_t j = 0; j < s.value.size(); ++j) {
      if (!std::isfinite(s.value[j])) continue;
      d_min = std::min(d_min, s.value[j]), d_max = std::max(d_max, s.value[j]);
      if (has_error_bar(s, j)) d_min = std::min(d_min, s.lo[j]), d_max = std::max(d_max, s.hi[j]);
    }
  }
  if (!(d_min <= d_max)) IMAPSIM_FAIL(name, ": no series has a finite value (all values NaN)");
  for (const auto& [field, v] : {std::pair{"y_min", chart.y_min}, std::pair{"y_max", chart.y_max}})
    if (v && !std::isfinite(*v)) IMAPSIM_FAIL(name, ": ", field, " is ", *v, ", expected a finite value");

  Placed p;
  BarChartLayout& L = p.layout;
  const auto [auto_lo, auto_hi] = auto_range(d_min, d_max);
  L.y_lo = chart.y_min.value_or(auto_lo);
  L.y_hi = chart.y_max.value_or(auto_hi);
  if (!(L.y_lo < L.y_hi))
    IMAPSIM_FAIL(name, ": y range [", L.y_lo, ", ", L.y_hi, "] is empty (y_min must be below y_max",
                 chart.y_min && !chart.y_max ? " and below the data's maximum" : "",
                 !chart.y_min && chart.y_max ? " and y_max above the data's minimum and 0" : "", ")");
  p.yt = nice_ticks(L.y_lo, L.y_hi);
  L.y_ticks = p.yt.values;

  std::vector<std::string> labels;
  for (const BarSeries& s : chart.series) labels.push_back(s.label);
  const int legend_w = legend_width(labels, kSwatchLen);
  const int legend_h = legend_height(labels.size());
  L.plot.left = plot_left(p.yt, chart.y_label);
  L.plot.top = kPad + title_height(chart.title);
  int bottom_margin = kPad + font::kGlyphHeight + kTickGap + kTickLen + 1;  // category labels
  L.plot.bottom = chart.height - 1 - bottom_margin;
  if (legend_fits_right(legend_w, legend_h, chart.width, L.plot.bottom - L.plot.top + 1)) {
    L.legend = {chart.width - kPad - legend_w, L.plot.top, chart.width - kPad - 1, L.plot.top + legend_h - 1};
    L.plot.right = L.legend.left - kLegendGap;
  } else {  // below the category labels
    L.legend = {L.plot.left, chart.height - kPad - legend_h, L.plot.left + legend_w - 1, chart.height - kPad - 1};
    bottom_margin += legend_h + kLabelGap;
    L.plot.bottom = chart.height - 1 - bottom_margin;
    L.plot.right = chart.width - 1 - kPad;
  }
  const int plot_w = L.plot.right - L.plot.left + 1;
  if (plot_w < kMinPlot || L.plot.bottom - L.plot.top + 1 < kMinPlot)
    IMAPSIM_FAIL(name, ": size ", chart.width, "x", chart.height, " leaves a plot area of ", plot_w, "x",
                 L.plot.bottom - L.plot.top + 1,
                 " pixels after title, labels and legend; make the chart larger or the labels shorter");
  place_legend_rows(L.legend, labels, kSwatchLen, L.legend_swatches, L.legend_labels);

  // Columns as a continuous axis from plot.left to plot.right + 1 (pixel c covers [c, c + 1)),
  // each edge rounded on its own: neighbouring bars then share an edge, never a pixel.
  const std::size_t n = chart.categories.size(), m = chart.series.size();
  const double slot_w = static_cast<double>(plot_w) / n;
  const double bar_w = kGroupFill * slot_w / m;
  if (bar_w < 1)
    IMAPSIM_FAIL(name, ": ", n, " categories x ", m, " series need a plot at least ",
                 static_cast<int>(std::ceil(n * m / kGroupFill)), " pixels wide for one pixel per bar, it is ",
                 plot_w, "; make the chart wider");
  auto edge = [&](double x) { return static_cast<int>(std::lround(L.plot.left + x)); };
  L.bars.assign(m, std::vector<ChartRect>(n));
  p.columns.assign(m, std::vector<ChartRect>(n));
  const int label_top = L.plot.bottom + 2 + kTickLen + kTickGap;
  for (std::size_t j = 0; j < n; ++j) {
    const double x0 = j * slot_w + (1 - kGroupFill) / 2 * slot_w;
    for (std::size_t k = 0; k < m; ++k) {
      const int left = edge(x0 + k * bar_w), right = edge(x0 + (k + 1) * bar_w) - 1;
      p.columns[k][j] = {left, L.plot.top, right, L.plot.bottom};
      L.bars[k][j] = bar_rect(L, chart.series[k].value[j], left, right);
    }
    const int s0 = edge(j * slot_w), s1 = edge((j + 1) * slot_w) - 1;
    const int avail = s1 - s0 + 1 - 2 * kCategoryGap;
    std::string text = fit_label(chart.categories[j], avail);
    const int w = font::text_width(text);
    const int left = s0 + kCategoryGap + (avail - w) / 2;
    L.category_labels.push_back({left, label_top, left + w - 1, label_top + font::kGlyphHeight - 1});
    p.category_text.push_back(std::move(text));
    p.category_cols.push_back(static_cast<int>(std::floor(L.plot.left + (j + 0.5) * slot_w)));
  }
  return p;
}

// A 2 px vertical line from hi to lo in the middle of the bar, with caps 2 rows tall at each end
// that lies inside the plot (an end clipped away has no cap: its value is beyond the edge). Caps
// stay within the bar's columns, so they never touch the neighbouring bar.
// `bar` gives the columns only: a bar clipped away entirely still shows the part of its error
// bar that reaches into the range.
void draw_error_bar(Canvas& cv, const BarChartLayout& L, const ChartRect& bar, double lo, double hi) {
  const int w = bar.right - bar.left + 1;
  const int c0 = w >= 2 ? bar.left + (w - 2) / 2 : bar.left, c1 = std::min(c0 + 1, bar.right);
  const int reach = std::clamp(w / 4, kCapHalfMin, kCapHalfMax);
  const int cap_l = std::max(bar.left, c0 - reach), cap_r = std::min(bar.right, c1 + reach);
  const int r_hi = pixel_row(L, hi), r_lo = pixel_row(L, lo);
  const int top = std::max(r_hi, L.plot.top), bottom = std::min(r_lo, L.plot.bottom);
  if (top > bottom) return;
  cv.fill({c0, top, c1, bottom}, kErrorBar);
  if (r_hi == top) cv.fill({cap_l, r_hi, cap_r, std::min(r_hi + 1, bottom)}, kErrorBar);
  if (r_lo == bottom) cv.fill({cap_l, std::max(r_lo - 1, top), cap_r, r_lo}, kErrorBar);
}

}  // namespace

BarChartLayout layout_bar_chart(const BarChart& chart) { return place(chart).layout; }

RgbImage draw_bar_chart(const BarChart& chart) {
  const Placed p = place(chart);
  const BarChartLayout& L = p.layout;
  RgbImage img = blank_image(chart.width, chart.height);
  Canvas cv{img};
  const ChartRect& P = L.plot;

  std::vector<int> y_rows;
  for (double v : L.y_ticks) y_rows.push_back(static_cast<int>(std::lround(row_of(L, v))));
  draw_grid_rows_and_frame(cv, P, y_rows);
  draw_y_tick_labels(cv, P, y_rows, p.yt);
  // With negative and positive values in view, the bars grow both ways from a line at 0.
  if (L.y_lo < 0 && L.y_hi > 0) {
    const int r = pixel_row(L, 0);
    cv.fill({P.left, r, P.right, r}, kInk);
  }
  for (std::size_t j = 0; j < chart.categories.size(); ++j) {
    const int c = p.category_cols[j];
    cv.fill({c, P.bottom + 2, c, P.bottom + 1 + kTickLen}, kInk);
    cv.text(L.category_labels[j].left, L.category_labels[j].top, p.category_text[j], 1, kInk);
  }

  // Bars first, then every error bar over them.
  for (std::size_t k = 0; k < chart.series.size(); ++k)
    for (const ChartRect& bar : L.bars[k]) cv.fill(bar, chart.series[k].colour);
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const BarSeries& s = chart.series[k];
    for (std::size_t j = 0; j < s.value.size(); ++j)
      if (has_error_bar(s, j)) draw_error_bar(cv, L, p.columns[k][j], s.lo[j], s.hi[j]);
  }

  draw_title(cv, P, chart.title);
  draw_y_label(cv, P, chart.y_label);
  draw_legend_box(cv, L.legend);
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    cv.fill(L.legend_swatches[k], chart.series[k].colour);
    cv.text(L.legend_labels[k].left, L.legend_labels[k].top, chart.series[k].label, 1, kInk);
  }
  return img;
}

void write_bar_chart_png(const std::filesystem::path& path, const BarChart& chart, bool force) {
  const RgbImage img = draw_bar_chart(chart);
  prepare_output_file(path, force);
  write_png(path, img);
}

}  // namespace imapsim
