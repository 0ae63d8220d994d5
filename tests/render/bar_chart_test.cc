#include "render/bar_chart.h"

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
constexpr Rgb kGreen{44, 160, 44};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::uint32_t packed(Rgb c) { return (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | c.b; }

template <typename Pred>
int count_if(const RgbImage& img, ChartRect r, Pred pred) {
  int n = 0;
  for (int row = std::max(0, r.top); row <= std::min(img.height - 1, r.bottom); ++row)
    for (int col = std::max(0, r.left); col <= std::min(img.width - 1, r.right); ++col)
      n += pred(img.pixel(row, col));
  return n;
}

// Pixels of exactly colour c inside r (edges inclusive, clipped to the image).
int count(const RgbImage& img, ChartRect r, Rgb c) {
  return count_if(img, r, [&](std::uint32_t p) { return p == packed(c); });
}

int non_white(const RgbImage& img, ChartRect r) {
  return count_if(img, r, [](std::uint32_t p) { return p != 0xFFFFFFu; });
}

// The error bars' dark grey, found without knowing its exact shade: r == g == b below 100. No
// tab10 colour is such a grey, the grid is lighter, and the axes' ink is outside the plot (no
// line at 0 when the range starts at 0).
int dark_grey(const RgbImage& img, ChartRect r) {
  return count_if(img, r, [](std::uint32_t p) {
    const std::uint32_t red = p >> 16, green = (p >> 8) & 0xFF, blue = p & 0xFF;
    return red == green && green == blue && red < 100;
  });
}

bool empty(const ChartRect& r) { return r.right < r.left || r.bottom < r.top; }

// Slot j of n along the plot, as the bar chart divides it: plot width / n pixels each.
ChartRect slot(const BarChartLayout& L, std::size_t j, std::size_t n) {
  const double w = static_cast<double>(L.plot.right - L.plot.left + 1) / n;
  return {static_cast<int>(std::lround(L.plot.left + j * w)), L.plot.top,
          static_cast<int>(std::lround(L.plot.left + (j + 1) * w)) - 1, L.plot.bottom};
}

double row_of(const BarChartLayout& L, double y) {
  return L.plot.bottom - (y - L.y_lo) / (L.y_hi - L.y_lo) * (L.plot.bottom - L.plot.top);
}

BarChart planners_chart() {
  BarChart c;
  c.title = "Collision rate";
  c.y_label = "percent";
  c.categories = {"merge", "left turn", "roundabout"};
  c.series = {BarSeries{"ILF-MPC", kBlue, {2, 4, 8}, {1.5, 3, 7}, {2.5, 5, 9}},
              BarSeries{"IBR-MPC", kOrange, {3, 6, 5}, {}, {}},
              BarSeries{"CV", kGreen, {6, 1, 4}, {5, 0.5, 3}, {7, 1.5, 5}}};
  c.y_min = 0;
  c.y_max = 10;
  return c;
}

TEST(BarChart, BarsSitInTheirCategorySlotInSeriesOrder) {
  const BarChart c = planners_chart();
  const BarChartLayout L = layout_bar_chart(c);
  ASSERT_EQ(L.bars.size(), 3u);
  for (std::size_t j = 0; j < 3; ++j) {
    const ChartRect s = slot(L, j, 3);
    for (std::size_t k = 0; k < 3; ++k) {
      ASSERT_EQ(L.bars[k].size(), 3u);
      const ChartRect& b = L.bars[k][j];
      ASSERT_FALSE(empty(b));
      EXPECT_GE(b.left, s.left) << "series " << k << " category " << j;
      EXPECT_LE(b.right, s.right) << "series " << k << " category " << j;
      if (k > 0) {
        EXPECT_EQ(b.left, L.bars[k - 1][j].right + 1) << "side by side, in series order";
      }
      EXPECT_NEAR(b.right - b.left, L.bars[0][0].right - L.bars[0][0].left, 1) << "equal widths";
    }
    // The group leaves a gap to its neighbours and sits in the middle of its slot.
    EXPECT_GT(L.bars[0][j].left, s.left + 2);
    EXPECT_LT(L.bars[2][j].right, s.right - 2);
    EXPECT_NEAR(L.bars[0][j].left - s.left, s.right - L.bars[2][j].right, 2);
  }
  // The drawn image agrees: each bar's columns hold its colour only.
  const RgbImage img = draw_bar_chart(c);
  const ChartRect& b = L.bars[1][2];
  EXPECT_EQ(count(img, b, kOrange), (b.right - b.left + 1) * (b.bottom - b.top + 1));
  EXPECT_EQ(count(img, L.plot, kOrange), [&] {
    int n = 0;
    for (const ChartRect& r : L.bars[1]) n += (r.right - r.left + 1) * (r.bottom - r.top + 1);
    return n;
  }());
}

TEST(BarChart, BarHeightsFollowTheYMapping) {
  BarChart c = planners_chart();
  const BarChartLayout L = layout_bar_chart(c);
  const RgbImage img = draw_bar_chart(c);
  for (std::size_t k = 0; k < c.series.size(); ++k)
    for (std::size_t j = 0; j < c.categories.size(); ++j) {
      const ChartRect& b = L.bars[k][j];
      const double v = c.series[k].value[j];
      EXPECT_NEAR(b.top, row_of(L, v), 1.0) << "series " << k << " category " << j;
      EXPECT_EQ(b.bottom, L.plot.bottom) << "stands on 0, the bottom of the range";
      // Pixels: the bar's colour at its top row in the bar's middle column, white two rows up
      // (no error bar covers the middle of an IBR-MPC bar).
      if (k == 1) {
        const int mid = (b.left + b.right) / 2;
        EXPECT_EQ(img.pixel(b.top, mid), packed(kOrange));
        EXPECT_NE(img.pixel(b.top - 2, mid), packed(kOrange));
      }
    }
  // Proportional: 8 is twice 4 is twice 2, measured from the baseline.
  const auto height = [&](std::size_t k, std::size_t j) { return L.bars[k][j].bottom - L.bars[k][j].top + 1; };
  EXPECT_NEAR(height(0, 2), 2 * height(0, 1), 2);
  EXPECT_NEAR(height(0, 1), 2 * height(0, 0), 2);

  // Negative values hang from the row of 0, which is drawn as a line across the plot.
  c.y_min = -10;
  c.series[1].value = {-5, 5, 0};
  const BarChartLayout N = layout_bar_chart(c);
  const int zero = static_cast<int>(std::lround(row_of(N, 0)));
  EXPECT_EQ(N.bars[1][0].top, zero);
  EXPECT_NEAR(N.bars[1][0].bottom, row_of(N, -5), 1.0);
  EXPECT_EQ(N.bars[1][1].bottom, zero);
  EXPECT_NEAR(N.bars[1][1].top, row_of(N, 5), 1.0);
  EXPECT_EQ(N.bars[1][2].top, zero) << "a zero value is a one-row bar, not a gap";
  EXPECT_EQ(N.bars[1][2].bottom, zero);
  const RgbImage neg = draw_bar_chart(c);
  const int between = (N.bars[2][0].right + N.bars[0][1].left) / 2;  // between two groups
  EXPECT_NE(neg.pixel(zero, between), 0xFFFFFFu);
  EXPECT_EQ(neg.pixel(zero - 3, between), 0xFFFFFFu);
}

TEST(BarChart, NanValueLeavesAGap) {
  BarChart c = planners_chart();
  c.series[1].value[1] = kNaN;
  const BarChartLayout L = layout_bar_chart(c);
  EXPECT_TRUE(empty(L.bars[1][1]));
  EXPECT_FALSE(empty(L.bars[1][0]));
  // Where the bar would be, the plot holds no orange; control: without the NaN it does.
  const ChartRect where = {L.bars[0][1].right + 1, L.plot.top, L.bars[2][1].left - 1, L.plot.bottom};
  EXPECT_EQ(count(draw_bar_chart(c), where, kOrange), 0);
  c.series[1].value[1] = 6;
  EXPECT_GT(count(draw_bar_chart(c), where, kOrange), 100);
}

TEST(BarChart, ErrorBarsSpanLoToHiWithCaps) {
  BarChart c = planners_chart();
  const BarChartLayout L = layout_bar_chart(c);
  const RgbImage img = draw_bar_chart(c);
  // ILF-MPC in "roundabout": value 8, lo 7, hi 9.
  const ChartRect& b = L.bars[0][2];
  const ChartRect cols{b.left, L.plot.top, b.right, L.plot.bottom};
  const int r_hi = static_cast<int>(std::lround(row_of(L, 9))), r_lo = static_cast<int>(std::lround(row_of(L, 7)));
  EXPECT_GT(dark_grey(img, {b.left, r_hi, b.right, r_hi}), 2) << "a cap, wider than the 2 px line, at hi";
  EXPECT_GT(dark_grey(img, {b.left, r_lo, b.right, r_lo}), 2) << "a cap at lo";
  const int mid_row = (r_hi + r_lo) / 2;
  const int line = dark_grey(img, {b.left, mid_row, b.right, mid_row});
  EXPECT_GE(line, 1);
  EXPECT_LE(line, 2);
  for (int r = r_hi; r <= r_lo; ++r) EXPECT_GE(dark_grey(img, {b.left, r, b.right, r}), 1) << "row " << r;
  EXPECT_EQ(dark_grey(img, {cols.left, cols.top, cols.right, r_hi - 1}), 0) << "nothing above hi";
  EXPECT_EQ(dark_grey(img, {cols.left, r_lo + 1, cols.right, cols.bottom}), 0) << "nothing below lo";
  // The caps stay inside their bar's columns.
  EXPECT_EQ(dark_grey(img, {b.right + 1, r_hi, L.bars[1][2].right, r_lo}), 0);

  // IBR-MPC has no error bars at all; a NaN end removes one bar's.
  EXPECT_EQ(dark_grey(img, {L.bars[1][0].left, L.plot.top, L.bars[1][0].right, L.plot.bottom}), 0);
  c.series[0].hi[2] = kNaN;
  EXPECT_EQ(dark_grey(draw_bar_chart(c), cols), 0);
  c.series[0].hi[2] = 9;
  c.series[0].lo[2] = kNaN;
  EXPECT_EQ(dark_grey(draw_bar_chart(c), cols), 0);

  // Clipped at the plot's top: the line reaches the edge, with no cap there and nothing beyond.
  c.series[0].lo[2] = 7;
  c.series[0].hi[2] = 50;
  const RgbImage clipped = draw_bar_chart(c);
  EXPECT_GE(dark_grey(clipped, {b.left, L.plot.top, b.right, L.plot.top}), 1);
  EXPECT_LE(dark_grey(clipped, {b.left, L.plot.top, b.right, L.plot.top}), 2);
  EXPECT_EQ(dark_grey(clipped, {b.left, 0, b.right, L.plot.top - 2}), 0);
}

TEST(BarChart, LegendSwatchesHaveTheSeriesColours) {
  const BarChart c = planners_chart();
  const BarChartLayout L = layout_bar_chart(c);
  const RgbImage img = draw_bar_chart(c);
  ASSERT_EQ(L.legend_swatches.size(), 3u);
  ASSERT_EQ(L.legend_labels.size(), 3u);
  EXPECT_GT(L.legend.left, L.plot.right) << "right of the plot, where it hides no bar";
  const Rgb colours[] = {kBlue, kOrange, kGreen};
  for (std::size_t k = 0; k < 3; ++k) {
    const ChartRect& s = L.legend_swatches[k];
    EXPECT_TRUE(L.legend.contains(s.left, s.top) && L.legend.contains(s.right, s.bottom));
    EXPECT_EQ(img.pixel((s.top + s.bottom) / 2, (s.left + s.right) / 2), packed(colours[k])) << k;
    EXPECT_EQ(img.pixel(s.top, s.left), packed(colours[k])) << k;
    EXPECT_EQ(img.pixel(s.bottom, s.right), packed(colours[k])) << k;
    EXPECT_EQ(count(img, s, colours[k]), (s.right - s.left + 1) * (s.bottom - s.top + 1));
    const ChartRect& t = L.legend_labels[k];
    EXPECT_EQ(t.right - t.left + 1, font::text_width(c.series[k].label));
    EXPECT_GT(non_white(img, t), 10) << "label " << k;
  }
}

TEST(BarChart, CategoryLabelsFitTheirSlot) {
  BarChart c = planners_chart();
  BarChartLayout L = layout_bar_chart(c);
  RgbImage img = draw_bar_chart(c);
  ASSERT_EQ(L.category_labels.size(), 3u);
  for (std::size_t j = 0; j < 3; ++j) {
    const ChartRect& r = L.category_labels[j];
    EXPECT_EQ(r.right - r.left + 1, font::text_width(c.categories[j])) << "room enough: not shortened";
    EXPECT_GT(r.top, L.plot.bottom);
    EXPECT_GT(non_white(img, r), 20) << c.categories[j];
    const ChartRect s = slot(L, j, 3);
    EXPECT_NEAR((r.left + r.right) / 2.0, (s.left + s.right) / 2.0, 1.5) << "centred under its group";
  }

  // Long labels in a narrow chart are shortened and never reach into the neighbouring slot.
  c.categories = {"an unusually long scenario name", "another very long scenario", "x"};
  c.width = 300;
  L = layout_bar_chart(c);
  img = draw_bar_chart(c);
  const ChartRect band{L.plot.left, L.category_labels[0].top, L.plot.right, L.category_labels[0].bottom};
  int inside = 0;
  for (std::size_t j = 0; j < 3; ++j) {
    const ChartRect& r = L.category_labels[j];
    const ChartRect s = slot(L, j, 3);
    EXPECT_GT(r.left, s.left) << j;
    EXPECT_LT(r.right, s.right) << j;
    if (j < 2) {
      EXPECT_LT(r.right - r.left + 1, font::text_width(c.categories[j])) << "shortened";
    }
    inside += non_white(img, r);
  }
  EXPECT_GT(inside, 60);
  EXPECT_EQ(non_white(img, band), inside) << "no text outside the label boxes";
  EXPECT_EQ(L.category_labels[2].right - L.category_labels[2].left + 1, font::text_width("x"));
}

TEST(BarChart, RangeComesFromTheDataWithZeroIncluded) {
  BarChart c;
  c.categories = {"a", "b"};
  c.series = {BarSeries{"s", kBlue, {3, 5}, {}, {}}};
  BarChartLayout L = layout_bar_chart(c);
  EXPECT_EQ(L.y_lo, 0) << "bars stand on the axis";
  EXPECT_DOUBLE_EQ(L.y_hi, 5.25);
  EXPECT_GE(L.y_ticks.size(), 4u);
  EXPECT_LE(L.y_ticks.size(), 6u);
  EXPECT_EQ(L.bars[0][0].bottom, L.plot.bottom);

  c.series[0].lo = {2, 4};  // error bar ends count too
  c.series[0].hi = {4, 8};
  L = layout_bar_chart(c);
  EXPECT_DOUBLE_EQ(L.y_hi, 8.4);
  c.series[0].value[1] = kNaN;  // ...but not those of a bar that is not drawn
  L = layout_bar_chart(c);
  EXPECT_DOUBLE_EQ(L.y_hi, 4.2);

  c.series[0] = BarSeries{"s", kBlue, {-2, 4}, {}, {}};
  L = layout_bar_chart(c);
  EXPECT_DOUBLE_EQ(L.y_lo, -2.3);
  EXPECT_DOUBLE_EQ(L.y_hi, 4.3);
  c.series[0].value = {-2, -4};
  L = layout_bar_chart(c);
  EXPECT_DOUBLE_EQ(L.y_lo, -4.2);
  EXPECT_EQ(L.y_hi, 0);
  EXPECT_EQ(L.bars[0][0].top, L.plot.top);
  c.series[0].value = {0, 0};
  L = layout_bar_chart(c);
  EXPECT_LT(L.y_lo, L.y_hi);

  // Only y_max fixed: a bar above it is clipped at the plot's top, one wholly below y_min is empty.
  c.series[0].value = {3, 20};
  c.y_max = 10;
  L = layout_bar_chart(c);
  EXPECT_EQ(L.y_lo, 0);
  EXPECT_EQ(L.y_hi, 10);
  EXPECT_EQ(L.bars[0][1].top, L.plot.top);
  c.y_min = 5;
  L = layout_bar_chart(c);
  EXPECT_TRUE(empty(L.bars[0][0]));
  EXPECT_EQ(L.bars[0][1].bottom, L.plot.bottom);
  const RgbImage img = draw_bar_chart(c);
  EXPECT_EQ(count(img, {0, 0, img.width - 1, L.plot.top - 1}, kBlue), 0) << "clipped at the top";
  EXPECT_EQ(count(img, {0, L.plot.bottom + 1, img.width - 1, img.height - 1}, kBlue), 0) << "and the bottom";
}

void expect_error(const BarChart& c, const std::string& part) {
  try {
    draw_bar_chart(c);
    ADD_FAILURE() << "expected Error containing '" << part << "'";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(part), std::string::npos) << what;
    EXPECT_NE(what.find("bar chart 'Collision rate'"), std::string::npos) << "names the chart: " << what;
  }
}

