// Float RGB images and their files: PNG (8-bit sRGB), OpenEXR (linear
// float) and Radiance HDR (RGBE) for environment maps. Writers go through a
// temporary file and a rename, so a failed write never leaves a half file.
#pragma once

#include <string>
#include <vector>

#include "strata/preview/view.h"
#include "strata/spectrum.h"

namespace strata::preview {

struct Image {
    int width = 0, height = 0;
    std::vector<float> rgb;  ///< row-major, row 0 at the top, 3 floats per pixel

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(std::size_t(w) * std::size_t(h) * 3, 0.0f) {}
    float* at(int x, int y) { return &rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3]; }
    const float* at(int x, int y) const { return &rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3]; }
    void set(int x, int y, const Spectrum& s) {
        float* p = at(x, y);
        for (int c = 0; c < 3; ++c) p[c] = float(s[std::size_t(c) % kChannels]);
    }
};

/// Linear value to an 8-bit sRGB code (clamped).
unsigned char to_srgb8(double linear);

/// Write a PNG of scene-linear RGB through the view (exposure, view
/// transform, sRGB encoding; view.h). Throws std::runtime_error naming the file.
void write_png(const std::string& path, const Image& img, const View& view);
/// The 8-bit sRGB codes write_png stores for one scene-linear pixel.
void encode_pixel(const View& view, const float linear[3], unsigned char out[3]);
/// Write a PNG. `display` = the values are already display-referred in [0, 1]
/// (lobe pictures); otherwise they are linear radiance, scaled by 2^exposure,
/// clamped and sRGB-encoded (the `clamp` view).
void write_png(const std::string& path, const Image& img, bool display = false, double exposure = 0);
/// Write linear float RGB OpenEXR.
void write_exr(const std::string& path, const Image& img);
/// Read an environment map: .hdr (Radiance RGBE) or .exr, linear.
Image read_hdr(const std::string& path);
Image read_exr(const std::string& path);
Image read_environment_image(const std::string& path);

/// True when the path's extension is .exr (case-insensitive).
bool has_exr_extension(const std::string& path);
/// True when the path's extension is .png (case-insensitive).
bool has_png_extension(const std::string& path);

}  // namespace strata::preview
