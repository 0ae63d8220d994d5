#include "render/bitmap_font.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace imapsim {
namespace {

TEST(BitmapFont, LabelGlyphsAreDistinctAndNonEmpty) {
  const std::string chars = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ.-=:ms";
  std::set<std::string> seen;
  for (char c : chars) {
    const font::Glyph& g = font::glyph(c);
    std::string bits(reinterpret_cast<const char*>(g.rows), font::kGlyphHeight);
    int lit = 0;
    for (int r = 0; r < font::kGlyphHeight; ++r) lit += __builtin_popcount(g.rows[r]);
    EXPECT_GT(lit, 0) << "glyph '" << c << "' is blank";
    EXPECT_TRUE(seen.insert(bits).second) << "glyph '" << c << "' repeats another";
  }
}

TEST(BitmapFont, LegendLowerCaseHasItsOwnGlyphs) {
  // Legend labels ("constant velocity", "flashing amber") are lower case: each letter they
  // use needs a glyph of its own, distinct from the others and from its upper case.
  const std::string chars = "abcdefghijklmnoprstuvwxyz";
  std::set<std::string> seen;
  for (char c : chars) {
    const font::Glyph& g = font::glyph(c);
    EXPECT_NE(&g, &font::glyph(static_cast<char>(c - 'a' + 'A'))) << "'" << c << "' falls back to upper case";
    EXPECT_TRUE(seen.insert(std::string(reinterpret_cast<const char*>(g.rows), font::kGlyphHeight)).second)
        << "glyph '" << c << "' repeats another";
  }
}

TEST(BitmapFont, UnknownFallsBackAndWidthCounts) {
  EXPECT_EQ(&font::glyph('~'), &font::glyph('?'));
  EXPECT_EQ(&font::glyph('q'), &font::glyph('Q'));
  EXPECT_EQ(font::text_width(""), 0);
  EXPECT_EQ(font::text_width("12"), 11);
}

}  // namespace
}  // namespace imapsim
