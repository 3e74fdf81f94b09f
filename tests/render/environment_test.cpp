// Environments (strata/preview/environment.h): a rotated map samples,
// evaluates and reports densities consistently; its pdf integrates to one;
// whole turns and compositions give back the same lighting; the rotation
// turns the way the header says; a uniform environment ignores it; and the
// built-in studio has the layout and the exposure docs/render.md promises.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "strata/constants.h"
#include "strata/preview/environment.h"

namespace strata::preview {
namespace {

// Rotation about +y by a, right-handed (+x toward -z), written out here
// rather than taken from the code under test.
Vec3 turn(const Vec3& d, double a) {
    return {std::cos(a) * d.x + std::sin(a) * d.z, d.y, -std::sin(a) * d.x + std::cos(a) * d.z};
}

// Uniform directions on the sphere from a fixed low-discrepancy-free LCG.
struct Directions {
    std::uint64_t state = 0x9e3779b97f4a7c15ull;
    double next01() {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return double(state >> 11) * 0x1.0p-53;
    }
    Vec3 next() {
        const double z = 1 - 2 * next01(), phi = kTwoPi * next01(), r = std::sqrt(std::max(0.0, 1 - z * z));
        return {r * std::cos(phi), r * std::sin(phi), z};
    }
};

TEST(Environment, RotatedSampleAgreesWithEvalAndPdf) {
    const Environment env = Environment::studio(128).rotated(0.7);
    Directions rng;
    int valid = 0;
    for (int i = 0; i < 20000; ++i) {
        const EnvSample s = env.sample(rng.next01(), rng.next01());
        if (!(s.pdf > 0)) continue;
        ++valid;
        EXPECT_NEAR(length(s.wi), 1.0, 1e-12);
        EXPECT_NEAR(s.pdf, env.pdf(s.wi), 1e-9 * s.pdf) << i;
        EXPECT_EQ(s.L, env.eval(s.wi)) << i;
    }
    EXPECT_GT(valid, 19900);
}

TEST(Environment, RotatedPdfIntegratesToOne) {
    for (double a : {0.0, 0.7, -2.4}) {
        const Environment env = Environment::studio(128).rotated(a);
        // Over uniform directions: E[pdf * 4 pi] = 1.
        Directions rng;
        const int n = 1 << 19;
        double s1 = 0, s2 = 0;
        for (int i = 0; i < n; ++i) {
            const double x = env.pdf(rng.next()) * 4 * kPi;
            s1 += x, s2 += x * x;
        }
        double mean = s1 / n, sigma = std::sqrt((s2 / n - mean * mean) / (n - 1));
        EXPECT_NEAR(mean, 1.0, 4 * sigma) << "angle " << a << " sigma " << sigma;
        // Over the environment's own samples: E[1 / pdf] = 4 pi, the solid
        // angle of its support (every studio direction has some light).
        s1 = s2 = 0;
        for (int i = 0; i < n; ++i) {
            const EnvSample s = env.sample(rng.next01(), rng.next01());
            const double x = s.pdf > 0 ? 1 / s.pdf : 0;
            s1 += x, s2 += x * x;
        }
        mean = s1 / n, sigma = std::sqrt((s2 / n - mean * mean) / (n - 1));
        EXPECT_NEAR(mean, 4 * kPi, 4 * sigma) << "angle " << a << " sigma " << sigma;
    }
}

TEST(Environment, RotatedEvalIsTheOriginalAtTheTurnedDirection) {
    const Environment env = Environment::studio(128);
    Directions rng;
    for (double a : {0.3, kPi / 2, -1.9, 3.0}) {
        const Environment r = env.rotated(a);
        for (int i = 0; i < 2000; ++i) {
            const Vec3 d = rng.next();
            EXPECT_EQ(r.eval(turn(d, a)), env.eval(d)) << a;
            EXPECT_NEAR(r.pdf(turn(d, a)), env.pdf(d), 1e-12 * env.pdf(d)) << a;
        }
    }
}

TEST(Environment, WholeTurnsAndCompositionsGiveTheSameLighting) {
    const Environment env = Environment::studio(128);
    const Environment full = env.rotated(kTwoPi), back = env.rotated(-3 * kTwoPi);
    EXPECT_EQ(full.rotation(), 0.0);
    EXPECT_EQ(back.rotation(), 0.0);
    const Environment ab = env.rotated(1.0).rotated(2.5), sum = env.rotated(3.5);
    const Environment there_and_back = env.rotated(0.4).rotated(-0.4);
    EXPECT_NEAR(ab.rotation(), 3.5 - kTwoPi, 1e-12);  // kept in (-pi, pi]
    Directions rng;
    int differ = 0;
    for (int i = 0; i < 4000; ++i) {
        const Vec3 d = rng.next();
        EXPECT_EQ(full.eval(d), env.eval(d));
        EXPECT_EQ(back.eval(d), env.eval(d));
        EXPECT_EQ(there_and_back.eval(d), env.eval(d));
        EXPECT_NEAR(ab.pdf(d), sum.pdf(d), 1e-12 * sum.pdf(d));
        differ += !(ab.eval(d) == sum.eval(d));
    }
    EXPECT_EQ(differ, 0);
    const EnvSample s = full.sample(0.3, 0.6), t = env.sample(0.3, 0.6);
    EXPECT_EQ(s.wi.x, t.wi.x);
    EXPECT_EQ(s.wi.z, t.wi.z);
    EXPECT_EQ(s.pdf, t.pdf);
}

TEST(Environment, PositiveAnglesTurnCounterClockwiseSeenFromAbove) {
    // A dim map with one bright patch toward +x (u = 0.75, v = 0.5).
    Image img(64, 32);
    std::fill(img.rgb.begin(), img.rgb.end(), 0.1f);
    for (int y = 14; y < 18; ++y)
        for (int x = 44; x < 52; ++x)
            for (int c = 0; c < 3; ++c) img.at(x, y)[c] = 100;
    const Environment env = Environment::from_image(img);
    ASSERT_EQ(env.eval({1, 0, 0})[0], 100);
    // A quarter turn counter-clockwise seen from above (+y toward the
    // viewer, +x to the right, so -z is up on the page): +x goes to -z.
    const Environment r = env.rotated(kPi / 2);
    EXPECT_EQ(r.eval({0, 0, -1})[0], 100);
    EXPECT_NEAR(r.eval({1, 0, 0})[0], 0.1, 1e-6);
    EXPECT_NEAR(r.eval({0, 0, 1})[0], 0.1, 1e-6);
    // And its samples go there too.
    Directions rng;
    int toward = 0;
    for (int i = 0; i < 1000; ++i) toward += r.sample(rng.next01(), rng.next01()).wi.z < -0.9;
    EXPECT_GT(toward, 900);
}

TEST(Environment, UniformIgnoresRotation) {
    const Environment env = Environment::uniform(Spectrum(0.7)), r = env.rotated(1.2);
    const Vec3 d = normalize(Vec3{0.3, -0.5, 0.8});
    EXPECT_EQ(r.eval(d), env.eval(d));
    EXPECT_EQ(r.pdf(d), 1 / (4 * kPi));
    for (double u : {0.1, 0.5, 0.93}) {
        const EnvSample a = env.sample(u, 1 - u), b = r.sample(u, 1 - u);
        EXPECT_EQ(a.wi, b.wi);
        EXPECT_EQ(a.L, b.L);
        EXPECT_EQ(a.pdf, b.pdf);
    }
}

// Radiance-weighted cosine over the sphere, by a midpoint rule in (theta,
// phi) on the test's own grid: E(n) / pi.
double cosine_mean(const Environment& env, const Vec3& n) {
    const int nt = 360, np = 720;
    double sum = 0;
    for (int i = 0; i < nt; ++i) {
        const double theta = (i + 0.5) * kPi / nt;
        for (int j = 0; j < np; ++j) {
            const double phi = (j + 0.5) * kTwoPi / np;
            const Vec3 d{std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
            const double c = dot(d, n);
            if (c > 0) sum += env.eval(d).average() * c * std::sin(theta) * (kPi / nt) * (kTwoPi / np);
        }
    }
    return sum / kPi;
}

TEST(Environment, StudioHasLargeLightsAndAWellExposedKey) {
    const Environment env = Environment::studio();
    const Vec3 key = normalize(Vec3{-1, 0.75, 1}), fill = normalize(Vec3{1, 0.2, 0.55});
    const Vec3 rim = normalize(Vec3{0.3, 0.7, -1});
    const double backdrop = env.eval(normalize(Vec3{0, 0.3, -1})).average();
    // Large: still lit 20 degrees from each light's centre, along its width.
    for (const Vec3& c : {key, fill, rim}) {
        const Vec3 side = normalize(cross(Vec3{0, 1, 0}, c));
        const Vec3 off = normalize(c * std::cos(20 * kPi / 180) + side * std::sin(20 * kPi / 180));
        EXPECT_GT(env.eval(c).average(), 3 * backdrop);
        EXPECT_GT(env.eval(off).average(), 3 * backdrop);
    }
    EXPECT_GT(env.eval(key).average(), 2 * env.eval(fill).average());   // the fill is dimmer
    EXPECT_GT(env.eval(key)[0], env.eval(key)[2]);                      // warm key
    EXPECT_LT(env.eval(fill)[0], env.eval(fill)[2]);                    // cool fill
    // The backdrop: dark floor, a brighter band at the horizon, mid grey overhead.
    const double floor = env.eval(normalize(Vec3{0, -1, 0.2})).average();
    const double horizon = env.eval(normalize(Vec3{0, 0.01, -1})).average();
    const double high = env.eval(normalize(Vec3{0, 2, -1})).average();
    EXPECT_LT(floor, 0.1);
    EXPECT_GT(horizon, 1.5 * high);
    EXPECT_GT(high, 2 * floor);
    // A 0.5-albedo Lambertian surface facing the key reflects 0.5 E / pi:
    // well exposed through the default view at exposure 0.
    const double facing_key = 0.5 * cosine_mean(env, key);
    EXPECT_GT(facing_key, 0.5);
    EXPECT_LT(facing_key, 0.8);
}

}  // namespace
}  // namespace strata::preview
