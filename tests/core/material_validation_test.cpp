// Every class of bad material input is an error naming the key path and what
// was expected: through the library (parse_material) and through the CLI
// (non-zero exit, message on stderr, nothing on stdout).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "strata/material_io.h"

using namespace strata;
using nlohmann::json;

namespace {

json valid_material() {
    return {{"name", "valid"},
            {"top", {{"ior", 1.0}}},
            {"bottom", {{"ior", 1.0}}},
            {"layers",
             {{{"type", "dielectric"}, {"roughness", 0.1}},
              {{"type", "medium"}, {"ior", 1.5}, {"thickness", 1.0}, {"sigma_t", 0.5}, {"albedo", 0.9}, {"g", 0.2}},
              {{"type", "conductor"}, {"eta", {0.2, 0.92, 1.1}}, {"k", {3.9, 2.45, 2.14}}, {"roughness", {0.3, 0.2}}}}}};
}

struct BadCase {
    const char* what;
    std::function<void(json&)> edit;
    std::string path;      ///< the message must start with "path:"
    std::string expected;  ///< and contain this
    bool representable_as_text = true;  ///< NaN has no JSON spelling
};

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<BadCase> bad_cases() {
    return {
        {"unknown top-level key", [](json& j) { j["colour"] = 1; }, "colour", "unknown key"},
        {"unknown layer key", [](json& j) { j["layers"][1]["thicknes"] = 1; }, "layers[1].thicknes", "unknown key"},
        {"unknown exterior key", [](json& j) { j["top"]["eta"] = 1.2; }, "top.eta", "unknown key"},
        {"wrong type: thickness string", [](json& j) { j["layers"][1]["thickness"] = "thick"; }, "layers[1].thickness",
         "expected a number >= 0"},
        {"wrong type: name", [](json& j) { j["name"] = 3; }, "name", "expected a string"},
        {"wrong type: top", [](json& j) { j["top"] = 1.0; }, "top", "expected an object"},
        {"wrong type: layer", [](json& j) { j["layers"][1] = "medium"; }, "layers[1]", "expected an object"},
        {"wrong type: albedo boolean", [](json& j) { j["layers"][1]["albedo"] = true; }, "layers[1].albedo",
         "expected a number in [0, 1]"},
        {"unknown layer type", [](json& j) { j["layers"][0]["type"] = "plastic"; }, "layers[0].type", "expected \"dielectric\""},
        {"unknown distribution", [](json& j) { j["layers"][0]["distribution"] = "phong"; }, "layers[0].distribution",
         "expected \"ggx\" or \"beckmann\""},
        {"unknown shadowing", [](json& j) { j["layers"][0]["shadowing"] = "smith"; }, "layers[0].shadowing",
         "expected \"height-correlated\" or \"separable\""},
        {"unknown microsurface", [](json& j) { j["layers"][0]["microsurface"] = "double"; }, "layers[0].microsurface",
         "expected \"single\" or \"multiple\""},
        {"microsurface not a string", [](json& j) { j["layers"][0]["microsurface"] = 2; }, "layers[0].microsurface",
         "expected \"single\" or \"multiple\""},
        {"multiple with separable shadowing",
         [](json& j) {
             j["layers"][0]["microsurface"] = "multiple";
             j["layers"][0]["shadowing"] = "separable";
         },
         "layers[0].microsurface", "needs \"shadowing\": \"height-correlated\""},
        {"microsurface on a medium", [](json& j) { j["layers"][1]["microsurface"] = "multiple"; }, "layers[1].microsurface",
         "unknown key"},
        {"negative thickness", [](json& j) { j["layers"][1]["thickness"] = -1.0; }, "layers[1].thickness",
         "expected a number >= 0"},
        {"g = 1", [](json& j) { j["layers"][1]["g"] = 1.0; }, "layers[1].g", "expected a number in (-1, 1)"},
        {"g = -1.5", [](json& j) { j["layers"][1]["g"] = -1.5; }, "layers[1].g", "expected a number in (-1, 1)"},
        {"albedo > 1", [](json& j) { j["layers"][1]["albedo"] = 1.2; }, "layers[1].albedo", "expected a number in [0, 1]"},
        {"albedo channel > 1", [](json& j) { j["layers"][1]["albedo"] = {0.5, 1.2, 0.3}; }, "layers[1].albedo[1]",
         "expected a number in [0, 1]"},
        {"albedo of two channels", [](json& j) { j["layers"][1]["albedo"] = {0.5, 0.3}; }, "layers[1].albedo",
         "array of 3"},
        {"negative sigma_t", [](json& j) { j["layers"][1]["sigma_t"] = -0.5; }, "layers[1].sigma_t", "expected a number >= 0"},
        {"zero ior", [](json& j) { j["layers"][1]["ior"] = 0.0; }, "layers[1].ior", "expected a number > 0"},
        {"negative roughness", [](json& j) { j["layers"][0]["roughness"] = -0.1; }, "layers[0].roughness",
         "expected a number >= 0"},
        {"NaN sigma_t", [](json& j) { j["layers"][1]["sigma_t"] = kNaN; }, "layers[1].sigma_t", "expected", false},
        {"NaN thickness", [](json& j) { j["layers"][1]["thickness"] = kNaN; }, "layers[1].thickness", "expected", false},
        {"NaN ior", [](json& j) { j["top"]["ior"] = kNaN; }, "top.ior", "expected a number > 0", false},
        {"NaN g", [](json& j) { j["layers"][1]["g"] = kNaN; }, "layers[1].g", "expected", false},
        {"NaN roughness channel", [](json& j) { j["layers"][2]["roughness"] = {0.3, kNaN}; }, "layers[2].roughness[1]",
         "expected", false},
        // (Two interfaces in a row are the shorthand for a zero-thickness slab between them.)
        {"two media in a row", [](json& j) { j["layers"][2] = {{"type", "medium"}}; }, "layers[2]",
         "expected an interface"},
        {"unknown metal", [](json& j) { j["layers"][2] = {{"type", "conductor"}, {"metal", "unobtainium"}}; },
         "layers[2].metal", "unknown metal \"unobtainium\" (expected one of: aluminium, brass"},
        {"metal with eta", [](json& j) { j["layers"][2]["metal"] = "gold"; }, "layers[2].metal", "not both"},
        {"edge tint with eta", [](json& j) { j["layers"][2]["edge_tint"] = 0.5; }, "layers[2].edge_tint",
         "applies to a conductor given by \"reflectance\""},
        {"bad hex digit", [](json& j) { j["layers"][1]["albedo"] = "#12345g"; }, "layers[1].albedo", "bad digit 'g'"},
        {"short hex colour", [](json& j) { j["layers"][1]["albedo"] = "#123"; }, "layers[1].albedo", "6 hex digits"},
        {"sRGB channel > 1", [](json& j) { j["layers"][1]["albedo"] = {{"srgb", {0.5, 1.2, 0.3}}}; },
         "layers[1].albedo.srgb[1]", "expected an sRGB-encoded value in [0, 1]"},
        {"coat ior conflicts with the slab's", [](json& j) { j["layers"][0]["ior"] = 1.3; }, "layers[0].ior",
         "conflicts with layers[1].ior"},
        {"medium first", [](json& j) { j["layers"] = {{{"type", "medium"}}, {{"type", "diffuse"}}}; }, "layers[0]",
         "expected an interface"},
        {"ends with a medium", [](json& j) { j["layers"].erase(2); }, "layers[1]", "must end with an interface"},
        {"opaque interface not last",
         [](json& j) { j["layers"][0] = {{"type", "diffuse"}, {"reflectance", 0.5}}; }, "layers[0]",
         "must be the last layer"},
        {"empty stack", [](json& j) { j["layers"] = json::array(); }, "layers", "non-empty array"},
        {"missing layers", [](json& j) { j.erase("layers"); }, "layers", "missing"},
        {"semi-infinite medium not last",
         [](json& j) {
             j["layers"] = {{{"type", "dielectric"}},
                            {{"type", "medium"}, {"thickness", "inf"}},
                            {{"type", "dielectric"}},
                            {{"type", "medium"}},
                            {{"type", "dielectric"}}};
         },
         "layers[1].thickness", "only allowed for the last medium"},
        {"roughness \"high\"", [](json& j) { j["layers"][2]["roughness"] = "high"; }, "layers[2].roughness",
         "expected a number >= 0 or [x, y], got \"high\""},
    };
}

std::string message_of_parse(const json& j) {
    try {
        parse_material(j);
    } catch (const MaterialError& e) {
        return e.what();
    }
    return "<no error>";
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

struct CliRun {
    int status;
    std::string out, err;
};
std::string slurp(const std::string& path) {
    std::ifstream in(path);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
CliRun run_cli(const std::string& args, const std::string& tag) {
    const auto dir = std::filesystem::temp_directory_path();
    const std::string out = (dir / ("strata_validation_" + tag + ".out")).string();
    const std::string err = (dir / ("strata_validation_" + tag + ".err")).string();
    const std::string cmd = std::string("'") + STRATA_BINARY + "' " + args + " >'" + out + "' 2>'" + err + "'";
    const int rc = std::system(cmd.c_str());
    CliRun r{rc, slurp(out), slurp(err)};
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
}

}  // namespace

TEST(MaterialValidation, TheValidBaseMaterialParses) {
    EXPECT_EQ(message_of_parse(valid_material()), "<no error>");
}

TEST(MaterialValidation, RoughnessHighHasTheDocumentedExactMessage) {
    json j = valid_material();
    j["layers"][2]["roughness"] = "high";
    EXPECT_EQ(message_of_parse(j), R"(layers[2].roughness: expected a number >= 0 or [x, y], got "high")");
}

TEST(MaterialValidation, EveryBadInputNamesItsKeyPath) {
    for (const BadCase& c : bad_cases()) {
        json j = valid_material();
        c.edit(j);
        const std::string msg = message_of_parse(j);
        EXPECT_TRUE(starts_with(msg, c.path + ": ")) << c.what << ": message \"" << msg << "\" should start with \""
                                                     << c.path << ": \"";
        EXPECT_NE(msg.find(c.expected), std::string::npos) << c.what << ": message \"" << msg << "\" lacks \""
                                                           << c.expected << "\"";
    }
}

TEST(MaterialValidation, TextParsingReportsSyntaxErrorsWithTheSource) {
    for (const char* text : {"{\"layers\": [", "{\"layers\": [{\"type\": \"diffuse\", \"reflectance\": NaN}]}", "", "   "}) {
        try {
            parse_material_text(text, "mat.json");
            ADD_FAILURE() << "accepted: " << text;
        } catch (const MaterialError& e) {
            EXPECT_TRUE(starts_with(e.what(), "mat.json: ")) << e.what();
        }
    }
}

TEST(MaterialValidation, CliRejectsEveryTextualBadInput) {
    const auto dir = std::filesystem::temp_directory_path();
    int index = 0;
    for (const BadCase& c : bad_cases()) {
        if (!c.representable_as_text) continue;
        json j = valid_material();
        c.edit(j);
        const std::string file = (dir / ("strata_bad_material_" + std::to_string(index++) + ".json")).string();
        std::ofstream(file) << j.dump(2);
        for (const std::string& cmd : {std::string("eval '") + file + "' --wi 30 --wo 40 --samples 64",
                                       std::string("albedo '") + file + "' --theta 30 --samples 64 --json"}) {
            const CliRun r = run_cli(cmd, std::to_string(index));
            EXPECT_NE(r.status, 0) << c.what << ": " << cmd;
            EXPECT_EQ(r.out, "") << c.what << ": stdout must stay empty";
            EXPECT_NE(r.err.find(c.path + ": "), std::string::npos) << c.what << ": stderr \"" << r.err << "\"";
            EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.what << ": stderr \"" << r.err << "\"";
        }
        std::filesystem::remove(file);
    }
}

TEST(MaterialValidation, CliRejectsMissingFilesAndNonJson) {
    const auto dir = std::filesystem::temp_directory_path();
    const std::string missing = (dir / "strata_no_such_material.json").string();
    CliRun r = run_cli("eval '" + missing + "' --wi 0 --wo 0", "missing");
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;

    const std::string garbage = (dir / "strata_garbage_material.json").string();
    std::ofstream(garbage) << "{\"layers\": [ {\"type\": \"diffuse\", }";
    r = run_cli("albedo '" + garbage + "' --theta 10", "garbage");
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find(garbage), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
    std::filesystem::remove(garbage);
}
