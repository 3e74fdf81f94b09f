// strata export: a material as another renderer's material statement (pbrt-v4).
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cli_common.h"
#include "strata/interchange.h"
#include "strata/material_io.h"

namespace strata::cli {

namespace {
struct ExportArgs {
    std::string material;
    bool pbrt = false, json = false;
    std::int64_t maxdepth = PbrtExportOptions{}.maxdepth, nsamples = PbrtExportOptions{}.nsamples;
};

void run_export(const ExportArgs& a) {
    if (!a.pbrt) throw UsageError("export: choose a format (--pbrt)");
    if (a.maxdepth < 1 || a.maxdepth > 1000000) throw UsageError("--maxdepth: expected an integer in [1, 10^6]");
    if (a.nsamples < 1 || a.nsamples > 1000000) throw UsageError("--nsamples: expected an integer in [1, 10^6]");
    const StackDesc desc = load_material(a.material);
    PbrtMaterial m;
    try {
        m = to_pbrt(desc, {int(a.maxdepth), int(a.nsamples)});
    } catch (const ExportError& e) {
        throw MaterialError(fmt::format("{}: cannot export to pbrt-v4: {}", a.material, e.what()));
    }
    if (a.json) {
        std::puts(nlohmann::json{{"format", "pbrt-v4"}, {"type", m.type}, {"statement", m.statement()}}.dump().c_str());
        return;
    }
    if (!desc.name.empty()) fmt::print("# strata material \"{}\"\n", desc.name);
    fmt::print("{}", m.statement());
}
}  // namespace

void register_export(CLI::App& app) {
    auto args = std::make_shared<ExportArgs>();
    CLI::App* cmd = app.add_subcommand(
        "export", "Print the material as a pbrt-v4 Material statement (coateddiffuse / coatedconductor), or say why not");
    cmd->add_option("material", args->material, "Material file (JSON)")->required();
    cmd->add_flag("--pbrt", args->pbrt, "pbrt-v4 (docs/interchange.md)");
    cmd->add_option("--maxdepth", args->maxdepth, "pbrt's walk depth limit (strata's own walk has none)")
        ->capture_default_str();
    cmd->add_option("--nsamples", args->nsamples, "pbrt's walks per evaluation")->capture_default_str();
    cmd->add_flag("--json", args->json, "Print {\"format\", \"type\", \"statement\"}");
    cmd->callback([args] { run_export(*args); });
}

}  // namespace strata::cli
