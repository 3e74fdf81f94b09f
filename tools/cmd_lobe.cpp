// strata lobe: a false-colour image of f |cos theta_o| over the outgoing sphere.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include <fmt/format.h>

#include "cli_common.h"
#include "strata/atomic_file.h"
#include "strata/constants.h"
#include "strata/preview/image.h"
#include "strata/preview/lobe.h"
#include "strata/preview/material_point.h"

namespace strata::cli {

namespace {
struct LobeArgs {
    std::string material, wi, output, scale = "log", method = "auto", uv, csv;
    int resolution = 128;
    std::int64_t spp = 64;
    double decades = 4;
    std::uint64_t seed = 1;
    bool json = false, false_colour = false;
};

std::optional<std::pair<double, double>> uv_option(const std::string& text) {
    if (text.empty()) return std::nullopt;
    try {
        return preview::parse_uv(text, "--uv");
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
}

void run_lobe(const LobeArgs& a) {
    using namespace strata::preview;
    LobeSettings s;
    s.wi = parse_direction(a.wi, "--wi");
    const auto method = method_option(a.method);
    if (a.resolution < 8 || a.resolution > 2048) throw UsageError("--res: expected a disk diameter in [8, 2048] pixels");
    s.resolution = a.resolution;
    s.spp = int(std::min<std::uint64_t>(positive_count(a.spp, "--spp"), 1u << 24));
    s.seed = a.seed;
    if (a.scale != "log" && a.scale != "linear")
        throw UsageError(fmt::format("--scale: expected log or linear, got \"{}\"", a.scale));
    if (!(a.decades > 0 && a.decades <= 12)) throw UsageError("--decades: expected a number in (0, 12]");
    if (!has_png_extension(a.output))
        throw UsageError(fmt::format("-o: expected a file ending in .png, got \"{}\"", a.output));
    const Stack stack = load_stack_at(a.material, uv_option(a.uv));
    s.method = resolve_method(method, stack);

    Progress progress(!a.json);
    s.progress = &Progress::callback;
    s.progress_user = &progress;
    const LobeData d = compute_lobe(stack, s);
    progress.finish();
    std::string title = stack.name().empty() ? a.material : stack.name();
    // --wi is THETA[,PHI] in degrees.
    const std::size_t comma = a.wi.find(',');
    title += comma == std::string::npos ? fmt::format(", \u03B8i {}\u00B0", a.wi)
                                        : fmt::format(", \u03B8i {}\u00B0, \u03C6i {}\u00B0", a.wi.substr(0, comma),
                                                      a.wi.substr(comma + 1));
    write_png(a.output, lobe_picture(d, s.wi, LobeStyle{a.scale == "log", a.decades, a.false_colour}, title), true);
    if (!a.csv.empty()) {
        // Per-pixel values, for checks against `strata eval`.
        write_atomically(a.csv, [&](const std::string& tmp) {
            std::ofstream out(tmp);
            out << "hemisphere,px,py,theta_deg,phi_deg,value,stderr,r,g,b\n";
            for (int h = 0; h < 2; ++h)
                for (int py = 0; py < d.resolution; ++py)
                    for (int px = 0; px < d.resolution; ++px) {
                        Vec3 wo;
                        if (!lobe_pixel_direction(d.resolution, px, py, h, wo)) continue;
                        const std::size_t i = std::size_t(py) * std::size_t(d.resolution) + std::size_t(px);
                        const Spectrum& c = d.rgb[h][i];
                        // R: the hemisphere of the light's side (h 0 is +z).
                        const bool reflect = (h == 0) == (s.wi.z > 0);
                        out << fmt::format("{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", reflect ? "R" : "T",
                                           px, py, std::acos(std::clamp(wo.z, -1.0, 1.0)) * 180 / kPi,
                                           std::atan2(wo.y, wo.x) * 180 / kPi, d.value[h][i], d.stderr_[h][i], c[0],
                                           c[1], c[2 % kChannels]);
                    }
            out.close();
            if (!out) throw std::runtime_error(a.csv + ": cannot write");
        });
    }
    if (a.json) {
        nlohmann::json j = {{"max", d.max_value}, {"resolution", d.resolution}, {"spp", s.spp},
                            {"delta_reflection", to_json(d.delta_reflection)},
                            {"delta_transmission", to_json(d.delta_transmission)},
                            {"method", std::string(method_name(s.method))}, {"output", a.output}};
        std::puts(j.dump().c_str());
    } else {
        fmt::print("wrote {} ({}x{} per hemisphere, {} samples per pixel), max f|cos| = {:.4g}\n", a.output,
                   d.resolution, d.resolution, s.spp, d.max_value);
    }
}
}  // namespace

void register_lobe(CLI::App& app) {
    auto a = std::make_shared<LobeArgs>();
    CLI::App* cmd = app.add_subcommand("lobe", "False-colour image of f |cos theta_o| over the outgoing sphere");
    cmd->add_option("material", a->material, "Material file (JSON)")->required();
    cmd->add_option("--wi", a->wi, "Direction toward the light: THETA[,PHI] in degrees")->required();
    cmd->add_option("-o,--output", a->output, "Output PNG")->required();
    cmd->add_option("--scale", a->scale, "Colour scale: log or linear")->capture_default_str();
    cmd->add_option("--decades", a->decades, "Decades below the maximum shown by the log scale")->capture_default_str();
    cmd->add_option("--method", a->method, "Estimator: auto (the more efficient for this material), uni or bdpt")->capture_default_str();
    cmd->add_option("--res", a->resolution, "Disk diameter in pixels")->capture_default_str();
    cmd->add_option("--spp", a->spp, "Eval samples per pixel")->capture_default_str();
    cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
    cmd->add_option("--uv", a->uv, "Evaluate a textured material at U,V");
    cmd->add_option("--csv", a->csv, "Also write every pixel's value and standard error as CSV");
    cmd->add_flag("--false-colour", a->false_colour,
                  "False colour of the channel mean instead of the pixels' own colour (docs/render.md)");
    cmd->add_flag("--json", a->json, "Print a JSON summary");
    cmd->callback([a] { run_lobe(*a); });
}

}  // namespace strata::cli
