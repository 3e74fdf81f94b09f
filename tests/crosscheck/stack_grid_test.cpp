// Every estimator of f against an independent arbiter, on an enumerated grid
// of stack classes (stack_grid.h), one test per class.
//
// The arbiter is the analog walk: scatter_walk from wi in Importance mode
// follows the light with no next-event estimation, so the weighted fraction of
// its exits landing in a small cone C (delta-flagged exits left out: eval never
// contains delta lobes) estimates
//     E(C) = int_C f(wi, wo) |cos theta_o| dwo.
// uni (eval_uni), uni from the light side (eval_walk, Importance) and bdpt
// (eval_bdpt) each estimate the same integral by Monte Carlo over directions
// drawn uniformly in C. Each must agree with the arbiter within 4 combined
// standard errors (test::agree). Where only specular paths exist (all_delta)
// the arbiter must count no exit and every estimate must be exactly zero.
// Elsewhere an arbiter value of zero is a count that came out zero, not a
// proof that f vanishes: its error is then the count's (arbiter_for), and a
// positive estimate below what the walks could resolve passes. Also per class:
// uni and bdpt reciprocity at one reflection and one transmission pair, no NaN/inf or
// negative sample and no invalid sample, and no disagreement between the
// pilots of choose_method; safety-capped walks are reported.
//
// Power: sample counts follow from short pilot runs (discarded, so that the
// counts of the tested run depend on nothing it measures): 2% relative error
// for the arbiter on the dimmest cone that is not tiny, capped at kMaxWalks
// walks, and for each estimator on each cone 1.5% in the full grid, 2% in the
// reduced one (CI's 30-minute budget). Where the cap does not bind a 10% bias
// (11% in the reduced grid) is a 4-sigma failure; on dim cones the cap leaves
// the arbiter at 3-7%, and only larger biases fail there.
//
// Environment: STRATA_GRID=full selects the full grid (scripts/crosscheck);
// STRATA_TEST_SCALE multiplies every sample count, and below 1 (the sanitizer
// stage) runs only kSmokeClasses; STRATA_GRID_PRECISION sets the
// estimators' relative error per cone; STRATA_GRID_CSV=file appends one
// tab-separated line per (cone, estimator): values, errors, counts, z, verdict.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "crosscheck/stack_grid.h"
#include "robustness/robust_common.h"
#include "strata/constants.h"
#include "strata/estimators.h"
#include "strata/frame.h"
#include "support/cone.h"
#include "support/stats.h"

using namespace strata;
namespace grid = strata::test::grid;

namespace strata::test::grid {
// gtest prints the parameter in test lists and failures; the material itself is in every failure's trace.
inline void PrintTo(const StackClass& c, std::ostream* os) { *os << c.name(); }
}  // namespace strata::test::grid

