// Spatially varying parameter values over the (u, v) square: a constant, an
// image, a checkerboard or band-limited value noise. Textures are evaluated
// once per shading point, then a stack is built from the resulting values.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "strata/spectrum.h"

namespace strata {

/// The sRGB transfer function's decode (IEC 61966-2-1), an encoded value in
/// [0, 1] to linear: c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055)^2.4.
/// The one used for PNG textures, "#rrggbb" and {"srgb": ...} material
/// colours, and Mitsuba's srgb values.
double srgb_to_linear(double c);

/// Linear RGB pixels, row 0 at the top (v = 0).
struct TextureImage {
    int width = 0, height = 0;
    std::vector<float> rgb;  ///< width * height * 3
};

/// Read an 8- or 16-bit PNG (grey, grey+alpha, RGB or RGBA; alpha ignored).
/// With `srgb`, values are decoded from the sRGB transfer curve to linear.
/// Throws std::runtime_error naming the file.
TextureImage read_png_texture(const std::string& path, bool srgb);

class Texture {
public:
    enum class Kind : std::uint8_t { Constant, Image, Checker, Noise };

    Texture() = default;
    static Texture constant(const Spectrum& v);
    /// value = scale * texel, bilinear, repeating; `tiling` repeats per unit of uv.
    static Texture image(std::shared_ptr<const TextureImage> img, double scale, double tiling_u, double tiling_v);
    /// a where floor(u su) + floor(v sv) is even, b elsewhere.
    static Texture checker(const Spectrum& a, const Spectrum& b, double su, double sv);
    /// a + (b - a) n(u, v), n in [0, 1]: fractal value noise with `octaves`
    /// octaves of base frequency `scale` (periodic in u, so the sphere has no seam).
    static Texture noise(const Spectrum& a, const Spectrum& b, double scale, int octaves, std::uint32_t seed);

    Kind kind() const { return kind_; }
    Spectrum eval(double u, double v) const;
    /// Per-channel bounds of every value eval() can return (for validation).
    Spectrum min_value() const { return lo_; }
    Spectrum max_value() const { return hi_; }

private:
    Spectrum image_lookup(double u, double v) const;
    double noise_value(double u, double v) const;

    Kind kind_ = Kind::Constant;
    Spectrum a_{0.0}, b_{0.0};
    Spectrum lo_{0.0}, hi_{0.0};
    double su_ = 1, sv_ = 1, scale_ = 1;
    int octaves_ = 1;
    std::uint32_t seed_ = 0;
    std::shared_ptr<const TextureImage> img_;
};

}  // namespace strata
