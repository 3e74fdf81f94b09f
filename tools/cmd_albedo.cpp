// strata albedo: fractions reflected (R) and transmitted (T), delta parts included.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cli_common.h"

namespace strata::cli {

namespace {
struct AlbedoArgs {
    std::string material, theta, phi = "0";
    std::int64_t samples = 1 << 18;
    std::uint64_t seed = 1;
    int max_depth = 0;
    bool json = false;
};

void run_albedo(const AlbedoArgs& a) {
    const double theta = parse_angle(a.theta, "--theta", 0, 180);
    const double phi = parse_angle(a.phi, "--phi", -360, 360);
    RunOptions opt;
    opt.samples = positive_count(a.samples, "--samples");
    opt.seed = a.seed;
    opt.walk.max_depth = a.max_depth;
    const Stack stack = load_stack(a.material);
    Progress progress(!a.json);
    opt.progress = &Progress::callback;
    opt.progress_user = &progress;
    const AlbedoEstimate e = estimate_albedo(stack, direction_from_degrees(theta, phi), opt);
    progress.finish();
    warn_diagnostics(e.R.diag);
    if (a.json) {
        nlohmann::json j = {{"R", to_json(e.R.mean)},        {"T", to_json(e.T.mean)},
                            {"R_stderr", to_json(e.R.stderr_)}, {"T_stderr", to_json(e.T.stderr_)},
                            {"samples", e.R.samples},        {"seconds", e.R.seconds}};
        std::puts(j.dump().c_str());
        return;
    }
    fmt::print("R = {}  (stderr {})\nT = {}  (stderr {})\n", format_spectrum(e.R.mean), format_spectrum(e.R.stderr_),
               format_spectrum(e.T.mean), format_spectrum(e.T.stderr_));
    if (e.R_delta.mean.max() > 0 || e.T_delta.mean.max() > 0)
        fmt::print("of which specular (delta lobes, not in f): R {}  T {}\n", format_spectrum(e.R_delta.mean),
                   format_spectrum(e.T_delta.mean));
    fmt::print("samples = {}  time = {:.3f} s\n", e.R.samples, e.R.seconds);
}
}  // namespace

void register_albedo(CLI::App& app) {
    auto args = std::make_shared<AlbedoArgs>();
    CLI::App* cmd = app.add_subcommand("albedo", "Estimate the reflected and transmitted fractions of light from THETA");
    cmd->add_option("material", args->material, "Material file (JSON)")->required();
    cmd->add_option("--theta", args->theta, "Incident polar angle in degrees (> 90: from below)")->required();
    cmd->add_option("--phi", args->phi, "Incident azimuth in degrees")->capture_default_str();
    cmd->add_option("--samples,-n", args->samples, "Number of walks")->capture_default_str();
    cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
    cmd->add_option("--max-depth", args->max_depth, "Cap the walk at this many vertices (biased; 0 = off)")
        ->check(CLI::Range(0, 1 << 30))
        ->capture_default_str();
    cmd->add_flag("--json", args->json, "Print one JSON object");
    cmd->callback([args] { run_albedo(*args); });
}

}  // namespace strata::cli
