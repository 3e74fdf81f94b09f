// strata eval: one BSDF value f(wi, wo) with its standard error.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cli_common.h"

namespace strata::cli {

namespace {
struct EvalArgs {
    std::string material, wi, wo, method = "uni";
    std::int64_t samples = 1 << 16;
    std::uint64_t seed = 1;
    int max_depth = 0;
    bool json = false;
};

void run_eval(const EvalArgs& a) {
    const Vec3 wi = parse_direction(a.wi, "--wi");
    const Vec3 wo = parse_direction(a.wo, "--wo");
    RunOptions opt;
    opt.samples = positive_count(a.samples, "--samples");
    opt.seed = a.seed;
    opt.method = method_option(a.method);
    opt.walk.max_depth = a.max_depth;
    const Stack stack = load_stack(a.material);
    Progress progress(!a.json);
    opt.progress = &Progress::callback;
    opt.progress_user = &progress;
    const Estimate e = estimate_eval(stack, wi, wo, opt);
    progress.finish();
    warn_diagnostics(e.diag);
    if (a.json) {
        nlohmann::json j = {{"value", to_json(e.mean)}, {"stderr", to_json(e.stderr_)}, {"samples", e.samples},
                            {"seconds", e.seconds}, {"method", std::string(method_name(opt.method))}};
        std::puts(j.dump().c_str());
        return;
    }
    fmt::print("f       = {}\nstderr  = {}\nsamples = {}  method = {}  time = {:.3f} s\n", format_spectrum(e.mean),
               format_spectrum(e.stderr_), e.samples, method_name(opt.method), e.seconds);
}
}  // namespace

void register_eval(CLI::App& app) {
    auto args = std::make_shared<EvalArgs>();
    CLI::App* cmd = app.add_subcommand("eval", "Estimate the BSDF f(wi, wo) (per steradian, no cosine, delta lobes excluded)");
    cmd->add_option("material", args->material, "Material file (JSON)")->required();
    cmd->add_option("--wi", args->wi, "Direction toward the light: THETA[,PHI] in degrees")->required();
    cmd->add_option("--wo", args->wo, "Direction toward the viewer: THETA[,PHI] in degrees")->required();
    cmd->add_option("--samples,-n", args->samples, "Number of samples")->capture_default_str();
    cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
    cmd->add_option("--method", args->method, "Estimator: uni, bdpt or bdpt-naive")->capture_default_str();
    cmd->add_option("--max-depth", args->max_depth, "Cap the walk at this many vertices (biased; 0 = off)")
        ->capture_default_str();
    cmd->add_flag("--json", args->json, "Print one JSON object");
    cmd->callback([args] { run_eval(*args); });
}

}  // namespace strata::cli
