#include "strata/preview/font.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <utility>
#include <vector>

#include <ft2build.h>
#include FT_FREETYPE_H

#ifndef STRATA_DEFAULT_FONT
#define STRATA_DEFAULT_FONT ""
#endif

namespace strata::preview {

namespace {

// ---- UTF-8 ----------------------------------------------------------------

// Code points of a UTF-8 string; a malformed sequence gives U+FFFD and
// resynchronises at the next byte.
std::vector<char32_t> decode_utf8(const std::string& s) {
    std::vector<char32_t> out;
    std::size_t i = 0;
    while (i < s.size()) {
        const unsigned char b = static_cast<unsigned char>(s[i]);
        const int n = b < 0x80 ? 0 : (b >> 5) == 0x6 ? 1 : (b >> 4) == 0xe ? 2 : (b >> 3) == 0x1e ? 3 : -1;
        char32_t c = n == 0 ? b : n == 1 ? (b & 0x1f) : n == 2 ? (b & 0x0f) : (b & 0x07);
        bool ok = n >= 0 && i + std::size_t(n) < s.size();
        for (int k = 1; ok && k <= n; ++k) {
            const unsigned char t = static_cast<unsigned char>(s[i + std::size_t(k)]);
            if ((t & 0xc0) != 0x80) ok = false;
            else c = (c << 6) | (t & 0x3f);
        }
        if (ok && (c > 0x10ffff || (c >= 0xd800 && c <= 0xdfff))) ok = false;
        out.push_back(ok ? c : U'\uFFFD');
        i += ok ? std::size_t(n) + 1 : 1;
    }
    return out;
}

// ---- Blending ---------------------------------------------------------------

float srgb_decode(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}
float srgb_encode(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
}

// Coverage is a fraction of the pixel's area, so it mixes light: blend in
// linear values whatever the image stores.
void blend(Image& img, int x, int y, float alpha, const float colour[3], TextEncoding enc) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height || !(alpha > 0)) return;
    float* p = img.at(x, y);
    for (int c = 0; c < 3; ++c) {
        if (enc == TextEncoding::Linear) {
            p[c] += (colour[c] - p[c]) * alpha;
        } else {
            const float bg = srgb_decode(p[c]), fg = srgb_decode(colour[c]);
            p[c] = srgb_encode(bg + (fg - bg) * alpha);
        }
    }
}

// ---- The built-in bitmap font (the fallback) ----------------------------------

constexpr int kGlyphW = 5, kGlyphH = 7;

struct BitmapGlyph {
    char32_t c;
    const char* rows;  // 7 rows of 5 cells, '#' set
};

