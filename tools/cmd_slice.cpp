// strata slice: f |cos theta_o| along the plane of incidence, reflection and
// transmission halves, per method, with standard errors; optional plot.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "cli_common.h"
#include "strata/atomic_file.h"
#include "strata/constants.h"
#include "strata/preview/material_point.h"
#include "strata/preview/slice.h"

#ifndef STRATA_SCRIPTS_DIR
#define STRATA_SCRIPTS_DIR "scripts"
#endif
#ifndef STRATA_INSTALLED_SCRIPTS_DIR
#define STRATA_INSTALLED_SCRIPTS_DIR STRATA_SCRIPTS_DIR
#endif

namespace strata::cli {

namespace {
struct SliceArgs {
    std::string material, wi, plane = "0", csv, methods = "auto", plot, uv, title;
    double step = 2;
    std::int64_t samples = 1 << 14;
    std::uint64_t seed = 1;
    bool json = false, log = false;
};

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
}

void run_slice(const SliceArgs& a) {
    const double theta_i = parse_angle(a.wi, "--wi", 0, 180);
    const double phi = parse_angle(a.plane, "--plane", -360, 360);
    if (!(a.step >= 0.05 && a.step <= 45)) throw UsageError("--step: expected degrees in [0.05, 45]");
    if (a.csv.empty() && a.plot.empty()) throw UsageError("give --csv FILE, --plot FILE.png or both");
    std::vector<std::optional<Method>> choices;
    std::stringstream ms(a.methods);
    for (std::string m; std::getline(ms, m, ',');) choices.push_back(method_option(m));
    if (choices.empty()) throw UsageError("--method: expected a comma-separated list, e.g. uni,bdpt");
    std::optional<std::pair<double, double>> uv;
    if (!a.uv.empty()) {
        try {
            uv = preview::parse_uv(a.uv, "--uv");
        } catch (const std::invalid_argument& e) {
            throw UsageError(e.what());
        }
    }
    const Stack stack = preview::load_stack_at(a.material, uv);
    preview::SliceSettings settings;
    settings.theta_i = theta_i;
    settings.plane = phi;
    settings.step = a.step;
    settings.methods.clear();
    for (const auto& c : choices) settings.methods.push_back(resolve_method(c, stack));
    settings.samples = positive_count(a.samples, "--samples");
    settings.seed = a.seed;
    Progress progress(!a.json);
    settings.progress = &Progress::callback;
    settings.progress_user = &progress;
    double seconds = 0;
    Diagnostics diag;
    const std::vector<preview::SlicePoint> points = preview::compute_slice(stack, settings, &seconds, &diag);
    progress.finish();
    warn_diagnostics(diag);
    const int total = int(points.size());
    std::ostringstream out;
    out << "method,side,theta_o,value,stderr,r,g,b,r_stderr,g_stderr,b_stderr\n";
    for (const preview::SlicePoint& p : points) {
        const Spectrum& v = p.value;
        const Spectrum& e = p.stderr_;
        out << fmt::format("{},{},{:.6g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                           method_name(p.method), p.transmission ? "T" : "R", p.theta_o, v.average(),
                           e.average() /* an upper bound: the channels share walks */, v[0], v[1 % kChannels],
                           v[2 % kChannels], e[0], e[1 % kChannels], e[2 % kChannels]);
    }
    // Without --csv the plot reads a temporary CSV next to it, removed afterwards.
    const std::string csv = a.csv.empty() ? a.plot + ".slice.csv" : a.csv;
    write_file_atomically(csv, out.str());
    bool plotted = false;
    if (!a.plot.empty()) {
        // The source tree's script, or the installed copy once the tree is gone.
        std::string script = std::string(STRATA_SCRIPTS_DIR) + "/plot_slice.py";
        if (!std::ifstream(script)) script = std::string(STRATA_INSTALLED_SCRIPTS_DIR) + "/plot_slice.py";
        // Titled with the material and the incidence, the delta lobes marked.
        const preview::SliceDeltaLobes delta = preview::slice_delta_lobes(stack, theta_i, a.seed);
        const std::string title = !a.title.empty() ? a.title
                                  : fmt::format("{}, theta_i {:g} deg", stack.name().empty() ? a.material : stack.name(), theta_i);
        const std::string cmd = fmt::format("/usr/bin/python3 {} {} -o {} --title {} --delta {:.6g} {:.6g} {:.6g} {:.6g}{}",
                                            shell_quote(script), shell_quote(csv), shell_quote(a.plot), shell_quote(title),
                                            delta.reflection.average(), delta.transmission.average(),
                                            delta.theta_reflection, delta.theta_transmission, a.log ? " --log" : "");
        plotted = std::system(cmd.c_str()) == 0;
        if (a.csv.empty()) {
            std::remove(csv.c_str());
            if (!plotted)
                throw std::runtime_error(a.plot + ": plotting failed (needs /usr/bin/python3 with matplotlib); "
                                         "nothing written (add --csv to keep the data)");
        } else if (!plotted) {
            std::fprintf(stderr, "strata: warning: plotting failed (needs /usr/bin/python3 with matplotlib); %s written\n",
                         a.csv.c_str());
        }
    }
    if (a.json) {
        nlohmann::json j = {{"csv", a.csv.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.csv)},
                            {"points", total}, {"seconds", seconds}, {"plotted", plotted}};
        std::puts(j.dump().c_str());
    } else if (a.csv.empty()) {
        fmt::print("wrote {} ({} points, {:.2f} s)\n", a.plot, total, seconds);
    } else {
        fmt::print("wrote {} ({} points, {:.2f} s){}\n", a.csv, total, seconds, plotted ? " and " + a.plot : "");
    }
}
}  // namespace

void register_slice(CLI::App& app) {
    auto a = std::make_shared<SliceArgs>();
    CLI::App* cmd = app.add_subcommand("slice", "f |cos theta_o| along the plane of incidence, with standard errors (CSV)");
    cmd->add_option("material", a->material, "Material file (JSON)")->required();
    cmd->add_option("--wi", a->wi, "Incident polar angle THETA in degrees")->required();
    cmd->add_option("--plane", a->plane, "Azimuth PHI of the plane of incidence (wi lies at PHI)")->capture_default_str();
    cmd->add_option("--csv", a->csv, "Output CSV (--csv, --plot or both)");
    cmd->add_option("--method", a->methods, "Comma-separated estimators (auto, uni, bdpt, bdpt-naive), e.g. uni,bdpt")->capture_default_str();
    cmd->add_option("--step", a->step, "Angular step in degrees")->capture_default_str();
    cmd->add_option("--samples,-n", a->samples, "Samples per point")->capture_default_str();
    cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
    cmd->add_option("--uv", a->uv, "Evaluate a textured material at U,V");
    cmd->add_option("--plot", a->plot, "Also plot to this PNG with scripts/plot_slice.py");
    cmd->add_flag("--log", a->log, "Plot on a logarithmic value axis");
    cmd->add_option("--title", a->title, "Plot title (default: the material's name and theta_i)");
    cmd->add_flag("--json", a->json, "Print a JSON summary");
    cmd->callback([a] { run_slice(*a); });
}

}  // namespace strata::cli
