#pragma once
// Internal to render/: the drawing primitives, margins and tick rules that the line and bar
// charts share, so that the two kinds of figure look alike (one font, one set of margins and
// colours, one tick rule) and a fix lands in both. Not part of the public API.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "env/draw/frame_renderer.h"
#include "render/line_chart.h"
#include "render/style.h"

namespace imapsim::chart_drawing {

inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kInk{34, 34, 34};          // text, axes, tick marks
inline constexpr Rgb kGrid{226, 226, 226};      // light enough that data stays the darkest thing
inline constexpr Rgb kLegendFrame{170, 170, 170};

// Layout constants in pixels. The font is 5x7, so these are a few glyph heights at most.
inline constexpr int kPad = 10;         // outer margin
inline constexpr int kTickLen = 5;
inline constexpr int kTickGap = 4;      // between a tick mark and its label
inline constexpr int kLabelGap = 6;     // between tick labels and the axis label
inline constexpr int kTitleScale = 2;
inline constexpr int kLegendPad = 6;
inline constexpr int kLegendRowGap = 5;
inline constexpr int kLegendGap = 12;   // between the plot and a legend on its right
inline constexpr int kMinPlot = 20;     // smallest plot area worth drawing

// Pixel writes clipped to the image, so callers can draw text or shapes that run off an edge.
struct Canvas {
  RgbImage& img;
  void set(int col, int row, Rgb c) {
    if (col < 0 || row < 0 || col >= img.width || row >= img.height) return;
    const std::size_t i = (static_cast<std::size_t>(row) * img.width + col) * 3;
    img.rgb[i] = c.r;
    img.rgb[i + 1] = c.g;
    img.rgb[i + 2] = c.b;
  }
  void fill(const ChartRect& r, Rgb c);
  void frame(const ChartRect& r, Rgb c);
  // Text with its top-left corner at (col, row), each font pixel a scale x scale block.
  void text(int col, int row, std::string_view s, int scale, Rgb c);
  // Text turned 90 degrees counter-clockwise (reads bottom to top), the glyph tops facing
  // left: its start at the bottom-left corner (col, row).
  void text_up(int col, int row, std::string_view s, Rgb c);
};

// A white image of the given size.
RgbImage blank_image(int width, int height);

struct Ticks {
  std::vector<double> values;
  int decimals = 0;  // enough to tell neighbouring ticks apart without float noise
};
// See chart_ticks (line_chart.h); contract error unless lo < hi, both finite.
Ticks nice_ticks(double lo, double hi);
std::string tick_label(double v, int decimals);

// The leftmost column at which text `w` pixels wide still fits in the image (when it can).
int clamp_left(int left, int w, int image_w);

// Rows taken by a title (2x font plus a gap), 0 without one.
int title_height(const std::string& title);
// The plot's left column: room for the y axis label, the widest y tick label, the tick marks
// and the axis line.
int plot_left(const Ticks& y_ticks, const std::string& y_label);

// Size of a legend box with one row per label: a swatch `swatch_len` wide, then the label.
int legend_width(const std::vector<std::string>& labels, int swatch_len);
int legend_height(std::size_t rows);
// The legend goes right of the plot, where it cannot hide data, unless that would take more
// than about a third of the width or it is taller than the plot; then the caller puts it below.
bool legend_fits_right(int legend_w, int legend_h, int chart_width, int plot_h);
// The swatch and label rectangles of each row inside the legend box.
void place_legend_rows(const ChartRect& legend, const std::vector<std::string>& labels, int swatch_len,
                       std::vector<ChartRect>& swatches, std::vector<ChartRect>& label_rects);

// Light horizontal grid lines at `rows` across the plot, then the frame one pixel outside it
// (so clipped data never hides the axes).
void draw_grid_rows_and_frame(Canvas& cv, const ChartRect& plot, const std::vector<int>& rows);
// Tick marks left of the axis at `rows` and their labels, right-aligned.
void draw_y_tick_labels(Canvas& cv, const ChartRect& plot, const std::vector<int>& rows, const Ticks& ticks);
// Title (2x) centred over the plot.
void draw_title(Canvas& cv, const ChartRect& plot, const std::string& title);
// The y label, reading bottom to top, centred on the plot's height at the left margin.
void draw_y_label(Canvas& cv, const ChartRect& plot, const std::string& y_label);
// The legend box: white, framed; the caller draws swatches and labels into it.
void draw_legend_box(Canvas& cv, const ChartRect& legend);

}  // namespace imapsim::chart_drawing