namespace {

constexpr double kConeHalfAngleDeg = 5;
/// Relative standard errors aimed at: the analog walk is the expensive side
/// (its walks are shared by every cone of a light, but few land in any one),
/// so the estimators, cheap per cone, are pushed further in the full grid:
/// sqrt(2^2 + 1.5^2) = 2.5%. The reduced grid, run by CI, aims at 2% (2.8%
/// combined) for 0.56x the estimators' samples.
constexpr double kArbiterRel = 0.02;
double estimator_rel();
/// Cone values below this are "tiny" (f|cos| averaging below ~0.004 per sr):
/// still compared, but they set no sample counts and are left out of the power figures.
constexpr double kTiny = 1e-4;
/// Sample counts (times STRATA_TEST_SCALE). The analog walk's cost is what
/// the 4-minute budget of the reduced grid is spent on: one walk in ~100 or
/// fewer lands in a 5-degree cone, so its cap limits the dimmest cones.
constexpr std::uint64_t kPilotWalks = 1 << 14, kMinWalks = 1 << 17, kMaxWalks = 1 << 20;
constexpr std::uint64_t kPilotSamples = 1 << 10, kMinSamples = 1 << 12, kMaxSamples = 1 << 16;
constexpr std::uint64_t kReciprocitySamples = 1 << 13;

/// Classes run at STRATA_TEST_SCALE < 1: one of each size, each base kind once.
const std::vector<std::string> kSmokeClasses = {
    "rough0.3",
    "smooth|clear|diffuse",
    "glossy0.02|scatter|smooth",
    "matched0.3|chroma|metal0.3",
    "smooth|clear|smooth|clear|diffuse",  // the first clear coat a user wrote
    "multi0.3|scatter|multimetal0.3",     // both multiple-scattering kinds
};

double scale() { return robust::test_scale(); }
std::uint64_t scaled(std::uint64_t n, std::uint64_t at_least) { return robust::scaled(n, at_least); }
bool full_grid_requested() {
    const char* g = std::getenv("STRATA_GRID");
    return g && std::string(g) == "full";
}
std::vector<grid::StackClass> classes() { return full_grid_requested() ? grid::full_grid() : grid::reduced_grid(); }
// STRATA_GRID_PRECISION overrides the estimators' relative error per cone
// (0.005-0.1), e.g. 0.02 for the whole grid in about half the time.
double estimator_rel() {
    if (const char* p = std::getenv("STRATA_GRID_PRECISION")) {
        const double rel = std::atof(p);
        if (rel >= 0.005 && rel <= 0.1) return rel;
    }
    return full_grid_requested() ? 0.015 : 0.02;
}

/// FNV-1a of "class/run": every run's seed follows its class and its own name
/// (light, cone, estimator, pilot or main), not its place in the grid or in the
/// test, so the reduced and the full grid test a class identically, and adding
/// a cone reseeds nothing else.
std::uint64_t run_seed(const std::string& s) {
    std::uint64_t h = 1469598103934665603ULL;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
    return h;
}

/// A cone with a name for the messages.
struct Cone : test::Cone {
    std::string what;
};
Cone cone(std::string what, double theta, double phi) {
    return {test::cone_deg(theta, phi, kConeHalfAngleDeg), std::move(what)};
}

/// One incident direction and the cones it is checked in.
struct Light {
    std::string what;
    Vec3 wi;
    std::vector<Cone> cones;
};
std::vector<Light> lights(const Stack& stack) {
    // From above at 30 degrees: the mirror direction (30, 180) lies inside the
    // near-specular cone, and so does the straight-through one (150, 180) of
    // equal exteriors inside the near-straight cone: delta exits are left out
    // by their flag, so those cones see the glossy lobes around them. From
    // below, one cone of each kind (the analog walks are the cost).
    Light top{"light above (30,0)", direction_from_degrees(30, 0),
              {cone("R off-specular (15,90)", 15, 90), cone("R near-specular (33,180)", 33, 180),
               cone("R grazing (80,160)", 80, 160)}};
    if (!stack.transmissive()) return {top};
    top.cones.push_back(cone("T near-straight (153,180)", 153, 180));
    top.cones.push_back(cone("T off-straight (170,90)", 170, 90));
    top.cones.push_back(cone("T grazing (100,180)", 100, 180));
    Light below{"light below (150,0)", direction_from_degrees(150, 0),
                {cone("R near-specular (147,180)", 147, 180), cone("T near-straight (27,180)", 27, 180)}};
    return {top, below};
}

/// Everything a Monte Carlo run saw besides its mean.
struct Health {
    Diagnostics diag;
    std::uint64_t bad = 0;  ///< samples that were NaN, infinite or negative
};
using LocalHealth = tbb::enumerable_thread_specific<Health>;
Health combine(LocalHealth& local) {
    Health h;
    for (const Health& l : local) {
        h.diag += l.diag;
        h.bad += l.bad;
    }
    return h;
}

/// The analog walk's exits in one cone: per walk, weight * 1{exit in cone, not delta} (misses included).
struct Tally {
    test::Measured value;     ///< mean and its sample standard error
    std::uint64_t hits = 0;   ///< exits counted
    Spectrum weight_ratio{1};  ///< sum w^2 / sum w over the hits: the typical weight of one hit
};
/// Every cone of a light at once, from one set of walks.
std::vector<Tally> analog_tally(const Stack& stack, const Light& light, std::uint64_t walks, std::uint64_t seed,
                                Health& health) {
    constexpr std::uint64_t kChunk = 4096;
    const std::size_t nc = light.cones.size();
    const std::uint64_t chunks = (walks + kChunk - 1) / kChunk;
    // Per chunk and cone (the last slot: every non-delta exit), merged in chunk order.
    struct Sums {
        Spectrum w{0.0}, w2{0.0};
        std::uint64_t hits = 0;
    };
    std::vector<std::vector<Sums>> sums(chunks, std::vector<Sums>(nc + 1));
    LocalHealth local;
    tbb::parallel_for(std::uint64_t(0), chunks, [&](std::uint64_t c) {
        Rng rng(seed, 0x9e3779b97f4a7c15ULL + c);
        Health& h = local.local();
        const std::uint64_t n = std::min(kChunk, walks - c * kChunk);
        for (std::uint64_t i = 0; i < n; ++i) {
            const auto s = scatter_walk(stack, light.wi, TransportMode::Importance, rng, {}, &h.diag);
            if (!s || s->delta) continue;
            if (!robust::finite_non_negative(s->weight)) {
                ++h.bad;
                continue;
            }
            // Zero weights count as misses: walks through an albedo-0 slab make (dead) medium vertices.
            if (s->weight.max() == 0) continue;
            for (std::size_t k = 0; k <= nc; ++k)
                if (k == nc || light.cones[k].contains(s->w)) {
                    sums[c][k].w += s->weight;
                    sums[c][k].w2 += s->weight * s->weight;
                    ++sums[c][k].hits;
                }
        }
    });
    const Health h = combine(local);
    health.diag += h.diag;
    health.bad += h.bad;
    std::vector<Sums> total(nc + 1);
    for (std::uint64_t c = 0; c < chunks; ++c)
        for (std::size_t k = 0; k <= nc; ++k) {
            total[k].w += sums[c][k].w;
            total[k].w2 += sums[c][k].w2;
            total[k].hits += sums[c][k].hits;
        }
    auto ratio = [](const Sums& s) {
        Spectrum r(1.0);
        for (std::size_t ch = 0; ch < Spectrum::size(); ++ch)
            if (s.w[ch] > 0) r[ch] = s.w2[ch] / s.w[ch];
        return r;
    };
    std::vector<Tally> out(nc);
    const double n = double(walks);
    for (std::size_t k = 0; k < nc; ++k) {
        const Spectrum mean = total[k].w / n;
        const Spectrum var = map(total[k].w2 / n - mean * mean, [n](double v) { return std::max(0.0, v) / (n - 1); });
        out[k].value = test::Measured(mean, sqrt(var));
        out[k].hits = total[k].hits;
        // A cone without hits borrows the typical weight of every non-delta exit.
        out[k].weight_ratio = ratio(total[k].hits > 0 ? total[k] : total[nc]);
    }
    return out;
}

/// The tally's error for a comparison with a value `other`: the larger of its
/// sample error and the error its count would have if the larger of the two
/// values were right, sqrt(value * (sum w^2 / sum w) / walks). From a handful
/// of hits (or none) the sample error understates the truth exactly when the
/// count came out low; counting tests take their variance from the expected
/// count for that reason (as chi-square does). With thousands of hits the two
/// coincide. Below kFewHits the per-channel weights of the few hits say little
/// about other paths' colours (one red-heavy copper path, say), so every
/// channel takes the largest typical weight.
constexpr std::uint64_t kFewHits = 30;
test::Measured arbiter_for(const Tally& t, const test::Measured& other, std::uint64_t walks) {
    test::Measured a = t.value;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        const double v = std::max({t.value.mean[c], other.mean[c], 0.0});
        const double r = t.hits < kFewHits ? t.weight_ratio.max() : t.weight_ratio[c];
        a.stderr_[c] = std::max(a.stderr_[c], std::sqrt(v * r / double(walks)));
    }
    return a;
}