TEST(BarChart, BadInputsAreErrors) {
  BarChart c = planners_chart();
  c.categories.clear();
  expect_error(c, "has no categories");

  c = planners_chart();
  c.series.clear();
  expect_error(c, "has no series");

  c = planners_chart();
  c.series[1].value.pop_back();
  expect_error(c, "series 1 ('IBR-MPC') has 2 values for 3 categories");

  c = planners_chart();
  c.series[1].lo = {1, 2, 3};
  expect_error(c, "series 1 ('IBR-MPC') has 3 lo and 0 hi values; give both error bar ends or neither");
  c.series[1].lo.clear();
  c.series[1].hi = {1, 2, 3};
  expect_error(c, "series 1 ('IBR-MPC') has 0 lo and 3 hi values");

  c = planners_chart();
  c.series[2].hi.pop_back();
  expect_error(c, "series 2 ('CV') has 3 lo and 2 hi values for 3 categories");
  c = planners_chart();
  c.series[2].lo.push_back(1);
  c.series[2].hi.push_back(2);
  expect_error(c, "series 2 ('CV') has 4 lo and 4 hi values for 3 categories");

  const double inf = std::numeric_limits<double>::infinity();
  c = planners_chart();
  c.series[1].value[2] = inf;
  expect_error(c, "series 1 ('IBR-MPC') value[2] (category 'roundabout') is inf");
  c = planners_chart();
  c.series[0].lo[1] = -inf;
  expect_error(c, "series 0 ('ILF-MPC') lo[1] (category 'left turn') is -inf");
  c = planners_chart();
  c.series[2].hi[0] = inf;
  expect_error(c, "series 2 ('CV') hi[0] (category 'merge') is inf");

  c = planners_chart();
  c.series[0].lo[1] = 6;
  expect_error(c, "series 0 ('ILF-MPC') lo[1] = 6 is above hi[1] = 5");

  c = planners_chart();
  for (BarSeries& s : c.series) std::fill(s.value.begin(), s.value.end(), kNaN);
  expect_error(c, "no series has a finite value");

  c = planners_chart();
  c.width = 99;
  expect_error(c, "99x500 is under the minimum");
  c.width = 900;
  c.height = 99;
  expect_error(c, "900x99 is under the minimum");

  c = planners_chart();
  c.y_min = 4;
  c.y_max = 4;
  expect_error(c, "y range [4, 4] is empty");
  c.y_max = kNaN;
  expect_error(c, "y_max is nan");
  c.y_max.reset();
  c.y_min = -inf;
  expect_error(c, "y_min is -inf");
  c.y_min = 20;  // above the data's top
  expect_error(c, "y range [20, 9.45] is empty");

  c = planners_chart();  // more bars than pixels
  c.categories.assign(400, "c");
  for (BarSeries& s : c.series) s.value.assign(400, 1), s.lo.clear(), s.hi.clear();
  expect_error(c, "400 categories x 3 series need a plot at least 1500 pixels wide");

  c = planners_chart();  // a 2x title, a y label and a three-row legend do not fit in 100x100
  c.width = c.height = 100;
  expect_error(c, "leaves a plot area of");

  // Without a title the chart is still named as a bar chart.
  c = planners_chart();
  c.title.clear();
  c.series.clear();
  EXPECT_THROW(
      {
        try {
          layout_bar_chart(c);
        } catch (const Error& e) {
          EXPECT_EQ(std::string(e.what()), "bar chart: has no series");
          throw;
        }
      },
      Error);
}

