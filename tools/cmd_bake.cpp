// strata bake: a material tabulated as an MDL measured BSDF (.mbsdf) file.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cli_common.h"
#include "strata/material_io.h"
#include "strata/mbsdf.h"
#include "strata/preview/image.h"

namespace strata::cli {

namespace {
struct BakeArgs {
    std::string material, output, resolution = "32,64", method = "auto", stderr_exr, check;
    std::int64_t samples = 256;
    std::uint64_t seed = 1;
    bool json = false;
};

// Beyond this many cells a table is hundreds of MB and days of compute: a typo.
constexpr long kMaxThetaPhi = 1024;
constexpr double kMaxCells = double(1 << 24);

std::pair<int, int> parse_resolution(const std::string& text) {
    const auto comma = text.find(',');
    auto count = [&](const std::string& s, const char* what) {
        std::size_t used = 0;
        long v = 0;
        try {
            v = std::stol(s, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != s.size() || v < 2 || v > kMaxThetaPhi)
            throw UsageError(fmt::format("--resolution: {} steps \"{}\": expected an integer in [2, {}]", what, s,
                                         kMaxThetaPhi));
        return int(v);
    };
    const int nt = count(text.substr(0, comma), "theta");
    const int np = comma == std::string::npos ? 2 * nt : count(text.substr(comma + 1), "phi");
    if (double(nt) * nt * np > kMaxCells)
        throw UsageError(fmt::format("--resolution {},{}: {} cells per table is too many (at most 2^24)", nt, np,
                                     double(nt) * nt * np));
    return {nt, np};
}

// The smooth top interface's mirror reflection is a delta lobe: not in f.
bool smooth_top(const Stack& stack) {
    const StackDesc& d = stack.desc();
    const InterfaceDesc& top = d.interfaces.front();
    if (top.kind == InterfaceDesc::Kind::Diffuse || top.alpha_x != 0 || top.alpha_y != 0) return false;
    const double below = d.slabs.empty() ? d.bottom_ior : d.slabs.front().ior;
    return !(top.kind == InterfaceDesc::Kind::Dielectric && below == d.top_ior);  // index-matched: no reflection
}

// Standard errors as an image: one row per theta_i, columns theta_o-major
// then delta_phi (the file's order); the transmission block below.
preview::Image stderr_image(const MbsdfBake& b) {
    const MbsdfTable& r = b.reflection_stderr;
    const bool t = b.mbsdf.has_transmission;
    preview::Image img(r.n_theta * r.n_phi, r.n_theta * (t ? 2 : 1));
    for (int block = 0; block < (t ? 2 : 1); ++block) {
        const MbsdfTable& s = block ? b.transmission_stderr : r;
        for (int ti = 0; ti < s.n_theta; ++ti)
            for (int to = 0; to < s.n_theta; ++to)
                for (int p = 0; p < s.n_phi; ++p) img.set(to * s.n_phi + p, block * s.n_theta + ti, s.value(ti, to, p));
    }
    return img;
}

double max_of(const MbsdfTable& t) {
    double m = 0;
    for (float v : t.rgb) m = std::max(m, double(v));
    return m;
}

nlohmann::json resolution_json(const Mbsdf& m, bool transmission) {
    const bool has = transmission ? m.has_transmission : m.has_reflection;
    const MbsdfTable& t = transmission ? m.transmission : m.reflection;
    return has ? nlohmann::json{t.n_theta, t.n_phi} : nlohmann::json(nullptr);
}

// --check: read a file as the bake's reader does (MbsdfError: exit 1).
void run_check(const BakeArgs& a) {
    if (!a.material.empty() || !a.output.empty()) throw UsageError("--check FILE takes no material and no -o");
    const Mbsdf m = read_mbsdf(a.check);
    if (a.json) {
        nlohmann::json meta = nlohmann::json::object();
        for (const auto& [k, v] : m.metadata) meta[k] = v;
        std::puts(nlohmann::json{{"file", a.check},
                                 {"valid", true},
                                 {"reflection", resolution_json(m, false)},
                                 {"transmission", resolution_json(m, true)},
                                 {"metadata", meta}}
                      .dump()
                      .c_str());
        return;
    }
    fmt::print("{}: valid MBSDF\n", a.check);
    for (const bool t : {false, true})
        if (t ? m.has_transmission : m.has_reflection) {
            const MbsdfTable& tab = t ? m.transmission : m.reflection;
            fmt::print("  {}: {} x {} x {} RGB values, largest {:.6g}\n", t ? "transmission" : "reflection", tab.n_theta,
                       tab.n_theta, tab.n_phi, max_of(tab));
        }
    for (const auto& [k, v] : m.metadata) fmt::print("  {} = {}\n", k, v);
}

void run_bake(const BakeArgs& a) {
    if (!a.check.empty()) return run_check(a);
    if (a.material.empty()) throw UsageError("a material file is required (or --check FILE.mbsdf)");
    if (a.output.empty()) throw UsageError("-o/--output FILE.mbsdf is required");
    const auto [nt, np] = parse_resolution(a.resolution);
    MbsdfBakeOptions opt;
    opt.n_theta = nt;
    opt.n_phi = np;
    opt.samples = positive_count(a.samples, "--samples");
    opt.seed = a.seed;
    const auto method = method_option(a.method);
    if (!a.stderr_exr.empty() && !preview::has_exr_extension(a.stderr_exr))
        throw UsageError("--stderr: expected a file name ending in .exr");
    const Stack stack = load_stack(a.material);
    if (const std::string why = mbsdf_anisotropy(stack); !why.empty())
        throw MaterialError(fmt::format("{}: cannot bake to MBSDF: {}", a.material, why));
    const bool delta_top = smooth_top(stack);
    if (delta_top)
        std::fprintf(stderr, "strata: warning: the top interface is smooth: its mirror reflection is a delta lobe, "
                             "which a table cannot hold; the file has the non-delta part only\n");
    if (!stack.scatters())
        std::fprintf(stderr, "strata: warning: every path through this material is specular: the table is zero\n");
    opt.method = resolve_method(method, stack);

    Progress progress(!a.json);
    opt.progress = &Progress::callback;
    opt.progress_user = &progress;
    MbsdfBake bake = bake_mbsdf(stack, opt);
    progress.finish();
    warn_diagnostics(bake.diag);

    Mbsdf& m = bake.mbsdf;
    m.metadata = {
        {"generator", kVersion},
        {"material", stack.name()},
        {"content", "f per steradian without cosine, RGB (linear Rec.709); delta (specular) lobes excluded"},
        {"delta_lobes", delta_top ? "excluded: the smooth top interface's mirror reflection is not in this file"
                                  : "excluded (none from the top interface)"},
        {"method", std::string(method_name(opt.method)) + (method ? "" : " (auto)")},
        {"samples_per_value", std::to_string(opt.samples)},
        {"seed", std::to_string(opt.seed)},
        {"resolution", fmt::format("{},{}", nt, np)},
        {"sample_positions", "cell centres: theta (j+0.5)*90/n_theta deg, delta_phi (k+0.5)*180/n_phi deg"},
        {"reflection", "reciprocal: one estimate per unordered (theta_i, theta_o) pair, half its samples each order"},
    };
    if (m.has_transmission) m.metadata.emplace_back("transmission", "light below, viewer above; not symmetrised");
    write_mbsdf(a.output, m);
    if (!a.stderr_exr.empty()) preview::write_exr(a.stderr_exr, stderr_image(bake));

    const double max_se = std::max(max_of(bake.reflection_stderr), m.has_transmission ? max_of(bake.transmission_stderr) : 0.0);
    if (a.json) {
        nlohmann::json j{{"file", a.output},
                         {"reflection", true},
                         {"transmission", m.has_transmission},
                         {"resolution", {nt, np}},
                         {"samples", opt.samples},
                         {"method", std::string(method_name(opt.method))},
                         {"seed", opt.seed},
                         {"seconds", bake.seconds},
                         {"max_value", std::max(max_of(m.reflection), m.has_transmission ? max_of(m.transmission) : 0.0)},
                         {"max_stderr", max_se},
                         {"delta_excluded", delta_top},
                         {"stderr_exr", a.stderr_exr.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.stderr_exr)}};
        std::puts(j.dump().c_str());
        return;
    }
    fmt::print("wrote {}: reflection{}, {} x {} x {} cells, {} samples per value, method {}{}, {:.1f} s, "
               "largest standard error {:.3g}\n",
               a.output, m.has_transmission ? " and transmission" : "", nt, nt, np, opt.samples,
               method_name(opt.method), method ? "" : " (auto)", bake.seconds, max_se);
}
}  // namespace

void register_bake(CLI::App& app) {
    auto args = std::make_shared<BakeArgs>();
    CLI::App* cmd = app.add_subcommand(
        "bake", "Tabulate the material as an MDL measured BSDF file (.mbsdf: isotropic, RGB, delta lobes excluded)");
    cmd->add_option("material", args->material, "Material file (JSON)");
    cmd->add_option("-o,--output", args->output, "Output file (.mbsdf); required with a material");
    cmd->add_option("--resolution", args->resolution,
                    "THETA[,PHI]: steps of theta_i and theta_o over [0, 90] deg, of delta_phi over [0, 180] deg "
                    "(PHI defaults to 2 THETA)")
        ->capture_default_str();
    cmd->add_option("--samples,-n", args->samples, "Samples per table value")->capture_default_str();
    cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
    cmd->add_option("--method", args->method, "Estimator: auto, uni, bdpt or bdpt-naive")->capture_default_str();
    cmd->add_option("--stderr", args->stderr_exr, "Also write the per-value standard errors as an OpenEXR image");
    cmd->add_option("--check", args->check,
                    "Instead of baking: read FILE.mbsdf, print its blocks and metadata, exit 1 if it is not valid");
    cmd->add_flag("--json", args->json, "Print one JSON object");
    cmd->callback([args] { run_bake(*args); });
}

}  // namespace strata::cli
