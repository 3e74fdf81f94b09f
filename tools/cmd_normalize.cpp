// strata normalize: a material's canonical form, every shorthand expanded.
#include <cstdio>
#include <memory>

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
    const nlohmann::json canonical = material_to_json(load_material(a.material));
    if (a.json) {
        std::puts(nlohmann::json{{"material", canonical}}.dump().c_str());
        return;
    }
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
