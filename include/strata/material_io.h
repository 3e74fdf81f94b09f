// Material files (JSON): parsing with key-path error messages, and writing.
// The format is documented in docs/material-format.md.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "strata/stack.h"

namespace strata {

/// A bad material: the message names the key path and what was expected,
/// e.g. `layers[2].roughness: expected a number >= 0 or [x, y], got "high"`.
class MaterialError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Parse and validate a material description. Throws MaterialError.
StackDesc parse_material(const nlohmann::json& j);
/// Parse JSON text (syntax errors are reported with their position).
StackDesc parse_material_text(const std::string& text, const std::string& source = "<string>");
/// Read a file: missing, unreadable, directory, oversized and non-JSON files
/// are all MaterialErrors naming the file.
StackDesc load_material(const std::string& path);

/// The JSON a StackDesc round-trips through.
nlohmann::json material_to_json(const StackDesc& desc);

}  // namespace strata
