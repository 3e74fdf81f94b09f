// Authoring an artist can predict (docs/material-format.md): named metals,
// edge-tint conductors (Gulbrandsen 2014), sRGB colours, the shorthand and
// `strata normalize`.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "strata/estimators.h"
#include "strata/fresnel.h"
#include "strata/material_io.h"
#include "strata/stack.h"
#include "support/stats.h"

using namespace strata;
using nlohmann::json;

namespace {

// Normal-incidence Fresnel reflectance of n + i k against n = 1, written
// here rather than taken from the library.
double normal_reflectance(double n, double k) { return ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k); }

InterfaceDesc conductor_of(const json& layer) {
    return parse_material(json{{"layers", json::array({layer})}}).interfaces.at(0);
}

std::string message_of(const json& j) {
    try {
        parse_material(j);
    } catch (const MaterialError& e) {
        return e.what();
    }
    return "<no error>";
}

// The integrated RGB reflectance of each metal's measured spectrum, as
// scripts/metals.py wrote it beside the table (independently of its fit).
std::map<std::string, Spectrum> published_reflectance() {
    std::ifstream in(std::string(STRATA_SOURCE_DIR) + "/tests/data/metals_reflectance.txt");
    std::map<std::string, Spectrum> out;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ss(line);
        std::string name;
        Spectrum r;
        ss >> name >> r[0] >> r[1] >> r[2];
        out[name] = r;
    }
    return out;
}

}  // namespace

// --- Named metals ---------------------------------------------------------

TEST(NamedMetals, NormalIncidenceReflectanceMatchesTheMeasuredSpectraWithinOnePercent) {
    const auto published = published_reflectance();
    ASSERT_EQ(published.size(), 10u);
    for (const char* name : {"gold", "copper", "silver", "aluminium", "brass", "chromium", "titanium", "iron",
                             "platinum", "nickel"}) {
        ASSERT_TRUE(published.count(name)) << name;
        const InterfaceDesc d = conductor_of({{"type", "conductor"}, {"metal", name}});
        EXPECT_FALSE(d.conductor_from_reflectance);
        for (std::size_t c = 0; c < 3; ++c) {
            const double r = normal_reflectance(d.eta[c], d.k[c]);
            EXPECT_NEAR(r, published.at(name)[c], 0.01 * published.at(name)[c]) << name << " channel " << c;
        }
    }
    // The American spelling is the same metal.
    EXPECT_EQ(conductor_of({{"type", "conductor"}, {"metal", "aluminum"}}),
              conductor_of({{"type", "conductor"}, {"metal", "aluminium"}}));
}

TEST(NamedMetals, SpotChecksAgainstPublishedRgbReflectance) {
    // Linear-RGB normal-incidence reflectance (F0) of metals in Akenine-Moller
    // et al., Real-Time Rendering, 4th ed. (2018), Table 9.2 (Hoffman's values
    // from measured spectra). Brass and chromium agree to round-off (the same
    // data sets, Querry's Cu70Zn30 and Johnson and Christy 1974); aluminium
    // (here Rakic 1995) and copper (here Johnson and Christy 1972) come from
    // other measurements, hence the looser tolerances.
    struct Spot {
        const char* name;
        Spectrum f0;
        double tol;
    };
    for (const Spot& s : {Spot{"brass", {0.910, 0.778, 0.423}, 0.005}, Spot{"chromium", {0.549, 0.556, 0.554}, 0.005},
                          Spot{"aluminium", {0.913, 0.922, 0.924}, 0.01}, Spot{"copper", {0.955, 0.638, 0.538}, 0.03}}) {
        const InterfaceDesc d = conductor_of({{"type", "conductor"}, {"metal", s.name}});
        for (std::size_t c = 0; c < 3; ++c)
            EXPECT_NEAR(normal_reflectance(d.eta[c], d.k[c]), s.f0[c], s.tol) << s.name << " channel " << c;
    }
}

