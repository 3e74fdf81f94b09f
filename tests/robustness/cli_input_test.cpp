// Input robustness of the material loader and the CLI (issue 6): every bad
// input gives one clear message on stderr naming what and where, a non-zero
// exit, nothing on stdout, and never a crash, a hang or an unbounded
// allocation. Runs the built strata binary (STRATA_BINARY).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "strata/material_io.h"
#include "strata/rng.h"

namespace fs = std::filesystem;

namespace {

struct Result {
    int code = -1;        ///< exit status, or 128 + signal
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// One scratch directory per test process, removed when the process ends.
struct ScratchDir {
    fs::path path = fs::temp_directory_path() / ("strata-cli-input-" + std::to_string(::getpid()));
    ScratchDir() { fs::create_directories(path); }
    ~ScratchDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};
fs::path scratch() {
    static const ScratchDir dir;
    return dir.path;
}

// Run the CLI with a 60 s timeout (a hang fails the test instead of the CI).
Result run(const std::vector<std::string>& args) {
    static int counter = 0;
    const fs::path out = scratch() / ("out" + std::to_string(counter) + ".txt");
    const fs::path err = scratch() / ("err" + std::to_string(counter++) + ".txt");
    std::string cmd = "timeout 60 " + quote(STRATA_BINARY);
    for (const auto& a : args) cmd += " " + quote(a);
    cmd += " >" + quote(out.string()) + " 2>" + quote(err.string()) + " </dev/null";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

fs::path write_file(const std::string& name, const std::string& content) {
    const fs::path p = scratch() / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
}

const std::string kGood = std::string(STRATA_SOURCE_DIR) + "/examples/materials/plastic.json";

// One bad input: the command, and a fragment the message must contain.
struct Case {
    std::string what;
    std::vector<std::string> args;
    std::string expect;
};

void expect_clean_failure(const Case& c) {
    const Result r = run(c.args);
    SCOPED_TRACE(c.what);
    EXPECT_NE(r.code, 124) << "timed out (hang)";
    EXPECT_LT(r.code, 128) << "killed by a signal (crash): " << r.err;
    // 1 for a bad material, 2 for a bad argument (CLI11's own codes included).
    EXPECT_TRUE(r.code == 1 || r.code == 2) << "exit code " << r.code << ", stderr: " << r.err;
    EXPECT_TRUE(r.out.empty()) << "stdout must stay empty, got: " << r.out;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << "stderr lacks \"" << c.expect << "\": " << r.err;
    // One message: at most two lines (CLI11's own errors add a --help hint).
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
    for (const char* bad : {"terminate", "Aborted", "bad_alloc", "Segmentation", "what()", "AddressSanitizer",
                            "runtime error"})
        EXPECT_EQ(r.err.find(bad), std::string::npos) << "stderr shows \"" << bad << "\": " << r.err;
}

std::vector<Case> bad_files() {
    std::vector<Case> v;
    const fs::path dir = scratch() / "a-directory.json";
    fs::create_directories(dir);
    v.push_back({"missing file", {"eval", (scratch() / "does-not-exist.json").string(), "--wi", "10", "--wo", "20"}, "no such file"});
    v.push_back({"a directory", {"eval", dir.string(), "--wi", "10", "--wo", "20"}, "is a directory"});
    v.push_back({"empty file", {"eval", write_file("empty.json", "").string(), "--wi", "10", "--wo", "20"}, "empty"});
    v.push_back({"whitespace only", {"eval", write_file("blank.json", " \n\t\n").string(), "--wi", "10", "--wo", "20"}, "empty"});
    {
        std::string bytes;
        strata::Rng rng(7, 7);
        for (int i = 0; i < 4096; ++i) bytes += char(rng.next_u32() & 0xff);
        v.push_back({"binary file", {"eval", write_file("binary.json", bytes).string(), "--wi", "10", "--wo", "20"}, "not valid JSON"});
        v.push_back({"NUL bytes", {"eval", write_file("nul.json", std::string(64, '\0')).string(), "--wi", "10", "--wo", "20"}, "not valid JSON"});
    }
    {
        const fs::path huge = scratch() / "huge.json";
        { std::ofstream(huge) << "{"; }
        fs::resize_file(huge, 64u << 20);  // sparse: costs no disk
        v.push_back({"huge file (64 MiB)", {"eval", huge.string(), "--wi", "10", "--wo", "20"}, "limited to"});
    }
    v.push_back({"deeply nested", {"eval", write_file("deep.json", std::string(200000, '[') + std::string(200000, ']')).string(), "--wi", "10", "--wo", "20"}, "nested deeper"});
    v.push_back({"deeply nested objects", {"eval", write_file("deepobj.json", [] { std::string s; for (int i = 0; i < 100000; ++i) s += "{\"a\":"; return s + "1" + std::string(100000, '}'); }()).string(), "--wi", "10", "--wo", "20"}, "nested deeper"});
    v.push_back({"truncated JSON", {"eval", write_file("trunc.json", "{\"layers\": [{\"type\": \"dielectric\"").string(), "--wi", "10", "--wo", "20"}, "not valid JSON"});
    v.push_back({"invalid UTF-8", {"eval", write_file("utf8.json", "{\"name\": \"\xff\xfe\", \"layers\": []}").string(), "--wi", "10", "--wo", "20"}, "not valid JSON"});
    return v;
}

// Valid JSON, wrong material: the message names the key path.
std::vector<Case> wrong_materials() {
    const std::vector<std::pair<std::string, std::string>> docs = {
        {"[1, 2, 3]", "must be a JSON object"},
        {"{}", "layers: missing"},
        {"{\"layers\": []}", "layers: expected a non-empty array"},
        {"{\"layers\": {}}", "layers: expected a non-empty array"},
        {"{\"layers\": [{\"type\": \"medium\"}]}", "layers[0]: expected an interface"},
        {"{\"layers\": [{\"type\": \"dielectric\"}, {\"type\": \"medium\"}]}", "must end with an interface"},
        {"{\"layers\": [{\"type\": \"glass\"}]}", "layers[0].type"},
        {"{\"layers\": [{\"roughness\": 0.1}]}", "layers[0].type: missing"},
        {"{\"layers\": [{\"type\": \"dielectric\", \"roughness\": \"high\"}]}", "layers[0].roughness"},
        {"{\"layers\": [{\"type\": \"dielectric\", \"roughness\": -1}]}", "layers[0].roughness"},
        {"{\"layers\": [{\"type\": \"dielectric\", \"roughness\": 1e400}]}", "number overflow"},
        {"{\"layers\": [{\"type\": \"dielectric\", \"colour\": 1}]}", "layers[0].colour: unknown key"},
        {"{\"layers\": [{\"type\": \"dielectric\", \"roughness\": 0.3, \"microsurface\": \"double\"}]}",
         "layers[0].microsurface: expected \"single\" or \"multiple\""},
        {"{\"layers\": [{\"type\": \"conductor\", \"roughness\": 0.3, \"shadowing\": \"separable\", \"microsurface\": "
         "\"multiple\"}]}",
         "layers[0].microsurface: \"multiple\" needs"},
        {"{\"layers\": [{\"type\": \"diffuse\"}, {\"type\": \"medium\"}, {\"type\": \"dielectric\"}]}", "layers[0]: an opaque diffuse"},
        {"{\"layers\": [{\"type\": \"dielectric\"}, {\"type\": \"medium\", \"g\": 1}, {\"type\": \"dielectric\"}]}", "layers[1].g"},
        {"{\"layers\": [{\"type\": \"dielectric\"}, {\"type\": \"medium\", \"ior\": 0}, {\"type\": \"dielectric\"}]}", "layers[1].ior"},
        {"{\"layers\": [{\"type\": \"dielectric\"}, {\"type\": \"medium\", \"thickness\": -1}, {\"type\": \"dielectric\"}]}", "layers[1].thickness"},
        {"{\"layers\": [{\"type\": \"dielectric\"}, {\"type\": \"medium\", \"albedo\": 2}, {\"type\": \"dielectric\"}]}", "layers[1].albedo"},
        {"{\"layers\": [{\"type\": \"dielectric\"}, {\"type\": \"medium\", \"sigma_t\": [1, 2]}, {\"type\": \"dielectric\"}]}", "layers[1].sigma_t"},
        {"{\"layers\": [{\"type\": \"dielectric\"}, {\"type\": \"medium\", \"sigma_t\": null}, {\"type\": \"dielectric\"}]}", "layers[1].sigma_t"},
        {"{\"layers\": [{\"type\": \"conductor\", \"eta\": 1, \"reflectance\": 0.5}]}", "not both"},
        {"{\"top\": 1.5, \"layers\": [{\"type\": \"dielectric\"}]}", "top: expected an object"},
        {"{\"name\": 5, \"layers\": [{\"type\": \"dielectric\"}]}", "name: expected a string"},
        {"{\"layers\": [{\"type\": \"dielectric\"}, {\"type\": \"medium\", \"thickness\": \"inf\"}, {\"type\": \"dielectric\"}, {\"type\": \"medium\"}, {\"type\": \"dielectric\"}]}", "only allowed for the last medium"},
    };
    std::vector<Case> v;
    int i = 0;
    for (const auto& [doc, expect] : docs) {
        const fs::path p = write_file("wrong" + std::to_string(i++) + ".json", doc);
        v.push_back({"wrong material " + doc, {"eval", p.string(), "--wi", "10", "--wo", "20"}, expect});
    }
    return v;
}

std::vector<Case> bad_arguments() {
    std::vector<Case> v;
    auto eval = [&](std::string what, std::vector<std::string> extra, std::string expect) {
        std::vector<std::string> args = {"eval", kGood};
        args.insert(args.end(), extra.begin(), extra.end());
        v.push_back({std::move(what), args, std::move(expect)});
    };
    eval("theta NaN", {"--wi", "nan", "--wo", "20"}, "--wi (theta)");
    eval("theta -NaN", {"--wi", "-nan", "--wo", "20"}, "--wi (theta)");
    eval("theta 1e308", {"--wi", "1e308", "--wo", "20"}, "--wi (theta)");
    eval("theta inf", {"--wi", "inf", "--wo", "20"}, "--wi (theta)");
    eval("theta text", {"--wi", "abc", "--wo", "20"}, "--wi (theta): expected an angle");
    eval("theta empty", {"--wi", "", "--wo", "20"}, "--wi");
    eval("theta 181", {"--wi", "181", "--wo", "20"}, "outside [0, 180]");
    eval("theta -1", {"--wi", "-1", "--wo", "20"}, "outside [0, 180]");
    eval("phi NaN", {"--wi", "10,nan", "--wo", "20"}, "--wi (phi)");
    eval("phi text", {"--wi", "10,east", "--wo", "20"}, "--wi (phi)");
    eval("three components", {"--wi", "10,20,30", "--wo", "20"}, "--wi (phi)");
    eval("wo 1e308", {"--wi", "10", "--wo", "1e308"}, "--wo (theta)");
    eval("zero samples", {"--wi", "10", "--wo", "20", "-n", "0"}, "--samples");
    eval("negative samples", {"--wi", "10", "--wo", "20", "-n", "-5"}, "--samples");
    eval("text samples", {"--wi", "10", "--wo", "20", "-n", "many"}, "--samples");
    eval("fractional samples", {"--wi", "10", "--wo", "20", "-n", "1.5"}, "--samples");
    eval("overflowing samples", {"--wi", "10", "--wo", "20", "-n", "99999999999999999999999"}, "--samples");
    eval("absurd samples", {"--wi", "10", "--wo", "20", "-n", "9223372036854775807"}, "--samples");
    eval("negative max depth", {"--wi", "10", "--wo", "20", "--max-depth", "-3"}, "--max-depth");
    eval("unknown method", {"--wi", "10", "--wo", "20", "--method", "magic"}, "--method");
    eval("missing --wo", {"--wi", "10"}, "--wo");
    eval("unknown option", {"--wi", "10", "--wo", "20", "--colour", "red"}, "colour");
    v.push_back({"albedo theta NaN", {"albedo", kGood, "--theta", "nan"}, "--theta"});
    v.push_back({"albedo theta text", {"albedo", kGood, "--theta", "up"}, "--theta"});
    v.push_back({"albedo phi 1e308", {"albedo", kGood, "--theta", "10", "--phi", "1e308"}, "--phi"});
    v.push_back({"albedo zero samples", {"albedo", kGood, "--theta", "10", "-n", "0"}, "--samples"});
    v.push_back({"albedo negative samples", {"albedo", kGood, "--theta", "10", "-n", "-1"}, "--samples"});
    const std::string out = (scratch() / "out").string();
    v.push_back({"render unknown view", {"render", kGood, "-o", (scratch() / "x.png").string(), "--view", "filmic"}, "--view"});
    const std::string png = (scratch() / "x.png").string();
    v.push_back({"render unknown scene", {"render", kGood, "-o", png, "--scene", "teapot"}, "--scene"});
    v.push_back({"render noise 5", {"render", kGood, "-o", png, "--noise", "5"}, "--noise"});
    v.push_back({"render noise NaN", {"render", kGood, "-o", png, "--noise", "nan"}, "--noise"});
    v.push_back({"render core albedo 2", {"render", kGood, "-o", png, "--core-albedo", "2"}, "--core-albedo"});
    v.push_back({"render negative turntable", {"render", kGood, "-o", png, "--turntable", "-1"}, "--turntable"});
    v.push_back({"render mesh in the pane", {"render", kGood, "-o", png, "--scene", "pane", "--mesh", kGood}, "--mesh"});
    v.push_back({"render missing mesh", {"render", kGood, "-o", png, "--mesh", (scratch() / "none.obj").string()}, "none.obj"});
    v.push_back({"render mesh without faces", {"render", kGood, "-o", png, "--mesh", write_file("nofaces.obj", "v 0 0 0\nv 1 0 0\n").string()}, "nofaces.obj"});
    v.push_back({"sheet without -o", {"sheet", kGood}, "-o"});
    v.push_back({"sheet to an EXR", {"sheet", kGood, "-o", (scratch() / "x.exr").string()}, ".png"});
    v.push_back({"sheet with a bad material", {"sheet", kGood, write_file("sheetbad.json", "{\"layers\": 3}").string(), "-o", png}, "sheetbad.json"});
    v.push_back({"bake without -o", {"bake", kGood}, "-o"});
    v.push_back({"bake resolution 1", {"bake", kGood, "-o", (scratch() / "x.mbsdf").string(), "--resolution", "1,4"}, "--resolution"});
    v.push_back({"bake --check on JSON", {"bake", "--check", kGood}, "not a valid MBSDF"});
    v.push_back({"bake --check truncated", {"bake", "--check", write_file("t.mbsdf", std::string("NVIDIA ARC MBSDF V1\nMBSDF_DATA_REFLECTION=\n\x01\x00", 45)).string()}, "truncated"});
    v.push_back({"import without --mitsuba", {"import", "-o", out}, "--mitsuba"});
    v.push_back({"import malformed XML", {"import", "--mitsuba", write_file("bad.xml", "<scene><bsdf type=\"multilayered\">").string(), "-o", out}, "not well-formed XML"});
    v.push_back({"import normal map", {"import", "--mitsuba", write_file("nm.xml", "<scene version=\"0.6.0\"><bsdf type=\"multilayered\" id=\"m\"><integer name=\"nbLayers\" value=\"1\"/><bsdf type=\"diffuse\" name=\"surface_0\"/><texture type=\"bitmap\" name=\"normal_tex_0\"/></bsdf></scene>").string(), "-o", out}, "normal map"});
    v.push_back({"no subcommand", {}, "subcommand"});
    v.push_back({"unknown subcommand", {"explode"}, "subcommand"});
    return v;
}

TEST(CliInput, BadFilesFailCleanly) {
    for (const Case& c : bad_files()) expect_clean_failure(c);
}
TEST(CliInput, WrongMaterialsNameTheKeyPath) {
    for (const Case& c : wrong_materials()) expect_clean_failure(c);
}
TEST(CliInput, BadArgumentsFailCleanly) {
    for (const Case& c : bad_arguments()) expect_clean_failure(c);
}

// The same files through the library: a MaterialError naming the file, no
// other exception type.
TEST(LoaderInput, BadFilesThrowMaterialErrorOnly) {
    for (const Case& c : bad_files()) {
        const std::string path = c.args[1];
        try {
            (void)strata::load_material(path);
            ADD_FAILURE() << c.what << ": loaded";
        } catch (const strata::MaterialError& e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        } catch (const std::exception& e) {
            ADD_FAILURE() << c.what << ": " << e.what() << " is not a MaterialError";
        }
    }
}

// Long walks: the safety cap triggers at the default cap (albedo 1,
// optical depth 1e4) and the CLI says so on stderr, with a finite result.
TEST(CliInput, SafetyCapIsReportedByTheCli) {
    const fs::path m = write_file("long-walks.json",
                                  "{\"layers\": [{\"type\": \"dielectric\"}, {\"type\": \"medium\", \"thickness\": 10000, "
                                  "\"sigma_t\": 1, \"albedo\": 1}, {\"type\": \"dielectric\"}]}");
    const Result r = run({"albedo", m.string(), "--theta", "0", "-n", "2000", "--seed", "3"});
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("safety cap"), std::string::npos) << "stderr: " << r.err;
    EXPECT_NE(r.out.find("R = "), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
}

}  // namespace
