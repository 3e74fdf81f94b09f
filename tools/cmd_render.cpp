// strata render: the material in a preview scene, path traced; with
// --turntable, a sequence of frames with the environment turned.
#include <cmath>
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cli_common.h"
#include "render_options.h"
#include "strata/constants.h"
#include "strata/material_io.h"
#include "strata/preview/image.h"

namespace strata::cli {

namespace {
struct RenderArgs {
    std::string material, output, exr;
    RenderOptions render;
    int turntable = 0;
    bool json = false;
};

void run_render(const RenderArgs& a) {
    using namespace strata::preview;
    if (a.output.empty() && a.exr.empty()) throw UsageError("-o/--output or --exr: give an output file");
    const bool out_exr = !a.output.empty() && has_exr_extension(a.output);
    if (!a.output.empty() && !out_exr && !has_png_extension(a.output))
        throw UsageError(fmt::format("-o: expected a file ending in .png or .exr, got \"{}\"", a.output));
    if (!a.exr.empty() && !has_exr_extension(a.exr))
        throw UsageError(fmt::format("--exr: expected a file ending in .exr, got \"{}\"", a.exr));
    if (a.turntable < 0 || a.turntable > 3600)
        throw UsageError(fmt::format("--turntable: expected a frame count in [1, 3600] (0 = off), got {}", a.turntable));
    const RenderSetup setup = render_setup(a.render);
    const MaterialTemplate material = load_material_template(a.material);

    const int frames = std::max(1, a.turntable);
    nlohmann::json frame_summaries = nlohmann::json::array();
    for (int k = 0; k < frames; ++k) {
        // Frame k sees the environment turned by k/N of a full turn (the
        // object's lighting and reflections revolve; the camera stays).
        const Environment env = a.turntable ? setup.env.rotated(kTwoPi * k / frames) : setup.env;
        const MaterialRender r = render_material(setup, material, a.material, env, !a.json);
        const std::string output = a.turntable && !a.output.empty() ? frame_path(a.output, k, frames) : a.output;
        const std::string exr = a.turntable && !a.exr.empty() ? frame_path(a.exr, k, frames) : a.exr;
        if (!output.empty()) {
            if (out_exr) write_exr(output, r.result.image);
            else write_png(output, r.result.image, setup.view);
        }
        if (!exr.empty()) write_exr(exr, r.result.image);
        const RenderStats& st = r.result.stats;
        if (a.json) {
            nlohmann::json j = render_json(setup, a.render, r, material);
            if (!a.turntable) {
                std::puts(j.dump().c_str());
                return;
            }
            j["frame"] = k;
            j["output"] = output.empty() ? exr : output;
            frame_summaries.push_back(std::move(j));
            continue;
        }
        const RenderSettings& s = setup.settings;
        if (a.turntable) fmt::print("frame {}/{}: {}\n", k + 1, frames, output.empty() ? exr : output);
        if (s.noise > 0)
            fmt::print("adaptive: {:.1f}% of pixels reach noise {} under the cap of {} spp; {:.1f} spp on average (pilot {} spp, not in the image)\n",
                       100 * st.converged_fraction, s.noise, s.spp, st.mean_spp, std::min(s.pilot_spp, s.spp));
        fmt::print("{}x{} @ {} spp  {:.2f} s (pdf fit {:.2f} s)  {:.3g} samples/s  {:.2f} BSDF queries per shading point  object mean {}\n",
                   s.width, s.height, s.spp, st.seconds, st.setup_seconds, st.samples_per_second,
                   st.bsdf_queries_per_shading_point(), format_spectrum(st.object_mean));
    }
    if (a.json) std::puts(nlohmann::json{{"turntable", frames}, {"frames", frame_summaries}}.dump().c_str());
}
}  // namespace

void register_render(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "Path trace the material in a preview scene under an environment");
    cmd->add_option("material", a->material, "Material file (JSON; textured parameters allowed)")->required();
    cmd->add_option("-o,--output", a->output, "Output image: .png (view-transformed sRGB) or .exr (linear float)");
    cmd->add_option("--exr", a->exr, "Also write linear OpenEXR to this file");
    add_render_options(cmd, a->render, "Image size WxH");
    cmd->add_option("--turntable", a->turntable,
                    "Write N frames, the environment turned by 360/N degrees each: out.png becomes out_000.png ...");
    cmd->add_flag("--json", a->json, "Print the summary as one JSON object");
    cmd->callback([a] { run_render(*a); });
}

}  // namespace strata::cli