TEST(NamedMetals, UnknownNamesAndConflictsAreErrorsAtTheKeyPath) {
    const auto layers = [](const json& conductor) {
        return json{{"layers", {{{"type", "dielectric"}}, {{"type", "medium"}}, conductor}}};
    };
    std::string msg = message_of(layers({{"type", "conductor"}, {"metal", "unobtainium"}}));
    EXPECT_EQ(msg.rfind("layers[2].metal: unknown metal \"unobtainium\" (expected one of: aluminium, brass, chromium, "
                        "copper, gold, iron, nickel, platinum, silver, titanium)",
                        0),
              0u)
        << msg;
    msg = message_of(layers({{"type", "conductor"}, {"metal", 3}}));
    EXPECT_EQ(msg.rfind("layers[2].metal: expected a metal name", 0), 0u) << msg;
    for (const char* other : {"eta", "k", "reflectance", "edge_tint"}) {
        msg = message_of(layers({{"type", "conductor"}, {"metal", "gold"}, {other, 0.5}}));
        EXPECT_EQ(msg.rfind("layers[2].metal: give either \"metal\" or \"" + std::string(other) + "\", not both", 0), 0u)
            << msg;
    }
}

// --- Edge-tint conductors (Gulbrandsen 2014) -------------------------------

TEST(EdgeTint, ArtistParametersRoundTripAndGiveTheReflectanceExactly) {
    for (double r = 0.0; r < 0.999; r += 0.037) {
        for (double g = 0.0; g <= 1.0; g += 0.0625) {
            const ComplexIor n = conductor_ior_from_artist(r, g);
            ASSERT_TRUE(std::isfinite(n.eta) && n.eta > 0 && n.k >= 0) << r << " " << g;
            // The normal-incidence reflectance is r (to round-off).
            EXPECT_NEAR(normal_reflectance(n.eta, n.k), r, 1e-12) << r << " " << g;
            const ArtistConductor back = artist_from_conductor_ior(n.eta, n.k);
            EXPECT_NEAR(back.reflectance, r, 1e-12);
            if (r > 0.01) EXPECT_NEAR(back.edge_tint, g, 1e-7) << r << " " << g;  // at r = 0 every g is eta 1, k 0
        }
    }
    // n, k -> (r, g) -> n, k for every named metal's channels (measured metals
    // lie in Gulbrandsen's range, g in [0, 1]).
    for (const char* name : {"gold", "copper", "silver", "aluminium", "brass", "chromium", "titanium", "iron",
                             "platinum", "nickel"}) {
        const InterfaceDesc d = conductor_of({{"type", "conductor"}, {"metal", name}});
        for (std::size_t c = 0; c < 3; ++c) {
            const ArtistConductor a = artist_from_conductor_ior(d.eta[c], d.k[c]);
            EXPECT_GE(a.edge_tint, 0.0) << name;
            EXPECT_LE(a.edge_tint, 1.0) << name;
            const ComplexIor n = conductor_ior_from_artist(a.reflectance, a.edge_tint);
            EXPECT_NEAR(n.eta, d.eta[c], 1e-9 * (1 + d.eta[c])) << name << " channel " << c;
            EXPECT_NEAR(n.k, d.k[c], 1e-9 * (1 + d.k[c])) << name << " channel " << c;
        }
    }
}

TEST(EdgeTint, ReflectanceOneIsAPerfectMirrorForEveryTint) {
    for (double g : {0.0, 0.3, 1.0}) {
        const ComplexIor n = conductor_ior_from_artist(1.0, g);
        EXPECT_EQ(n.eta, std::numeric_limits<double>::infinity());
        EXPECT_EQ(n.k, 0.0);
        const Stack stack(parse_material(
            json{{"layers", {{{"type", "conductor"}, {"reflectance", 1}, {"edge_tint", g}, {"roughness", 0.3}}}}}));
        for (double cos_i : {1.0, 0.5, 0.01}) EXPECT_EQ(fresnel_conductor(cos_i, n.eta, n.k), 1.0);
        // A smooth one reflects everything: every walk leaves with weight exactly 1.
        const Stack smooth(parse_material(json{{"layers", {{{"type", "conductor"}, {"reflectance", 1}, {"edge_tint", g}}}}}));
        const AlbedoEstimate a = test::run_albedo(smooth, direction_from_degrees(30, 0), 256, 3);
        EXPECT_EQ(a.R.mean, Spectrum(1.0));
        EXPECT_EQ(stack.num_interfaces(), 1);
    }
}

