// Shared helpers of the renderer tests: small fast settings and inline materials.
#pragma once

#include <string>

#include "strata/material_io.h"
#include "strata/preview/render.h"

namespace strata::test {

inline MaterialTemplate material_from(const std::string& json_text) {
    return parse_material_template_text(json_text, "<test>", STRATA_SOURCE_DIR);
}

/// Small renders: a light pdf fit keeps each test fast (MIS weights only).
inline preview::RenderSettings small_settings(preview::SceneKind scene, int size, int spp, std::uint64_t seed = 7) {
    preview::RenderSettings s;
    s.width = s.height = size;
    s.spp = spp;
    s.seed = seed;
    s.scene = scene;
    s.pdf.rows = 6;
    s.pdf.walks_per_row = 1 << 12;
    return s;
}

}  // namespace strata::test