using EvalFn = std::function<Spectrum(const Stack&, const Vec3& wi, const Vec3& wo, Rng&, Diagnostics*)>;
struct Estimator {
    std::string name;
    EvalFn eval;
    std::uint64_t max_samples;  ///< cap of the precision rounds (times STRATA_TEST_SCALE)
    /// Cone integrals by randomised QMC (estimate_eval's default, docs/rqmc.md)
    /// rather than i.i.d. samples: the grid checks that stratified walks stay
    /// unbiased on every class, and that the replicates' standard error is honest.
    bool rqmc = false;
};
const std::vector<Estimator>& estimators() {
    static const std::vector<Estimator> list = {
        {"uni", [](const Stack& s, const Vec3& wi, const Vec3& wo, Rng& r, Diagnostics* d) {
             return eval_uni(s, wi, wo, r, {}, d);
         }, 1 << 18, true},
        {"uni-importance", [](const Stack& s, const Vec3& wi, const Vec3& wo, Rng& r, Diagnostics* d) {
             return eval_walk(s, wi, wo, TransportMode::Importance, r, {}, d);
         }, 1 << 18},
        {"bdpt", [](const Stack& s, const Vec3& wi, const Vec3& wo, Rng& r, Diagnostics* d) {
             return eval_bdpt(s, wi, wo, r, {}, d);
         }, 1 << 16},
    };
    return list;
}