TEST(EdgeTint, KeysDefaultsAndCanonicalForm) {
    const InterfaceDesc plain = conductor_of({{"type", "conductor"}, {"reflectance", 0.8}});
    EXPECT_TRUE(plain.conductor_from_reflectance);
    EXPECT_EQ(plain.edge_tint, Spectrum(1.0));  // the documented default
    const InterfaceDesc tinted = conductor_of({{"type", "conductor"}, {"reflectance", 0.8}, {"edge_tint", {0.2, 0.5, 0.9}}});
    EXPECT_EQ(tinted.edge_tint, (Spectrum{0.2, 0.5, 0.9}));
    const json out = material_to_json(parse_material(
        json{{"layers", {{{"type", "conductor"}, {"reflectance", 0.8}, {"edge_tint", {0.2, 0.5, 0.9}}}}}}));
    EXPECT_EQ(out["layers"][0]["edge_tint"], json({0.2, 0.5, 0.9}));
    std::string msg = message_of(json{{"layers", {{{"type", "conductor"}, {"eta", 0.2}, {"edge_tint", 0.5}}}}});
    EXPECT_EQ(msg.rfind("layers[0].edge_tint: applies to a conductor given by \"reflectance\"", 0), 0u) << msg;
    msg = message_of(json{{"layers", {{{"type", "conductor"}, {"reflectance", 0.8}, {"edge_tint", 1.5}}}}});
    EXPECT_EQ(msg.rfind("layers[0].edge_tint: expected a number in [0, 1]", 0), 0u) << msg;
}

// --- Colours --------------------------------------------------------------

TEST(Colours, HexAndSrgbDecodeExactly) {
    // Hand-computed: c = byte / 255, linear = ((c + 0.055) / 1.055)^2.4, or c / 12.92 for c <= 0.04045.
    const Spectrum hex = parse_material(json{{"layers", {{{"type", "diffuse"}, {"reflectance", "#b87333"}}}}})
                             .interfaces[0]
                             .reflectance;
    EXPECT_NEAR(hex[0], 0.4793201831008268, 1e-15);    // 0xb8 = 184
    EXPECT_NEAR(hex[1], 0.1714411007328226, 1e-15);    // 0x73 = 115
    EXPECT_NEAR(hex[2], 0.033104766570885055, 1e-15);  // 0x33 = 51
    const Spectrum upper = parse_material(json{{"layers", {{{"type", "diffuse"}, {"reflectance", "#B87333"}}}}})
                               .interfaces[0]
                               .reflectance;
    EXPECT_EQ(upper, hex);
    const Spectrum low = parse_material(json{{"layers", {{{"type", "diffuse"}, {"reflectance", "#0a00ff"}}}}})
                             .interfaces[0]
                             .reflectance;
    EXPECT_NEAR(low[0], 0.003035269835488375, 1e-15);  // 10 / 255 / 12.92, the linear segment
    EXPECT_EQ(low[1], 0.0);
    EXPECT_EQ(low[2], 1.0);
    const Spectrum srgb =
        parse_material(json{{"layers", {{{"type", "diffuse"}, {"reflectance", {{"srgb", {0.72, 0.45, 0.2}}}}}}}})
            .interfaces[0]
            .reflectance;
    EXPECT_NEAR(srgb[0], 0.47699978456654196, 1e-15);
    EXPECT_NEAR(srgb[1], 0.17064493581555268, 1e-15);
    EXPECT_NEAR(srgb[2], 0.033104766570885055, 1e-15);
    const Spectrum grey =
        parse_material(json{{"layers", {{{"type", "diffuse"}, {"reflectance", {{"srgb", 0.72}}}}}}}).interfaces[0].reflectance;
    EXPECT_EQ(grey, Spectrum(srgb[0]));
    // Any RGB parameter: a medium's albedo, a conductor's reflectance; written back linear.
    const StackDesc d = parse_material(json{{"layers",
                                             {{{"type", "dielectric"}},
                                              {{"type", "medium"}, {"sigma_t", 1}, {"albedo", "#b87333"}},
                                              {{"type", "conductor"}, {"reflectance", {{"srgb", {0.72, 0.45, 0.2}}}}}}}});
    EXPECT_EQ(d.slabs[0].albedo, hex);
    EXPECT_EQ(d.interfaces[1].reflectance, srgb);
    EXPECT_EQ(material_to_json(d)["layers"][1]["albedo"][0].get<double>(), hex[0]);
}

