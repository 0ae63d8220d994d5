#include "render/chart_drawing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "env/core/error.h"
#include "render/bitmap_font.h"

namespace imapsim::chart_drawing {

void Canvas::fill(const ChartRect& r, Rgb c) {
  for (int y = r.top; y <= r.bottom; ++y)
    for (int x = r.left; x <= r.right; ++x) set(x, y, c);
}

void Canvas::frame(const ChartRect& r, Rgb c) {
  for (int x = r.left; x <= r.right; ++x) set(x, r.top, c), set(x, r.bottom, c);
  for (int y = r.top; y <= r.bottom; ++y) set(r.left, y, c), set(r.right, y, c);
}

void Canvas::text(int col, int row, std::string_view s, int scale, Rgb c) {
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

void Canvas::text_up(int col, int row, std::string_view s, Rgb c) {
  for (std::size_t k = 0; k < s.size(); ++k) {
    const font::Glyph& g = font::glyph(s[k]);
    for (int r = 0; r < font::kGlyphHeight; ++r)
      for (int q = 0; q < font::kGlyphWidth; ++q)
        if (g.rows[r] & (1u << (font::kGlyphWidth - 1 - q)))
          set(col + r, row - (static_cast<int>(k) * font::kGlyphAdvance + q), c);
  }
}

RgbImage blank_image(int width, int height) {
  return RgbImage{width, height, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 3, 255)};
}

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

int clamp_left(int left, int w, int image_w) { return std::clamp(left, 0, std::max(0, image_w - w)); }

int title_height(const std::string& title) {
  return title.empty() ? 0 : font::kGlyphHeight * kTitleScale + 10;
}

int plot_left(const Ticks& y_ticks, const std::string& y_label) {
  int tick_w = 0;
  for (double v : y_ticks.values) tick_w = std::max(tick_w, font::text_width(tick_label(v, y_ticks.decimals)));
  const int y_label_w = y_label.empty() ? 0 : font::kGlyphHeight + kLabelGap;
  return kPad + y_label_w + tick_w + kTickGap + kTickLen + 1;  // +1: the axis line
}

int legend_width(const std::vector<std::string>& labels, int swatch_len) {
  int label_w = 0;
  for (const std::string& s : labels) label_w = std::max(label_w, font::text_width(s));
  return kLegendPad + swatch_len + kLegendPad + label_w + kLegendPad;
}

int legend_height(std::size_t rows) {
  const int n = static_cast<int>(rows);
  return 2 * kLegendPad + n * font::kGlyphHeight + (n - 1) * kLegendRowGap;
}

bool legend_fits_right(int legend_w, int legend_h, int chart_width, int plot_h) {
  return legend_w + kLegendGap <= 0.35 * chart_width && legend_h <= plot_h;
}

void place_legend_rows(const ChartRect& legend, const std::vector<std::string>& labels, int swatch_len,
                       std::vector<ChartRect>& swatches, std::vector<ChartRect>& label_rects) {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int row = legend.top + kLegendPad + static_cast<int>(i) * (font::kGlyphHeight + kLegendRowGap);
    const int sx = legend.left + kLegendPad;
    swatches.push_back({sx, row, sx + swatch_len - 1, row + font::kGlyphHeight - 1});
    const int tx = sx + swatch_len + kLegendPad;
    label_rects.push_back({tx, row, tx + font::text_width(labels[i]) - 1, row + font::kGlyphHeight - 1});
  }
}

void draw_grid_rows_and_frame(Canvas& cv, const ChartRect& plot, const std::vector<int>& rows) {
  for (int r : rows) cv.fill({plot.left, r, plot.right, r}, kGrid);
  cv.frame({plot.left - 1, plot.top - 1, plot.right + 1, plot.bottom + 1}, kInk);
}

void draw_y_tick_labels(Canvas& cv, const ChartRect& plot, const std::vector<int>& rows, const Ticks& ticks) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int r = rows[i];
    cv.fill({plot.left - 1 - kTickLen, r, plot.left - 2, r}, kInk);
    const std::string s = tick_label(ticks.values[i], ticks.decimals);
    cv.text(plot.left - 1 - kTickLen - kTickGap - font::text_width(s), r - font::kGlyphHeight / 2, s, 1, kInk);
  }
}

void draw_title(Canvas& cv, const ChartRect& plot, const std::string& title) {
  if (title.empty()) return;
  const int w = font::text_width(title) * kTitleScale;
  cv.text(clamp_left((plot.left + plot.right) / 2 - w / 2, w, cv.img.width), kPad, title, kTitleScale, kInk);
}

void draw_y_label(Canvas& cv, const ChartRect& plot, const std::string& y_label) {
  if (y_label.empty()) return;
  const int h = font::text_width(y_label);
  const int bottom = std::min(cv.img.height - 1, (plot.top + plot.bottom) / 2 + h / 2);
  cv.text_up(kPad, bottom, y_label, kInk);
}

void draw_legend_box(Canvas& cv, const ChartRect& legend) {
  cv.fill(legend, kWhite);
  cv.frame(legend, kLegendFrame);
}

}  // namespace imapsim::chart_drawing
