#pragma once
/// A 5 by 7 pixel bitmap font of our own design (printable ASCII: digits, upper- and
/// lower-case letters, punctuation such as . - + e % = : ( ) [ ] / , _) for image labels.

#include <string_view>

#include "client/export/image.h"

namespace modalfold {

/// Glyph cell in font pixels: 5 by 7 glyph plus one column and one row of spacing.
inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = kGlyphWidth + 1;
inline constexpr int kLineAdvance = kGlyphHeight + 2;
/// The margin kept around a block of text in every image of the report (plots, renders), in
/// font pixels: one value, so labels sit alike in all of them.
inline constexpr int kPaddingFontPx = 4;

/// Width in pixels of text drawn at the given integer scale (no trailing spacing column).
int text_width(std::string_view text, int scale);

/// Height in pixels of one line of text at the given scale, baseline to cap height; the
/// descenders of g, p, q, y reach 2 font pixels further down.
inline int text_height(int scale) { return kGlyphHeight * scale; }

/// Draws text with its top-left corner at (x, y), each font pixel a scale by scale square;
/// characters outside printable ASCII are drawn as '?'. Clipped to the image.
void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale);

/// Draws text rotated 90 degrees counter-clockwise (reading bottom to top), its bounding
/// box's top-left corner at (x, y); for vertical axis titles.
void draw_text_vertical(Image& image, int x, int y, std::string_view text, Rgb colour, int scale);

}  // namespace modalfold
