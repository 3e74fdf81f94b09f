// `strata import --mitsuba`: the paper plugin's `multilayered` BSDFs become
// strata materials. Every parameter the plugin reads is checked against the
// value written in the XML (tests/data/mitsuba/paper.xml, written by hand in
// the plugin's format), what strata cannot represent is refused with its
// element path, nothing is written on a failure, and the files round-trip.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "strata/material_io.h"
#include "strata/mitsuba.h"
#include "support/cli_capture.h"

namespace strata::test {
namespace {
namespace fs = std::filesystem;

const std::string kScene = std::string(STRATA_SOURCE_DIR) + "/tests/data/mitsuba/paper.xml";

std::string read(const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

const MitsubaMaterial& find(const std::vector<MitsubaMaterial>& ms, const std::string& name) {
    for (const auto& m : ms)
        if (m.name == name) return m;
    throw std::runtime_error("no material " + name);
}

void expect_rgb(const Spectrum& s, double r, double g, double b, const std::string& what) {
    EXPECT_NEAR(s[0], r, 1e-12) << what;
    EXPECT_NEAR(s[1], g, 1e-12) << what;
    EXPECT_NEAR(s[2], b, 1e-12) << what;
}

// A multilayered BSDF around `body` (one dielectric over a diffuse base when
// the body adds nothing), for the refusals.
std::string bsdf_with(const std::string& body, const std::string& id = "m") {
    return R"(<bsdf type="multilayered" id=")" + id + R"(">)" + body + "</bsdf>";
}
std::string scene_with(const std::string& body, const std::string& id = "m") {
    return R"(<scene version="0.6.0">)" + bsdf_with(body, id) + "</scene>";
}
const std::string kTwoLayers = R"(
    <bsdf type="roughdielectric" name="surface_0"><float name="intIOR" value="1.5"/><float name="extIOR" value="1"/></bsdf>
    <phase type="hg" name="phase_0"><float name="g" value="0"/></phase>
    <bsdf type="diffuse" name="surface_1"/>)";

std::string import_error(const std::string& xml) {
    try {
        import_mitsuba(xml);
    } catch (const ImportError& e) {
        return e.what();
    }
    return "(no error)";
}

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("strata-import-" + name);
    fs::remove_all(d);
    return d;
}

TEST(MitsubaImport, EveryPluginParameterMapsToItsStrataValue) {
    const auto ms = import_mitsuba(read(kScene));
    ASSERT_EQ(ms.size(), 4u);  // the plain diffuse BSDF is not a multilayered one
    EXPECT_EQ(ms[0].name, "gold_coat");
    EXPECT_EQ(ms[1].name, "bsdf_1");  // no id: its place among the multilayered BSDFs
    EXPECT_TRUE(ms[1].id.empty());
    EXPECT_EQ(ms[2].name, "sheet");
    EXPECT_EQ(ms[3].name, "mirror");

    {  // gold_coat
        const StackDesc& d = find(ms, "gold_coat").desc;
        EXPECT_EQ(d.name, "gold_coat");
        ASSERT_EQ(d.interfaces.size(), 2u);  // nbLayers 2
        ASSERT_EQ(d.slabs.size(), 1u);
        EXPECT_EQ(d.top_ior, 1.0);  // surface_0 extIOR
        const InterfaceDesc& coat = d.interfaces[0];
        EXPECT_EQ(coat.kind, InterfaceDesc::Kind::Dielectric);
        EXPECT_EQ(coat.distribution, Distribution::GGX);
        EXPECT_EQ(coat.shadowing, Shadowing::Separable);  // Mitsuba 0.6's G1 * G1
        EXPECT_EQ(coat.alpha_x, 0.05);
        EXPECT_EQ(coat.alpha_y, 0.05);
        const Slab& s = d.slabs[0];
        EXPECT_EQ(s.ior, 1.5);        // surface_0 intIOR
        EXPECT_EQ(s.thickness, 1.0);  // the plugin's media are unit-depth
        expect_rgb(s.sigma_t, 0.5, 1, 2, "sigmaT_0");
        expect_rgb(s.albedo, 0.9, 0.9, 0.9, "albedo_0");
        EXPECT_EQ(s.phase.g(), 0.3);
        const InterfaceDesc& base = d.interfaces[1];
        EXPECT_EQ(base.kind, InterfaceDesc::Kind::Conductor);
        EXPECT_FALSE(base.conductor_from_reflectance);
        EXPECT_EQ(base.distribution, Distribution::Beckmann);
        EXPECT_EQ(base.alpha_x, 0.2);
        EXPECT_EQ(base.alpha_y, 0.4);
        // Mitsuba's eta, k are relative to extEta (1.25); strata's absolute,
        // against the slab's 1.5.
        expect_rgb(base.eta, 0.2 / 1.25 * 1.5, 0.9 / 1.25 * 1.5, 1.1 / 1.25 * 1.5, "eta");
        expect_rgb(base.k, 3.9 / 1.25 * 1.5, 2.4 / 1.25 * 1.5, 2.1 / 1.25 * 1.5, "k");
        // The estimator settings, sampleVisible, ensureEnergyConservation and
        // the isotropic medium's density / orientation are accepted with a
        // note each.
        const auto& notes = find(ms, "gold_coat").notes;
        EXPECT_EQ(notes.size(), 14u);
        for (const char* p : {"bidir", "pdf", "maxDepth", "MIS", "multilayer", "stochPdfDepth", "pdfRepetitive",
                              "diffusePdf", "bidirUseAnalog", "maxSurvivalProb", "sampleVisible", "density_0",
                              "orientation_0", "ensureEnergyConservation"}) {
            bool seen = false;
            for (const auto& n : notes) seen |= n.find("[@name='" + std::string(p) + "']: ignored") != std::string::npos;
            EXPECT_TRUE(seen) << p;
        }
    }
    {  // bsdf_1: named indices, isotropic and default-g phases, sRGB base
        const StackDesc& d = find(ms, "bsdf_1").desc;
        ASSERT_EQ(d.interfaces.size(), 3u);
        ASSERT_EQ(d.slabs.size(), 2u);
        EXPECT_EQ(d.top_ior, 1.0);                // "vacuum"
        EXPECT_EQ(d.slabs[0].ior, 1.3330);        // "water"
        EXPECT_EQ(d.interfaces[0].alpha_x, 0.0);  // smooth dielectric
        expect_rgb(d.slabs[0].sigma_t, 2, 2, 2, "sigmaT_0");
        expect_rgb(d.slabs[0].albedo, 0.5, 0.6, 0.7, "albedo_0");
        EXPECT_EQ(d.slabs[0].phase.g(), 0.0);  // isotropic
        const InterfaceDesc& mid = d.interfaces[1];
        EXPECT_EQ(mid.distribution, Distribution::Beckmann);  // Mitsuba's default
        EXPECT_EQ(mid.alpha_x, 0.1);
        EXPECT_EQ(mid.alpha_y, 0.3);
        // Relative index 1.6 / 1.333 below water (1.333): 1.6.
        EXPECT_NEAR(d.slabs[1].ior, 1.6, 1e-12);
        expect_rgb(d.slabs[1].sigma_t, 1, 1, 1, "sigmaT_1 default");
        expect_rgb(d.slabs[1].albedo, 1, 1, 1, "albedo_1 default");
        EXPECT_EQ(d.slabs[1].phase.g(), 0.8);  // Mitsuba hg's default
        EXPECT_EQ(d.interfaces[2].kind, InterfaceDesc::Kind::Diffuse);
        auto lin = [](double c) { return std::pow((c / 255.0 + 0.055) / 1.055, 2.4); };  // all above 0.04045
        expect_rgb(d.interfaces[2].reflectance, lin(0x80), lin(0x40), lin(0x20), "srgb #804020");
        EXPECT_TRUE(find(ms, "bsdf_1").notes.empty());
    }
    {  // sheet: Mitsuba's roughdielectric defaults, a transmissive stack
        const StackDesc& d = find(ms, "sheet").desc;
        ASSERT_EQ(d.interfaces.size(), 2u);  // nbLayers' default
        EXPECT_EQ(d.top_ior, 1.000277);      // extIOR default "air"
        EXPECT_EQ(d.slabs[0].ior, 1.5046);   // intIOR default "bk7"
        EXPECT_EQ(d.interfaces[0].distribution, Distribution::Beckmann);
        EXPECT_EQ(d.interfaces[0].alpha_x, 0.1);
        expect_rgb(d.slabs[0].sigma_t, 0.25, 0.25, 0.25, "sigmaT_0");
        EXPECT_EQ(d.slabs[0].phase.g(), -0.2);
        EXPECT_EQ(d.interfaces[1].alpha_x, 1e-4);  // alpha 0, clamped as Mitsuba does
        EXPECT_EQ(d.bottom_ior, 1.0);              // surface_1 intIOR below
    }
    {  // mirror: null top, conductor "none"
        const StackDesc& d = find(ms, "mirror").desc;
        EXPECT_EQ(d.top_ior, 1.0);
        EXPECT_EQ(d.interfaces[0].kind, InterfaceDesc::Kind::Dielectric);
        EXPECT_EQ(d.interfaces[0].alpha_x, 0.0);
        EXPECT_EQ(d.slabs[0].ior, 1.0);  // index-matched: passes light straight through
        expect_rgb(d.slabs[0].sigma_t, 1, 1, 1, "sigmaT_0 default");
        EXPECT_TRUE(d.interfaces[1].conductor_from_reflectance);
        expect_rgb(d.interfaces[1].reflectance, 1, 1, 1, "perfect mirror");
    }
}

TEST(MitsubaImport, UnsupportedParametersAreRefusedWithTheirPath) {
    struct Case {
        std::string body, path, reason;
    };
    const std::string m = "scene/bsdf[@id='m']";
    const std::vector<Case> cases = {
        {kTwoLayers + R"(<texture type="bitmap" name="normal_tex_0"><string name="filename" value="n.png"/></texture>)",
         m + "/texture[@name='normal_tex_0']", "normal map"},
        {kTwoLayers + R"(<boolean name="aniso_0" value="true"/>)", m + "/boolean[@name='aniso_0']", "microflake"},
        {R"(<bsdf type="roughdielectric" name="surface_0"/><phase type="microflake" name="phase_0"/>
            <bsdf type="diffuse" name="surface_1"/>)",
         m + "/phase[@name='phase_0']/@type", "microflake"},
        {R"(<bsdf type="roughdielectric" name="surface_0"/><phase type="isotropic" name="phase_0"/>
            <bsdf type="diffuse" name="surface_1"><texture type="bitmap" name="reflectance">
            <string name="filename" value="wood.jpg"/></texture></bsdf>)",
         m + "/bsdf[@name='surface_1']/texture[@name='reflectance']", "textured reflectance"},
        {kTwoLayers + R"(<texture type="bitmap" name="sigmaT_tex_0"/>)", m + "/texture[@name='sigmaT_tex_0']",
         "textured medium"},
        {kTwoLayers + R"(<float name="normalMap" value="1"/>)", m + "/float[@name='normalMap']", "unknown parameter"},
        {kTwoLayers + R"(<spectrum name="sigmaT_1" value="1"/>)", m + "/spectrum[@name='sigmaT_1']",
         "unknown parameter"},
        {kTwoLayers + "<colour/>", m + "/colour", "unknown element"},
        {kTwoLayers + R"(<float name="diffusePdf" value="0.1" units="cm"/>)", m + "/float[@name='diffusePdf']/@units",
         "unknown attribute"},
        {kTwoLayers + R"(<vector name="normal_1" x="0.1" y="0" z="1"/>)", m + "/vector[@name='normal_1']", "tilted"},
        {kTwoLayers + R"(<spectrum name="sigmaT_0" value="400:0.1, 700:0.2"/>)", m + "/spectrum[@name='sigmaT_0']/@value",
         "sampled spectrum"},
        {kTwoLayers + R"(<float name="sigmaT_0" value="1"/>)", m + "/float[@name='sigmaT_0']", "expected <spectrum>"},
        {kTwoLayers + R"(<rgb name="albedo_0" value="0.5 high 0.5"/>)", m + "/rgb[@name='albedo_0']/@value",
         "expected numbers"},
        {R"(<bsdf type="roughdielectric" name="surface_0"/><phase type="isotropic" name="phase_0"/>
            <bsdf type="roughconductor" name="surface_1"><string name="material" value="Au"/></bsdf>)",
         m + "/bsdf[@name='surface_1']/string[@name='material']", "measured conductor data"},
        {R"(<bsdf type="roughdielectric" name="surface_0"><string name="distribution" value="phong"/></bsdf>
            <phase type="isotropic" name="phase_0"/><bsdf type="diffuse" name="surface_1"/>)",
         m + "/bsdf[@name='surface_0']/string[@name='distribution']", "Phong"},
        {R"(<bsdf type="roughplastic" name="surface_0"/><phase type="isotropic" name="phase_0"/>
            <bsdf type="diffuse" name="surface_1"/>)",
         m + "/bsdf[@name='surface_0']/@type", "has no strata interface"},
        {R"(<bsdf type="normalmap" name="surface_0"/><phase type="isotropic" name="phase_0"/>
            <bsdf type="diffuse" name="surface_1"/>)",
         m + "/bsdf[@name='surface_0']/@type", "shading normals"},
        {R"(<bsdf type="dielectric" name="surface_0"><spectrum name="specularReflectance" value="0.5"/></bsdf>
            <phase type="isotropic" name="phase_0"/><bsdf type="diffuse" name="surface_1"/>)",
         m + "/bsdf[@name='surface_0']/spectrum[@name='specularReflectance']", "scale on the Fresnel"},
        {R"(<bsdf type="dielectric" name="surface_0"><float name="alpha" value="0.1"/></bsdf>
            <phase type="isotropic" name="phase_0"/><bsdf type="diffuse" name="surface_1"/>)",
         m + "/bsdf[@name='surface_0']/float[@name='alpha']", "unknown parameter"},
        {R"(<bsdf type="dielectric" name="surface_0"/><phase type="isotropic" name="phase_0"/>)", m,
         "missing <bsdf name=\"surface_1\">"},
        {R"(<bsdf type="dielectric" name="surface_0"/><bsdf type="diffuse" name="surface_1"/>)", m,
         "missing <phase name=\"phase_0\">"},
        {R"(<bsdf type="diffuse" name="surface_0"/><phase type="isotropic" name="phase_0"/>
            <bsdf type="diffuse" name="surface_1"/>)",
         m, "must be the last layer"},
        {kTwoLayers + R"(<ref id="other" name="surface_2"/>)", m + "/ref[@id='other']", "references"},
        {kTwoLayers + R"(<integer name="nbLayers" value="0"/>)", m + "/integer[@name='nbLayers']/@value", "[1, 64]"},
    };
    for (const Case& c : cases) {
        const std::string e = import_error(scene_with(c.body));
        EXPECT_EQ(e.rfind(c.path + ": ", 0), 0u) << "expected the path " << c.path << " in: " << e;
        EXPECT_NE(e.find(c.reason), std::string::npos) << "expected \"" << c.reason << "\" in: " << e;
    }
    // Scene-level problems.
    EXPECT_NE(import_error("<scene><bsdf type='diffuse'/></scene>").find("no <bsdf type=\"multilayered\">"),
              std::string::npos);
    EXPECT_NE(import_error("<scene><bsdf").find("not well-formed XML"), std::string::npos);
    EXPECT_NE(import_error(scene_with(kTwoLayers, "../evil")).find("/@id: not usable as a file name"),
              std::string::npos);
    const std::string twice = "<scene>" + bsdf_with(kTwoLayers) + bsdf_with(kTwoLayers) + "</scene>";
    EXPECT_NE(import_error(twice).find("a second material named \"m\""), std::string::npos) << import_error(twice);
}

