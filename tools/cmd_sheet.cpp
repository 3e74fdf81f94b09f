// strata sheet: several materials in one scene and one light, rendered
// tile by tile into a labelled contact sheet.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <fmt/format.h>

#include "cli_common.h"
#include "render_options.h"
#include "strata/preview/font.h"
#include "strata/preview/image.h"

namespace strata::cli {

namespace {
struct SheetArgs {
    std::vector<std::string> materials;
    std::string output;
    RenderOptions render;
    int columns = 0;
    bool json = false;
};

// The material's "name" if the file has one, else the file's stem.
std::string label_for(const std::string& path) {
    try {
        std::ifstream in(path);
        const auto j = nlohmann::json::parse(in, nullptr, false);
        if (j.is_object() && j.contains("name") && j["name"].is_string() && !j["name"].get<std::string>().empty())
            return j["name"].get<std::string>();
    } catch (const std::exception&) {
    }
    return std::filesystem::path(path).stem().string();
}

void run_sheet(SheetArgs a) {
    using namespace strata::preview;
    if (a.output.empty()) throw UsageError("-o/--output: give the sheet's .png file");
    if (!has_png_extension(a.output))
        throw UsageError(fmt::format("-o: expected a file ending in .png, got \"{}\"", a.output));
    const int n = int(a.materials.size());
    if (a.columns < 0 || a.columns > 64) throw UsageError(fmt::format("--columns: expected 1 to 64 (0 = automatic), got {}", a.columns));
    const int cols = a.columns ? std::min(a.columns, n) : int(std::ceil(std::sqrt(double(n))));
    const int rows = (n + cols - 1) / cols;
    const RenderSetup setup = render_setup(a.render);
    const int tw = setup.settings.width, th = setup.settings.height;
    // Every material is loaded before anything renders: a bad file fails fast.
    std::vector<MaterialTemplate> materials;
    for (const std::string& path : a.materials) materials.push_back(load_material_template(path));

    // One text size for every label, proportionate to the tiles.
    const int text_px = std::clamp(tw / 14, 10, 40), pad = std::max(2, text_px / 3), band = text_height(text_px) + 2 * pad;
    Image sheet(cols * tw + (cols + 1) * pad, rows * (th + band) + pad);
    const float background[3] = {0.12f, 0.12f, 0.12f}, ink[3] = {0.85f, 0.85f, 0.85f};  // sRGB codes / 255
    for (int y = 0; y < sheet.height; ++y)
        for (int x = 0; x < sheet.width; ++x) std::copy(background, background + 3, sheet.at(x, y));
    nlohmann::json tiles = nlohmann::json::array();
    for (int i = 0; i < n; ++i) {
        if (!a.json) fmt::print(stderr, "[{}/{}] {}\n", i + 1, n, a.materials[std::size_t(i)]);
        const MaterialRender r = render_material(setup, materials[std::size_t(i)], a.materials[std::size_t(i)], setup.env, !a.json);
        const int x0 = pad + (i % cols) * (tw + pad), y0 = pad + (i / cols) * (th + band);
        // Each tile encoded as `render` encodes its PNG (the view, then
        // sRGB), so the sheet holds sRGB codes and its tiles are render's
        // pixels exactly; the labels blend into those codes.
        for (int y = 0; y < th; ++y)
            for (int x = 0; x < tw; ++x) {
                unsigned char code[3];
                encode_pixel(setup.view, r.result.image.at(x, y), code);
                float* q = sheet.at(x0 + x, y0 + y);
                for (int c = 0; c < 3; ++c) q[c] = float(code[c]) / 255.0f;
            }
        std::string label = label_for(a.materials[std::size_t(i)]);
        while (text_width(label, text_px) > tw && label.size() > 4) label = label.substr(0, label.size() - 4) + "...";
        draw_text(sheet, x0 + (tw - text_width(label, text_px)) / 2, y0 + th + pad, label, text_px, ink, TextEncoding::Srgb);
        const RenderStats& st = r.result.stats;
        tiles.push_back({{"material", a.materials[std::size_t(i)]},
                         {"x", x0},
                         {"y", y0},
                         {"label", label},
                         {"mean", to_json(st.object_mean)},
                         {"seconds", st.seconds},
                         {"method", std::string(method_name(r.method))}});
    }
    write_png(a.output, sheet, true);
    if (a.json)
        std::puts(nlohmann::json{{"output", a.output},
                                 {"width", sheet.width},
                                 {"height", sheet.height},
                                 {"columns", cols},
                                 {"rows", rows},
                                 {"scene", preview::scene_name(setup.settings.scene)},
                                 {"spp", setup.settings.spp},
                                 {"tiles", tiles}}
                      .dump()
                      .c_str());
    else
        fmt::print("{} materials, {}x{} tiles in {} x {}: {} ({}x{})\n", n, tw, th, cols, rows, a.output, sheet.width, sheet.height);
}
}  // namespace

void register_sheet(CLI::App& app) {
    auto a = std::make_shared<SheetArgs>();
    a->render.size = "256x256";
    CLI::App* cmd = app.add_subcommand("sheet", "Render several materials in one scene and light into a labelled contact sheet");
    cmd->add_option("materials", a->materials, "Material files (JSON), one tile each, in order")->required();
    cmd->add_option("-o,--output", a->output, "The sheet: a .png (each tile through the view transform)")->required();
    add_render_options(cmd, a->render, "Size of each tile WxH");
    cmd->add_option("--columns", a->columns, "Tiles per row (0 = about square)")->capture_default_str();
    cmd->add_flag("--json", a->json, "Print a JSON summary (every tile's mean radiance and time)");
    cmd->callback([a] { run_sheet(*a); });
}

}  // namespace strata::cli
