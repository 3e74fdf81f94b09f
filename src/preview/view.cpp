// View transforms (strata/preview/view.h).
#include "strata/preview/view.h"

#include <algorithm>
#include <cmath>

namespace strata::preview {

std::optional<ViewTransform> parse_view_transform(std::string_view name) {
    if (name == "neutral") return ViewTransform::Neutral;
    if (name == "clamp") return ViewTransform::Clamp;
    return std::nullopt;
}

std::string_view view_transform_name(ViewTransform v) { return v == ViewTransform::Neutral ? "neutral" : "clamp"; }

namespace {

// Khronos PBR Neutral, from its published specification: a toe that removes
// a small offset (the darkest channel's, up to 0.04), linear up to
// kStart, then a rational shoulder that reaches 1 only at infinity, with the
// colour pulled toward white as much as the peak was compressed.
void pbr_neutral(double c[3]) {
    constexpr double kStart = 0.8 - 0.04, kDesaturation = 0.15;
    const double x = std::min({c[0], c[1], c[2]});
    const double offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    for (int i = 0; i < 3; ++i) c[i] -= offset;
    const double peak = std::max({c[0], c[1], c[2]});
    if (peak < kStart) return;
    constexpr double d = 1 - kStart;
    const double new_peak = 1 - d * d / (peak + d - kStart);
    const double g = 1 - 1 / (kDesaturation * (peak - new_peak) + 1);
    for (int i = 0; i < 3; ++i) c[i] = c[i] * (new_peak / peak) * (1 - g) + new_peak * g;
}

}  // namespace

void apply_view(const View& view, const double in[3], double out[3]) {
    const double gain = std::exp2(view.exposure);
    double c[3];
    // NaN fails `> 0` too; the cap keeps the shoulder's arithmetic finite.
    for (int i = 0; i < 3; ++i) c[i] = in[i] > 0 ? std::min(in[i] * gain, 1e30) : 0.0;
    if (view.transform == ViewTransform::Neutral) pbr_neutral(c);
    for (int i = 0; i < 3; ++i) out[i] = std::clamp(c[i], 0.0, 1.0);
}

}  // namespace strata::preview