/// E(C) by uniform directions in the cone, one estimator sample each.
test::Measured cone_integral(const Estimator& e, const Stack& stack, const Vec3& wi, const Cone& cone,
                             std::uint64_t samples, std::uint64_t seed, Health& health) {
    LocalHealth local;
    const double omega = cone.solid_angle();
    auto sample = [&](Rng& rng) {
        const Vec3 wo = cone.sample(rng.next(), rng.next());
        Health& h = local.local();
        const Spectrum f = e.eval(stack, wi, wo, rng, &h.diag);
        if (!robust::finite_non_negative(f)) {
            ++h.bad;
            return Spectrum(0.0);
        }
        return f * (std::abs(wo.z) * omega);
    };
    const test::Measured m = e.rqmc ? test::rqmc_monte_carlo(samples, seed, kDefaultQmcDims, sample)
                                    : test::monte_carlo(samples, seed, sample);
    const Health h = combine(local);
    health.diag += h.diag;
    health.bad += h.bad;
    return m;
}

/// Worst relative standard error over the channels whose value is not tiny (0 if none is).
double worst_rel(const test::Measured& m) {
    double r = 0;
    for (std::size_t c = 0; c < Spectrum::size(); ++c)
        if (m.mean[c] >= kTiny) r = std::max(r, m.stderr_[c] / m.mean[c]);
    return r;
}
/// Relative standard error of an estimate m, against the larger of it and the
/// arbiter's value per channel (channels where both are tiny are left out).
double precision(const test::Measured& m, const test::Measured& arbiter) {
    double r = 0;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        const double v = std::max(m.mean[c], arbiter.mean[c]);
        if (v >= kTiny) r = std::max(r, m.stderr_[c] / v);
    }
    return r;
}
/// Two independent runs of na and nb samples as one: the pooled mean and the
/// standard error of the pooled per-sample variance (the spread between the two
/// means included).
test::Measured pool(const test::Measured& a, std::uint64_t na, const test::Measured& b, std::uint64_t nb) {
    const double n1 = double(na), n2 = double(nb), n = n1 + n2;
    test::Measured r;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        // Per-sample variances of the two runs.
        const double v1 = a.stderr_[c] * a.stderr_[c] * n1, v2 = b.stderr_[c] * b.stderr_[c] * n2;
        const double d = a.mean[c] - b.mean[c];
        const double v = ((n1 - 1) * v1 + (n2 - 1) * v2 + n1 * n2 / n * d * d) / (n - 1);
        r.mean[c] = (n1 * a.mean[c] + n2 * b.mean[c]) / n;
        r.stderr_[c] = std::sqrt(v / n);
    }
    return r;
}
/// Samples for a run to reach relative error `target`, from a pilot's, within [lo, hi].
std::uint64_t samples_for(double target, double pilot_rel, std::uint64_t pilot, std::uint64_t lo, std::uint64_t hi) {
    const double need = double(pilot) * (pilot_rel / target) * (pilot_rel / target);
    return std::clamp(std::uint64_t(need), lo, hi);
}
/// Worst relative combined error, over the channels where the arbiter's value is not tiny.
double combined_rel(const test::Measured& a, const test::Measured& b) {
    double r = 0;
    for (std::size_t c = 0; c < Spectrum::size(); ++c)
        if (a.mean[c] >= kTiny) r = std::max(r, std::hypot(a.stderr_[c], b.stderr_[c]) / a.mean[c]);
    return r;
}
double max_z(const test::Measured& a, const test::Measured& b) {
    double z = 0;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        const double s = std::hypot(a.stderr_[c], b.stderr_[c]);
        const double d = std::abs(a.mean[c] - b.mean[c]);
        z = std::max(z, s > 0 ? d / s : (d > 0 ? INFINITY : 0.0));
    }
    return z;
}

/// STRATA_GRID_CSV: one tab-separated line per (cone, estimator), written whole (parallel ctest processes append).
void csv_line(const std::string& line) {
    static std::mutex mutex;
    const char* path = std::getenv("STRATA_GRID_CSV");
    if (!path) return;
    std::lock_guard lock(mutex);
    if (FILE* f = std::fopen(path, "a")) {
        std::fwrite(line.data(), 1, line.size(), f);
        std::fclose(f);
    }
}
std::string csv_spectrum(const Spectrum& s) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.6g %.6g %.6g", s[0], s[1], s[2]);
    return buf;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
