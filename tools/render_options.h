// The scene, light and sampling options that `render` and `sheet` share:
// one definition of each option, its checks and its help text.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "strata/material_io.h"
#include "strata/preview/environment.h"
#include "strata/preview/render.h"
#include "strata/preview/view.h"

namespace strata::cli {

struct RenderOptions {
    std::string scene = "ball", env = "studio", method = "auto", size = "512x512", view = "neutral", mesh;
    std::int64_t spp = 16;
    int threads = 0;
    std::uint64_t seed = 1;
    int max_bounces = 0;
    int bsdf_evals = 1;
    double exposure = 0, noise = 0, core_albedo = 0.18;
    bool no_backdrop = false, no_split = false;
    bool spp_given = false;
};

/// Register the options on `cmd`; `size_help` says what --size sizes.
void add_render_options(CLI::App* cmd, RenderOptions& o, const std::string& size_help);

/// The options checked and turned into renderer inputs. Throws UsageError
/// (exit 2) for a bad option and MaterialError (exit 1) for an unreadable mesh.
struct RenderSetup {
    preview::RenderSettings settings;
    preview::Environment env;
    preview::View view;
    std::optional<Method> method;  ///< empty: auto, per material
};
RenderSetup render_setup(const RenderOptions& o);

/// Render one material file with the setup: the estimator resolved for it
/// (auto: bdpt only where it wins by the renderer's margin).
struct MaterialRender {
    preview::RenderResult result;
    Method method = Method::Uni;
};
MaterialRender render_material(const RenderSetup& setup, const MaterialTemplate& material, const std::string& path,
                               const preview::Environment& env, bool progress);

/// The summary keys of one render (render --json's object).
nlohmann::json render_json(const RenderSetup& setup, const RenderOptions& o, const MaterialRender& r,
                           const MaterialTemplate& material);

/// "-o out.png" for frame k of n: out_000.png (digits: enough for n).
std::string frame_path(const std::string& path, int k, int n);

}  // namespace strata::cli
