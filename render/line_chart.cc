#include "render/line_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string_view>
#include <tuple>
#include <utility>

#include "env/core/error.h"
#include "render/bitmap_font.h"
#include "render/output_path.h"
#include "render/png_io.h"

namespace imapsim {

namespace {

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kInk{34, 34, 34};          // text, axes, tick marks
constexpr Rgb kGrid{226, 226, 226};      // light enough that data lines stay the darkest thing
constexpr Rgb kLegendFrame{170, 170, 170};

// Layout constants in pixels. The font is 5x7, so these are a few glyph heights at most.
constexpr int kPad = 10;         // outer margin
constexpr int kTickLen = 5;
constexpr int kTickGap = 4;      // between a tick mark and its label
constexpr int kLabelGap = 6;     // between tick labels and the axis label
constexpr int kTitleScale = 2;
constexpr int kLegendPad = 6;
constexpr int kSwatchLen = 24;
constexpr int kLegendRowGap = 5;
constexpr int kLegendGap = 12;   // between the plot and a legend on its right
constexpr int kMinPlot = 20;     // smallest plot area worth drawing
constexpr int kMarkerRadius = 3;

struct Canvas {
  RgbImage& img;
  void set(int col, int row, Rgb c) {
    if (col < 0 || row < 0 || col >= img.width || row >= img.height) return;
    const std::size_t i = (static_cast<std::size_t>(row) * img.width + col) * 3;
    img.rgb[i] = c.r;
    img.rgb[i + 1] = c.g;
    img.rgb[i + 2] = c.b;
  }
  void fill(const ChartRect& r, Rgb c) {
    for (int y = r.top; y <= r.bottom; ++y)
      for (int x = r.left; x <= r.right; ++x) set(x, y, c);
  }
  void frame(const ChartRect& r, Rgb c) {
    for (int x = r.left; x <= r.right; ++x) set(x, r.top, c), set(x, r.bottom, c);
    for (int y = r.top; y <= r.bottom; ++y) set(r.left, y, c), set(r.right, y, c);
  }
  // Text with its top-left corner at (col, row), each font pixel a scale x scale block.
  void text(int col, int row, std::string_view s, int scale, Rgb c) {
    for (std::size_t k = 0; k < s.size(); ++k) {
      const font::Glyph& g = font::glyph(s[k]);
      const int gx = col + static_cast<int>(k) * font::kGlyphAdvance * scale;
      for (int r = 0; r < font::kGlyphHeight; ++r)
        for (int q = 0; q < font::kGlyphWidth; ++q)
          if (g.rows[r] & (1u << (font::kGlyphWidth - 1 - q)))
            for (int dy = 0; dy < scale; ++dy)
              for (int dx = 0; dx < scale; ++dx) set(gx + q * scale + dx, row + r * scale + dy, c);
    }
  }
  // Text turned 90 degrees counter-clockwise (reads bottom to top), the glyph tops facing
  // left: its start at the bottom-left corner (col, row).
  void text_up(int col, int row, std::string_view s, Rgb c) {
    for (std::size_t k = 0; k < s.size(); ++k) {
      const font::Glyph& g = font::glyph(s[k]);
      for (int r = 0; r < font::kGlyphHeight; ++r)
        for (int q = 0; q < font::kGlyphWidth; ++q)
          if (g.rows[r] & (1u << (font::kGlyphWidth - 1 - q)))
            set(col + r, row - (static_cast<int>(k) * font::kGlyphAdvance + q), c);
    }
  }
};

std::string chart_name(const LineChart& chart) {
  return chart.title.empty() ? std::string("line chart") : "line chart '" + chart.title + "'";
}

std::string series_name(const ChartSeries& s, std::size_t i) {
  return "series " + std::to_string(i) + " ('" + s.label + "')";
}

struct Ticks {
  std::vector<double> values;
  int decimals = 0;  // enough to tell neighbouring ticks apart without float noise
};

Ticks nice_ticks(double lo, double hi) {
  IMAPSIM_CHECK(std::isfinite(lo) && std::isfinite(hi) && lo < hi, "tick range [", lo, ", ", hi, "]");
  const double span = hi - lo;
  // Mantissas in order of preference. Together their neighbours are at most 1.5x apart, so some
  // step lies in (span/6, span/4] and gives 4 to 6 ticks; the first tier is tried first because
  // 1-2-5 steps read best.
  static const std::vector<std::vector<double>> kTiers = {{1, 2, 5}, {2.5}, {4}, {1.5, 3, 6, 8}};
  const int k0 = static_cast<int>(std::floor(std::log10(span))) - 2;
  for (const auto& tier : kTiers) {
    double best_step = 0;
    int best_k = 0, best_count = 0;
    double best_m = 0;
    for (int k = k0; k <= k0 + 3; ++k)
      for (double m : tier) {
        const double step = k >= 0 ? m * std::pow(10.0, k) : m / std::pow(10.0, -k);
        // The small slack keeps ticks that sit exactly on lo or hi from being lost to rounding.
        const double first = std::ceil(lo / step - 1e-9), last = std::floor(hi / step + 1e-9);
        const int count = static_cast<int>(last - first) + 1;
        if (count < 4 || count > 6) continue;
        if (best_count == 0 || std::abs(count - 5) < std::abs(best_count - 5)) {
          best_step = step, best_k = k, best_count = count, best_m = m;
        }
      }
    if (best_count == 0) continue;
    Ticks t;
    const double first = std::ceil(lo / best_step - 1e-9);
    for (int i = 0; i < best_count; ++i) {
      const double n = first + i;
      // n * m * 10^k with the division for negative k: 3 * 1 / 10 is exactly 0.3 when
      // printed, 3 * 0.1 is 0.30000000000000004.
      double v = best_k >= 0 ? n * best_m * std::pow(10.0, best_k) : n * best_m / std::pow(10.0, -best_k);
      if (std::abs(v) < best_step * 1e-6) v = 0;  // no "-0"
      t.values.push_back(v);
    }
    const bool fractional_m = best_m != std::floor(best_m);
    t.decimals = std::max(0, (fractional_m ? 1 : 0) - best_k);
    return t;
  }
  IMAPSIM_CHECK(false, "no 4-6 ticks for [", lo, ", ", hi, "]");  // unreachable, see above
  return {};
}

std::string tick_label(double v, int decimals) {
  char buf[64];
  if (std::abs(v) >= 1e7 || decimals > 6)
    std::snprintf(buf, sizeof buf, "%.3g", v);
  else
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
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

  int y_tick_w = 0;
  for (double v : p.yt.values) y_tick_w = std::max(y_tick_w, font::text_width(tick_label(v, p.yt.decimals)));
  const int title_h = chart.title.empty() ? 0 : font::kGlyphHeight * kTitleScale + 10;
  const int y_label_w = chart.y_label.empty() ? 0 : font::kGlyphHeight + kLabelGap;
  const int x_label_h = chart.x_label.empty() ? 0 : font::kGlyphHeight + kLabelGap;

  int label_w = 0;
  for (const ChartSeries& s : chart.series) label_w = std::max(label_w, font::text_width(s.label));
  const int n = static_cast<int>(chart.series.size());
  const int legend_w = kLegendPad + kSwatchLen + kLegendPad + label_w + kLegendPad;
  const int legend_h = 2 * kLegendPad + n * font::kGlyphHeight + (n - 1) * kLegendRowGap;

  L.plot.left = kPad + y_label_w + y_tick_w + kTickGap + kTickLen + 1;  // +1: the axis line
  L.plot.top = kPad + title_h;
  int bottom_margin = kPad + x_label_h + font::kGlyphHeight + kTickGap + kTickLen + 1;
  L.plot.bottom = chart.height - 1 - bottom_margin;
  // The legend goes right of the plot, where it cannot hide data, unless that would take more
  // than about a third of the width or it is taller than the plot; then below the x label.
  const bool right = legend_w + kLegendGap <= 0.35 * chart.width && legend_h <= L.plot.bottom - L.plot.top + 1;
  if (right) {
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
  for (int i = 0; i < n; ++i) {
    const int row = L.legend.top + kLegendPad + i * (font::kGlyphHeight + kLegendRowGap);
    const int sx = L.legend.left + kLegendPad;
    L.legend_swatches.push_back({sx, row, sx + kSwatchLen - 1, row + font::kGlyphHeight - 1});
    const int tx = sx + kSwatchLen + kLegendPad;
    L.legend_labels.push_back({tx, row, tx + font::text_width(chart.series[i].label) - 1, row + font::kGlyphHeight - 1});
  }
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

int clamp_left(int left, int w, int image_w) { return std::clamp(left, 0, std::max(0, image_w - w)); }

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
  RgbImage img{chart.width, chart.height,
               std::vector<std::uint8_t>(static_cast<std::size_t>(chart.width) * chart.height * 3, 255)};
  Canvas cv{img};
  const ChartRect& P = L.plot;

  // Grid and axes: the frame sits one pixel outside the plot area so clipped data never hides it.
  std::vector<int> x_cols, y_rows;
  for (double v : L.x_ticks) x_cols.push_back(static_cast<int>(std::lround(to_pixel(L, v, L.y_lo).col)));
  for (double v : L.y_ticks) y_rows.push_back(static_cast<int>(std::lround(to_pixel(L, L.x_lo, v).row)));
  for (int c : x_cols) cv.fill({c, P.top, c, P.bottom}, kGrid);
  for (int r : y_rows) cv.fill({P.left, r, P.right, r}, kGrid);
  cv.frame({P.left - 1, P.top - 1, P.right + 1, P.bottom + 1}, kInk);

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
  for (std::size_t i = 0; i < y_rows.size(); ++i) {
    const int r = y_rows[i];
    cv.fill({P.left - 1 - kTickLen, r, P.left - 2, r}, kInk);
    const std::string s = tick_label(L.y_ticks[i], p.yt.decimals);
    cv.text(P.left - 1 - kTickLen - kTickGap - font::text_width(s), r - font::kGlyphHeight / 2, s, 1, kInk);
  }

  // Data: lines first, then markers on top, series in order (later series drawn over earlier).
  for (const ChartSeries& s : chart.series) {
    for (std::size_t j = 1; j < s.x.size(); ++j)
      if (finite_point(s, j - 1) && finite_point(s, j))
        draw_segment(cv, P, to_pixel(L, s.x[j - 1], s.y[j - 1]), to_pixel(L, s.x[j], s.y[j]), s.colour);
    for (std::size_t j = 0; j < s.x.size(); ++j)
      if (finite_point(s, j)) draw_marker(cv, P, to_pixel(L, s.x[j], s.y[j]), s.colour);
  }

  // Title (2x) centred over the plot, axis labels centred on their axes.
  const int mid_col = (P.left + P.right) / 2;
  if (!chart.title.empty()) {
    const int w = font::text_width(chart.title) * kTitleScale;
    cv.text(clamp_left(mid_col - w / 2, w, chart.width), kPad, chart.title, kTitleScale, kInk);
  }
  if (!chart.x_label.empty()) {
    const int w = font::text_width(chart.x_label);
    cv.text(clamp_left(mid_col - w / 2, w, chart.width),
            P.bottom + 2 + kTickLen + kTickGap + font::kGlyphHeight + kLabelGap, chart.x_label, 1, kInk);
  }
  if (!chart.y_label.empty()) {
    const int h = font::text_width(chart.y_label);
    const int bottom = std::min(chart.height - 1, (P.top + P.bottom) / 2 + h / 2);
    cv.text_up(kPad, bottom, chart.y_label, kInk);
  }

  // Legend: a framed box, per series a short line with a marker in its colour, then the label.
  cv.fill(L.legend, kWhite);
  cv.frame(L.legend, kLegendFrame);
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
