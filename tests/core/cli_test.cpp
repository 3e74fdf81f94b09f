// The command line's machine-readable output: `strata eval --json` and
// `strata albedo --json` print exactly one JSON object with the documented
// keys, and their numbers are the library's (same seed, same samples).
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "strata/estimators.h"
#include "strata/material_io.h"
#include "support/cli_capture.h"
#include "support/stats.h"

using namespace strata;
using nlohmann::json;

namespace {

using Output = strata::test::CliOutput;
Output capture(const std::string& args) { return strata::test::run_cli(args); }

std::string example(const char* name) { return std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name; }

std::set<std::string> keys_of(const json& j) {
    std::set<std::string> k;
    for (const auto& [key, v] : j.items()) k.insert(key);
    return k;
}

Spectrum spectrum_of(const json& a) {
    EXPECT_TRUE(a.is_array() && a.size() == 3) << a.dump();
    Spectrum s;
    for (std::size_t c = 0; c < 3 && c < a.size(); ++c) s[c] = a[c].get<double>();
    return s;
}

// The whole of stdout is one JSON object on one line.
json single_object(const std::string& out) {
    EXPECT_FALSE(out.empty());
    EXPECT_EQ(out.back(), '\n');
    EXPECT_EQ(out.find('\n'), out.size() - 1) << "more than one line on stdout:\n" << out;
    json j;
    EXPECT_NO_THROW(j = json::parse(out)) << out;
    EXPECT_TRUE(j.is_object()) << out;
    return j;
}

}  // namespace

TEST(Cli, EvalJsonIsOneObjectWithTheLibraryValue) {
    const std::string file = example("rough-plastic.json");
    const Output o = capture("eval '" + file + "' --wi 30,0 --wo 45,120 --samples 20000 --seed 9 --json");
    ASSERT_EQ(o.status, 0) << o.out;
    const json j = single_object(o.out);
    EXPECT_EQ(keys_of(j), (std::set<std::string>{"value", "stderr", "samples", "seconds", "method"}));
    EXPECT_EQ(j["samples"].get<std::uint64_t>(), 20000u);
    EXPECT_GE(j["seconds"].get<double>(), 0.0);

    // The default method is auto: the library's choice for this material.
    const Stack stack(load_material(file));
    RunOptions opt = test::fixed_run(20000, 9);
    opt.method = choose_method(stack).method;
    EXPECT_EQ(j["method"], std::string(method_name(opt.method)));
    const Estimate e = estimate_eval(stack, direction_from_degrees(30, 0), direction_from_degrees(45, 120), opt);
    EXPECT_TRUE(test::close_relative(spectrum_of(j["value"]), e.mean, 1e-12));
    EXPECT_TRUE(test::close_relative(spectrum_of(j["stderr"]), e.stderr_, 1e-12));
    EXPECT_GT(e.mean.max(), 0);
}

TEST(Cli, ExplicitMethodsAreReportedAsGiven) {
    for (const char* m : {"uni", "bdpt", "bdpt-naive"}) {
        const Output o = capture("eval '" + example("car-paint.json") + "' --wi 30 --wo 45,180 --samples 64 --method " +
                                 m + " --json");
        ASSERT_EQ(o.status, 0) << o.out;
        EXPECT_EQ(single_object(o.out)["method"], m);
    }
}

TEST(Cli, AlbedoJsonIsOneObjectWithTheLibraryValues) {
    const std::string file = example("translucent-sheet.json");
    const Output o = capture("albedo '" + file + "' --theta 30 --samples 30000 --seed 4 --json");
    ASSERT_EQ(o.status, 0) << o.out;
    const json j = single_object(o.out);
    EXPECT_EQ(keys_of(j), (std::set<std::string>{"R", "T", "R_stderr", "T_stderr", "samples", "seconds"}));
    EXPECT_EQ(j["samples"].get<std::uint64_t>(), 30000u);

    const Stack stack(load_material(file));
    const AlbedoEstimate a = test::run_albedo(stack, direction_from_degrees(30, 0), 30000, 4);
    EXPECT_TRUE(test::close_relative(spectrum_of(j["R"]), a.R.mean, 1e-12));
    EXPECT_TRUE(test::close_relative(spectrum_of(j["T"]), a.T.mean, 1e-12));
    EXPECT_TRUE(test::close_relative(spectrum_of(j["R_stderr"]), a.R.stderr_, 1e-12));
    EXPECT_TRUE(test::close_relative(spectrum_of(j["T_stderr"]), a.T.stderr_, 1e-12));
    EXPECT_GT(a.T.mean.max(), 0);  // the sheet transmits
}

