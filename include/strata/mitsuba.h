// Interchange with the paper's own code: Mitsuba 0.6 `multilayered` BSDFs
// (Guo, Hasan, Zhao 2018, github.com/tflsguoyu/layeredbsdf) as strata stacks.
//
// The plugin describes the same model strata implements: interfaces given as
// nested Mitsuba BSDFs (`surface_<i>`) separated by unit-depth homogeneous
// media (`sigmaT_<i>`, `albedo_<i>`, `phase_<i>`). Every parameter it reads
// is either mapped onto a strata key or refused with its XML element path and
// the reason; the settings of the plugin's own estimator (sample counts,
// depth limits, pdf modes) have no strata counterpart, as strata's walk is
// unbiased, and are accepted with a note. docs/interchange.md lists them all.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "strata/stack.h"

namespace strata {

/// A Mitsuba scene strata cannot import exactly; what() is
/// `<element path>: <reason>`, e.g.
/// `scene/bsdf[@id='paint']/texture[@name='normal_tex_0']: normal maps ...`.
class ImportError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// One `multilayered` BSDF of a scene.
struct MitsubaMaterial {
    std::string id;    ///< its `id` attribute; empty when it has none
    std::string name;  ///< the output name: `id`, or `bsdf_<n>` (n: its 0-based place among the scene's multilayered BSDFs)
    StackDesc desc;    ///< desc.name == name
    /// Parameters accepted without effect (estimator settings), one line
    /// each: `<element path>: <why it is ignored>`.
    std::vector<std::string> notes;
};

/// Every `multilayered` BSDF in the Mitsuba 0.6 scene `xml_text`, in
/// document order, each validated as a strata material. Throws ImportError
/// on the first problem (malformed XML, no multilayered BSDF, a parameter
/// strata cannot represent, duplicate or unsafe output names); `source`
/// (when not empty) names the text in XML syntax errors only.
std::vector<MitsubaMaterial> import_mitsuba(const std::string& xml_text, const std::string& source = "<string>");

}  // namespace strata
