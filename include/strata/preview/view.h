// The colour pipeline of every PNG the tools write (docs/render.md, "Colour
// pipeline"): scene-linear Rec.709 RGB, times 2^exposure, through a view
// transform to display-linear [0, 1], then the sRGB transfer function to 8
// bits. EXR files skip all of it and stay scene-linear.
#pragma once

#include <optional>
#include <string_view>

namespace strata::preview {

enum class ViewTransform {
    /// Khronos PBR Neutral (Khronos 3D Commerce, 2024): identity below 0.76
    /// apart from a small toe offset, so base colours stay true, then a
    /// smooth shoulder to 1 with desaturation toward white, so highlights
    /// roll off instead of clipping to flat colour. The default.
    Neutral,
    /// Each channel clamped to [0, 1]: round 1's behaviour, for comparisons.
    Clamp,
};

/// "neutral" or "clamp"; nothing for any other name.
std::optional<ViewTransform> parse_view_transform(std::string_view name);
std::string_view view_transform_name(ViewTransform v);

struct View {
    ViewTransform transform = ViewTransform::Neutral;
    double exposure = 0;  ///< stops: the linear input is scaled by 2^exposure first
};

/// Scene-linear RGB to display-linear RGB in [0, 1] (before the sRGB
/// encoding). Negative and NaN inputs count as 0, infinite ones as 1e30.
void apply_view(const View& view, const double in[3], double out[3]);

}  // namespace strata::preview