bool exactly_zero(const Spectrum& s) { return s[0] == 0 && s[1] == 0 && s[2] == 0; }
double exterior_ior(const Stack& s, const Vec3& w) { return w.z > 0 ? s.top_ior() : s.bottom_ior(); }

class StackGrid : public ::testing::TestWithParam<grid::StackClass> {};

TEST_P(StackGrid, EstimatorsAgreeWithAnalogWalk) {
    const grid::StackClass& sc = GetParam();
    const std::string name = sc.name();
    if (scale() < 1 && std::find(kSmokeClasses.begin(), kSmokeClasses.end(), name) == kSmokeClasses.end())
        GTEST_SKIP() << "STRATA_TEST_SCALE < 1 runs only the smoke classes";
    SCOPED_TRACE("material: " + sc.json().dump());
    const Stack stack(sc.desc());
    const bool zero = sc.all_delta();
    std::map<std::string, Health> health;  // per estimator, and the analog walk's

    for (const Light& light : lights(stack)) {
        // Arbiter: walks enough for the dimmest non-tiny cone, within [kMinWalks, kMaxWalks].
        const std::uint64_t pilot = scaled(kPilotWalks, 1 << 11);
        double rel = 0;
        for (const Tally& t : analog_tally(stack, light, pilot, run_seed(name + "/" + light.what + "/pilot"),
                                           health["analog walk"]))
            rel = std::max(rel, worst_rel(t.value));
        const std::uint64_t walks =
            samples_for(kArbiterRel, rel, pilot, scaled(kMinWalks, 1 << 13), scaled(kMaxWalks, 1 << 14));
        const auto t0 = std::chrono::steady_clock::now();
        const auto arbiter =
            analog_tally(stack, light, walks, run_seed(name + "/" + light.what + "/walks"), health["analog walk"]);
        const double arbiter_s = seconds_since(t0);

        for (std::size_t k = 0; k < light.cones.size(); ++k) {
            const Cone& cone = light.cones[k];
            const Tally& t = arbiter[k];
            const std::string where = name + ", " + light.what + ", " + cone.what;
            if (zero)
                EXPECT_EQ(t.hits, 0u) << where << ": only specular paths, yet the analog walk counted non-delta exits "
                                      << test::to_string(t.value.mean);
            for (const Estimator& e : estimators()) {
                // Estimator: samples for estimator_rel() from a pilot, within [kMinSamples, kMaxSamples].
                const auto t1 = std::chrono::steady_clock::now();
                const std::uint64_t p = scaled(kPilotSamples, 1 << 8);
                const std::string run = name + "/" + light.what + "/" + cone.what + "/" + e.name;
                const auto pe = cone_integral(e, stack, light.wi, cone, p, run_seed(run + "/pilot"), health[e.name]);
                const std::uint64_t n = samples_for(estimator_rel(), worst_rel(pe), p, scaled(kMinSamples, 1 << 10),
                                                    scaled(kMaxSamples, 1 << 11));
                test::Measured m = cone_integral(e, stack, light.wi, cone, n, run_seed(run + "/main"), health[e.name]);
                // A pilot understates a heavy-tailed estimator's error (uni where a glossy
                // interface is crossed twice, around a mirror: samples that line up two narrow
                // lobes are rare and large), and so does a run that has not met its tail yet. So
                // until the run reaches the precision aimed at and agrees with the arbiter, 3x
                // more samples are added (fresh seeds), up to e.max_samples; the verdict is that
                // of the last run. A real bias only grows more significant with more samples.
                std::uint64_t total = n;
                auto settled = [&] {
                    return precision(m, t.value) <= estimator_rel() && (zero || test::agree(arbiter_for(t, m, walks), m));
                };
                for (int round = 0; !settled() && total < scaled(e.max_samples, 1 << 11); ++round) {
                    const std::uint64_t more = 3 * total;
                    const std::uint64_t seed = run_seed(run + "/more" + std::to_string(round));
                    const test::Measured x = cone_integral(e, stack, light.wi, cone, more, seed, health[e.name]);
                    m = pool(m, total, x, more);
                    total += more;
                }
                const double est_s = seconds_since(t1);
                const std::uint64_t samples_used = total;
                const test::Measured a = arbiter_for(t, m, walks);
                const ::testing::AssertionResult verdict = !zero               ? test::agree(a, m)
                                                           : exactly_zero(m.mean) ? ::testing::AssertionSuccess()
                                                                                  : ::testing::AssertionFailure()
                                                                                        << "only specular paths exist";
                EXPECT_TRUE(verdict) << where << ", " << e.name << " (b) against the analog walk (a): " << t.hits
                                     << " hits in " << walks << " walks, " << samples_used << " samples; b = "
                                     << test::to_string(m.mean) << " +- " << test::to_string(m.stderr_);
                char buf[192];
                std::snprintf(buf, sizeof buf, "\t%llu\t%llu\t%llu\t%.4g\t%.4g\t%.4g\t%.4g\t%.3g\t%.3g\t%s\n",
                              (unsigned long long)walks, (unsigned long long)t.hits, (unsigned long long)samples_used,
                              worst_rel(a), worst_rel(m), combined_rel(a, m), max_z(a, m), arbiter_s, est_s,
                              verdict ? "pass" : "FAIL");
                csv_line(name + "\t" + light.what + "\t" + cone.what + "\t" + e.name + "\t" + csv_spectrum(a.mean) +
                         "\t" + csv_spectrum(a.stderr_) + "\t" + csv_spectrum(m.mean) + "\t" +
                         csv_spectrum(m.stderr_) + buf);
            }
        }
    }

    // Reciprocity of uni and bdpt at point values; in transmission f(wi, wo) / eta(wo)^2 = f(wo, wi) / eta(wi)^2
    // (tests/core/reciprocity_test.cpp derives it). Heavy-tailed estimators get the cones' precision rounds.
    // In transmission also a pair far off the straight-through direction (the
    // same azimuth on both sides): light trapped between two glossy interfaces
    // once made uni 23x low there from one side only, and the near-straight
    // pair did not show it (docs/unidirectional.md, "The light subpath").
    std::vector<std::pair<Vec3, Vec3>> pairs = {{direction_from_degrees(20, 0), direction_from_degrees(45, 160)}};
    if (stack.transmissive()) {
        pairs.push_back({direction_from_degrees(25, 0), direction_from_degrees(140, 200)});
        pairs.push_back({direction_from_degrees(25, 0), direction_from_degrees(140, 0)});
    }
    for (const Estimator* est : {&estimators().front(), &estimators().back()}) {
        const Estimator& e = *est;
        const std::string who = e.name + " (reciprocity)";
        for (const auto& [u, v] : pairs) {
            auto point = [&](const Vec3& wi, const Vec3& wo, std::uint64_t n, const std::string& round) {
                LocalHealth local;
                const std::string run =
                    name + "/reciprocity/" + e.name + "/" + std::to_string(wi.z) + "/" + std::to_string(wo.z) + round;
                const test::Measured m = test::monte_carlo(n, run_seed(run), [&](Rng& rng) {
                    Health& h = local.local();
                    const Spectrum f = e.eval(stack, wi, wo, rng, &h.diag);
                    if (robust::finite_non_negative(f)) return f;
                    ++h.bad;
                    return Spectrum(0.0);
                });
                const Health h = combine(local);
                health[who].diag += h.diag;
                health[who].bad += h.bad;
                return m;
            };
            const double su = 1 / (exterior_ior(stack, v) * exterior_ior(stack, v));
            const double sv = 1 / (exterior_ior(stack, u) * exterior_ior(stack, u));
            std::uint64_t n = scaled(kReciprocitySamples, 1 << 10);
            test::Measured uv = point(u, v, n, ""), vu = point(v, u, n, "");
            auto sides = [&] {
                return std::pair{test::Measured(uv.mean * su, uv.stderr_ * su),
                                 test::Measured(vu.mean * sv, vu.stderr_ * sv)};
            };
            for (int round = 0; !test::agree(sides().first, sides().second) && n < scaled(e.max_samples, 1 << 11);
                 ++round) {
                const std::uint64_t more = 3 * n;
                uv = pool(uv, n, point(u, v, more, "/more" + std::to_string(round)), more);
                vu = pool(vu, n, point(v, u, more, "/more" + std::to_string(round)), more);
                n += more;
            }
            const auto [lhs, rhs] = sides();
            const ::testing::AssertionResult verdict = test::agree(lhs, rhs);
            EXPECT_TRUE(verdict) << name << ": " << e.name << " reciprocity, wi.z=" << u.z << " wo.z=" << v.z << ", "
                                 << n << " samples each way";
            if (zero) EXPECT_TRUE(exactly_zero(uv.mean) && exactly_zero(vu.mean)) << name << ": reciprocity pair";
            char buf[160];
            std::snprintf(buf, sizeof buf, "\t%llu\t0\t%llu\t0\t0\t0\t%.4g\t0\t0\t%s\n", (unsigned long long)n,
                          (unsigned long long)n, max_z(lhs, rhs), verdict ? "pass" : "FAIL");
            csv_line(name + "\treciprocity\t" + (u.z * v.z > 0 ? "R" : "T") + " pair\t" + e.name + "\t" +
                     csv_spectrum(lhs.mean) + "\t" + csv_spectrum(lhs.stderr_) + "\t" + csv_spectrum(rhs.mean) + "\t" +
                     csv_spectrum(rhs.stderr_) + buf);
        }
    }

    // The default method's pilots must never disagree: a disagreement means one estimator misses paths.
    if (scale() >= 1) {
        const MethodChoice choice = choose_method(stack);
        EXPECT_EQ(choice.diag.disagreements, 0u) << name << ": choose_method's uni and bdpt pilots disagree";
    }

    for (const auto& [who, h] : health) {
        EXPECT_EQ(h.bad, 0u) << name << ", " << who << ": NaN, infinite or negative samples";
        EXPECT_EQ(h.diag.invalid, 0u) << name << ", " << who << ": samples discarded as non-finite";
        // The caps are documented and counted, a bias bounded by the capped fraction: reported, not failed.
        if (h.diag.safety_capped > 0)
            std::printf("note: %s, %s: %llu of %llu walks stopped by the safety cap\n", name.c_str(), who.c_str(),
                        (unsigned long long)h.diag.safety_capped, (unsigned long long)h.diag.walks);
    }
}

