// Material files (JSON): parsing with key-path error messages, and writing.
// The format is documented in docs/material-format.md.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "strata/stack.h"
#include "strata/texture.h"

namespace strata {

/// A bad material: the message names the key path and what was expected,
/// e.g. `layers[2].roughness: expected a number >= 0 or [x, y], got "high"`.
class MaterialError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A parameter solved for a "target_albedo" (docs/material-format.md).
struct AlbedoSolve {
    std::string path;       ///< the key, e.g. "layers[2].target_albedo"
    std::string parameter;  ///< what was solved: "reflectance" (diffuse base) or "albedo" (slab)
    Spectrum target, value;
    Spectrum achieved, stderr_;  ///< the solved stack's albedo at normal incidence (fixed seed) and its error
};

/// Parse and validate a material description. Throws MaterialError.
StackDesc parse_material(const nlohmann::json& j);
/// Parse JSON text (syntax errors are reported with their position).
StackDesc parse_material_text(const std::string& text, const std::string& source = "<string>");
/// Read a file: missing, unreadable, directory, oversized and non-JSON files
/// are all MaterialErrors naming the file.
StackDesc load_material(const std::string& path);
/// The same, appending what a "target_albedo" solved (if any) to `solves`.
StackDesc parse_material(const nlohmann::json& j, std::vector<AlbedoSolve>* solves);
StackDesc parse_material_text(const std::string& text, const std::string& source, std::vector<AlbedoSolve>* solves);
StackDesc load_material(const std::string& path, std::vector<AlbedoSolve>* solves);

// --- Textured (spatially varying) materials -------------------------------
// Any scalar or RGB parameter may be {"texture": "file.png", ...},
// {"checker": {...}} or {"noise": {...}} (docs/render.md). parse_material()
// and load_material() reject such files, naming the key path; the template
// functions below accept them.

/// The StackDesc field a texture drives.
enum class TexturedField : std::uint8_t { Roughness, Eta, K, Reflectance, Ior, Thickness, SigmaT, Albedo, G, EdgeTint };

struct TexturedParameter {
    std::string path;  ///< key path in the file, e.g. "layers[2].reflectance"
    TexturedField field = TexturedField::Reflectance;
    int index = 0;     ///< interface index (roughness, eta, k, reflectance, edge tint) or slab index
    bool scalar = false;  ///< a scalar field takes the mean of the texture's channels
    Texture texture;
};

/// A material whose parameters may vary over (u, v).
struct MaterialTemplate {
    StackDesc base;  ///< textured fields hold their value at (u, v) = (0.5, 0.5)
    std::vector<TexturedParameter> textures;

    bool textured() const { return !textures.empty(); }
    /// The description at (u, v), written into `out` (its storage is reused,
    /// so a caller that keeps `out` allocates nothing after the first call).
    void build(double u, double v, StackDesc& out) const;
    StackDesc at(double u, double v) const;
};

/// Like parse_material, accepting textures; image paths are relative to base_dir.
MaterialTemplate parse_material_template(const nlohmann::json& j, const std::string& base_dir = ".");
MaterialTemplate parse_material_template_text(const std::string& text, const std::string& source = "<string>",
                                              const std::string& base_dir = ".");
/// Image paths are relative to the material file's folder.
MaterialTemplate load_material_template(const std::string& path);

/// The JSON a StackDesc round-trips through: the canonical form, every
/// shorthand expanded (layers alternate, each slab has its own "ior", a named
/// metal is its eta and k) and every colour written as its linear values.
nlohmann::json material_to_json(const StackDesc& desc);

}  // namespace strata
