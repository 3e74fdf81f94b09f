// strata render: the material on the preview object, path traced.
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include <fmt/format.h>

#include "cli_common.h"
#include "strata/material_io.h"
#include "strata/preview/render.h"

namespace strata::cli {

namespace {
struct RenderArgs {
    std::string material, output, exr, scene = "sphere", env = "studio", method = "auto", size = "512x512",
                view = "neutral";
    std::int64_t spp = 16;
    int threads = 0;
    std::uint64_t seed = 1;
    int max_bounces = 0;
    int bsdf_evals = 1;
    double exposure = 0;
    bool json = false;
};

void parse_size(const std::string& text, int& w, int& h) {
    const auto x = text.find_first_of("xX");
    auto number = [&](const std::string& part) {
        std::size_t used = 0;
        long v = -1;
        try {
            v = std::stol(part, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != part.size() || part.empty() || v < 1 || v > 16384)
            throw UsageError(fmt::format("--size: expected WxH with sizes in [1, 16384], got \"{}\"", text));
        return int(v);
    };
    if (x == std::string::npos) throw UsageError(fmt::format("--size: expected WxH, e.g. 512x512, got \"{}\"", text));
    w = number(text.substr(0, x));
    h = number(text.substr(x + 1));
}

void run_render(const RenderArgs& a) {
    using namespace strata::preview;
    RenderSettings s;
    parse_size(a.size, s.width, s.height);
    s.spp = int(std::min<std::uint64_t>(positive_count(a.spp, "--spp"), 1u << 20));
    if (a.threads < 0) throw UsageError(fmt::format("--threads: expected a count >= 0, got {}", a.threads));
    s.threads = a.threads;
    s.seed = a.seed;
    const auto method = method_option(a.method);
    if (a.max_bounces < 0) throw UsageError("--max-bounces: expected a count >= 0 (0 = unlimited)");
    s.max_bounces = a.max_bounces;
    s.bsdf_evals = int(positive_count(a.bsdf_evals, "--bsdf-evals"));
    const auto scene = parse_scene(a.scene);
    if (!scene) throw UsageError(fmt::format("--scene: expected sphere, float or probe, got \"{}\"", a.scene));
    s.scene = *scene;
    if (a.output.empty() && a.exr.empty()) throw UsageError("-o/--output or --exr: give an output file");
    const auto transform = parse_view_transform(a.view);
    if (!transform) throw UsageError(fmt::format("--view: expected neutral or clamp, got \"{}\"", a.view));
    if (!std::isfinite(a.exposure) || std::abs(a.exposure) > 64)
        throw UsageError("--exposure: expected stops in [-64, 64]");
    const bool out_exr = !a.output.empty() && has_exr_extension(a.output);
    if (!a.output.empty() && !out_exr) {
        const auto ext = a.output.size() >= 4 ? a.output.substr(a.output.size() - 4) : "";
        if (ext != ".png" && ext != ".PNG")
            throw UsageError(fmt::format("-o: expected a file ending in .png or .exr, got \"{}\"", a.output));
    }

    Environment env;
    try {
        env = Environment::from_spec(a.env);
    } catch (const std::runtime_error& e) {
        throw UsageError(e.what());
    }
    const MaterialTemplate material = load_material_template(a.material);
    try {
        const Stack base(material.base);
        // A textured material: chosen for its base description. The BSDF's
        // eval is one of several noise sources of a pixel, so bdpt must win by more.
        s.method = resolve_method(method, base, kRenderMinGain);
    } catch (const std::invalid_argument& e) {
        throw MaterialError(a.material + ": " + e.what());
    }

    Progress progress(!a.json);
    s.progress = &Progress::callback;
    s.progress_user = &progress;
    const RenderResult r = render(material, env, s);
    progress.finish();

    if (!a.output.empty()) {
        if (out_exr) write_exr(a.output, r.image);
        else write_png(a.output, r.image, View{*transform, a.exposure});
    }
    if (!a.exr.empty()) write_exr(a.exr, r.image);
    if (r.stats.bounce_capped)
        std::fprintf(stderr, "strata: warning: %llu paths stopped at --max-bounces (biased low)\n",
                     static_cast<unsigned long long>(r.stats.bounce_capped));
    const RenderStats& st = r.stats;
    if (a.json) {
        nlohmann::json j = {{"seconds", st.seconds},
                            {"setup_seconds", st.setup_seconds},
                            {"samples_per_second", st.samples_per_second},
                            {"mean", to_json(st.object_mean)},
                            {"width", s.width},
                            {"height", s.height},
                            {"spp", s.spp},
                            {"bsdf_queries_per_shading_point", st.bsdf_queries_per_shading_point()},
                            {"method", std::string(method_name(s.method))},
                            {"view", std::string(view_transform_name(*transform))},
                            {"exposure", a.exposure},
                            {"scene", scene_name(s.scene)},
                            {"textured", material.textured()}};
        std::puts(j.dump().c_str());
        return;
    }
    fmt::print("{}x{} @ {} spp  {:.2f} s (pdf fit {:.2f} s)  {:.3g} samples/s  {:.2f} BSDF queries per shading point  object mean {}\n",
               s.width, s.height, s.spp, st.seconds, st.setup_seconds, st.samples_per_second, st.bsdf_queries_per_shading_point(),
               format_spectrum(st.object_mean));
}
}  // namespace

void register_render(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "Path trace the material on a preview object under an environment");
    cmd->add_option("material", a->material, "Material file (JSON; textured parameters allowed)")->required();
    cmd->add_option("-o,--output", a->output, "Output image: .png (tonemapped sRGB) or .exr (linear float)");
    cmd->add_option("--exr", a->exr, "Also write linear OpenEXR to this file");
    cmd->add_option("--scene", a->scene, "sphere (on a ground plane), float (no ground) or probe (orthographic, no ground)")
        ->capture_default_str();
    cmd->add_option("--env", a->env, "studio (built in), uniform:R,G,B, or an equirectangular .hdr/.exr file")
        ->capture_default_str();
    cmd->add_option("--method", a->method, "Estimator inside the BSDF: auto (bdpt where it is over 4x as efficient for this material), uni or bdpt")->capture_default_str();
    cmd->add_option("--spp", a->spp, "Samples per pixel")->capture_default_str();
    cmd->add_option("--size", a->size, "Image size WxH")->capture_default_str();
    cmd->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->capture_default_str();
    cmd->add_option("--seed", a->seed, "Random seed (same seed: bit-identical image, any thread count)")
        ->capture_default_str();
    cmd->add_option("--max-bounces", a->max_bounces, "Cap the path length (biased; 0 = Russian roulette only)")
        ->capture_default_str();
    cmd->add_option("--bsdf-evals", a->bsdf_evals, "BSDF eval estimates averaged per light sample")->capture_default_str();
    cmd->add_option("--exposure", a->exposure, "Exposure in stops for the PNG (EXR stays linear and unscaled)")
        ->capture_default_str();
    cmd->add_option("--view", a->view,
                    "View transform for the PNG: neutral (Khronos PBR Neutral) or clamp (docs/render.md)")
        ->capture_default_str();
    cmd->add_flag("--json", a->json, "Print the summary as one JSON object");
    cmd->callback([a] { run_render(*a); });
}

}  // namespace strata::cli
