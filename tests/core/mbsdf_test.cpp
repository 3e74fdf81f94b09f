// strata bake / the MBSDF reader (docs/interchange.md, "Bake: MDL measured
// BSDF"): a Lambertian bakes to rho/pi; the reader of a bake agrees with
// independent estimates within the sampling error plus a bound on the grid's
// interpolation error taken from the table's own differences; the table is
// reciprocal and independent of the thread count; the file's bytes follow
// the MDL specification (checked here byte by byte, not with the reader);
// corrupted files and bad options are refused. Small grids: the whole file
// runs in about a second.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "strata/material_io.h"
#include "strata/mbsdf.h"
#include "support/cli_capture.h"

namespace strata::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

const char* kLambert = R"({"name": "lambert", "layers": [{"type": "diffuse", "reflectance": [0.2, 0.5, 0.8]}]})";

Stack stack_from(const std::string& json) { return Stack(parse_material_text(json)); }
Stack example(const std::string& name) {
    return Stack(load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name));
}

MbsdfBake bake(const Stack& s, int nt, int np, std::uint64_t samples, std::uint64_t seed = 1) {
    MbsdfBakeOptions o;
    o.n_theta = nt;
    o.n_phi = np;
    o.samples = samples;
    o.seed = seed;
    return bake_mbsdf(s, o);
}

// Uniform over the upper hemisphere's cap theta <= theta_max.
Vec3 random_above(std::mt19937_64& g, double theta_max = 0.5 * kPi) {
    std::uniform_real_distribution<double> u(0, 1);
    const double cos_t = 1 - u(g) * (1 - std::cos(theta_max)), phi = 2 * kPi * u(g);
    const double sin_t = std::sqrt(1 - cos_t * cos_t);
    return {sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t};
}

std::string read_bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void write_bytes(const std::string& path, const std::string& b) {
    std::ofstream f(path, std::ios::binary);
    f.write(b.data(), std::streamsize(b.size()));
}

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        path = std::filesystem::temp_directory_path() /
               ("strata_mbsdf_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TempDir() { std::filesystem::remove_all(path); }
    std::string file(const std::string& name) const { return (path / name).string(); }
};

TEST(Mbsdf, LambertianBakesToRhoOverPi) {
    const Stack s = stack_from(kLambert);
    const MbsdfBake b = bake(s, 4, 8, 32);
    ASSERT_TRUE(b.mbsdf.has_reflection);
    EXPECT_FALSE(b.mbsdf.has_transmission);  // an opaque base
    const double rho[3] = {0.2, 0.5, 0.8};
    double max_se = 0;
    for (float v : b.reflection_stderr.rgb) max_se = std::max(max_se, double(v));
    const MbsdfTable& t = b.mbsdf.reflection;
    for (int ti = 0; ti < 4; ++ti)
        for (int to = 0; to < 4; ++to)
            for (int p = 0; p < 8; ++p)
                for (int c = 0; c < 3; ++c)
                    EXPECT_NEAR(t.at(ti, to, p)[c], rho[c] / kPi,
                                4 * b.reflection_stderr.at(ti, to, p)[c] + 1e-6 * rho[c] / kPi);
    std::mt19937_64 g(5);
    for (int k = 0; k < 200; ++k) {
        const Spectrum f = b.mbsdf.eval(random_above(g), random_above(g));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(f[std::size_t(c)], rho[c] / kPi, 4 * max_se + 1e-6 * rho[c] / kPi);
    }
    // The viewer below sees nothing; light from below finds no transmission block.
    EXPECT_EQ(b.mbsdf.eval({0, 0, 1}, {0, 0.6, -0.8}).max(), 0.0);
    EXPECT_EQ(b.mbsdf.eval({0, 0.6, -0.8}, {0, 0, 1}).max(), 0.0);
}