// Drawn for this project, one row of five cells after another.
constexpr BitmapGlyph kGlyphs[] = {
    {'A', ".###.#...##...#######...##...##...#"}, {'B', "####.#...##...#####.#...##...#####."},
    {'C', ".###.#...##....#....#....#...#.###."}, {'D', "####.#...##...##...##...##...#####."},
    {'E', "######....#....####.#....#....#####"}, {'F', "######....#....####.#....#....#...."},
    {'G', ".###.#...##....#.####...##...#.####"}, {'H', "#...##...##...#######...##...##...#"},
    {'I', ".###...#....#....#....#....#...###."}, {'J', "..###...#....#....#....##..#..##..."},
    {'K', "#...##..#.#.#..##...#.#..#..#.#...#"}, {'L', "#....#....#....#....#....#....#####"},
    {'M', "#...###.###.#.##.#.##...##...##...#"}, {'N', "#...##...###..##.#.##..###...##...#"},
    {'O', ".###.#...##...##...##...##...#.###."}, {'P', "####.#...##...#####.#....#....#...."},
    {'Q', ".###.#...##...##...##.#.##..#..##.#"}, {'R', "####.#...##...#####.#.#..#..#.#...#"},
    {'S', ".#####....#.....###.....#....#####."}, {'T', "#####..#....#....#....#....#....#.."},
    {'U', "#...##...##...##...##...##...#.###."}, {'V', "#...##...##...##...##...#.#.#...#.."},
    {'W', "#...##...##...##.#.##.#.##.#.#.#.#."}, {'X', "#...##...#.#.#...#...#.#.#...##...#"},
    {'Y', "#...##...#.#.#...#....#....#....#.."}, {'Z', "#####....#...#...#...#...#....#####"},
    {'0', ".###.#...##..###.#.###..##...#.###."}, {'1', "..#...##....#....#....#....#...###."},
    {'2', ".###.#...#....#...#...#...#...#####"}, {'3', "#####...#...#.....#.....##...#.###."},
    {'4', "...#...##..#.#.#..#.#####...#....#."}, {'5', "######....####.....#....##...#.###."},
    {'6', "..##..#...#....####.#...##...#.###."}, {'7', "#####....#...#...#...#....#....#..."},
    {'8', ".###.#...##...#.###.#...##...#.###."}, {'9', ".###.#...##...#.####....#...#..##.."},
    {'.', "..........................##...##.."}, {'-', "...............#####..............."},
    {'+', ".......#....#..#####..#....#......."}, {'%', "##...##..#...#...#...#...#..##...##"},
    {'=', "..........#####.....#####.........."}, {':', "......##...##..........##...##....."},
    {'(', "...#...#...#....#....#.....#.....#."}, {')', ".#.....#.....#....#....#...#...#..."},
    {',', "....................##....#...#...."}, {'/', "....#....#...#...#...#...#....#...."},
    {'|', "..#....#....#....#....#....#....#.."}, {'[', ".###..#....#....#....#....#....###."},
    {']', ".###....#....#....#....#....#..###."}, {'_', "..............................#####"},
    {'\'', "..#....#..........................."}, {'!', "..#....#....#....#....#.........#.."},
    {'?', ".###.#...#....#...#...#.........#.."}, {'<', "...#...#...#...#.....#.....#.....#."},
    {'>', ".#.....#.....#.....#...#...#...#..."}, {'*', ".....#.#.#.###.#####.###.#.#.#....."},
    {U'\u00B0', ".##..#..#..##......................"},  // degree sign
    {U'\u00B5', "..........#...##...##..#####.##...."},  // micro sign
    {U'\u03BC', "..........#...##...##..#####.##...."},  // Greek mu
    {U'\u03C3', "...........#####..#.#...##...#.###."},  // Greek sigma
    {U'\u03B8', ".###.#...##...#######...##...#.###."},  // Greek theta
    {U'\u03C6', ".......#...###.#.#.##.#.#.###...#.."},  // Greek phi
};

const char* bitmap_rows(char32_t c) {
    if (c >= 'a' && c <= 'z') c -= 'a' - 'A';  // lower case prints as upper case
    for (const BitmapGlyph& g : kGlyphs)
        if (g.c == c) return g.rows;
    return nullptr;
}

// Font pixels per bitmap cell for a requested em size: 7 cells is about a
// capital's height, 0.73 em in DejaVu Sans.
int bitmap_scale(int pixel_height) { return std::max(1, int(std::lround(pixel_height * 0.73 / kGlyphH))); }

int bitmap_width(std::size_t glyphs, int scale) { return glyphs == 0 ? 0 : int(glyphs) * (kGlyphW + 1) * scale - scale; }

void bitmap_draw(Image& img, int x, int y, const std::vector<char32_t>& text, int scale, const float colour[3],
                 TextEncoding enc) {
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char* rows = bitmap_rows(text[i]);
        if (!rows) continue;  // unknown characters print as blanks
        const int gx = x + int(i) * (kGlyphW + 1) * scale;
        for (int r = 0; r < kGlyphH; ++r)
            for (int c = 0; c < kGlyphW; ++c) {
                if (rows[r * kGlyphW + c] != '#') continue;
                for (int dy = 0; dy < scale; ++dy)
                    for (int dx = 0; dx < scale; ++dx) blend(img, gx + c * scale + dx, y + r * scale + dy, 1, colour, enc);
            }
    }
}

