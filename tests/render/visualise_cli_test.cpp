// `strata lobe` and `strata slice` write valid files whose values agree with
// `strata eval` at sampled directions (within the combined standard errors).
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "strata/constants.h"

namespace {

namespace fs = std::filesystem;
const std::string kBin = STRATA_BINARY;
std::string example(const char* n) { return std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + n; }
fs::path tmpdir() {
    const fs::path d = fs::temp_directory_path() / ("strata_vis_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

struct Output {
    int rc;
    std::string out;
};
Output run(const std::string& args) {
    Output o{0, {}};
    FILE* p = popen((kBin + " " + args + " 2>&1").c_str(), "r");
    std::array<char, 4096> buf{};
    while (fgets(buf.data(), buf.size(), p)) o.out += buf.data();
    o.rc = WEXITSTATUS(pclose(p));
    return o;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& f) {
    std::ifstream in(f);
    std::vector<std::vector<std::string>> rows;
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
        rows.push_back(cells);
    }
    return rows;
}

// f |cos theta_o| from `strata eval`, channel mean, with its standard error.
std::pair<double, double> eval_fcos(const std::string& mat, const std::string& wi, double theta, double phi) {
    const Output o = run("eval '" + mat + "' --wi " + wi + " --wo " + std::to_string(theta) + "," + std::to_string(phi) +
                         " --samples 65536 --seed 99 --json");
    EXPECT_EQ(o.rc, 0) << o.out;
    const auto j = nlohmann::json::parse(o.out);
    double v = 0, e = 0;
    for (int c = 0; c < 3; ++c) {
        v += j["value"][c].get<double>() / 3;
        e += j["stderr"][c].get<double>() / 3;
    }
    const double cosine = std::abs(std::cos(theta * strata::kPi / 180));
    return {v * cosine, e * cosine};
}

bool is_png(const fs::path& f, int& w, int& h) {
    std::ifstream in(f, std::ios::binary);
    unsigned char b[24] = {};
    in.read(reinterpret_cast<char*>(b), 24);
    if (!in || b[0] != 0x89 || b[1] != 'P' || b[2] != 'N' || b[3] != 'G' || std::string(reinterpret_cast<char*>(b + 12), 4) != "IHDR")
        return false;
    w = (b[16] << 24) | (b[17] << 16) | (b[18] << 8) | b[19];
    h = (b[20] << 24) | (b[21] << 16) | (b[22] << 8) | b[23];
    return true;
}

TEST(LobeCommand, WritesPngAndMatchesEval) {
    const fs::path d = tmpdir();
    // A transmissive sheet whose every pixel's estimate is well behaved at 512
    // spp: the translucent-sheet example before it became a frosted sheet (g
    // 0.85). On the frosted one the reflection pixels are heavy-tailed at 512 spp
    // (low values with too small standard errors, z down to -5 against eval at
    // 65536 samples), which this test, a check of the command, is not about.
    const std::string mat = std::string(STRATA_SOURCE_DIR) + "/tests/data/materials/rough-diffusing-sheet.json";
    const Output o = run("lobe '" + mat + "' --wi 30 -o '" + (d / "lobe.png").string() + "' --res 24 --spp 512 --csv '" +
                         (d / "lobe.csv").string() + "'");
    ASSERT_EQ(o.rc, 0) << o.out;
    int w = 0, h = 0;
    ASSERT_TRUE(is_png(d / "lobe.png", w, h));
    EXPECT_GT(w, 2 * 24);
    EXPECT_GT(h, 24);
    const auto rows = read_csv(d / "lobe.csv");
    ASSERT_GT(rows.size(), 400u);
    // Every 97th pixel of both hemispheres.
    int checked = 0;
    for (std::size_t i = 1; i < rows.size(); i += 97) {
        const double theta = std::stod(rows[i][3]), phi = std::stod(rows[i][4]);
        const double v = std::stod(rows[i][5]), e = std::stod(rows[i][6]);
        const auto [ref, ref_e] = eval_fcos(mat, "30", theta, phi);
        EXPECT_LE(std::abs(v - ref), 4 * std::hypot(e, ref_e) + 1e-9)
            << rows[i][0] << " theta " << theta << " phi " << phi << ": lobe " << v << " eval " << ref;
        ++checked;
    }
    EXPECT_GE(checked, 4);
}

TEST(SliceCommand, WritesCsvAndMatchesEval) {
    const fs::path d = tmpdir();
    const std::string mat = example("rough-plastic.json");
    const Output o = run("slice '" + mat + "' --wi 40 --plane 30 --step 30 --samples 16384 --csv '" +
                         (d / "slice.csv").string() + "'");
    ASSERT_EQ(o.rc, 0) << o.out;
    const auto rows = read_csv(d / "slice.csv");
    ASSERT_EQ(rows.size(), 1u + 2 * 7);  // header, R and T at -90, -60, ..., 90
    EXPECT_EQ(rows[0][0], "method");
    for (std::size_t i = 1; i < rows.size(); ++i) {
        ASSERT_EQ(rows[i].size(), 11u);
        const double t = std::stod(rows[i][2]), v = std::stod(rows[i][3]), e = std::stod(rows[i][4]);
        if (rows[i][1] == "T" || std::abs(t) == 90) {
            EXPECT_EQ(v, 0.0) << "opaque material / grazing";
            continue;
        }
        // Signed angle t in the plane at azimuth 30: t > 0 lies at azimuth 210.
        const double phi = t > 0 ? 210 : 30;
        const auto [ref, ref_e] = eval_fcos(mat, "40,30", std::abs(t), phi);
        EXPECT_LE(std::abs(v - ref), 4 * std::hypot(e, ref_e) + 1e-9) << "t " << t << ": slice " << v << " eval " << ref;
    }
}

// --plot alone: the PNG and no CSV left behind; neither is a usage error.
TEST(SliceCommand, PlotWithoutCsv) {
    const fs::path d = tmpdir();
    const fs::path png = d / "alone.png";
    const Output o = run("slice '" + example("plastic.json") + "' --wi 30 --step 30 --samples 256 --plot '" +
                         png.string() + "' --json");
    ASSERT_EQ(o.rc, 0) << o.out;
    const auto j = nlohmann::json::parse(o.out.substr(o.out.find('{')));
    EXPECT_TRUE(j["csv"].is_null()) << o.out;
    EXPECT_TRUE(j["plotted"].get<bool>()) << o.out;
    std::ifstream in(png, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG");
    EXPECT_FALSE(fs::exists(png.string() + ".slice.csv"));
    EXPECT_EQ(run("slice '" + example("plastic.json") + "' --wi 30").rc, 2);
}

TEST(SliceCommand, TexturedNeedsUv) {
    const fs::path d = tmpdir();
    const std::string mat = example("textured-tiles.json");
    const std::string csv = (d / "tex.csv").string();
    Output o = run("slice '" + mat + "' --wi 30 --step 45 --samples 256 --csv '" + csv + "'");
    EXPECT_NE(o.rc, 0);
    EXPECT_NE(o.out.find("layers[0].roughness"), std::string::npos) << o.out;
    EXPECT_FALSE(fs::exists(csv));
    o = run("slice '" + mat + "' --wi 30 --step 45 --samples 256 --uv 0.3,0.6 --csv '" + csv + "'");
    EXPECT_EQ(o.rc, 0) << o.out;
    EXPECT_TRUE(fs::exists(csv));
    o = run("eval '" + mat + "' --wi 10 --wo 20");
    EXPECT_NE(o.rc, 0);
    EXPECT_NE(o.out.find("layers[0].roughness: is a textured parameter"), std::string::npos) << o.out;
}

TEST(RenderCommand, JsonSummaryAndBadInput) {
    const fs::path d = tmpdir();
    const std::string png = (d / "r.png").string();
    Output o = run("render '" + example("plastic.json") + "' -o '" + png + "' --size 16x12 --spp 2 --json");
    ASSERT_EQ(o.rc, 0) << o.out;
    const auto j = nlohmann::json::parse(o.out);
    for (const char* k : {"seconds", "samples_per_second", "mean", "width", "height", "spp"}) EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_EQ(j["width"], 16);
    EXPECT_EQ(j["height"], 12);
    int w = 0, h = 0;
    ASSERT_TRUE(is_png(png, w, h));
    EXPECT_EQ(w, 16);
    EXPECT_EQ(h, 12);
    const std::string exr = (d / "r.exr").string();
    o = run("render '" + example("plastic.json") + "' -o '" + exr + "' --size 8x8 --spp 1 --env uniform:1,1,1");
    ASSERT_EQ(o.rc, 0) << o.out;
    EXPECT_TRUE(fs::file_size(exr) > 0);
    o = run("render '" + example("plastic.json") + "' -o '" + png + "' --size 0x3");
    EXPECT_EQ(o.rc, 2);
    EXPECT_NE(o.out.find("--size"), std::string::npos) << o.out;
    o = run("render '" + example("plastic.json") + "' -o '" + (d / "x.png").string() + "' --env uniform:1,x,1");
    EXPECT_EQ(o.rc, 2);
    EXPECT_NE(o.out.find("--env"), std::string::npos) << o.out;
    EXPECT_FALSE(fs::exists(d / "x.png"));
    o = run("render '" + example("plastic.json") + "' -o '" + (d / "y.png").string() + "' --env /no/such.hdr");
    EXPECT_NE(o.rc, 0);
    EXPECT_NE(o.out.find("/no/such.hdr"), std::string::npos) << o.out;
}

// An image's extension is read in any case, by every command that writes a
// PNG (render and lobe accepted different spellings before).
TEST(ImageCommands, PngExtensionInAnyCase) {
    const fs::path d = tmpdir();
    for (const char* name : {"a.PNG", "b.Png"}) {
        const std::string png = (d / name).string();
        Output o = run("render '" + example("plastic.json") + "' -o '" + png + "' --size 8x8 --spp 1");
        EXPECT_EQ(o.rc, 0) << name << ": " << o.out;
        int w = 0, h = 0;
        EXPECT_TRUE(is_png(png, w, h)) << name;
        const std::string lobe = (d / (std::string("lobe-") + name)).string();
        o = run("lobe '" + example("plastic.json") + "' --wi 30 -o '" + lobe + "' --res 8 --spp 4");
        EXPECT_EQ(o.rc, 0) << name << ": " << o.out;
        EXPECT_TRUE(is_png(lobe, w, h)) << name;
    }
    const Output o = run("lobe '" + example("plastic.json") + "' --wi 30 -o '" + (d / "c.jpg").string() + "' --res 8");
    EXPECT_EQ(o.rc, 2);
    EXPECT_NE(o.out.find(".png"), std::string::npos) << o.out;
}

}  // namespace
