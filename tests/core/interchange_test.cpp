// `strata export --pbrt`: the README's reference materials M1-M4 come out as
// the pbrt-v4 parameters they were defined with (expected values written
// here from the definitions, read back from the printed statement by a parser
// of this test's own), and stacks pbrt cannot represent are refused with
// their reason.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "strata/interchange.h"
#include "strata/material_io.h"
#include "support/cli_capture.h"

namespace strata::test {
namespace {

struct Statement {
    std::string type;
    std::map<std::string, std::vector<double>> params;  // "type name" -> values (bool: 0 / 1)
};

// Material "type" then "ptype pname" [v ...] or true / false, any spacing.
Statement parse_statement(const std::string& text) {
    Statement s;
    std::smatch m;
    if (std::regex_search(text, m, std::regex(R"(Material\s+"([a-z]+)\")"))) s.type = m[1];
    const std::regex param(R"re("(\w+) ([\w.]+)"\s+(\[([^\]]*)\]|true|false))re");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), param); it != std::sregex_iterator(); ++it) {
        const std::smatch& p = *it;
        std::vector<double> v;
        if (p[3] == "true" || p[3] == "false") {
            v.push_back(p[3] == "true" ? 1.0 : 0.0);
        } else {
            std::istringstream in(p[4].str());
            for (double x; in >> x;) v.push_back(x);
        }
        s.params[p[1].str() + " " + p[2].str()] = v;
    }
    return s;
}

std::string write_temp(const std::string& name, const std::string& json) {
    const auto path = std::filesystem::temp_directory_path() / ("strata-export-" + name + ".json");
    std::ofstream(path) << json;
    return path.string();
}

void expect_statement(const std::string& name, const std::string& json, const std::string& type,
                      const std::map<std::string, std::vector<double>>& expected) {
    const CliOutput o = run_cli("export --pbrt '" + write_temp(name, json) + "'");
    ASSERT_EQ(o.exit_code(), 0) << name << ":\n" << o.out;
    const Statement s = parse_statement(o.out);
    EXPECT_EQ(s.type, type) << name;
    ASSERT_EQ(s.params.size(), expected.size()) << name << ":\n" << o.out;
    for (const auto& [key, values] : expected) {
        const auto it = s.params.find(key);
        ASSERT_NE(it, s.params.end()) << name << ": no " << key << " in\n" << o.out;
        ASSERT_EQ(it->second.size(), values.size()) << name << " " << key;
        for (std::size_t i = 0; i < values.size(); ++i)
            EXPECT_NEAR(it->second[i], values[i], 1e-12 * std::max(1.0, std::abs(values[i]))) << name << " " << key;
    }
}

const std::vector<double> grey(double v) { return {v, v, v}; }

