#include "render/line_chart.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "env/core/error.h"
#include "render/bitmap_font.h"
#include "render/png_io.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

constexpr Rgb kBlue{31, 119, 180};
constexpr Rgb kOrange{255, 127, 14};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::uint32_t packed(Rgb c) { return (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | c.b; }

// Pixels of exactly colour c inside r (edges inclusive, clipped to the image).
int count(const RgbImage& img, ChartRect r, Rgb c) {
  int n = 0;
  for (int row = std::max(0, r.top); row <= std::min(img.height - 1, r.bottom); ++row)
    for (int col = std::max(0, r.left); col <= std::min(img.width - 1, r.right); ++col)
      n += img.pixel(row, col) == packed(c);
  return n;
}

int non_white(const RgbImage& img, ChartRect r) {
  int n = 0;
  for (int row = std::max(0, r.top); row <= std::min(img.height - 1, r.bottom); ++row)
    for (int col = std::max(0, r.left); col <= std::min(img.width - 1, r.right); ++col)
      n += img.pixel(row, col) != 0xFFFFFFu;
  return n;
}

// The four corner regions of the plot area, each 40% of its width and height: a band through
// the centre is left out, where a line from corner to corner crosses between them.
struct Quarters {
  ChartRect top_left, top_right, bottom_left, bottom_right;
};
Quarters quarters(const ChartRect& p) {
  const int w = (p.right - p.left) * 2 / 5, h = (p.bottom - p.top) * 2 / 5;
  return {{p.left, p.top, p.left + w, p.top + h},
          {p.right - w, p.top, p.right, p.top + h},
          {p.left, p.bottom - h, p.left + w, p.bottom},
          {p.right - w, p.bottom - h, p.right, p.bottom}};
}

ChartSeries line(std::string label, Rgb colour, std::vector<double> y) {
  ChartSeries s{std::move(label), colour, {}, std::move(y)};
  for (std::size_t i = 0; i < s.y.size(); ++i) s.x.push_back(static_cast<double>(i));
  return s;
}

LineChart convergence_chart() {
  LineChart c;
  c.title = "Planner convergence";
  c.x_label = "CEM iteration";
  c.y_label = "reward";
  c.series = {line("ILF-MPC", kBlue, {-9, -6, -4, -3, -2.5, -2.2}),
              line("IBR-MPC", kOrange, {-9.5, -8, -7, -6.5, -6.2, -6})};
  return c;
}

TEST(LineChart, RisingSeriesRunsFromBottomLeftToTopRight) {
  LineChart c;
  c.series = {line("rising", kBlue, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9})};
  const LineChartLayout L = layout_line_chart(c);
  const RgbImage img = draw_line_chart(c);
  ASSERT_EQ(img.width, 800);
  ASSERT_EQ(img.height, 500);
  const Quarters q = quarters(L.plot);
  EXPECT_GT(count(img, q.bottom_left, kBlue), 100);
  EXPECT_GT(count(img, q.top_right, kBlue), 100);
  EXPECT_EQ(count(img, q.top_left, kBlue), 0);
  EXPECT_EQ(count(img, q.bottom_right, kBlue), 0);
  // The very corners: the first point sits 5% in from the bottom-left, the last 5% in from the
  // top-right (the padding), so each corner tenth of the plot holds a marker.
  const int w = L.plot.right - L.plot.left, h = L.plot.bottom - L.plot.top;
  EXPECT_GT(count(img, {L.plot.left, L.plot.bottom - h / 10, L.plot.left + w / 10, L.plot.bottom}, kBlue), 20);
  EXPECT_GT(count(img, {L.plot.right - w / 10, L.plot.top, L.plot.right, L.plot.top + h / 10}, kBlue), 20);

  // Control: the mirrored (falling) series fills the other two quarters, so the checks above
  // tell the directions apart.
  c.series = {line("falling", kBlue, {9, 8, 7, 6, 5, 4, 3, 2, 1, 0})};
  const RgbImage fall = draw_line_chart(c);
  EXPECT_GT(count(fall, q.top_left, kBlue), 100);
  EXPECT_EQ(count(fall, q.top_right, kBlue), 0);
}

