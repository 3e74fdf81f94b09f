// Text on generated images (strata/preview/font.h): the ink stays in the box
// text_width x text_height reports, sizes grow as they should, lower case is
// not upper case, the symbols labels use render, a font that cannot be loaded
// falls back to the bitmap font (in the library and in the tool), and
// drawing is clipped at the image's edges.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "strata/preview/font.h"
#include "support/cli_capture.h"

namespace strata::preview {
namespace {

const float kWhite[3] = {1, 1, 1};

// Sets STRATA_FONT for one scope (unset when value is null), restoring it after.
class FontEnv {
public:
    explicit FontEnv(const char* value) {
        if (const char* old = std::getenv("STRATA_FONT")) saved_ = old, had_ = true;
        if (value) ::setenv("STRATA_FONT", value, 1);
        else ::unsetenv("STRATA_FONT");
    }
    ~FontEnv() {
        if (had_) ::setenv("STRATA_FONT", saved_.c_str(), 1);
        else ::unsetenv("STRATA_FONT");
    }

private:
    std::string saved_;
    bool had_ = false;
};

struct Ink {
    int count = 0, x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;  // bounding box, inclusive
};
Ink ink(const Image& img) {
    Ink k;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            if (img.at(x, y)[0] > 0) {
                ++k.count;
                k.x0 = std::min(k.x0, x), k.y0 = std::min(k.y0, y), k.x1 = std::max(k.x1, x), k.y1 = std::max(k.y1, y);
            }
    return k;
}

void expect_ink_in_box(const std::string& s, int px) {
    const int w = text_width(s, px), h = text_height(px), x = 13, y = 9;
    ASSERT_GT(w, 0);
    ASSERT_GT(h, 0);
    Image img(w + 2 * x, h + 2 * y);
    draw_text(img, x, y, s, px, kWhite);
    const Ink k = ink(img);
    EXPECT_GT(k.count, 0) << s;
    EXPECT_GE(k.x0, x) << s;
    EXPECT_GE(k.y0, y) << s;
    EXPECT_LT(k.x1, x + w) << s;
    EXPECT_LT(k.y1, y + h) << s;
    // The box is the text's, not a generous bound: ink near both of its ends.
    const int slack = std::max(w / 4, 2);  // side bearings
    EXPECT_LE(k.x0, x + slack) << s;
    EXPECT_GE(k.x1, x + w - 1 - slack) << s;
}

bool have_default_font() { return !default_font_path().empty() && std::filesystem::exists(default_font_path()); }

TEST(Font, DefaultIsTheFontFoundAtConfigureTime) {
    const FontEnv env(nullptr);
    if (!have_default_font()) GTEST_SKIP() << "no DejaVuSans.ttf was found at configure time";
    EXPECT_EQ(font_in_use(), default_font_path());
}

TEST(Font, InkStaysInsideTheReportedBox) {
    const FontEnv env(nullptr);
    // Ascenders, descenders, a negative left bearing (j) and the symbols.
    for (const char* s : {"Hgjpq|", "jig", "f cos max 1.23e-02", "25\u00B0 50% \u03C3 \u00B5m", "W"})
        for (int px : {9, 14, 31}) expect_ink_in_box(s, px);
}

TEST(Font, BitmapFallbackInkStaysInsideTheReportedBox) {
    const FontEnv env("/nonexistent/strata-font.ttf");
    for (const char* s : {"HGJPQ|", "f cos max 1.23e-02", "25\u00B0 50% \u03C3 \u00B5M", "W"})
        for (int px : {9, 14, 31}) expect_ink_in_box(s, px);
}

TEST(Font, WidthGrowsWithTheStringAndTheSize) {
    for (const char* font : {static_cast<const char*>(nullptr), "/nonexistent/strata-font.ttf"}) {
        const FontEnv env(font);
        EXPECT_EQ(text_width("", 14), 0);
        EXPECT_LT(text_width("ab", 14), text_width("abc", 14));
        EXPECT_LT(text_width("abc", 14), text_width("abcabc", 14));
        EXPECT_LT(text_width("abc", 12), text_width("abc", 24));
        EXPECT_LT(text_height(12), text_height(24));
        // A multi-byte character is one character, not two.
        EXPECT_LT(text_width("\u03C3", 14), text_width("oo", 14));
    }
}

TEST(Font, LowerAndUpperCaseDiffer) {
    const FontEnv env(nullptr);
    if (!have_default_font()) GTEST_SKIP() << "the bitmap font prints lower case as upper case";
    EXPECT_NE(text_width("abcdef", 20), text_width("ABCDEF", 20));
    // A lower-case x is shorter than a capital X: its ink starts lower.
    Image lower(40, 40), upper(40, 40);
    draw_text(lower, 5, 5, "x", 24, kWhite);
    draw_text(upper, 5, 5, "X", 24, kWhite);
    const Ink a = ink(lower), b = ink(upper);
    ASSERT_GT(a.count, 0);
    ASSERT_GT(b.count, 0);
    EXPECT_EQ(a.y1, b.y1);           // both sit on the baseline
    EXPECT_GT(a.y0, b.y0 + 2);  // x-height well below cap height
}

TEST(Font, SymbolsAreTheirOwnGlyphs) {
    // Each must draw ink, and not the box of a missing glyph: compare with a
    // private-use code point no font here has.
    for (const char* font : {static_cast<const char*>(nullptr), "/nonexistent/strata-font.ttf"}) {
        const FontEnv env(font);
        auto picture = [](const std::string& s) {
            Image img(60, 60);
            draw_text(img, 10, 10, s, 30, kWhite);
            return img;
        };
        const Image missing = picture("\uE000");
        for (const char* s : {"\u00B0", "%", "\u03C3", "\u00B5", "\u03BC", "\u03B8", "\u03C6", "0", "7", ".", ",", ":", "(", "-", "+", "=", "/"}) {
            const Image img = picture(s);
            EXPECT_GT(ink(img).count, 0) << s << " font " << (font ? font : "default");
            EXPECT_NE(img.rgb, missing.rgb) << s << " font " << (font ? font : "default");
        }
        if (have_default_font() && !font) {
            for (const char* s : {"a", "g", "z"}) EXPECT_NE(picture(s).rgb, missing.rgb) << s;
        }
    }
}

TEST(Font, MissingOrBrokenFontFallsBackToTheBitmapFont) {
    for (const char* bad : {"/nonexistent/strata-font.ttf", STRATA_SOURCE_DIR "/README.md"}) {
        const FontEnv env(bad);
        EXPECT_EQ(font_in_use(), "") << bad;
        const int w = text_width("AB", 14), h = text_height(14);
        ASSERT_GT(w, 0);
        Image img(w + 4, h + 4);
        draw_text(img, 2, 2, "AB", 14, kWhite);
        // Bitmap cells are drawn whole: every pixel is background or ink.
        int inked = 0;
        for (float v : img.rgb) {
            EXPECT_TRUE(v == 0.0f || v == 1.0f) << v;
            inked += v == 1.0f;
        }
        EXPECT_GT(inked, 0);
    }
    // Unset again: the default font comes back.
    const FontEnv env(nullptr);
    if (have_default_font()) {
        EXPECT_EQ(font_in_use(), default_font_path());
    }
}

TEST(Font, ToolRunsWithoutAFont) {
    const FontEnv env("/nonexistent/strata-font.ttf");  // the child inherits it
    const std::filesystem::path out =
        std::filesystem::temp_directory_path() / ("strata_font_" + std::to_string(::getpid()) + ".png");
    const test::CliOutput o = test::run_cli("lobe '" STRATA_SOURCE_DIR "/examples/materials/plastic.json' --wi 30 --res 16 --spp 2 -o '" +
                                            out.string() + "'");
    EXPECT_EQ(o.exit_code(), 0) << o.out;
    EXPECT_TRUE(std::filesystem::exists(out));
    std::filesystem::remove(out);
}

TEST(Font, ClippedAtTheImageEdges) {
    for (const char* font : {static_cast<const char*>(nullptr), "/nonexistent/strata-font.ttf"}) {
        const FontEnv env(font);
        const std::string s = "Wj\u00B5 gyp|";
        const int px = 20, w = text_width(s, px), h = text_height(px);
        // The whole text on a big canvas at (50, 50)...
        Image big(w + 100, h + 100);
        draw_text(big, 50, 50, s, px, kWhite);
        // ...and cut by each edge of a small one: the visible part is the same pixels.
        Image small(w / 2, h / 2);
        for (const auto& [ox, oy] : {std::pair{-w / 3, -h / 3}, std::pair{w / 4, h / 4}, std::pair{-w / 4, h / 3}}) {
            std::fill(small.rgb.begin(), small.rgb.end(), 0.0f);
            draw_text(small, ox, oy, s, px, kWhite);
            for (int y = 0; y < small.height; ++y)
                for (int x = 0; x < small.width; ++x)
                    ASSERT_EQ(small.at(x, y)[0], big.at(50 + x - ox, 50 + y - oy)[0]) << x << "," << y;
        }
        // Far outside, or into an empty image: nothing, and no out-of-bounds write.
        draw_text(small, -100000, 5, s, px, kWhite);
        draw_text(small, 5, 100000, s, px, kWhite);
        Image empty;
        draw_text(empty, 0, 0, s, px, kWhite);
        EXPECT_TRUE(empty.rgb.empty());
    }
}

TEST(Font, SrgbImagesBlendInLinearLight) {
    // White over black: a pixel of coverage a is a in linear values, and that
    // linear value sRGB-encoded (IEC 61966-2-1) in a display-referred image.
    const FontEnv env(nullptr);
    const std::string s = "so\u03C3";
    Image lin(80, 40), srgb(80, 40);
    draw_text(lin, 3, 3, s, 22, kWhite, TextEncoding::Linear);
    draw_text(srgb, 3, 3, s, 22, kWhite, TextEncoding::Srgb);
    int partial = 0;
    for (std::size_t i = 0; i < lin.rgb.size(); ++i) {
        const double a = lin.rgb[i];
        const double want = a <= 0.0031308 ? 12.92 * a : 1.055 * std::pow(a, 1 / 2.4) - 0.055;
        EXPECT_NEAR(srgb.rgb[i], want, 2e-5) << i;
        partial += a > 0.05 && a < 0.95;
    }
    if (have_default_font()) {
        EXPECT_GT(partial, 0);  // anti-aliased
    }
    // Over grey: half coverage of white on a mid-grey (linear 0.2) is linear 0.6.
    Image grey(80, 40);
    const float g = float(1.055 * std::pow(0.2, 1 / 2.4) - 0.055);
    std::fill(grey.rgb.begin(), grey.rgb.end(), g);
    draw_text(grey, 3, 3, s, 22, kWhite, TextEncoding::Srgb);
    for (std::size_t i = 0; i < lin.rgb.size(); ++i) {
        const double a = lin.rgb[i], L = 0.2 + 0.8 * a;
        EXPECT_NEAR(grey.rgb[i], 1.055 * std::pow(L, 1 / 2.4) - 0.055, 2e-5) << i;
    }
}

}  // namespace
}  // namespace strata::preview