TEST(Colours, BadColoursNameTheKeyPath) {
    const auto with_albedo = [](const json& a) {
        return json{{"layers", {{{"type", "dielectric"}}, {{"type", "medium"}, {"albedo", a}}, {{"type", "dielectric"}}}}};
    };
    struct Bad {
        json value;
        std::string prefix;
    };
    for (const Bad& b : {Bad{"#12345g", "layers[1].albedo: expected a colour \"#rrggbb\" of hex digits"},
                         Bad{"#1234", "layers[1].albedo: expected a colour \"#rrggbb\" (6 hex digits"},
                         Bad{"#1234567", "layers[1].albedo: expected a colour \"#rrggbb\" (6 hex digits"},
                         Bad{"red", "layers[1].albedo: expected a number in [0, 1] or an array of 3 such numbers, or a colour"},
                         Bad{{{"srgb", {0.5, 1.2, 0.0}}}, "layers[1].albedo.srgb[1]: expected an sRGB-encoded value in [0, 1]"},
                         Bad{{{"srgb", -0.1}}, "layers[1].albedo.srgb: expected an sRGB-encoded value in [0, 1]"},
                         Bad{{{"srgb", {0.5, 0.2}}}, "layers[1].albedo.srgb: expected an sRGB-encoded value"},
                         Bad{{{"srgb", 0.5}, {"gamma", 2}}, "layers[1].albedo.gamma: unknown key"}}) {
        const std::string msg = message_of(with_albedo(b.value));
        EXPECT_EQ(msg.rfind(b.prefix, 0), 0u) << b.value << ": " << msg;
    }
    // The parameter's own range applies to the decoded value: eta > 0.
    const std::string msg = message_of(json{{"layers", {{{"type", "conductor"}, {"eta", "#000000"}}}}});
    EXPECT_EQ(msg.rfind("layers[0].eta: expected a number > 0; the colour \"#000000\" is 0", 0), 0u) << msg;
}

// --- Shorthand ------------------------------------------------------------

TEST(Shorthand, ACoatDirectlyOverABaseGetsAZeroThicknessClearSlab) {
    const StackDesc shorthand = parse_material(json::parse(R"({"layers": [
        {"type": "dielectric", "roughness": 0.1}, {"type": "diffuse", "reflectance": 0.6}]})"));
    const StackDesc canonical = parse_material(json::parse(R"({"top": {"ior": 1.0}, "bottom": {"ior": 1.0}, "layers": [
        {"type": "dielectric", "roughness": 0.1},
        {"type": "medium", "ior": 1.5, "thickness": 0, "sigma_t": 0, "albedo": 1, "g": 0},
        {"type": "diffuse", "reflectance": 0.6}]})"));
    EXPECT_EQ(shorthand, canonical);
    // Anywhere in a stack, and with the coat's "ior".
    const StackDesc s2 = parse_material(json::parse(R"({"layers": [
        {"type": "dielectric", "ior": 1.3}, {"type": "dielectric", "ior": 1.6},
        {"type": "medium", "thickness": 2, "sigma_t": 1}, {"type": "conductor", "reflectance": 0.9}]})"));
    const StackDesc c2 = parse_material(json::parse(R"({"layers": [
        {"type": "dielectric"}, {"type": "medium", "ior": 1.3, "thickness": 0},
        {"type": "dielectric"}, {"type": "medium", "ior": 1.6, "thickness": 2, "sigma_t": 1},
        {"type": "conductor", "reflectance": 0.9, "edge_tint": 1}]})"));
    EXPECT_EQ(s2, c2);
    EXPECT_EQ(material_to_json(s2), material_to_json(c2));
}