TEST(LineChart, LinesAreTwoPixelsWide) {
  LineChart c;
  c.series = {line("flat", kBlue, {1, 1})};
  c.y_min = 0;
  c.y_max = 2;
  const LineChartLayout L = layout_line_chart(c);
  const RgbImage img = draw_line_chart(c);
  const int col = (L.plot.left + L.plot.right) / 2;  // far from both markers
  EXPECT_EQ(count(img, {col, L.plot.top, col, L.plot.bottom}, kBlue), 2);
}

TEST(LineChart, TwoSeriesShowBothColoursInThePlot) {
  const LineChart c = convergence_chart();
  const LineChartLayout L = layout_line_chart(c);
  const RgbImage img = draw_line_chart(c);
  EXPECT_GT(count(img, L.plot, kBlue), 200);
  EXPECT_GT(count(img, L.plot, kOrange), 200);
  // ILF-MPC ends higher than IBR-MPC: at the right edge blue is above orange.
  const ChartRect right_strip{L.plot.right - 40, L.plot.top, L.plot.right, L.plot.bottom};
  int blue_row = -1, orange_row = -1;
  for (int r = right_strip.top; r <= right_strip.bottom; ++r) {
    if (blue_row < 0 && count(img, {right_strip.left, r, right_strip.right, r}, kBlue) > 0) blue_row = r;
    if (orange_row < 0 && count(img, {right_strip.left, r, right_strip.right, r}, kOrange) > 0) orange_row = r;
  }
  ASSERT_GE(blue_row, 0);
  ASSERT_GE(orange_row, 0);
  EXPECT_LT(blue_row, orange_row);
}

TEST(LineChart, LegendShowsEachSeriesColourAndLabel) {
  const LineChart c = convergence_chart();
  const LineChartLayout L = layout_line_chart(c);
  const RgbImage img = draw_line_chart(c);
  ASSERT_EQ(L.legend_labels.size(), 2u);
  ASSERT_EQ(L.legend_swatches.size(), 2u);
  // The legend sits outside the plot, so it never hides data.
  EXPECT_GT(L.legend.left, L.plot.right);
  EXPECT_GT(count(img, L.legend_swatches[0], kBlue), 20);
  EXPECT_EQ(count(img, L.legend_swatches[0], kOrange), 0);
  EXPECT_GT(count(img, L.legend_swatches[1], kOrange), 20);
  for (std::size_t i = 0; i < 2; ++i) {
    const ChartRect& r = L.legend_labels[i];
    EXPECT_EQ(r.right - r.left + 1, font::text_width(c.series[i].label));
    EXPECT_GT(r.left, L.legend_swatches[i].right);
    EXPECT_GT(non_white(img, r), 40) << "label text at " << r.left << "," << r.top;
  }
  // Control: blank labels of the same length (same layout) leave that box white.
  LineChart blank = c;
  blank.series[0].label = std::string(c.series[0].label.size(), ' ');
  blank.series[1].label = std::string(c.series[1].label.size(), ' ');
  ASSERT_EQ(layout_line_chart(blank).legend_labels[0].left, L.legend_labels[0].left);
  const RgbImage no_text = draw_line_chart(blank);
  const ChartRect where = L.legend_labels[0];
  EXPECT_EQ(non_white(no_text, where), 0);
}

TEST(LineChart, TitleAndAxisLabelsAreDrawnOutsideThePlot) {
  LineChart c = convergence_chart();
  const LineChartLayout L = layout_line_chart(c);
  const RgbImage img = draw_line_chart(c);
  EXPECT_GT(non_white(img, {0, 0, img.width - 1, L.plot.top - 5}), 100) << "title";
  EXPECT_GT(non_white(img, {0, L.plot.top, 9 + 7, L.plot.bottom}), 20) << "y label";
  c.title = "";
  c.y_label = "";
  const LineChartLayout L2 = layout_line_chart(c);
  const RgbImage bare = draw_line_chart(c);
  EXPECT_LT(L2.plot.top, L.plot.top) << "no title, more room";
  EXPECT_LT(L2.plot.left, L.plot.left) << "no y label, more room";
  EXPECT_EQ(non_white(bare, {0, 0, L2.legend.left - 1, L2.plot.top - 5}), 0);
}