// ---- FreeType -------------------------------------------------------------

struct CachedGlyph {
    int left = 0, top = 0, width = 0, rows = 0;  ///< bitmap placement from the pen on the baseline
    FT_Pos advance = 0;                          ///< 26.6 pixels
    std::vector<unsigned char> coverage;         ///< width x rows, 0..255
};

// One face, its path and its rendered glyphs. FT_Face is not thread-safe:
// every use holds the mutex.
struct FontState {
    std::mutex mutex;
    bool loaded_once = false;
    std::string wanted, path;  ///< the path asked for; the one loaded ("" = none)
    FT_Library library = nullptr;
    FT_Face face = nullptr;
    int size = 0;  ///< the pixel size set on the face
    std::map<std::pair<int, FT_UInt>, CachedGlyph> glyphs;

    ~FontState() { release(); }
    void release() {
        if (face) FT_Done_Face(face);
        if (library) FT_Done_FreeType(library);
        face = nullptr;
        library = nullptr;
        path.clear();
        glyphs.clear();
        size = 0;
    }
    // Load the font named by STRATA_FONT or the default, if that is not the
    // one already tried. False: no font, use the bitmap font.
    bool ready() {
        const char* env = std::getenv("STRATA_FONT");
        const std::string want = env && *env ? std::string(env) : std::string(STRATA_DEFAULT_FONT);
        if (!loaded_once || want != wanted) {
            release();
            loaded_once = true;
            wanted = want;
            if (!want.empty() && FT_Init_FreeType(&library) == 0) {
                if (FT_New_Face(library, want.c_str(), 0, &face) != 0 || !FT_IS_SCALABLE(face)) {
                    if (face) FT_Done_Face(face);
                    face = nullptr;
                }
            }
            if (face) path = want;
            else release();
        }
        return face != nullptr;
    }
    bool set_size(int px) {
        if (size == px) return true;
        if (FT_Set_Pixel_Sizes(face, 0, FT_UInt(px)) != 0) return false;
        size = px;
        return true;
    }
    // Ascender and descender in whole pixels, rounded outward.
    void line(int& ascender, int& descender) const {
        ascender = int((face->size->metrics.ascender + 63) >> 6);
        descender = int((-face->size->metrics.descender + 63) >> 6);
    }
    const CachedGlyph& glyph(FT_UInt index) {
        auto [it, fresh] = glyphs.try_emplace({size, index});
        CachedGlyph& g = it->second;
        if (!fresh) return g;
        // Light hinting: sharp horizontal stems, unchanged advance widths.
        if (FT_Load_Glyph(face, index, FT_LOAD_TARGET_LIGHT) != 0 ||
            FT_Render_Glyph(face->glyph, FT_RENDER_MODE_LIGHT) != 0)
            return g;  // nothing drawn, no advance
        const FT_GlyphSlot s = face->glyph;
        const FT_Bitmap& b = s->bitmap;
        g.advance = s->advance.x;
        if (b.pixel_mode != FT_PIXEL_MODE_GRAY) return g;
        g.left = s->bitmap_left;
        g.top = s->bitmap_top;
        g.width = int(b.width);
        g.rows = int(b.rows);
        g.coverage.resize(std::size_t(g.width) * std::size_t(g.rows));
        const int pitch = std::abs(b.pitch);
        for (int r = 0; r < g.rows; ++r) {
            // A negative pitch stores the rows bottom up.
            const unsigned char* src = b.buffer + std::size_t(b.pitch >= 0 ? r : g.rows - 1 - r) * std::size_t(pitch);
            std::copy(src, src + g.width, g.coverage.begin() + std::ptrdiff_t(r) * g.width);
        }
        return g;
    }
};

FontState& font_state() {
    static FontState state;  // thread-safe initialisation; the mutex guards the rest
    return state;
}

