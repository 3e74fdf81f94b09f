// strata pdf: the deterministic sampling density pdf(wo, wi) a renderer uses for MIS.
#include <cstdio>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "batch.h"
#include "cli_common.h"
#include "strata/bsdf.h"

namespace strata::cli {

namespace {
struct PdfArgs {
    std::string material, wi, wo;
    bool json = false, stdin_batch = false;
};

void run_pdf(const PdfArgs& a) {
    if (a.stdin_batch && (!a.wi.empty() || !a.wo.empty()))
        throw UsageError("--stdin: the directions come from standard input; drop --wi and --wo");
    if (!a.stdin_batch && (a.wi.empty() || a.wo.empty())) throw UsageError("--wi and --wo are required (or use --stdin)");
    const auto queries = a.stdin_batch ? read_queries(std::cin) : std::vector<Query>{};
    const Vec3 wi = a.stdin_batch ? Vec3() : parse_direction(a.wi, "--wi");
    const Vec3 wo = a.stdin_batch ? Vec3() : parse_direction(a.wo, "--wo");
    const LayeredBSDF bsdf(load_stack(a.material));
    if (a.stdin_batch) {
        run_batch(queries, [&](std::size_t, const Query& q) {
            return nlohmann::json{{"pdf", bsdf.pdf(q.wo, q.wi)}}.dump();
        });
        fail_if_malformed(queries);
        return;
    }
    const double p = bsdf.pdf(wo, wi);
    if (a.json) {
        std::puts(nlohmann::json{{"pdf", p}}.dump().c_str());
        return;
    }
    fmt::print("pdf     = {:.6g} per sr\ndelta   = {:.6g} (share of samples in delta lobes for this wo)\n", p,
               bsdf.delta_probability(wo));
}
}  // namespace

void register_pdf(CLI::App& app) {
    auto args = std::make_shared<PdfArgs>();
    CLI::App* cmd = app.add_subcommand(
        "pdf", "Deterministic density of sampled wi given wo (per steradian, for MIS; delta lobes excluded)");
    cmd->add_option("material", args->material, "Material file (JSON)")->required();
    cmd->add_option("--wi", args->wi, "Direction toward the light: THETA[,PHI] in degrees");
    cmd->add_option("--wo", args->wo, "Direction toward the viewer: THETA[,PHI] in degrees");
    cmd->add_flag("--json", args->json, "Print one JSON object {\"pdf\": p}");
    cmd->add_flag("--stdin", args->stdin_batch,
                  "Batch mode: read lines \"theta_i phi_i theta_o phi_o\" (degrees), print one JSON object per line");
    cmd->callback([args] { run_pdf(*args); });
}

}  // namespace strata::cli