TEST(BarChart, SmallestChartDraws) {
  BarChart c;
  c.width = c.height = 100;
  c.categories = {"a", "b"};
  c.series = {BarSeries{"s", kBlue, {1, 2}, {0.5, 1.5}, {1.5, 2.5}}};
  const BarChartLayout L = layout_bar_chart(c);
  const RgbImage img = draw_bar_chart(c);
  EXPECT_EQ(img.width, 100);
  EXPECT_EQ(img.height, 100);
  EXPECT_GT(count(img, L.plot, kBlue), 30);
  EXPECT_GT(L.legend.top, L.plot.bottom) << "too narrow for a legend on the right: it goes below";
  EXPECT_LE(L.legend.bottom, 99);
}

TEST(BarChart, WritesPngAndRefusesToOverwrite) {
  const auto dir = imapsim::testing::temp_dir();
  const auto path = dir / "figs" / "collisions.png";  // missing folder is created
  BarChart c = planners_chart();
  c.width = 640;
  c.height = 360;
  write_bar_chart_png(path, c, false);
  const RgbImage back = read_png(path);
  EXPECT_EQ(back.width, 640);
  EXPECT_EQ(back.height, 360);
  EXPECT_TRUE(back == draw_bar_chart(c)) << "PNG is lossless and drawing is deterministic";

  const std::string before = imapsim::testing::read_file(path);
  c.title = "other";
  try {
    write_bar_chart_png(path, c, false);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("already exists"), std::string::npos) << e.what();
  }
  EXPECT_EQ(imapsim::testing::read_file(path), before);
  write_bar_chart_png(path, c, true);
  EXPECT_NE(imapsim::testing::read_file(path), before);
  EXPECT_TRUE(read_png(path) == draw_bar_chart(c));

  // A bad chart fails before anything is created.
  BarChart bad;
  EXPECT_THROW(write_bar_chart_png(dir / "never" / "x.png", bad, false), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "never"));
}

}  // namespace
}  // namespace imapsim