TEST(LineChart, NanPointsLeaveAGap) {
  LineChart c;
  c.series = {line("gappy", kBlue, {0, 1, kNaN, 3, 4})};
  const LineChartLayout L = layout_line_chart(c);
  const int col = static_cast<int>(std::lround(L.plot.left + (2 - L.x_lo) / (L.x_hi - L.x_lo) * (L.plot.right - L.plot.left)));
  EXPECT_EQ(count(draw_line_chart(c), {col - 3, L.plot.top, col + 3, L.plot.bottom}, kBlue), 0);
  c.series[0].y[2] = 2;  // control: without the NaN the line crosses that column
  EXPECT_GT(count(draw_line_chart(c), {col - 3, L.plot.top, col + 3, L.plot.bottom}, kBlue), 10);
  // A NaN x works the same, and the range ignores non-finite points.
  c.series[0].x[2] = kNaN;
  c.series[0].y[2] = 1e9;
  const LineChartLayout L3 = layout_line_chart(c);
  EXPECT_LT(L3.y_hi, 5);
}

TEST(LineChart, AxisRangesArePaddedOrFixed) {
  LineChart c;
  c.series = {line("s", kBlue, {10, 30})};  // x 0..1, y 10..30
  LineChartLayout L = layout_line_chart(c);
  EXPECT_DOUBLE_EQ(L.x_lo, -0.05);
  EXPECT_DOUBLE_EQ(L.x_hi, 1.05);
  EXPECT_DOUBLE_EQ(L.y_lo, 9);
  EXPECT_DOUBLE_EQ(L.y_hi, 31);
  EXPECT_GE(L.x_ticks.size(), 4u);
  EXPECT_LE(L.x_ticks.size(), 6u);
  EXPECT_GE(L.y_ticks.size(), 4u);
  EXPECT_LE(L.y_ticks.size(), 6u);

  // Fixed range below the data: the line is clipped to the plot, nothing spills over the title.
  c.title = "clipped";
  c.y_min = 0;
  c.y_max = 20;
  L = layout_line_chart(c);
  EXPECT_EQ(L.y_lo, 0);
  EXPECT_EQ(L.y_hi, 20);
  const RgbImage img = draw_line_chart(c);
  EXPECT_GT(count(img, {L.plot.left, L.plot.top, L.plot.right, L.plot.top + 3}, kBlue), 0) << "reaches the top";
  EXPECT_EQ(count(img, {0, 0, L.legend.left - 1, L.plot.top - 1}, kBlue), 0) << "clipped at the top";

  c.y_max.reset();  // only y_min: the top still comes from the data
  L = layout_line_chart(c);
  EXPECT_EQ(L.y_lo, 0);
  EXPECT_DOUBLE_EQ(L.y_hi, 31);

  c.series = {line("one point", kBlue, {3})};  // a single value still gives a non-empty range
  c.y_min.reset();
  L = layout_line_chart(c);
  EXPECT_LT(L.x_lo, 0);
  EXPECT_GT(L.x_hi, 0);
  EXPECT_LT(L.y_lo, 3);
  EXPECT_GT(L.y_hi, 3);
}

