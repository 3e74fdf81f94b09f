// Text for generated images (lobe pictures): anti-aliased DejaVu Sans drawn
// by FreeType, or, where no font file can be loaded, a built-in 5x7 bitmap
// font (upper case, digits, some punctuation and symbols), so that a tool
// never fails for want of a font.
//
// The font file is $STRATA_FONT when set, else the DejaVuSans.ttf found when
// strata was configured (default_font_path()). It is loaded once per path,
// on first use; drawing is thread-safe.
#pragma once

#include <string>

#include "strata/preview/image.h"

namespace strata::preview {

/// How an image's values are encoded, for blending text into it with its
/// coverage as alpha: in linear light either way.
enum class TextEncoding {
    Linear,  ///< scene-linear values (renders)
    Srgb,    ///< display-referred sRGB-encoded values in [0, 1] (lobe pictures)
};

/// Draw UTF-8 text with the top-left corner of its box at (x, y), at a font
/// size of pixel_height pixels per em, in a colour given in the image's
/// encoding. The ink stays inside the box, text_width x text_height; it is
/// clipped to the image.
void draw_text(Image& img, int x, int y, const std::string& utf8, int pixel_height, const float colour[3],
               TextEncoding encoding = TextEncoding::Linear);
/// Width in pixels of the text's box (0 for no text).
int text_width(const std::string& utf8, int pixel_height);
/// Height in pixels of a line (the text's box) at this size.
int text_height(int pixel_height);

/// The font file text is drawn with now, or "" for the built-in bitmap font.
std::string font_in_use();
/// The DejaVuSans.ttf path found at configure time ("" if none was).
std::string default_font_path();

}  // namespace strata::preview