TEST(MitsubaImport, CliWritesRoundTrippingFilesAndListsThemAsJson) {
    const fs::path dir = fresh_dir("ok") / "nested";  // created when missing
    const CliOutput o = run_cli("import --mitsuba '" + kScene + "' -o '" + dir.string() + "' --json");
    ASSERT_EQ(o.exit_code(), 0) << o.out;
    const auto j = nlohmann::json::parse(o.out);
    const std::vector<std::string> names = {"gold_coat", "bsdf_1", "sheet", "mirror"};
    ASSERT_EQ(j.at("files").size(), names.size());
    ASSERT_EQ(j.at("materials").size(), names.size());
    const auto ms = import_mitsuba(read(kScene));
    for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string file = (dir / (names[i] + ".json")).string();
        EXPECT_EQ(j["files"][i], file);
        EXPECT_EQ(j["materials"][i]["file"], file);
        EXPECT_EQ(j["materials"][i]["name"], names[i]);
        if (names[i] == "bsdf_1") EXPECT_TRUE(j["materials"][i]["id"].is_null());
        else EXPECT_EQ(j["materials"][i]["id"], names[i]);
        // Round trip: the file loads as the imported description, and
        // writing that again gives the file (less its free-text description).
        nlohmann::json written = nlohmann::json::parse(read(file));
        EXPECT_NE(written.at("description").get<std::string>().find("Mitsuba"), std::string::npos);
        written.erase("description");
        const StackDesc loaded = load_material(file);
        EXPECT_EQ(loaded, ms[i].desc) << file;
        EXPECT_EQ(material_to_json(loaded), written) << file;
    }
    // Nothing else (no temporary files) is left.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), long(names.size()));
    // The notes of ignored estimator settings travel in the description.
    EXPECT_NE(read((dir / "gold_coat.json").string()).find("stochPdfDepth"), std::string::npos);
}