TEST(LineChart, TicksAreFourToSixEvenlySpacedInRange) {
  const std::pair<double, double> ranges[] = {{0, 1},          {-0.05, 1.05}, {-0.2, 4.2},  {-9.64, -1.86},
                                              {0, 7},          {0, 3.9},      {0, 5.9},     {1e-4, 3e-4},
                                              {-1234.5, 8e3},  {99, 101},     {0.95, 1.05}, {-1e8, 3e8},
                                              {17.3, 17.3001}, {-3, -2.99}};
  for (const auto& [lo, hi] : ranges) {
    const std::vector<double> t = chart_ticks(lo, hi);
    ASSERT_GE(t.size(), 4u) << lo << ".." << hi;
    ASSERT_LE(t.size(), 6u) << lo << ".." << hi;
    const double step = t[1] - t[0], tol = (hi - lo) * 1e-9;
    EXPECT_GT(step, 0);
    EXPECT_GE(t.front(), lo - tol);
    EXPECT_LE(t.back(), hi + tol);
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], step, step * 1e-6);
  }
  EXPECT_EQ(chart_ticks(-0.2, 4.2), (std::vector<double>{0, 1, 2, 3, 4}));
  EXPECT_THROW(chart_ticks(1, 1), ContractError);
}

void expect_error(const LineChart& c, const std::string& part) {
  try {
    draw_line_chart(c);
    ADD_FAILURE() << "expected Error containing '" << part << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(LineChart, BadInputsAreErrors) {
  LineChart c = convergence_chart();
  c.series.clear();
  expect_error(c, "no series");

  c = convergence_chart();
  c.series[1].y.pop_back();
  expect_error(c, "series 1 ('IBR-MPC') has 6 x values and 5 y values");

  c = convergence_chart();
  for (auto& s : c.series) std::fill(s.y.begin(), s.y.end(), kNaN);
  expect_error(c, "no series has a point with finite x and y");
  c.series = {ChartSeries{"empty", kBlue, {}, {}}};
  expect_error(c, "no series has a point");

  c = convergence_chart();
  c.width = 99;
  expect_error(c, "99x500 is under the minimum");
  c.width = 800;
  c.height = 99;
  expect_error(c, "800x99 is under the minimum");

  c = convergence_chart();
  c.y_min = 1;
  c.y_max = 1;
  expect_error(c, "y range [1, 1] is empty");
  c.y_max = kNaN;
  expect_error(c, "y_max is nan");

  c = convergence_chart();  // a 2x title, both labels and a two-row legend do not fit in 100x100
  c.width = c.height = 100;
  expect_error(c, "leaves a plot area of");

  // The error names the chart.
  c = convergence_chart();
  c.series.clear();
  expect_error(c, "line chart 'Planner convergence'");
}

TEST(LineChart, SmallestChartDraws) {
  LineChart c;
  c.width = c.height = 100;
  c.series = {line("a", kBlue, {0, 1, 2})};
  const LineChartLayout L = layout_line_chart(c);
  const RgbImage img = draw_line_chart(c);
  EXPECT_EQ(img.width, 100);
  EXPECT_EQ(img.height, 100);
  EXPECT_GT(count(img, L.plot, kBlue), 30);
  EXPECT_GT(L.legend.top, L.plot.bottom) << "too narrow for a legend on the right: it goes below";
  EXPECT_LE(L.legend.bottom, 99);
}

TEST(LineChart, WritesPngAndRefusesToOverwrite) {
  const auto dir = imapsim::testing::temp_dir();
  const auto path = dir / "figs" / "convergence.png";  // missing folder is created
  LineChart c = convergence_chart();
  c.width = 640;
  c.height = 360;
  write_line_chart_png(path, c, false);
  const RgbImage back = read_png(path);
  EXPECT_EQ(back.width, 640);
  EXPECT_EQ(back.height, 360);
  EXPECT_TRUE(back == draw_line_chart(c)) << "PNG is lossless and drawing is deterministic";

  const std::string before = imapsim::testing::read_file(path);
  c.title = "other";
  try {
    write_line_chart_png(path, c, false);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("already exists"), std::string::npos) << e.what();
  }
  EXPECT_EQ(imapsim::testing::read_file(path), before);
  write_line_chart_png(path, c, true);
  EXPECT_NE(imapsim::testing::read_file(path), before);

  // A bad chart fails before anything is created.
  LineChart bad;
  EXPECT_THROW(write_line_chart_png(dir / "never" / "x.png", bad, false), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "never"));
}

}  // namespace
}  // namespace imapsim