// Bound on the trilinear interpolation error at a query, from the table's
// differences around it: per axis, a quarter of the largest second difference
// centred on any of the cell's 8 corner nodes (twice the 1D bound h^2 |f''| / 8,
// for f'' varying across the cell) and, where the query lies in an edge's half
// cell (the reader clamps there), half the first difference.
double max_abs(const Spectrum& s) {
    double m = 0;
    for (double v : s) m = std::max(m, std::abs(v));
    return m;
}
double interpolation_bound(const MbsdfTable& t, const MbsdfAngles& a) {
    const double h_theta = 0.5 * kPi / t.n_theta, h_phi = kPi / t.n_phi;
    const double x[3] = {a.theta_i / h_theta - 0.5, a.theta_o / h_theta - 0.5, a.delta_phi / h_phi - 0.5};
    const int n[3] = {t.n_theta, t.n_theta, t.n_phi};
    int lo[3];
    for (int d = 0; d < 3; ++d) lo[d] = std::clamp(int(std::floor(x[d])), 0, n[d] - 1);
    auto value = [&](const int* k) { return t.value(k[0], k[1], k[2]); };
    double bound = 0;
    for (int d = 0; d < 3; ++d) {
        double second = 0, first = 0;
        for (int corner = 0; corner < 8; ++corner) {
            int k[3];
            for (int e = 0; e < 3; ++e) k[e] = std::min(lo[e] + ((corner >> e) & 1), n[e] - 1);
            int c[3] = {k[0], k[1], k[2]};
            c[d] = std::clamp(k[d], 1, n[d] - 2);
            int m[3] = {c[0], c[1], c[2]}, p[3] = {c[0], c[1], c[2]};
            --m[d];
            ++p[d];
            second = std::max(second, max_abs(value(m) - 2.0 * value(c) + value(p)));
            int q[3] = {k[0], k[1], k[2]};
            q[d] = k[d] == 0 ? 1 : k[d] - 1;
            first = std::max(first, max_abs(value(q) - value(k)));
        }
        bound += 0.25 * second;
        // Δφ's edges are mirror lines of f: clamping there is second order.
        if (d < 2 && (x[d] < 0 || x[d] > n[d] - 1)) bound += 0.5 * first;
    }
    return bound;
}

TEST(Mbsdf, ReaderMatchesIndependentEstimates) {
    const Stack s = example("rough-plastic.json");
    const MbsdfBake b = bake(s, 8, 16, 64);
    const MbsdfTable& t = b.mbsdf.reflection;
    const MbsdfTable& se = b.reflection_stderr;
    std::mt19937_64 g(11);
    RunOptions ro;
    ro.samples = 256;
    double node_chi2 = 0, between_sq = 0, between_noise_sq = 0, worst_ratio = 0;
    constexpr int kPairs = 40;
    // Beyond ~75 deg the rough coat's grazing peak is narrower than the grid's
    // 11 deg cells: there the table's own differences no longer bound the
    // error (measured in docs/interchange.md), so the bound is checked below.
    const double kMaxTheta = 75 * kPi / 180;
    for (int k = 0; k < kPairs; ++k) {
        // At a grid node: the reader returns the node's value, so only noise separates it from the estimate.
        const int ti = int(g() % 8), to = int(g() % 8), p = int(g() % 16);
        const Vec3 wi = spherical_direction(t.theta(ti), 0.3), wo = spherical_direction(t.theta(to), 0.3 + t.delta_phi(p));
        ro.seed = 1000 + std::uint64_t(k);
        const Estimate ref = estimate_eval(s, wi, wo, ro);
        const Spectrum got = b.mbsdf.eval(wi, wo);
        for (std::size_t c = 0; c < 3; ++c) {
            const double sigma = std::hypot(se.value(ti, to, p)[c], ref.stderr_[c]);
            EXPECT_NEAR(got[c], t.value(ti, to, p)[c], 1e-6 * got[c]);
            EXPECT_NEAR(got[c], ref.mean[c], 4 * sigma + 1e-9) << "node " << ti << " " << to << " " << p;
            node_chi2 += std::pow((got[c] - ref.mean[c]) / sigma, 2);
        }
        // Between nodes: noise plus interpolation.
        const Vec3 qi = random_above(g, kMaxTheta), qo = random_above(g, kMaxTheta);
        ro.seed = 2000 + std::uint64_t(k);
        const Estimate r2 = estimate_eval(s, qi, qo, ro);
        const MbsdfAngles a = mbsdf_angles(qi, qo);
        const Spectrum q = b.mbsdf.eval(qi, qo);
        const double interp = interpolation_bound(t, a);
        // The weighted sum of the nodes' errors bounds the interpolated value's noise.
        const Spectrum se_q = se.lookup(a);
        for (std::size_t c = 0; c < 3; ++c) {
            const double sigma = std::hypot(se_q[c], r2.stderr_[c]);
            const double err = std::abs(q[c] - r2.mean[c]);
            EXPECT_LE(err, 4 * sigma + interp + 1e-9)
                << "pair " << k << " channel " << c << " at (" << a.theta_i * 180 / kPi << ", "
                << a.theta_o * 180 / kPi << ", " << a.delta_phi * 180 / kPi << ") deg: reader " << q[c] << ", estimate "
                << r2.mean[c] << " +- " << r2.stderr_[c] << ", table stderr " << se_q[c] << ", interpolation bound " << interp;
            worst_ratio = std::max(worst_ratio, err / (4 * sigma + interp + 1e-9));
            between_sq += err * err;
            between_noise_sq += sigma * sigma;
        }
    }
    // Measured (docs/interchange.md): the grid nodes' error is noise (chi^2 per
    // value near 1); between nodes the excess over noise is interpolation.
    const double n = 3.0 * kPairs;
    const double rms = std::sqrt(between_sq / n), noise = std::sqrt(between_noise_sq / n);
    std::printf("rough plastic 8x8x16, 64 samples: nodes chi2/value %.2f; between nodes rms error %.4f, "
                "rms noise %.4f, rms interpolation %.4f; worst error/tolerance %.2f\n",
                node_chi2 / n, rms, noise, std::sqrt(std::max(0.0, rms * rms - noise * noise)), worst_ratio);
    EXPECT_LT(node_chi2 / n, 2.0);
}

