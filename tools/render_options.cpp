#include "render_options.h"

#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "cli_common.h"
#include "strata/preview/mesh.h"

namespace strata::cli {

namespace {
// The most samples a pixel may take under --noise when --spp is not given.
constexpr std::int64_t kAdaptiveDefaultCap = 4096;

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
}  // namespace

void add_render_options(CLI::App* cmd, RenderOptions& o, const std::string& size_help) {
    cmd->add_option("--scene", o.scene,
                    "ball (shader ball and grey core on a neutral floor), pane (a flat pane before a checkered wall), "
                    "sphere (on a checkered ground), float (sphere alone) or probe (orthographic, alone)")
        ->capture_default_str();
    cmd->add_option("--mesh", o.mesh, "OBJ file that replaces the sphere or the ball (normalised to the unit sphere's bound)");
    cmd->add_flag("--no-backdrop", o.no_backdrop, "Remove the scene's floor, ground or wall (the object alone under the environment)");
    cmd->add_option("--core-albedo", o.core_albedo, "Albedo of the shader ball's reference core")->capture_default_str();
    cmd->add_option("--env", o.env, "studio (built in), uniform:R,G,B, or an equirectangular .hdr/.exr file")
        ->capture_default_str();
    cmd->add_option("--method", o.method,
                    "Estimator inside the BSDF: auto (bdpt where it is over 4x as efficient for this material), uni or bdpt")
        ->capture_default_str();
    cmd->add_option("--spp", o.spp, "Samples per pixel (the cap under --noise)")
        ->capture_default_str()
        ->each([&o](const std::string&) { o.spp_given = true; });
    cmd->add_option("--noise", o.noise,
                    "Adaptive sampling to this relative standard error per pixel (e.g. 0.01); --spp is then the cap (default 4096)");
    cmd->add_flag("--no-split", o.no_split,
                  "Choose the coat's delta reflection by a Fresnel coin flip instead of tracing it as a branch of its own");
    cmd->add_option("--size", o.size, size_help)->capture_default_str();
    cmd->add_option("--threads", o.threads, "Worker threads (0 = all cores)")->capture_default_str();
    cmd->add_option("--seed", o.seed, "Random seed (same seed: bit-identical image, any thread count)")->capture_default_str();
    cmd->add_option("--max-bounces", o.max_bounces, "Cap the path length (biased; 0 = Russian roulette only)")
        ->capture_default_str();
    cmd->add_option("--bsdf-evals", o.bsdf_evals, "BSDF eval estimates averaged per light sample")->capture_default_str();
    cmd->add_option("--exposure", o.exposure, "Exposure in stops for the PNG (EXR stays linear and unscaled)")
        ->capture_default_str();
    cmd->add_option("--view", o.view, "View transform for the PNG: neutral (Khronos PBR Neutral) or clamp (docs/render.md)")
        ->capture_default_str();
}

RenderSetup render_setup(const RenderOptions& o) {
    using namespace strata::preview;
    RenderSetup r;
    RenderSettings& s = r.settings;
    parse_size(o.size, s.width, s.height);
    if (!std::isfinite(o.noise) || o.noise < 0 || (o.noise > 0 && o.noise < 1e-4) || o.noise > 1)
        throw UsageError(fmt::format("--noise: expected a relative standard error in [1e-4, 1] (or 0 for off), got {}", o.noise));
    s.noise = o.noise;
    const std::int64_t spp = o.noise > 0 && !o.spp_given ? kAdaptiveDefaultCap : o.spp;
    s.spp = int(std::min<std::uint64_t>(positive_count(spp, "--spp"), 1u << 20));
    if (o.threads < 0) throw UsageError(fmt::format("--threads: expected a count >= 0, got {}", o.threads));
    s.threads = o.threads;
    s.seed = o.seed;
    r.method = method_option(o.method);
    if (o.max_bounces < 0) throw UsageError("--max-bounces: expected a count >= 0 (0 = unlimited)");
    s.max_bounces = o.max_bounces;
    s.bsdf_evals = int(positive_count(o.bsdf_evals, "--bsdf-evals"));
    if (!std::isfinite(o.core_albedo) || o.core_albedo < 0 || o.core_albedo > 1)
        throw UsageError(fmt::format("--core-albedo: expected a value in [0, 1], got {}", o.core_albedo));
    s.core_albedo = o.core_albedo;
    s.backdrop = !o.no_backdrop;
    s.split_delta = !o.no_split;
    const auto scene = parse_scene(o.scene);
    if (!scene) throw UsageError(fmt::format("--scene: expected {}, got \"{}\"", scene_names(), o.scene));
    s.scene = *scene;
    const auto transform = parse_view_transform(o.view);
    if (!transform) throw UsageError(fmt::format("--view: expected neutral or clamp, got \"{}\"", o.view));
    if (!std::isfinite(o.exposure) || std::abs(o.exposure) > 64) throw UsageError("--exposure: expected stops in [-64, 64]");
    r.view = View{*transform, o.exposure};
    try {
        r.env = Environment::from_spec(o.env);
    } catch (const std::runtime_error& e) {
        throw UsageError(e.what());
    }
    if (!o.mesh.empty()) {
        if (s.scene == SceneKind::Pane)
            throw UsageError("--mesh: replaces the sphere or the ball; the pane scene has no object to replace");
        try {
            s.mesh = std::make_shared<const TriangleMesh>(TriangleMesh::load_obj(o.mesh));
        } catch (const std::runtime_error& e) {
            throw MaterialError(std::string("--mesh: ") + e.what());
        }
    }
    return r;
}

MaterialRender render_material(const RenderSetup& setup, const MaterialTemplate& material, const std::string& path,
                               const preview::Environment& env, bool progress) {
    preview::RenderSettings s = setup.settings;
    try {
        // A textured material: chosen for its base description. The BSDF's
        // eval is one of several noise sources of a pixel, so bdpt must win by more.
        s.method = resolve_method(setup.method, Stack(material.base), kRenderMinGain);
    } catch (const std::invalid_argument& e) {
        throw MaterialError(path + ": " + e.what());
    }
    Progress bar(progress);
    s.progress = &Progress::callback;
    s.progress_user = &bar;
    MaterialRender out{preview::render(material, env, s), s.method};
    bar.finish();
    if (out.result.stats.bounce_capped)
        std::fprintf(stderr, "strata: warning: %s: %llu paths stopped at --max-bounces (biased low)\n", path.c_str(),
                     static_cast<unsigned long long>(out.result.stats.bounce_capped));
    return out;
}

nlohmann::json render_json(const RenderSetup& setup, const RenderOptions& o, const MaterialRender& r,
                           const MaterialTemplate& material) {
    const preview::RenderSettings& s = setup.settings;
    const preview::RenderStats& st = r.result.stats;
    return {{"seconds", st.seconds},
            {"setup_seconds", st.setup_seconds},
            {"samples_per_second", st.samples_per_second},
            {"mean", to_json(st.object_mean)},
            {"width", s.width},
            {"height", s.height},
            {"spp", s.spp},
            {"bsdf_queries_per_shading_point", st.bsdf_queries_per_shading_point()},
            {"method", std::string(method_name(r.method))},
            {"view", std::string(preview::view_transform_name(setup.view.transform))},
            {"exposure", setup.view.exposure},
            {"scene", preview::scene_name(s.scene)},
            {"backdrop", s.backdrop},
            {"mesh", o.mesh},
            {"split_delta", s.split_delta},
            {"noise", s.noise},
            {"mean_spp", st.mean_spp},
            {"pilot_spp", s.noise > 0 ? std::min(s.pilot_spp, s.spp) : 0},
            {"converged_fraction", st.converged_fraction},
            {"textured", material.textured()}};
}

std::string frame_path(const std::string& path, int k, int n) {
    const auto dot = path.find_last_of('.');
    const auto slash = path.find_last_of('/');
    const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
    const int digits = std::max(3, int(std::to_string(std::max(n - 1, 0)).size()));
    const std::string stem = has_ext ? path.substr(0, dot) : path, ext = has_ext ? path.substr(dot) : "";
    return fmt::format("{}_{:0{}d}{}", stem, k, digits, ext);
}

}  // namespace strata::cli