TEST(Cli, HumanReadableOutputIsNotJson) {
    const Output o = capture("eval '" + example("plastic.json") + "' --wi 10 --wo 20 --samples 1000");
    ASSERT_EQ(o.status, 0);
    EXPECT_NE(o.out.find("f"), std::string::npos);
    EXPECT_FALSE(json::accept(o.out));
    EXPECT_NE(o.out.find("(auto)"), std::string::npos) << "an automatic choice says so";
    const Output explicit_uni = capture("eval '" + example("plastic.json") + "' --wi 10 --wo 20 --samples 100 --method uni");
    ASSERT_EQ(explicit_uni.status, 0);
    EXPECT_EQ(explicit_uni.out.find("(auto)"), std::string::npos);
}

TEST(Cli, BadArgumentsFailWithoutStdout) {
    for (const char* args : {"eval EXAMPLE --wi abc --wo 0", "eval EXAMPLE --wi 0 --wo 200", "eval EXAMPLE --wi 0",
                             "albedo EXAMPLE --theta 30 --samples 0", "eval EXAMPLE --wi 0 --wo 0 --method magic"}) {
        std::string a = args;
        a.replace(a.find("EXAMPLE"), 7, "'" + example("plastic.json") + "'");
        const Output o = capture(a + " 2>/dev/null");
        EXPECT_NE(o.status, 0) << a;
        EXPECT_EQ(o.out, "") << a;
    }
}

// A zero that is the answer (a purely specular material) is said to be one;
// a material that scatters gets no such note.
TEST(Cli, PurelySpecularMaterialsSayWhyFIsZero) {
    const std::string path = testing::TempDir() + "strata_specular_sheet.json";
    {
        std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "w"), std::fclose);
        ASSERT_TRUE(f);
        std::fputs(R"({"layers": [{"type": "dielectric"}, {"type": "medium", "ior": 1.5, "thickness": 1},
                     {"type": "dielectric"}]})", f.get());
    }
    const Output o = capture("eval '" + path + "' --wi 30 --wo 150 --samples 100");
    ASSERT_EQ(o.status, 0);
    EXPECT_NE(o.out.find("f       = 0 0 0"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("specular"), std::string::npos) << o.out;
    const Output p = capture("eval '" + example("plastic.json") + "' --wi 10 --wo 20 --samples 100 --method uni");
    EXPECT_EQ(p.out.find("specular"), std::string::npos) << p.out;
    std::remove(path.c_str());
}

// A near-specular material (a glossy interlayer between a smooth coat and a
// mirror, where uni once came out 4% low): every method answers, without a
// warning, and uni and bdpt agree within their errors.
TEST(Cli, UniAndBdptAgreeOnANearSpecularMaterial) {
    const std::string file = ::testing::TempDir() + "strata-near-specular.json";
    {
        std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(file.c_str(), "w"), std::fclose);
        ASSERT_TRUE(f);
        std::fputs(R"({"layers": [{"type": "dielectric", "roughness": 0},
            {"type": "medium", "ior": 1.5, "thickness": 0.5},
            {"type": "dielectric", "roughness": 0.02},
            {"type": "medium", "ior": 1.8, "thickness": 0.5},
            {"type": "conductor", "eta": [0.2, 0.92, 1.1], "k": [3.9, 2.45, 2.14]}]})",
                   f.get());
    }
    const std::string eval = "eval '" + file + "' --wi 60 --wo 20,180 --samples 65536 --seed 5 --json";
    nlohmann::json values[2];
    int i = 0;
    for (const char* method : {"uni", "bdpt"}) {
        const Output out = capture(eval + " --method " + method + " 2>&1");
        ASSERT_EQ(out.status, 0) << out.out;
        EXPECT_EQ(out.out.find("warning"), std::string::npos) << out.out;
        values[i++] = single_object(out.out);
    }
    for (std::size_t c = 0; c < 3; ++c) {
        const double u = values[0]["value"][c], su = values[0]["stderr"][c];
        const double b = values[1]["value"][c], sb = values[1]["stderr"][c];
        EXPECT_LT(std::abs(u - b), 4.0 * std::hypot(su, sb) + 1e-12 * b) << "channel " << c;
    }
    std::remove(file.c_str());
}
