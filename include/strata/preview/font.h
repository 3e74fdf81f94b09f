// A tiny built-in 5x7 bitmap font (upper case, digits, a little
// punctuation) for labels on generated images.
#pragma once

#include <string>

#include "strata/preview/image.h"

namespace strata::preview {

inline constexpr int kGlyphW = 5, kGlyphH = 7;

/// Draw text with its top-left corner at (x, y), each font pixel a
/// scale x scale block, in a display colour. Lower case prints as upper case;
/// unknown characters print as blanks. Clipped to the image.
void draw_text(Image& img, int x, int y, const std::string& text, int scale, const float colour[3]);
/// Width in pixels of the text at the given scale.
int text_width(const std::string& text, int scale);

}  // namespace strata::preview
