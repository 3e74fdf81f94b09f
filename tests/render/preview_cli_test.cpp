// The preview commands end to end: `strata sheet`, `render --turntable`,
// `render --noise` and `render --mesh`, through the binary and its files.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "strata/texture.h"
#include "support/cli_capture.h"

namespace strata::test {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
    static const fs::path dir = [] {
        const fs::path d = fs::temp_directory_path() / ("strata-preview-cli-" + std::to_string(::getpid()));
        fs::create_directories(d);
        return d;
    }();
    return dir;
}
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
std::string example(const std::string& name) { return q(fs::path(STRATA_SOURCE_DIR) / "examples/materials" / name); }
constexpr const char* kSmall = " --size 24x24 --spp 2 --scene probe --threads 2";

nlohmann::json run_json(const std::string& args) {
    const CliOutput r = run_cli(args + " --json");
    EXPECT_EQ(r.exit_code(), 0) << args;
    return nlohmann::json::parse(r.out, nullptr, false);
}

// A tile of the sheet is the PNG that render writes with the same options.
TEST(SheetCommand, TilesAreRendersPngsAndAreLabelled) {
    const fs::path sheet = scratch() / "sheet.png", one = scratch() / "plastic.png";
    const std::string opts = " --size 64x48 --spp 2 --scene probe --threads 2";
    const auto j = run_json("sheet " + example("plastic.json") + " " + example("coated-gold.json") + " -o " + q(sheet) + opts);
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j["columns"], 2);
    EXPECT_EQ(j["rows"], 1);
    ASSERT_EQ(j["tiles"].size(), 2u);
    EXPECT_EQ(j["tiles"][0]["label"], "plastic") << "the material's name labels its tile";
    EXPECT_EQ(run_cli("render " + example("plastic.json") + " -o " + q(one) + opts + " > /dev/null").exit_code(), 0);
    const TextureImage s = read_png_texture(sheet.string(), false), r = read_png_texture(one.string(), false);
    EXPECT_EQ(s.width, j["width"]);
    EXPECT_EQ(s.height, j["height"]);
    const int x0 = j["tiles"][0]["x"], y0 = j["tiles"][0]["y"];
    ASSERT_EQ(r.width, 64);
    ASSERT_EQ(r.height, 48);
    ASSERT_LE(x0 + 64, s.width);
    int differing = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c)
                differing += s.rgb[(std::size_t(y0 + y) * std::size_t(s.width) + std::size_t(x0 + x)) * 3 + std::size_t(c)] !=
                             r.rgb[(std::size_t(y) * 64 + std::size_t(x)) * 3 + std::size_t(c)];
    EXPECT_EQ(differing, 0);
    // The label band under the tiles has ink: some pixels brighter than the background.
    int ink = 0;
    for (int y = y0 + 48; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) ink += s.rgb[(std::size_t(y) * std::size_t(s.width) + std::size_t(x)) * 3] > 0.5f;
    EXPECT_GT(ink, 10);
}

TEST(SheetCommand, ABadMaterialWritesNothing) {
    const fs::path bad = scratch() / "bad.json", out = scratch() / "never.png";
    std::ofstream(bad) << R"({"layers": [{"type": "dielectric", "roughness": -1}]})";
    const CliOutput r = run_cli("sheet " + example("plastic.json") + " " + q(bad) + " -o " + q(out) + kSmall + " 2>/dev/null");
    EXPECT_EQ(r.exit_code(), 1);
    EXPECT_FALSE(fs::exists(out));
}

std::vector<unsigned char> bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

TEST(RenderCommand, TurntableWritesNumberedFramesTurningTheLight) {
    const fs::path spin = scratch() / "spin.png", plain = scratch() / "plain.png";
    const auto j = run_json("render " + example("coated-gold.json") + " -o " + q(spin) + kSmall + " --turntable 3");
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j["turntable"], 3);
    ASSERT_EQ(j["frames"].size(), 3u);
    for (int k = 0; k < 3; ++k) {
        const fs::path f = scratch() / ("spin_00" + std::to_string(k) + ".png");
        EXPECT_TRUE(fs::exists(f)) << f;
        EXPECT_EQ(j["frames"][std::size_t(k)]["frame"], k);
        EXPECT_EQ(j["frames"][std::size_t(k)]["output"], f.string());
    }
    EXPECT_EQ(run_cli("render " + example("coated-gold.json") + " -o " + q(plain) + kSmall + " > /dev/null").exit_code(), 0);
    EXPECT_EQ(bytes(scratch() / "spin_000.png"), bytes(plain)) << "frame 0 is the plain render";
    EXPECT_NE(bytes(scratch() / "spin_001.png"), bytes(plain)) << "the studio turned: the gold's reflections moved";
    // Under a constant light the turn changes nothing.
    const fs::path flat = scratch() / "flat.png";
    EXPECT_EQ(run_cli("render " + example("coated-gold.json") + " -o " + q(flat) + kSmall +
                      " --env uniform:1 --turntable 2 > /dev/null").exit_code(), 0);
    EXPECT_EQ(bytes(scratch() / "flat_000.png"), bytes(scratch() / "flat_001.png"));
}

TEST(RenderCommand, AdaptiveSamplingReportsItsCounts) {
    const auto j = run_json("render " + example("rough-plastic.json") + " -o " + q(scratch() / "a.png") +
                            " --size 24x24 --scene ball --threads 2 --noise 0.2 --spp 64");
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j["noise"], 0.2);
    EXPECT_EQ(j["spp"], 64);
    EXPECT_EQ(j["pilot_spp"], 16);
    EXPECT_GE(double(j["mean_spp"]), 1.0);
    EXPECT_LT(double(j["mean_spp"]), 64.0);
    EXPECT_GT(double(j["converged_fraction"]), 0.0);
}

TEST(RenderCommand, MeshReplacesTheObject) {
    // An octahedron, counter-clockwise seen from outside.
    const fs::path obj = scratch() / "octa.obj";
    std::ofstream(obj) << "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
                          "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";
    const auto j = run_json("render " + example("plastic.json") + " -o " + q(scratch() / "m.png") + " --mesh " + q(obj) +
                            " --size 24x24 --spp 2 --threads 2");
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j["mesh"], obj.string());
    EXPECT_EQ(j["scene"], "ball");
    EXPECT_GT(double(j["mean"][1]), 0.0) << "the octahedron is in the frame";
}

}  // namespace
}  // namespace strata::test