TEST(Mbsdf, TransmissionNodesMatchEstimates) {
    const Stack s = example("translucent-sheet.json");
    const MbsdfBake b = bake(s, 4, 8, 32);
    ASSERT_TRUE(b.mbsdf.has_transmission);
    const MbsdfTable& t = b.mbsdf.transmission;
    RunOptions ro;
    ro.samples = 128;
    std::mt19937_64 g(3);
    for (int k = 0; k < 10; ++k) {
        const int ti = int(g() % 4), to = int(g() % 4), p = int(g() % 8);
        Vec3 wi = spherical_direction(t.theta(ti), 1.0);  // light below, any azimuth
        wi.z = -wi.z;
        const Vec3 wo = spherical_direction(t.theta(to), 1.0 - t.delta_phi(p));
        ro.seed = 300 + std::uint64_t(k);
        const Estimate ref = estimate_eval(s, wi, wo, ro);
        const Spectrum got = b.mbsdf.eval(wi, wo);
        for (std::size_t c = 0; c < 3; ++c) {
            EXPECT_NEAR(got[c], t.value(ti, to, p)[c], 1e-6 * got[c]);
            EXPECT_NEAR(got[c], ref.mean[c], 4 * std::hypot(b.transmission_stderr.value(ti, to, p)[c], ref.stderr_[c]) + 1e-9);
        }
    }
}

TEST(Mbsdf, ReflectionTableIsReciprocal) {
    const MbsdfBake b = bake(example("rough-plastic.json"), 6, 8, 16);
    const MbsdfTable& t = b.mbsdf.reflection;
    for (int ti = 0; ti < 6; ++ti)
        for (int to = 0; to < 6; ++to)
            for (int p = 0; p < 8; ++p)
                for (int c = 0; c < 3; ++c) EXPECT_EQ(t.at(ti, to, p)[c], t.at(to, ti, p)[c]);
    std::mt19937_64 g(9);
    for (int k = 0; k < 100; ++k) {
        const Vec3 a = random_above(g), c = random_above(g);
        const Spectrum f = b.mbsdf.eval(a, c), r = b.mbsdf.eval(c, a);
        for (std::size_t ch = 0; ch < 3; ++ch) EXPECT_NEAR(f[ch], r[ch], 1e-12 + 1e-12 * f[ch]);
    }
}

TEST(Mbsdf, IndependentOfThreadCount) {
    const Stack s = example("translucent-sheet.json");
    const std::string all = serialize_mbsdf(bake(s, 3, 4, 16, 7).mbsdf);
    std::string one;
    {
        tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        one = serialize_mbsdf(bake(s, 3, 4, 16, 7).mbsdf);
    }
    EXPECT_EQ(all, one);
    EXPECT_NE(all, serialize_mbsdf(bake(s, 3, 4, 16, 8).mbsdf));  // the seed matters
}