INSTANTIATE_TEST_SUITE_P(Grid, StackGrid, ::testing::ValuesIn(classes()),
                         [](const ::testing::TestParamInfo<grid::StackClass>& info) { return info.param.test_name(); });

// The grid itself: its size, its names, that every class parses and that the
// reduced grid honours the covering rule documented in stack_grid.h.
TEST(StackGridDesign, SizesNamesAndMaterials) {
    const auto full = grid::full_grid();
    const auto reduced = grid::reduced_grid();
    EXPECT_EQ(full.size(), 10u + 5 * 4 * 10 + 5 * 4 * 5 * 4 * 10);
    EXPECT_EQ(reduced.size(), 10u + 5 * 4 * 10 + 128 + 36);
    // The classes without multiple scattering are the grid before it.
    const auto classic = std::count_if(full.begin(), full.end(), [](const auto& c) { return !c.multiple(); });
    EXPECT_EQ(classic, 8 + 4 * 4 * 8 + 4 * 4 * 4 * 4 * 8);
    std::set<std::string> names, test_names;
    for (const auto& c : full) {
        names.insert(c.name());
        test_names.insert(c.test_name());
        const Stack s(c.desc());
        EXPECT_EQ(s.transmissive(), !c.opaque_base()) << c.name();
        // Non-matched interfaces really separate two indices; matched ones do not.
        for (int i = 0; i < s.num_interfaces(); ++i) {
            const double above = i == 0 ? s.top_ior() : s.slab(i - 1).ior;
            const double below = i + 1 < s.num_interfaces() ? s.slab(i).ior : s.bottom_ior();
            const auto kind = c.interfaces[std::size_t(i)];
            if (kind == grid::Iface::Matched) EXPECT_EQ(above, below) << c.name() << " interface " << i;
            else if (!c.opaque_base() || i + 1 < s.num_interfaces())
                EXPECT_GE(std::abs(above - below), 0.15) << c.name() << " interface " << i;
            // The multiple-scattering kinds are, and only they are.
            EXPECT_EQ(s.interface(i).multiple_scattering(), grid::multiple_scattering(kind)) << c.name() << " interface " << i;
        }
    }
    EXPECT_EQ(names.size(), full.size());
    EXPECT_EQ(test_names.size(), full.size());
    std::set<std::string> reduced_names;
    for (const auto& c : reduced) reduced_names.insert(c.name());
    EXPECT_EQ(reduced_names.size(), reduced.size()) << "a class twice in the reduced grid";
    const std::string user_coat = "smooth|clear|smooth|clear|diffuse";  // uni gave f = 0 for it
    EXPECT_TRUE(reduced_names.count(user_coat));
    for (const auto& want : kSmokeClasses) EXPECT_TRUE(reduced_names.count(want)) << want;
}

