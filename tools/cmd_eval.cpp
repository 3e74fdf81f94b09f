// strata eval: one BSDF value f(wi, wo) with its standard error.
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>

#include <fmt/format.h>

#include "batch.h"
#include "cli_common.h"
#include "strata/qmc.h"

namespace strata::cli {

namespace {
struct EvalArgs {
    std::string material, wi, wo, method = "auto";
    std::int64_t samples = 1 << 16;
    std::int64_t batch_samples = 64;
    std::uint64_t seed = 1;
    int max_depth = 0;
    std::uint32_t qmc_dims = kDefaultQmcDims;
    bool json = false, stdin_batch = false;
};

nlohmann::json estimate_json(const Estimate& e, const RunOptions& o) {
    return {{"value", to_json(e.mean)}, {"stderr", to_json(e.stderr_)}, {"samples", e.samples},
            {"seconds", e.seconds}, {"method", std::string(method_name(o.method))}};
}

// --stdin: every line is one query; each gets its own seed so that answers do
// not share random numbers, and the result depends on the seed and line only.
void run_eval_batch(const EvalArgs& a) {
    if (!a.wi.empty() || !a.wo.empty())
        throw UsageError("--stdin: the directions come from standard input; drop --wi and --wo");
    RunOptions opt;
    opt.samples = positive_count(a.batch_samples, "--batch-samples");
    opt.qmc_dims = a.qmc_dims;
    const auto method = method_option(a.method);
    opt.walk.max_depth = a.max_depth;
    const auto queries = read_queries(std::cin);
    const Stack stack = load_stack(a.material);
    opt.method = resolve_method(method, stack);  // once for the whole batch
    Diagnostics diag;
    std::mutex diag_mutex;
    run_batch(queries, [&](std::size_t i, const Query& q) {
        RunOptions o = opt;
        o.seed = a.seed * 0x9e3779b97f4a7c15ULL + i;
        const Estimate e = estimate_eval(stack, q.wi, q.wo, o);
        {
            std::lock_guard lock(diag_mutex);
            diag += e.diag;
        }
        return estimate_json(e, o).dump();
    });
    warn_diagnostics(diag);
    fail_if_malformed(queries);
}

void run_eval(const EvalArgs& a) {
    if (a.stdin_batch) return run_eval_batch(a);
    if (a.wi.empty() || a.wo.empty()) throw UsageError("--wi and --wo are required (or use --stdin)");
    const Vec3 wi = parse_direction(a.wi, "--wi");
    const Vec3 wo = parse_direction(a.wo, "--wo");
    RunOptions opt;
    opt.samples = positive_count(a.samples, "--samples");
    opt.seed = a.seed;
    opt.qmc_dims = a.qmc_dims;
    const auto method = method_option(a.method);
    opt.walk.max_depth = a.max_depth;
    const Stack stack = load_stack(a.material);
    opt.method = resolve_method(method, stack);
    Progress progress(!a.json);
    opt.progress = &Progress::callback;
    opt.progress_user = &progress;
    const Estimate e = estimate_eval(stack, wi, wo, opt);
    progress.finish();
    warn_diagnostics(e.diag);
    if (a.json) {
        std::puts(estimate_json(e, opt).dump().c_str());
        return;
    }
    fmt::print("f       = {}\nstderr  = {}\nsamples = {}  method = {}{}  time = {:.3f} s\n", format_spectrum(e.mean),
               format_spectrum(e.stderr_), e.samples, method_name(opt.method), method ? "" : " (auto)", e.seconds);
    // A zero that is the answer, not a failure: say why.
    if (!stack.scatters())
        fmt::print("note: every path through this material is specular; f excludes delta lobes, so it is 0 "
                   "(see strata albedo and strata sample for the specular part)\n");
}
}  // namespace

void register_eval(CLI::App& app) {
    auto args = std::make_shared<EvalArgs>();
    CLI::App* cmd = app.add_subcommand("eval", "Estimate the BSDF f(wi, wo) (per steradian, no cosine, delta lobes excluded)");
    cmd->add_option("material", args->material, "Material file (JSON)")->required();
    cmd->add_option("--wi", args->wi, "Direction toward the light: THETA[,PHI] in degrees");
    cmd->add_option("--wo", args->wo, "Direction toward the viewer: THETA[,PHI] in degrees");
    cmd->add_option("--samples,-n", args->samples, "Number of samples")->capture_default_str();
    cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
    cmd->add_option("--method", args->method, "Estimator: auto (the more efficient of uni and bdpt for this material, by a short pilot), uni, bdpt or bdpt-naive")->capture_default_str();
    cmd->add_option("--max-depth", args->max_depth, "Cap the walk at this many vertices (biased; 0 = off)")
        ->check(CLI::Range(0, 1 << 30))
        ->capture_default_str();
    cmd->add_option("--qmc-dims", args->qmc_dims,
                    "Randomised quasi-Monte Carlo for this many leading sample values of each walk, the standard "
                    "error from independent replicates (docs/rqmc.md); 0 = plain Monte Carlo")
        ->check(CLI::Range(0u, qmc::kMaxDims))
        ->capture_default_str();
    cmd->add_flag("--json", args->json, "Print one JSON object");
    cmd->add_flag("--stdin", args->stdin_batch,
                  "Batch mode: read lines \"theta_i phi_i theta_o phi_o\" (degrees), print one JSON object per line "
                  "(the keys of --json), in input order");
    cmd->add_option("--batch-samples", args->batch_samples, "Samples per query in --stdin mode")->capture_default_str();
    cmd->callback([args] { run_eval(*args); });
}

}  // namespace strata::cli
