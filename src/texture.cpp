#include "strata/texture.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace strata {

double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

namespace {

double wrap01(double x) { return x - std::floor(x); }

// A 32-bit integer hash (Wellons' lowbias32): lattice values for the noise.
std::uint32_t hash32(std::uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

double lattice(int ix, int iy, std::uint32_t seed) {
    const std::uint32_t h = hash32(std::uint32_t(ix) * 0x9e3779b9U ^ hash32(std::uint32_t(iy) + seed * 0x85ebca6bU));
    return double(h) * (1.0 / 4294967296.0);
}

double smooth(double t) { return t * t * (3 - 2 * t); }

}  // namespace

TextureImage read_png_texture(const std::string& path, bool srgb) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path.c_str()))
        throw std::runtime_error(path + ": cannot read PNG (" + image.message + ")");
    image.format = PNG_FORMAT_RGB;
    if (image.width == 0 || image.height == 0 || image.width > 16384 || image.height > 16384) {
        png_image_free(&image);
        throw std::runtime_error(path + ": PNG size out of range");
    }
    std::vector<png_byte> bytes(PNG_IMAGE_SIZE(image));
    if (!png_image_finish_read(&image, nullptr, bytes.data(), 0, nullptr)) {
        png_image_free(&image);
        throw std::runtime_error(path + ": cannot decode PNG (" + image.message + ")");
    }
    TextureImage out;
    out.width = int(image.width);
    out.height = int(image.height);
    out.rgb.resize(bytes.size());
    // 256-entry table: decoding is per texel at load time only.
    float table[256];
    for (int i = 0; i < 256; ++i) table[i] = float(srgb ? srgb_to_linear(i / 255.0) : i / 255.0);
    for (std::size_t i = 0; i < bytes.size(); ++i) out.rgb[i] = table[bytes[i]];
    return out;
}

Texture Texture::constant(const Spectrum& v) {
    Texture t;
    t.kind_ = Kind::Constant;
    t.a_ = t.lo_ = t.hi_ = v;
    return t;
}

Texture Texture::image(std::shared_ptr<const TextureImage> img, double scale, double tiling_u, double tiling_v) {
    if (!img || img->width <= 0 || img->height <= 0) throw std::invalid_argument("empty texture image");
    Texture t;
    t.kind_ = Kind::Image;
    t.scale_ = scale;
    t.su_ = tiling_u;
    t.sv_ = tiling_v;
    Spectrum lo(1e30), hi(-1e30);
    for (std::size_t i = 0; i < img->rgb.size(); ++i) {
        const std::size_t c = i % 3;
        lo[c] = std::min(lo[c], double(img->rgb[i]) * scale);
        hi[c] = std::max(hi[c], double(img->rgb[i]) * scale);
    }
    t.lo_ = lo;
    t.hi_ = hi;
    t.img_ = std::move(img);
    return t;
}

Texture Texture::checker(const Spectrum& a, const Spectrum& b, double su, double sv) {
    Texture t;
    t.kind_ = Kind::Checker;
    t.a_ = a;
    t.b_ = b;
    t.su_ = su;
    t.sv_ = sv;
    for (std::size_t c = 0; c < kChannels; ++c) {
        t.lo_[c] = std::min(a[c], b[c]);
        t.hi_[c] = std::max(a[c], b[c]);
    }
    return t;
}

Texture Texture::noise(const Spectrum& a, const Spectrum& b, double scale, int octaves, std::uint32_t seed) {
    Texture t = checker(a, b, scale, scale);
    t.kind_ = Kind::Noise;
    t.scale_ = std::max(1.0, std::round(scale));
    t.octaves_ = std::clamp(octaves, 1, 12);
    t.seed_ = seed;
    return t;
}

Spectrum Texture::image_lookup(double u, double v) const {
    const TextureImage& im = *img_;
    // Texel centres at (i + 0.5) / width; bilinear with wrap-around.
    const double x = wrap01(u * su_) * im.width - 0.5, y = wrap01(v * sv_) * im.height - 0.5;
    const double fx = std::floor(x), fy = std::floor(y);
    const double tx = x - fx, ty = y - fy;
    auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
    const int x0 = wrap(int(fx), im.width), x1 = wrap(int(fx) + 1, im.width);
    const int y0 = wrap(int(fy), im.height), y1 = wrap(int(fy) + 1, im.height);
    Spectrum s;
    for (std::size_t c = 0; c < kChannels; ++c) {
        auto px = [&](int xi, int yi) { return double(im.rgb[(std::size_t(yi) * im.width + xi) * 3 + c % 3]); };
        const double top = px(x0, y0) * (1 - tx) + px(x1, y0) * tx;
        const double bot = px(x0, y1) * (1 - tx) + px(x1, y1) * tx;
        s[c] = scale_ * (top * (1 - ty) + bot * ty);
    }
    return s;
}

double Texture::noise_value(double u, double v) const {
    double sum = 0, norm = 0, amp = 1;
    int period = int(scale_);
    for (int o = 0; o < octaves_; ++o, period *= 2, amp *= 0.5) {
        const double x = wrap01(u) * period, y = v * period;
        const double fx = std::floor(x), fy = std::floor(y);
        const int ix = int(fx), iy = int(fy);
        const double tx = smooth(x - fx), ty = smooth(y - fy);
        const std::uint32_t s = seed_ + std::uint32_t(o) * 1013u;
        const int ix1 = (ix + 1) % period;  // periodic in u
        const double a = lattice(ix, iy, s) * (1 - tx) + lattice(ix1, iy, s) * tx;
        const double b = lattice(ix, iy + 1, s) * (1 - tx) + lattice(ix1, iy + 1, s) * tx;
        sum += amp * (a * (1 - ty) + b * ty);
        norm += amp;
    }
    return std::clamp(sum / norm, 0.0, 1.0);
}

Spectrum Texture::eval(double u, double v) const {
    switch (kind_) {
        case Kind::Constant: return a_;
        case Kind::Image: return image_lookup(u, v);
        case Kind::Checker: {
            const auto iu = static_cast<long long>(std::floor(u * su_));
            const auto iv = static_cast<long long>(std::floor(v * sv_));
            return ((iu + iv) & 1) == 0 ? a_ : b_;
        }
        case Kind::Noise: return a_ + (b_ - a_) * noise_value(u, v);
    }
    return a_;
}

}  // namespace strata
