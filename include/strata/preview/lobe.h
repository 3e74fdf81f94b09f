// BSDF lobe images: f(wi, wo) |cos theta_o| over the outgoing sphere at a
// fixed incidence, the reflection and transmission hemispheres side by side
// in Lambert's equal-area azimuthal projection (a disk point at radius r
// shows theta with cos theta = 1 - r^2; +x to the right, +y up; the
// transmission disk is seen from above, through the material).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "strata/estimators.h"
#include "strata/preview/image.h"
#include "strata/stack.h"

namespace strata::preview {

struct LobeSettings {
    Vec3 wi{0, 0, 1};
    Method method = Method::Uni;
    int resolution = 128;   ///< disk diameter in pixels
    int spp = 64;           ///< eval samples per pixel (at the pixel centre direction)
    std::uint64_t seed = 1;
    ProgressFn progress = nullptr;
    void* progress_user = nullptr;
};

/// Values per disk pixel, row-major, resolution^2 per hemisphere; pixels
/// outside the disk hold NaN. value = channel mean of f |cos theta_o|.
struct LobeData {
    int resolution = 0;
    std::vector<double> value[2], stderr_[2];  ///< [0] the +z hemisphere, [1] the -z one
    std::vector<Spectrum> rgb[2];              ///< per channel, f |cos theta_o|
    double max_value = 0;                      ///< of value (the channel mean)
    double max_channel = 0;                    ///< of rgb's largest channel
    bool transmissive = false;                 ///< whether light leaves through the other side
    /// The energy in delta lobes, which the disks leave out (delta_lobe_energy).
    Spectrum delta_reflection{0.0}, delta_transmission{0.0};
};

/// The energy in the delta lobes, which f leaves out and so no lobe or slice
/// view can draw: the shares of the light from wi that fully specular paths
/// reflect and transmit (estimate_albedo's R_delta, T_delta over 2^16 walks,
/// seeded from `seed`). Both views print or mark it.
struct DeltaLobeEnergy {
    Spectrum reflection{0.0}, transmission{0.0};
};
DeltaLobeEnergy delta_lobe_energy(const Stack& stack, const Vec3& wi, std::uint64_t seed);

/// Direction of disk pixel (px, py) of hemisphere h (0: +z, 1: -z); false outside the disk.
bool lobe_pixel_direction(int resolution, int px, int py, int hemisphere, Vec3& wo);
/// The pixel that shows direction wo (the inverse map).
void lobe_direction_pixel(int resolution, const Vec3& wo, int& px, int& py, int& hemisphere);

LobeData compute_lobe(const Stack& stack, const LobeSettings& settings);

struct LobeStyle {
    bool log = true;        ///< logarithmic brightness, `decades` below the maximum; else linear
    double decades = 4;
    /// True colour (the default): each pixel's own RGB hue, its brightness
    /// the largest channel on the scale, sRGB-encoded; the linear scale goes
    /// through the Khronos PBR Neutral view (view.h). False colour: the
    /// channel mean through colour_map.
    bool false_colour = false;
};

/// The picture: one disk per hemisphere that light leaves through (the
/// transmission disk only for stacks that transmit), rings at theta 30 and
/// 60 degrees, a cross at wi, a scale bar, the maximum, and the delta lobes'
/// energy as a figure. One text size throughout.
Image lobe_picture(const LobeData& data, const Vec3& wi, const LobeStyle& style, const std::string& title);
/// Round 1's call: false colour of the channel mean.
Image lobe_picture(const LobeData& data, const Vec3& wi, bool log, double decades, const std::string& title);

/// The false colour map (display RGB) at t in [0, 1].
void colour_map(double t, float out[3]);

}  // namespace strata::preview