TEST(Mbsdf, AnisotropicStackIsRefused) {
    const Stack s = stack_from(R"({"layers": [{"type": "conductor", "reflectance": 0.9, "roughness": [0.1, 0.3]}]})");
    EXPECT_THROW(bake(s, 3, 4, 4), MbsdfError);
    EXPECT_NE(mbsdf_anisotropy(s).find("layers[0]"), std::string::npos);
}

// Little-endian fields read straight from the bytes.
std::uint32_t u32_at(const std::string& b, std::size_t at) {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= std::uint32_t(static_cast<unsigned char>(b[at + std::size_t(k)])) << (8 * k);
    return v;
}
float f32_at(const std::string& b, std::size_t at) {
    const std::uint32_t v = u32_at(b, at);
    float f;
    std::memcpy(&f, &v, 4);
    return f;
}

struct Layout {
    std::vector<std::string> metadata;
    std::size_t refl_at = 0, trans_at = 0;  ///< offsets of the first float of each block (0: absent)
};
// The spec's structure: magic line, key="value" lines, then tagged binary blocks.
Layout check_structure(const std::string& b, int nt, int np, bool transmission) {
    Layout l;
    const std::string magic = "NVIDIA ARC MBSDF V1\n";
    EXPECT_EQ(magic.size(), 20u);
    EXPECT_EQ(b.substr(0, 20), magic);
    std::size_t at = 20;
    const std::string refl = "MBSDF_DATA_REFLECTION=\n", trans = "MBSDF_DATA_TRANSMISSION=\n";
    while (b.compare(at, refl.size(), refl) != 0) {
        const std::size_t nl = b.find('\n', at);
        EXPECT_NE(nl, std::string::npos);
        if (nl == std::string::npos) return l;
        const std::string line = b.substr(at, nl - at);
        EXPECT_LT(line.size() + 1, 1024u);  // the MDL SDK's line buffer
        EXPECT_NE(line.find("=\""), std::string::npos) << line;
        EXPECT_EQ(line.back(), '"') << line;
        for (unsigned char c : line) EXPECT_TRUE(c >= 0x20 && c <= 0x7e);
        l.metadata.push_back(line);
        at = nl + 1;
    }
    const std::size_t block = 12 + std::size_t(nt) * nt * np * 12;
    at += refl.size();
    EXPECT_EQ(u32_at(b, at), 1u);  // RGB
    EXPECT_EQ(u32_at(b, at + 4), std::uint32_t(nt));
    EXPECT_EQ(u32_at(b, at + 8), std::uint32_t(np));
    l.refl_at = at + 12;
    at += block;
    if (transmission) {
        EXPECT_EQ(b.substr(at, trans.size()), trans);
        at += trans.size();
        EXPECT_EQ(u32_at(b, at), 1u);
        EXPECT_EQ(u32_at(b, at + 4), std::uint32_t(nt));
        EXPECT_EQ(u32_at(b, at + 8), std::uint32_t(np));
        l.trans_at = at + 12;
        at += block;
    }
    EXPECT_EQ(at, b.size());  // nothing after the last block
    return l;
}

bool has_meta(const Layout& l, const std::string& key) {
    for (const auto& m : l.metadata)
        if (m.rfind(key + "=\"", 0) == 0) return true;
    return false;
}

