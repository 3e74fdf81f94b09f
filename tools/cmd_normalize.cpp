// strata normalize: a material's canonical form, every shorthand expanded.
#include <cstdio>
#include <memory>
#include <vector>

#include <fmt/format.h>

#include "cli_common.h"
#include "strata/material_io.h"

namespace strata::cli {

namespace {
struct NormalizeArgs {
    std::string material;
    bool json = false;
};

void run_normalize(const NormalizeArgs& a) {
    // The canonical form is what material_to_json writes: the loader's
    // StackDesc, so it loads back to the same description.
    std::vector<AlbedoSolve> solves;
    const nlohmann::json canonical = material_to_json(load_material(a.material, &solves));
    if (a.json) {
        nlohmann::json out = {{"material", canonical}};
        for (const AlbedoSolve& s : solves) {
            out["target_albedo_residual"] = to_json(s.achieved - s.target);
            out["target_albedo_stderr"] = to_json(s.stderr_);
        }
        std::puts(out.dump().c_str());
        return;
    }
    for (const AlbedoSolve& s : solves)
        fmt::print(stderr, "strata: note: {}: {} solved to {}: albedo {} (target {}, residual {}, stderr {})\n", s.path,
                   s.parameter, format_spectrum(s.value), format_spectrum(s.achieved), format_spectrum(s.target),
                   format_spectrum(s.achieved - s.target), format_spectrum(s.stderr_));
    std::puts(canonical.dump(2).c_str());
}
}  // namespace

void register_normalize(CLI::App& app) {
    auto args = std::make_shared<NormalizeArgs>();
    CLI::App* cmd = app.add_subcommand(
        "normalize", "Print the material's canonical form: shorthand expanded, named metals as eta and k, colours linear");
    cmd->add_option("material", args->material, "Material file (JSON)")->required();
    cmd->add_flag("--json", args->json, "Print {\"material\": canonical form} on one line");
    cmd->callback([args] { run_normalize(*args); });
}

}  // namespace strata::cli
