// Interchange with other renderers: a strata stack as a pbrt-v4 material.
//
// pbrt-v4's coateddiffuse and coatedconductor are themselves position-free
// layered BSDFs (one dielectric coat, one homogeneous slab, one base), so a
// stack of that shape maps onto them parameter for parameter. Anything else
// is refused with the reason: nothing is dropped or approximated silently.
// docs/interchange.md lists the correspondence and the pbrt conventions it
// relies on.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "strata/stack.h"

namespace strata {

/// A stack pbrt-v4 cannot represent exactly; what() says why.
class ExportError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// pbrt-v4's walk settings, which strata does not have: its walk is
/// unbiased (Russian roulette) where pbrt's stops at maxdepth. The default
/// depth is far past where pbrt's own roulette ends nearly every path.
struct PbrtExportOptions {
    int maxdepth = 100;
    int nsamples = 1;
};

/// One parameter of a pbrt-v4 statement: `"type name" [values]`.
struct PbrtParameter {
    std::string type;  ///< "float", "rgb", "integer" or "bool"
    std::string name;
    std::vector<double> values;  ///< a bool is one value, 0 or 1
};

struct PbrtMaterial {
    std::string type;  ///< "coateddiffuse" or "coatedconductor"
    std::vector<PbrtParameter> parameters;
    /// The parameter called `name`, or nullptr.
    const PbrtParameter* find(const std::string& name) const;
    /// `Material "type" "float roughness" [0.3] ...`, one parameter a line.
    std::string statement() const;
};

/// The pbrt-v4 material equal to `desc`. Throws ExportError naming the
/// reason when pbrt has none: more than one slab or two interfaces, a base
/// that transmits, a chromatic or infinite slab, Beckmann or separable
/// shadowing, a perfect-mirror base given by reflectance.
PbrtMaterial to_pbrt(const StackDesc& desc, const PbrtExportOptions& options = {});

}  // namespace strata