// Index of a kind in a list of kinds (-1 if absent).
template <class List, class Kind>
int index_in(const List& list, Kind k) {
    const auto it = std::find(list.begin(), list.end(), k);
    return it == list.end() ? -1 : int(it - list.begin());
}

TEST(StackGridDesign, ReducedGridCovers) {
    // Positions of a 3-interface class: I0 S0 I1 S1 I2, as indices into
    // kInnerIfaces, kSlabs, kInnerIfaces, kSlabs, kLastIfaces.
    using Row = std::array<int, 5>;
    auto row_of = [](const grid::StackClass& c) {
        return Row{index_in(grid::kInnerIfaces, c.interfaces[0]), index_in(grid::kSlabs, c.slabs[0]),
                   index_in(grid::kInnerIfaces, c.interfaces[1]), index_in(grid::kSlabs, c.slabs[1]),
                   index_in(grid::kLastIfaces, c.interfaces[2])};
    };
    const auto reduced = grid::reduced_grid();
    std::vector<Row> classic, multiple;
    std::set<std::string> names;
    for (const auto& c : reduced) {
        names.insert(c.name());
        if (c.interfaces.size() == 3) (c.multiple() ? multiple : classic).push_back(row_of(c));
    }
    // Every 1- and 2-interface class, with or without multiple scattering.
    for (const auto& c : grid::full_grid())
        if (c.interfaces.size() < 3) EXPECT_TRUE(names.count(c.name())) << c.name();

    // Classic: every pair of positions takes every pair of types (of the
    // classic kinds, the first 4 and 8 of the lists), and both adjacent
    // (interface, slab, interface) triples every combination.
    ASSERT_EQ(classic.size(), 128u);
    const std::array<int, 5> kinds = {4, 4, 4, 4, 8};
    for (const auto& r : classic)
        for (int p = 0; p < 5; ++p) EXPECT_LT(r[std::size_t(p)], kinds[std::size_t(p)]);
    for (int p = 0; p < 5; ++p)
        for (int q = p + 1; q < 5; ++q) {
            std::set<std::pair<int, int>> seen;
            for (const auto& r : classic) seen.insert({r[std::size_t(p)], r[std::size_t(q)]});
            EXPECT_EQ(int(seen.size()), kinds[std::size_t(p)] * kinds[std::size_t(q)]) << "positions " << p << "," << q;
        }
    for (int p : {0, 2}) {
        std::set<std::array<int, 3>> seen;
        for (const auto& r : classic) seen.insert({r[std::size_t(p)], r[std::size_t(p) + 1], r[std::size_t(p) + 2]});
        EXPECT_EQ(int(seen.size()), 4 * 4 * kinds[std::size_t(p) + 2]) << "triple at " << p;
    }

    // Multiple scattering: each multiple-scattering kind at each position it
    // can take meets every type at every other position; an interior one
    // meets every pair of slab types.
    ASSERT_EQ(multiple.size(), 36u);
    const std::array<int, 5> all = {5, 4, 5, 4, 10};
    const int multi_inner = index_in(grid::kInnerIfaces, grid::Iface::Multiple);
    const std::vector<std::pair<int, int>> pins = {
        {0, multi_inner},
        {2, multi_inner},
        {4, index_in(grid::kLastIfaces, grid::Iface::Multiple)},
        {4, index_in(grid::kLastIfaces, grid::Iface::MultipleConductor)}};
    for (const auto& [p, kind] : pins) {
        for (int q = 0; q < 5; ++q) {
            if (q == p) continue;
            std::set<int> seen;
            for (const auto& r : multiple)
                if (r[std::size_t(p)] == kind) seen.insert(r[std::size_t(q)]);
            EXPECT_EQ(int(seen.size()), all[std::size_t(q)]) << "kind " << kind << " at " << p << ", position " << q;
        }
    }
    std::set<std::pair<int, int>> slabs_around;
    for (const auto& r : multiple)
        if (r[2] == multi_inner) slabs_around.insert({r[1], r[3]});
    EXPECT_EQ(slabs_around.size(), 16u);
}

}  // namespace