TEST(Mbsdf, CliFileFollowsTheSpecification) {
    TempDir dir;
    const std::string sheet = std::string(STRATA_SOURCE_DIR) + "/examples/materials/translucent-sheet.json";
    const std::string out = dir.file("sheet.mbsdf"), se = dir.file("se.exr");
    const CliOutput r =
        run_cli("bake '" + sheet + "' -o '" + out + "' --resolution 3,5 --samples 8 --seed 4 --stderr '" + se + "' --json");
    ASSERT_EQ(r.exit_code(), 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["file"], out);
    EXPECT_EQ(j["reflection"], true);
    EXPECT_EQ(j["transmission"], true);
    EXPECT_EQ(j["resolution"], nlohmann::json({3, 5}));
    EXPECT_EQ(j["samples"], 8);
    EXPECT_TRUE(j.contains("method") && j.contains("seconds") && j.contains("max_stderr"));
    EXPECT_TRUE(std::filesystem::exists(se));

    const std::string b = read_bytes(out);
    const Layout l = check_structure(b, 3, 5, true);
    for (const char* key : {"generator", "material", "method", "samples_per_value", "seed", "resolution"})
        EXPECT_TRUE(has_meta(l, key)) << key;
    EXPECT_TRUE(has_meta(l, "material"));
    // The values: finite, >= 0, and the reader's (cell (ti, to, p) at the spec's offset).
    const Mbsdf m = parse_mbsdf(b);
    EXPECT_EQ(m.meta("samples_per_value"), "8");
    EXPECT_EQ(m.meta("material"), "thin translucent sheet");
    for (int ti = 0; ti < 3; ++ti)
        for (int to = 0; to < 3; ++to)
            for (int p = 0; p < 5; ++p)
                for (int c = 0; c < 3; ++c) {
                    const std::size_t off = 12 * (std::size_t(ti) * 5 * 3 + std::size_t(to) * 5 + std::size_t(p)) + 4 * std::size_t(c);
                    const float fr = f32_at(b, l.refl_at + off), ft = f32_at(b, l.trans_at + off);
                    EXPECT_TRUE(std::isfinite(fr) && fr >= 0 && std::isfinite(ft) && ft >= 0);
                    EXPECT_EQ(fr, m.reflection.at(ti, to, p)[c]);
                    EXPECT_EQ(ft, m.transmission.at(ti, to, p)[c]);
                }

    // An opaque material: a reflection block only.
    const std::string lam = dir.file("lambert.json");
    write_bytes(lam, kLambert);
    ASSERT_EQ(run_cli("bake '" + lam + "' -o '" + dir.file("l.mbsdf") + "' --resolution 2 --samples 2 --json").exit_code(), 0);
    check_structure(read_bytes(dir.file("l.mbsdf")), 2, 4, false);  // PHI defaults to 2 THETA
    EXPECT_EQ(run_cli("bake --check '" + dir.file("l.mbsdf") + "' --json").exit_code(), 0);
}

TEST(Mbsdf, SmoothTopIsReportedAsExcluded) {
    TempDir dir;
    const std::string plastic = std::string(STRATA_SOURCE_DIR) + "/examples/materials/plastic.json";
    const std::string out = dir.file("p.mbsdf");
    const CliOutput r = run_cli("bake '" + plastic + "' -o '" + out + "' --resolution 2 --samples 2 --json 2>/dev/null");
    ASSERT_EQ(r.exit_code(), 0);
    EXPECT_EQ(nlohmann::json::parse(r.out)["delta_excluded"], true);
    EXPECT_EQ(read_mbsdf(out).meta("delta_lobes").rfind("excluded: the smooth top interface", 0), 0u);
}

TEST(Mbsdf, CorruptedFilesAreRefused) {
    TempDir dir;
    const Mbsdf m = bake(example("translucent-sheet.json"), 2, 3, 4).mbsdf;
    const std::string good = serialize_mbsdf(m);
    EXPECT_NO_THROW(parse_mbsdf(good));
    const std::size_t refl = good.find("MBSDF_DATA_REFLECTION=\n") + 23;  // the block's type field
    auto patched_u32 = [&](std::size_t at, std::uint32_t v) {
        std::string b = good;
        for (int k = 0; k < 4; ++k) b[at + std::size_t(k)] = char((v >> (8 * k)) & 0xff);
        return b;
    };
    auto patched_f32 = [&](std::size_t at, float f) {
        std::uint32_t v;
        std::memcpy(&v, &f, 4);
        return patched_u32(at, v);
    };
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"empty", ""},
        {"header only", "NVIDIA ARC MBSDF V1\n"},
        {"bad header", "NVIDIA ARC MBSDF V2\n" + good.substr(20)},
        {"truncated by one byte", good.substr(0, good.size() - 1)},
        {"truncated in the reflection block", good.substr(0, refl + 30)},
        {"trailing bytes", good + "x"},
        {"theta resolution too large", patched_u32(refl + 4, 3)},
        {"phi resolution too small", patched_u32(refl + 8, 2)},
        {"zero resolution", patched_u32(refl + 4, 0)},
        {"huge resolution", patched_u32(refl + 4, 0xffffffffu)},
        {"unknown value type", patched_u32(refl, 2)},
        {"NaN", patched_f32(refl + 12 + 8, std::nanf(""))},
        {"infinite", patched_f32(refl + 12, INFINITY)},
        {"negative", patched_f32(refl + 16, -0.5f)},
        {"bad tag", [&] {
             std::string b = good;
             b.replace(refl - 23, 23, "MBSDF_DATA_REFLECTXON=\n");
             return b;
         }()},
        {"metadata without quotes", "NVIDIA ARC MBSDF V1\nkey=value\n" + good.substr(20)},
    };
    for (std::size_t k = 0; k < bad.size(); ++k) {
        const auto& [what, bytes] = bad[k];
        EXPECT_THROW(parse_mbsdf(bytes, what), MbsdfError) << what;
        const std::string f = dir.file("bad" + std::to_string(k) + ".mbsdf");
        write_bytes(f, bytes);
        EXPECT_EQ(run_cli("bake --check '" + f + "' 2>/dev/null").exit_code(), 1) << what;
    }
    EXPECT_THROW(read_mbsdf(dir.file("missing.mbsdf")), MbsdfError);
    // The older reflection tag MBSDF_DATA= is the same block.
    std::string old = good;
    old.replace(refl - 23, 23, "MBSDF_DATA=\n");
    EXPECT_EQ(parse_mbsdf(old).reflection.rgb, m.reflection.rgb);
}