TEST(ExportPbrt, ReferenceMaterialsGiveTheirDefiningParameters) {
    // M1, coated diffuse: rough coat alpha 0.3, slab of optical depth 0.5, albedo 0.8, g 0.3, diffuse 0.6.
    expect_statement("m1", R"({"layers": [
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": 1, "albedo": 0.8, "g": 0.3},
        {"type": "diffuse", "reflectance": 0.6}]})",
                     "coateddiffuse",
                     {{"rgb reflectance", grey(0.6)}, {"float roughness", {0.3}}, {"float eta", {1.5}},
                      {"float thickness", {0.5}}, {"rgb albedo", grey(0.8)}, {"float g", {0.3}},
                      {"integer maxdepth", {100}}, {"integer nsamples", {1}}, {"bool remaproughness", {0}}});
    // M2, smooth plastic: a smooth coat over a clear slab (optical depth 0, so pbrt's thickness 0 and
    // albedo 0) and a coloured diffuse base.
    expect_statement("m2", R"({"layers": [
        {"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.5, "thickness": 0.1, "sigma_t": 0},
        {"type": "diffuse", "reflectance": [0.7, 0.2, 0.1]}]})",
                     "coateddiffuse",
                     {{"rgb reflectance", {0.7, 0.2, 0.1}}, {"float roughness", {0}}, {"float eta", {1.5}},
                      {"float thickness", {0}}, {"rgb albedo", grey(0)}, {"float g", {0}},
                      {"integer maxdepth", {100}}, {"integer nsamples", {1}}, {"bool remaproughness", {0}}});
    // M3, coated conductor: GGX 0.2 coat of IOR 1.5, an absorbing slab of optical depth 0.1
    // (thickness 0.2 x sigma_t 0.5), a GGX 0.2 copper-like conductor given by absolute eta and k.
    expect_statement("m3", R"({"layers": [
        {"type": "dielectric", "roughness": 0.2},
        {"type": "medium", "ior": 1.5, "thickness": 0.2, "sigma_t": 0.5, "albedo": 0},
        {"type": "conductor", "eta": [0.2, 0.92, 1.1], "k": [3.9, 2.45, 2.14], "roughness": 0.2}]})",
                     "coatedconductor",
                     {{"float interface.roughness", {0.2}}, {"float interface.eta", {1.5}},
                      {"float conductor.roughness", {0.2}}, {"rgb conductor.eta", {0.2, 0.92, 1.1}},
                      {"rgb conductor.k", {3.9, 2.45, 2.14}}, {"float thickness", {0.1}}, {"rgb albedo", grey(0)},
                      {"float g", {0}}, {"integer maxdepth", {100}}, {"integer nsamples", {1}},
                      {"bool remaproughness", {0}}});
    // M4, thick bright coat: optical depth 4, albedo 0.95, under a rough coat over diffuse 0.6.
    expect_statement("m4", R"({"layers": [
        {"type": "dielectric", "roughness": 0.3},
        {"type": "medium", "ior": 1.5, "thickness": 4, "sigma_t": 1, "albedo": 0.95},
        {"type": "diffuse", "reflectance": 0.6}]})",
                     "coateddiffuse",
                     {{"rgb reflectance", grey(0.6)}, {"float roughness", {0.3}}, {"float eta", {1.5}},
                      {"float thickness", {4}}, {"rgb albedo", grey(0.95)}, {"float g", {0}},
                      {"integer maxdepth", {100}}, {"integer nsamples", {1}}, {"bool remaproughness", {0}}});
}

TEST(ExportPbrt, AnisotropyRelativeIndicesReflectanceAndWalkSettings) {
    // Above water, everything pbrt reads is relative to the medium outside the coat.
    const StackDesc d = parse_material_text(R"({"top": {"ior": 1.25}, "layers": [
        {"type": "dielectric", "roughness": [0.4, 0.1]},
        {"type": "medium", "ior": 1.5, "thickness": 2, "sigma_t": 0.25, "albedo": [0.5, 0.6, 0.7], "g": -0.4},
        {"type": "conductor", "reflectance": 0.5, "roughness": [0.05, 0.3]}]})");
    const PbrtMaterial m = to_pbrt(d, {7, 4});
    EXPECT_EQ(m.type, "coatedconductor");
    auto value = [&](const char* name, std::size_t i = 0) {
        const PbrtParameter* p = m.find(name);
        EXPECT_NE(p, nullptr) << name;
        return p && i < p->values.size() ? p->values[i] : std::nan("");
    };
    EXPECT_EQ(m.find("interface.roughness"), nullptr);
    EXPECT_DOUBLE_EQ(value("interface.uroughness"), 0.4);
    EXPECT_DOUBLE_EQ(value("interface.vroughness"), 0.1);
    EXPECT_DOUBLE_EQ(value("conductor.uroughness"), 0.05);
    EXPECT_DOUBLE_EQ(value("conductor.vroughness"), 0.3);
    EXPECT_DOUBLE_EQ(value("interface.eta"), 1.5 / 1.25);
    // Reflectance 0.5 against the slab, default edge tint 1: Gulbrandsen's relative index n = (1 - R) / (1 + R),
    // k^2 = (R (n+1)^2 - (n-1)^2) / (1 - R); pbrt divides the conductor's eta and k by the coat's, so they are
    // given times the coat's relative index.
    const double n = (1 - 0.5) / (1 + 0.5);
    const double k = std::sqrt((0.5 * (n + 1) * (n + 1) - (n - 1) * (n - 1)) / (1 - 0.5));
    for (std::size_t c = 0; c < 3; ++c) {
        EXPECT_NEAR(value("conductor.eta", c), n * (1.5 / 1.25), 1e-12);
        EXPECT_NEAR(value("conductor.k", c), k * (1.5 / 1.25), 1e-12);
    }
    EXPECT_DOUBLE_EQ(value("thickness"), 0.5);
    EXPECT_DOUBLE_EQ(value("albedo", 2), 0.7);
    EXPECT_DOUBLE_EQ(value("g"), -0.4);
    EXPECT_EQ(value("maxdepth"), 7);
    EXPECT_EQ(value("nsamples"), 4);
    // An absolute conductor index above water is divided by the exterior's.
    const StackDesc gold = parse_material_text(R"({"top": {"ior": 1.25}, "layers": [
        {"type": "dielectric"}, {"type": "medium", "ior": 1.5, "sigma_t": 0},
        {"type": "conductor", "eta": [0.5, 1, 2], "k": [2.5, 3, 5]}]})");
    const PbrtMaterial g = to_pbrt(gold);
    EXPECT_DOUBLE_EQ(g.find("conductor.eta")->values[2], 2 / 1.25);
    EXPECT_DOUBLE_EQ(g.find("conductor.k")->values[0], 2.5 / 1.25);
}