struct Placed {
    const CachedGlyph* glyph;
    int x;  ///< bitmap's left edge from the box's left edge
};

// Pen positions with kerning, in whole pixels, so that no ink falls left of
// the box (a negative left bearing shifts the line right). Returns the box width.
int layout(FontState& f, const std::vector<char32_t>& text, std::vector<Placed>* out) {
    FT_Pos pen = 0;
    FT_UInt previous = 0;
    int min_left = 0, max_right = 0;
    std::vector<Placed> placed;
    const bool kerning = FT_HAS_KERNING(f.face);
    for (char32_t c : text) {
        const FT_UInt index = FT_Get_Char_Index(f.face, FT_ULong(c));
        if (kerning && previous && index) {
            FT_Vector delta{0, 0};
            if (FT_Get_Kerning(f.face, previous, index, FT_KERNING_DEFAULT, &delta) == 0) pen += delta.x;
        }
        const CachedGlyph& g = f.glyph(index);
        const int x = int((pen + 32) >> 6) + g.left;
        if (g.width > 0) {
            min_left = std::min(min_left, x);
            max_right = std::max(max_right, x + g.width);
        }
        pen += g.advance;
        max_right = std::max(max_right, int((pen + 32) >> 6));
        placed.push_back({&g, x});
        previous = index;
    }
    if (out) {
        for (Placed& p : placed) p.x -= min_left;
        *out = std::move(placed);
    }
    return text.empty() ? 0 : max_right - min_left;
}

}  // namespace

std::string default_font_path() { return STRATA_DEFAULT_FONT; }

std::string font_in_use() {
    FontState& f = font_state();
    const std::lock_guard<std::mutex> lock(f.mutex);
    return f.ready() ? f.path : std::string();
}

int text_height(int pixel_height) {
    pixel_height = std::max(1, pixel_height);
    FontState& f = font_state();
    const std::lock_guard<std::mutex> lock(f.mutex);
    if (!f.ready() || !f.set_size(pixel_height)) return (kGlyphH + 2) * bitmap_scale(pixel_height);
    int ascender = 0, descender = 0;
    f.line(ascender, descender);
    return ascender + descender;
}

int text_width(const std::string& utf8, int pixel_height) {
    pixel_height = std::max(1, pixel_height);
    const std::vector<char32_t> text = decode_utf8(utf8);
    FontState& f = font_state();
    const std::lock_guard<std::mutex> lock(f.mutex);
    if (!f.ready() || !f.set_size(pixel_height)) return bitmap_width(text.size(), bitmap_scale(pixel_height));
    return layout(f, text, nullptr);
}

void draw_text(Image& img, int x, int y, const std::string& utf8, int pixel_height, const float colour[3],
               TextEncoding encoding) {
    pixel_height = std::max(1, pixel_height);
    const std::vector<char32_t> text = decode_utf8(utf8);
    FontState& f = font_state();
    const std::lock_guard<std::mutex> lock(f.mutex);
    if (!f.ready() || !f.set_size(pixel_height))
        return bitmap_draw(img, x, y, text, bitmap_scale(pixel_height), colour, encoding);
    int ascender = 0, descender = 0;
    f.line(ascender, descender);
    std::vector<Placed> placed;
    layout(f, text, &placed);
    const int baseline = y + ascender, bottom = y + ascender + descender;
    for (const Placed& p : placed) {
        const CachedGlyph& g = *p.glyph;
        for (int r = 0; r < g.rows; ++r) {
            const int py = baseline - g.top + r;
            if (py < y || py >= bottom) continue;  // the rare glyph taller than the line stays in the box
            for (int c = 0; c < g.width; ++c) {
                const unsigned char a = g.coverage[std::size_t(r) * std::size_t(g.width) + std::size_t(c)];
                if (a) blend(img, x + p.x + c, py, a / 255.0f, colour, encoding);
            }
        }
    }
}

}  // namespace strata::preview