TEST(Shorthand, ADielectricsIorIsTheMediumBelowIt) {
    const StackDesc shorthand = parse_material(json::parse(R"({"layers": [
        {"type": "dielectric", "ior": 1.7}, {"type": "medium", "thickness": 0.5, "sigma_t": 2, "albedo": 0.5},
        {"type": "diffuse"}]})"));
    const StackDesc canonical = parse_material(json::parse(R"({"layers": [
        {"type": "dielectric"}, {"type": "medium", "ior": 1.7, "thickness": 0.5, "sigma_t": 2, "albedo": 0.5},
        {"type": "diffuse"}]})"));
    EXPECT_EQ(shorthand, canonical);
    // The same value on both is no conflict.
    EXPECT_EQ(parse_material(json::parse(R"({"layers": [{"type": "dielectric", "ior": 1.7},
        {"type": "medium", "ior": 1.7, "thickness": 0.5, "sigma_t": 2, "albedo": 0.5}, {"type": "diffuse"}]})")),
              canonical);
    // On the last interface: the bottom exterior.
    const StackDesc glass = parse_material(json::parse(R"({"layers": [{"type": "dielectric", "ior": 1.5}]})"));
    EXPECT_EQ(glass, parse_material(json::parse(R"({"bottom": {"ior": 1.5}, "layers": [{"type": "dielectric"}]})")));
    // Conflicts are errors at the dielectric's key.
    std::string msg = message_of(json::parse(R"({"layers": [{"type": "dielectric", "ior": 1.7},
        {"type": "medium", "ior": 1.4}, {"type": "diffuse"}]})"));
    EXPECT_EQ(msg.rfind("layers[0].ior: 1.7 conflicts with layers[1].ior = 1.4", 0), 0u) << msg;
    msg = message_of(json::parse(R"({"bottom": {"ior": 1.33}, "layers": [{"type": "dielectric", "ior": 1.5}]})"));
    EXPECT_EQ(msg.rfind("layers[0].ior: 1.5 conflicts with bottom.ior = 1.33", 0), 0u) << msg;
    msg = message_of(json::parse(R"({"layers": [{"type": "dielectric", "ior": -1}, {"type": "diffuse"}]})"));
    EXPECT_EQ(msg.rfind("layers[0].ior: expected a number > 0", 0), 0u) << msg;
}

// --- strata normalize -----------------------------------------------------

namespace {
std::string run_cli(const std::string& args, int& status) {
    const auto out = std::filesystem::temp_directory_path() / "strata_normalize_test.out";
    const std::string cmd = std::string("'") + STRATA_BINARY + "' " + args + " >'" + out.string() + "' 2>/dev/null";
    status = std::system(cmd.c_str());
    std::ifstream in(out);
    std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    std::filesystem::remove(out);
    return text;
}
}  // namespace

TEST(Normalize, PrintsTheCanonicalFormWhichLoadsToTheSameStack) {
    const auto file = std::filesystem::temp_directory_path() / "strata_normalize_in.json";
    std::ofstream(file) << R"({"name": "artist", "layers": [
        {"type": "dielectric", "ior": 1.45, "roughness": 0.05},
        {"type": "conductor", "metal": "copper", "roughness": 0.2}]})";
    const StackDesc original = load_material(file.string());
    int status = 0;
    const std::string text = run_cli("normalize '" + file.string() + "'", status);
    ASSERT_EQ(status, 0) << text;
    const json canonical = json::parse(text);
    EXPECT_EQ(canonical, material_to_json(original));
    EXPECT_EQ(parse_material(canonical), original);
    EXPECT_EQ(canonical["layers"].size(), 3u);
    EXPECT_EQ(canonical["layers"][1]["thickness"], 0.0);
    EXPECT_EQ(canonical["layers"][1]["ior"], 1.45);
    const std::string one_line = run_cli("normalize '" + file.string() + "' --json", status);
    ASSERT_EQ(status, 0);
    EXPECT_EQ(json::parse(one_line)["material"], canonical);
    // A solved target albedo: its residual in --json; the canonical form holds the solved value.
    std::ofstream(file) << R"({"layers": [{"type": "dielectric", "roughness": 0.3}, {"type": "diffuse", "target_albedo": 0.4}]})";
    const json solved = json::parse(run_cli("normalize '" + file.string() + "' --json", status));
    ASSERT_EQ(status, 0);
    ASSERT_TRUE(solved.contains("target_albedo_residual")) << solved;
    ASSERT_TRUE(solved.contains("target_albedo_stderr")) << solved;
    EXPECT_LT(std::abs(solved["target_albedo_residual"][0].get<double>()), 0.01);
    EXPECT_FALSE(solved["material"]["layers"][2].contains("target_albedo"));
    EXPECT_EQ(parse_material(solved["material"]), load_material(file.string()));
    // A bad material is exit 1, a usage error 2.
    std::ofstream(file) << R"({"layers": [{"type": "conductor", "metal": "mithril"}]})";
    run_cli("normalize '" + file.string() + "'", status);
    EXPECT_EQ(WEXITSTATUS(status), 1);
    run_cli("normalize", status);
    EXPECT_EQ(WEXITSTATUS(status), 2);
    std::filesystem::remove(file);
}

// --- Target albedo --------------------------------------------------------