TEST(ExportPbrt, RefusesWhatPbrtCannotRepresentWithTheReason) {
    const std::string ex = std::string(STRATA_SOURCE_DIR) + "/examples/materials/";
    const std::pair<std::string, std::string> refused[] = {
        {ex + "car-paint.json", "3 interfaces and 2 slabs"},
        {ex + "coated-gold.json", "layers[1]: a chromatic sigma_t"},
        {ex + "translucent-sheet.json", "layers[2]: a dielectric base transmits"},
        {ex + "semi-infinite.json", "layers[1]: a semi-infinite slab"},
        {write_temp("beckmann", R"({"layers": [{"type": "dielectric", "roughness": 0.2, "distribution": "beckmann"},
            {"type": "medium", "sigma_t": 0}, {"type": "diffuse"}]})"),
         "layers[0]: Beckmann roughness"},
        {write_temp("separable", R"({"layers": [{"type": "dielectric"}, {"type": "medium", "sigma_t": 0},
            {"type": "conductor", "roughness": 0.2, "shadowing": "separable", "eta": 1.1, "k": 3}]})"),
         "layers[2]: separable shadowing"},
        {write_temp("multiple", R"({"layers": [{"type": "dielectric", "roughness": 0.3, "microsurface": "multiple"},
            {"type": "medium", "sigma_t": 0}, {"type": "diffuse"}]})"),
         "layers[0]: a multiple-scattering microsurface"},
        {write_temp("mirror", R"({"layers": [{"type": "dielectric"}, {"type": "medium", "sigma_t": 0},
            {"type": "conductor"}]})"),
         "layers[2]: a perfect mirror"},
        {write_temp("lone", R"({"layers": [{"type": "diffuse", "reflectance": 0.5}]})"), "1 interfaces and 0 slabs"},
    };
    for (const auto& [file, reason] : refused) {
        const CliOutput o = run_cli("export --pbrt '" + file + "' 2>&1");
        EXPECT_EQ(o.exit_code(), 1) << file << ": " << o.out;
        EXPECT_NE(o.out.find("cannot export to pbrt-v4: " + reason), std::string::npos) << file << ": " << o.out;
        EXPECT_EQ(o.out.find("Material \""), std::string::npos) << "nothing printed but the reason: " << o.out;
    }
}

TEST(ExportPbrt, UsageErrorsAndJson) {
    const std::string plastic = std::string(STRATA_SOURCE_DIR) + "/examples/materials/plastic.json";
    EXPECT_EQ(run_cli("export '" + plastic + "' 2>/dev/null").exit_code(), 2);  // no format
    EXPECT_EQ(run_cli("export --pbrt --maxdepth 0 '" + plastic + "' 2>/dev/null").exit_code(), 2);
    const CliOutput o = run_cli("export --pbrt --json --nsamples 3 '" + plastic + "'");
    ASSERT_EQ(o.exit_code(), 0) << o.out;
    const auto j = nlohmann::json::parse(o.out);
    EXPECT_EQ(j["format"], "pbrt-v4");
    EXPECT_EQ(j["type"], "coateddiffuse");
    EXPECT_EQ(parse_statement(j["statement"].get<std::string>()).params.at("integer nsamples"), std::vector<double>{3});
}

}  // namespace
}  // namespace strata::test