TEST(Mbsdf, MetadataRoundTrip) {
    Mbsdf m = bake(stack_from(kLambert), 2, 2, 1).mbsdf;
    m.metadata = {{"name", "a \"quoted\"\nline \\ here"}, {"utf8", "caf\xc3\xa9"}, {"long", std::string(5000, 'x')}};
    const Mbsdf r = parse_mbsdf(serialize_mbsdf(m));
    ASSERT_EQ(r.metadata.size(), 3u);
    EXPECT_EQ(r.meta("name"), "a \"quoted\"\nline \\ here");
    EXPECT_EQ(r.meta("utf8"), "caf??");  // printable ASCII only
    EXPECT_LT(r.meta("long").size(), 1024u);  // kept within the SDK's line buffer
    m.metadata = {{"bad key", "v"}};
    EXPECT_THROW(serialize_mbsdf(m), MbsdfError);
}

TEST(Mbsdf, CliRefusesBadInput) {
    TempDir dir;
    const std::string lam = dir.file("lambert.json"), aniso = dir.file("aniso.json"), out = dir.file("o.mbsdf");
    write_bytes(lam, kLambert);
    write_bytes(aniso, R"({"layers": [{"type": "conductor", "reflectance": 0.9, "roughness": [0.1, 0.3]}]})");
    auto code = [&](const std::string& args) { return run_cli("bake " + args + " 2>/dev/null").exit_code(); };
    EXPECT_EQ(code("'" + lam + "' -o '" + out + "' --resolution 1"), 2);
    EXPECT_EQ(code("'" + lam + "' -o '" + out + "' --resolution 4,1"), 2);
    EXPECT_EQ(code("'" + lam + "' -o '" + out + "' --resolution 5000"), 2);
    EXPECT_EQ(code("'" + lam + "' -o '" + out + "' --resolution 512,1024"), 2);  // 2^28 cells
    EXPECT_EQ(code("'" + lam + "' -o '" + out + "' --resolution x"), 2);
    EXPECT_EQ(code("'" + lam + "' -o '" + out + "' --samples 0"), 2);
    EXPECT_EQ(code("'" + lam + "' -o '" + out + "' --method fast"), 2);
    EXPECT_EQ(code("'" + lam + "' -o '" + out + "' --stderr se.png"), 2);
    EXPECT_EQ(code("'" + lam + "'"), 2);  // no -o
    EXPECT_EQ(code("'" + aniso + "' -o '" + out + "' --resolution 2"), 1);
    EXPECT_FALSE(std::filesystem::exists(out));
    // An unwritable destination: exit 1, and no temporary file left beside it.
    EXPECT_EQ(code("'" + lam + "' -o '" + dir.file("no/such/dir.mbsdf") + "' --resolution 2 --samples 1"), 1);
    EXPECT_EQ(code("'" + lam + "' -o '" + dir.path.string() + "' --resolution 2 --samples 1"), 1);  // a directory
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path)) ++entries;
    EXPECT_EQ(entries, 2u);  // the two material files
}

}  // namespace
}  // namespace strata::test
