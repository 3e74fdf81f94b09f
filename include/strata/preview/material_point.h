// One point of a possibly textured material, for the commands that study a
// single BSDF (lobe, slice): a textured file needs an explicit (u, v).
#pragma once

#include <optional>
#include <string>

#include "strata/material_io.h"
#include "strata/stack.h"

namespace strata::preview {

/// Load `path`; a textured material is evaluated at `uv` (from --uv U,V). Without
/// uv, a textured file is a MaterialError naming the first textured key path.
Stack load_stack_at(const std::string& path, const std::optional<std::pair<double, double>>& uv);

/// Parse "U,V" (each in [0, 1]); throws std::invalid_argument naming the option.
std::pair<double, double> parse_uv(const std::string& text, const std::string& option);

}  // namespace strata::preview
