// How close is pdf() to the density sample() really draws? The L1 distance
// between the two, measured on a (theta, phi) grid for every example
// material with the default fit, printed and bounded (a regression guard).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "strata/bsdf.h"
#include "strata/material_io.h"
#include "support/entry_density.h"
#include "support/sphere_histogram.h"

namespace strata::test {
namespace {

struct L1 {
    double distance = 0, noise_floor = 0;
};

// Both densities are those of successful non-delta samples, so each bin
// mass is a probability; the noise floor is the expected L1 of a histogram
// of this size against its own exact density.
L1 l1_distance(const LayeredBSDF& bsdf, const Vec3& wo, int n) {
    const SphereGrid grid(45, 90);
    const Stack& st = bsdf.stack();
    const Interface& entry = st.interface(wo.z > 0 ? 0 : st.num_interfaces() - 1);
    const double S = bsdf.pdf_model().success_probability(wo);
    auto exits = [&](const Vec3& w) { return st.num_interfaces() == 1 || w.z * wo.z > 0; };
    const bool exact_entry = !entry.delta();
    std::vector<double> model = grid.integrate(
        [&](const Vec3& w) {
            const double p = bsdf.pdf(wo, w);
            return exact_entry && exits(w) ? p - entry.pdf(wo, w) / S : p;
        },
        3);
    if (exact_entry) {  // the possibly sharp first-exit lobe, by sampling it (its law: entry_density.h)
        Rng rng(3, 1);
        const int m = 1 << 21;
        sample_entry_density(entry, wo, m, rng, [&](const Vec3& w, double weight) {
            if (exits(w)) model[std::size_t(grid.bin(w))] += weight / m / S;
        });
    }
    std::vector<double> actual(model.size(), 0.0);
    Rng rng(77, 7);
    int ok = 0;
    for (int i = 0; i < n; ++i) {
        const auto s = bsdf.sample(wo, rng);
        if (!s) continue;
        ++ok;
        if (!s->delta) actual[std::size_t(grid.bin(s->wi))] += 1;
    }
    L1 r;
    for (std::size_t b = 0; b < model.size(); ++b) {
        const double a = actual[b] / ok;
        r.distance += std::abs(model[b] - a);
        r.noise_floor += std::sqrt(2 * a / (3.14159265358979 * ok));
    }
    return r;
}

// The default fit (3-10 ms a material) and round 1's larger one (0.1-0.5 s),
// which a renderer with few materials may choose for closer MIS weights.
void expect_close_on_the_examples(const BSDFOptions& options, double bound, const char* fit) {
    for (const char* name : {"plastic", "rough-plastic", "coated-gold", "lacquered-copper", "car-paint",
                             "translucent-sheet", "semi-infinite", "frosted-glass", "pastel-satin"}) {
        const LayeredBSDF bsdf(
            Stack(load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json")), options);
        for (double theta : {20.0, 60.0}) {
            const L1 r = l1_distance(bsdf, direction_from_degrees(theta, 10), 400000);
            std::printf("[ L1 ] %-7s fit  %-18s theta_o %4.0f  L1 = %.4f  (histogram noise floor %.4f)\n", fit, name,
                        theta, r.distance, r.noise_floor);
            EXPECT_LT(r.distance, bound) << name << ", " << fit << " fit";
        }
    }
}

TEST(PdfQuality, L1DistanceToTheSampledDensityOnTheExamples) {
    expect_close_on_the_examples({}, 0.35, "default");  // measured 0.12-0.31 (noise floor 0.04-0.09)
}

// A mirror-symmetric sheet fits its side above only and serves light from
// below with the same tables (PdfModel's constructor): checked here against
// what sample() draws from below, which knows nothing of the shortcut.
TEST(PdfQuality, MirroredSideOfSymmetricSheetsMatchesTheSampledDensity) {
    for (const char* name : {"translucent-sheet", "frosted-glass"}) {
        const LayeredBSDF bsdf(
            Stack(load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json")), {});
        ASSERT_TRUE(mirror_symmetric(bsdf.stack())) << name;
        for (double theta : {160.0, 120.0}) {
            const L1 r = l1_distance(bsdf, direction_from_degrees(theta, 10), 400000);
            std::printf("[ L1 ] mirrored  %-18s theta_o %4.0f  L1 = %.4f  (histogram noise floor %.4f)\n", name, theta,
                        r.distance, r.noise_floor);
            EXPECT_LT(r.distance, 0.35) << name;  // the bound of the fitted sides above
        }
    }
}

TEST(PdfQuality, LargerFitIsCloser) {
    BSDFOptions o;
    o.pdf = PdfModelOptions::large();
    expect_close_on_the_examples(o, 0.2, "larger");  // measured 0.07-0.18
}

}  // namespace
}  // namespace strata::test
