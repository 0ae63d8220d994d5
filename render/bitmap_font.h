#pragma once
// A tiny built-in 5x7 bitmap font for frame labels (time, scale bar, agent ids). The project's
// dependency list has no font library (FreeType, fontconfig), and labels need only a few
// dozen glyphs at small sizes, where a bitmap font is also the most readable choice.
#include <cstdint>
#include <string_view>

namespace imapsim::font {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;  // one blank column between glyphs

// Row bits of character c: bit (4 - col) of row[r] is the pixel at (r, col), row 0 at the top.
// Covers digits, A-Z, a-z but q (legend labels are lower case; q falls back to Q) and
// " .,:;-+=/()#%_<>'!?"; anything else draws as '?'.
struct Glyph {
  std::uint8_t rows[kGlyphHeight];
};
const Glyph& glyph(char c);

// Width in font pixels of `text` drawn on one line (0 for empty text).
int text_width(std::string_view text);

}  // namespace imapsim::font