TEST(MitsubaImport, CliRefusalsExitOneAndWriteNothing) {
    const fs::path dir = fresh_dir("fail");
    const fs::path xml = fs::temp_directory_path() / "strata-import-fail.xml";
    // The first BSDF is fine, the second is not: neither is written.
    std::ofstream(xml) << "<scene>" << bsdf_with(kTwoLayers, "good")
                       << bsdf_with(kTwoLayers + R"(<texture type="bitmap" name="normal_tex_1"/>)", "bad") << "</scene>";
    const std::string cmd = "import --mitsuba '" + xml.string() + "' -o '" + dir.string() + "'";
    const CliOutput o = run_cli(cmd + " 2>&1");
    EXPECT_EQ(o.exit_code(), 1) << o.out;
    EXPECT_NE(o.out.find("strata: " + xml.string() + ": scene/bsdf[@id='bad']/texture[@name='normal_tex_1']: a normal map"),
              std::string::npos)
        << o.out;
    EXPECT_FALSE(fs::exists(dir));
    EXPECT_EQ(run_cli("import --mitsuba '/nonexistent/scene.xml' -o '" + dir.string() + "' 2>/dev/null").exit_code(),
              1);
}

TEST(MitsubaImport, UsageErrorsExitTwo) {
    const fs::path dir = fresh_dir("usage");
    EXPECT_EQ(run_cli("import --mitsuba '" + kScene + "' 2>/dev/null").exit_code(), 2);  // no -o
    EXPECT_EQ(run_cli("import -o '" + dir.string() + "' 2>/dev/null").exit_code(), 2);   // no --mitsuba
    EXPECT_EQ(run_cli("import 2>/dev/null").exit_code(), 2);
    EXPECT_EQ(run_cli("import --mitsuba '" + kScene + "' -o '" + dir.string() + "' --bogus 2>/dev/null").exit_code(),
              2);
    EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace strata::test