TEST(TargetAlbedo, TheSolvedStackHitsTheTarget) {
    const Spectrum target{0.2, 0.35, 0.5};
    const json base = json::parse(R"({"layers": [
        {"type": "dielectric", "roughness": 0.2},
        {"type": "medium", "ior": 1.5, "thickness": 1, "sigma_t": 0.3, "albedo": 0.8, "g": 0.3},
        {"type": "diffuse", "target_albedo": [0.2, 0.35, 0.5]}]})");
    json slab = base;
    slab["layers"][1] = {{"type", "medium"}, {"sigma_t", 3}, {"g", 0.3}, {"target_albedo", {0.12, 0.2, 0.3}}};
    slab["layers"][2] = {{"type", "diffuse"}, {"reflectance", 0.3}};
    struct Case {
        json material;
        Spectrum target;
        const char* parameter;
    };
    for (const Case& c : {Case{base, target, "reflectance"}, Case{slab, {0.12, 0.2, 0.3}, "albedo"}}) {
        std::vector<AlbedoSolve> solves;
        const StackDesc d = parse_material(c.material, &solves);
        ASSERT_EQ(solves.size(), 1u);
        EXPECT_EQ(solves[0].parameter, c.parameter);
        EXPECT_EQ(solves[0].target, c.target);
        // The solved parameter is in the description (and so in the canonical form).
        EXPECT_EQ(std::string(c.parameter) == "albedo" ? d.slabs[0].albedo : d.interfaces[1].reflectance,
                  solves[0].value);
        // An independent estimate (another seed, more samples) agrees within 4 sigma + 1%.
        RunOptions opt;
        opt.samples = 1 << 17;
        opt.seed = 4242;
        const Estimate e = estimate_albedo(Stack(d), Vec3(0, 0, 1), opt).R;
        for (std::size_t ch = 0; ch < 3; ++ch) {
            EXPECT_NEAR(e.mean[ch], c.target[ch], 4 * e.stderr_[ch] + 0.01 * c.target[ch]) << c.parameter << " " << ch;
            EXPECT_NEAR(solves[0].achieved[ch] - solves[0].target[ch], 0.0, 4 * solves[0].stderr_[ch] + 1e-3);
        }
        // Without the report, the same description.
        EXPECT_EQ(parse_material(c.material), d);
    }
}

TEST(TargetAlbedo, ConflictsAndUnreachableTargetsAreErrorsAtTheKeyPath) {
    const auto msg_of = [](const char* text) { return message_of(json::parse(text)); };
    std::string msg = msg_of(R"({"layers": [{"type": "diffuse", "reflectance": 0.5, "target_albedo": 0.3}]})");
    EXPECT_EQ(msg.rfind("layers[0].target_albedo: give either \"reflectance\" or \"target_albedo\"", 0), 0u) << msg;
    msg = msg_of(R"({"layers": [{"type": "dielectric"}, {"type": "medium", "albedo": 0.5, "target_albedo": 0.3},
        {"type": "diffuse"}]})");
    EXPECT_EQ(msg.rfind("layers[1].target_albedo: give either \"albedo\" or \"target_albedo\"", 0), 0u) << msg;
    msg = msg_of(R"({"layers": [{"type": "dielectric"}, {"type": "medium", "target_albedo": 0.3}, {"type": "diffuse"}]})");
    EXPECT_EQ(msg.rfind("layers[1].target_albedo: a clear slab", 0), 0u) << msg;
    msg = msg_of(R"({"layers": [{"type": "dielectric", "target_albedo": 0.3}, {"type": "diffuse"}]})");
    EXPECT_EQ(msg.rfind("layers[0].target_albedo: unknown key", 0), 0u) << msg;
    // A smooth coat reflects 4% whatever is below it: 0.01 cannot be reached.
    msg = msg_of(R"({"layers": [{"type": "dielectric"}, {"type": "diffuse", "target_albedo": 0.01}]})");
    EXPECT_EQ(msg.rfind("layers[1].target_albedo: 0.01 in channel 0 is out of reach", 0), 0u) << msg;
    msg = msg_of(R"({"layers": [{"type": "dielectric"}, {"type": "medium", "sigma_t": 1, "target_albedo": 0.3},
        {"type": "diffuse", "target_albedo": 0.2}]})");
    EXPECT_EQ(msg.rfind("layers[2].target_albedo: only one target_albedo per material", 0), 0u) << msg;
}
