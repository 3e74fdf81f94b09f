// Choosing between the unidirectional and the bidirectional estimator per
// stack (issue 3: bdpt is the default wherever it is the more efficient).
//
// Which one wins depends on the stack far more than on the directions. Since
// uni's estimates keep roulette's survivors at the threshold
// (docs/unidirectional.md, "Russian roulette") uni is the more efficient on
// every example and benchmark stack (by 1.17x on the smooth plastic, the
// closest); before, bdpt won on smooth coats over diffuse bases and a few
// stacks of smooth layers around a rough interface. The pilot measures that
// directly instead of guessing it from roughness values, so a stack where
// bdpt wins still gets it.
#include <algorithm>
#include <cmath>
#include <vector>

#include "strata/estimators.h"
#include "strata/qmc.h"

namespace strata {

namespace {

// Cost per sample in units of one unidirectional vertex, fitted (least
// squares, 2-core Xeon VM) to the measured time per sample of 12 stacks: a uni
// sample costs a fixed part (the direct term, the presampled exit) plus its
// vertices, a bdpt sample its two subpaths' vertices (each with its recorded
// reverse densities) plus the connections that contributed. The fit predicts
// the bdpt / uni cost ratio to within ~25% on those stacks. With RQMC
// (docs/rqmc.md) both also pay for their point, kQmcPerDim a dimension, and
// the bdpt constants were refitted: on M1-M4 (2-core AMD EPYC VM, RQMC on)
// the old ones overstated bdpt's cost ratio by 13-26%; these give it within
// 10% (measured 3.2, 2.6, 2.9 and 6.3 against predicted 3.1, 2.9, 2.7, 6.4).
constexpr double kUniFixed = 7.0;
constexpr double kBdptPerVertex = 3.1;
constexpr double kBdptPerConnection = 0.2;
constexpr double kQmcPerDim = 0.07;
// uni counts its light subpath's events as vertices and its connections to
// them like bdpt's (the same work: an interface evaluated, a weight summed).
constexpr double kUniPerConnection = kBdptPerConnection;

constexpr std::uint64_t kUniPilotSamples = 1 << 13;
constexpr std::uint64_t kBdptPilotSamples = 1 << 12;
// Work cap per estimator and pair, in uni-vertex units (~0.5 s): typical
// pilots need ~30x less, but bdpt on a thick albedo-1 stack can cost
// millions of connections per sample, and the pilot must never stall a run.
constexpr double kPilotWorkBudget = 5e6;
constexpr std::uint64_t kProbeSamples = 64;
// How many times longer a disagreeing pair's pilots run again (choose_method).
constexpr std::uint64_t kConfirmFactor = 32;

// Mean over the non-black channels of var / mean^2 for one sample.
double relative_variance(const Estimate& e) {
    double sum = 0;
    int channels = 0;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        if (!(e.mean[c] > 0)) continue;
        const double var = e.stderr_[c] * e.stderr_[c] * double(e.samples);
        sum += var / (e.mean[c] * e.mean[c]);
        ++channels;
    }
    return channels ? sum / channels : 0.0;
}

double work_per_sample(const Estimate& e, Method m) {
    const double n = double(e.samples);
    const double qmc = kQmcPerDim * double(std::min(RunOptions{}.qmc_dims, qmc::kMaxDims));
    if (m == Method::Uni)
        return qmc + kUniFixed + (double(e.diag.vertices) + kUniPerConnection * double(e.diag.connections)) / n;
    return qmc + (kBdptPerVertex * double(e.diag.vertices) + kBdptPerConnection * double(e.diag.connections)) / n;
}

// A pilot estimate with `samples` samples, or fewer when a probe of its work
// per sample says they would exceed the budget (counted work: deterministic).
Estimate pilot(const Stack& stack, const Vec3& wi, const Vec3& wo, Method m, std::uint64_t samples,
               std::uint64_t seed) {
    RunOptions o;
    o.seed = seed;
    o.method = m;
    o.samples = kProbeSamples;
    const Estimate probe = estimate_eval(stack, wi, wo, o);
    const double affordable = kPilotWorkBudget / std::max(1.0, work_per_sample(probe, m));
    o.samples = std::clamp<std::uint64_t>(std::uint64_t(affordable), kProbeSamples, samples);
    return o.samples == kProbeSamples ? probe : estimate_eval(stack, wi, wo, o);
}

// Means further apart than this many combined standard errors disagree: one
// estimator misses paths the other reaches (5 rather than 4 sigma: the
// pilots are short and there are up to 18 comparisons per material).
constexpr double kDisagreementSigmas = 5.0;
constexpr double kMaxLogRatio = 50.0;

}  // namespace

PilotComparison compare_pilots(const Estimate& u, const Estimate& b) {
    PilotComparison r;
    // Every contribution is non-negative, so an estimator that cannot reach
    // some paths comes out low: a zero, or a deficit beyond noise, loses.
    bool u_short = false, b_short = false;
    for (std::size_t c = 0; c < Spectrum::size(); ++c) {
        const double mu = u.mean[c], mb = b.mean[c];
        const double sigma = std::sqrt(u.stderr_[c] * u.stderr_[c] + b.stderr_[c] * b.stderr_[c]);
        const double floor = 1e-12 * std::max(std::abs(mu), std::abs(mb));
        const bool apart = std::abs(mu - mb) > kDisagreementSigmas * sigma + floor;
        if (!(mu > 0) && mb > 0) u_short = true;
        if (!(mb > 0) && mu > 0) b_short = true;
        if (apart) {
            r.disagree = true;
            (mu < mb ? u_short : b_short) = true;
        }
    }
    if (u_short != b_short) {
        r.log_gain = u_short ? kMaxLogRatio : -kMaxLogRatio;
        return r;
    }
    if (u_short) return r;  // short both ways (channels disagree): no preference, uni by the margin
    const double cost_u = relative_variance(u) * work_per_sample(u, Method::Uni);
    const double cost_b = relative_variance(b) * work_per_sample(b, Method::Bdpt);
    // An estimator without variance here (a single interface: both are
    // exact) wins outright; ties go to uni, the cheaper one per sample.
    if (cost_u == 0) r.log_gain = -kMaxLogRatio;
    else if (cost_b == 0) r.log_gain = kMaxLogRatio;
    else r.log_gain = std::clamp(std::log(cost_u / cost_b), -kMaxLogRatio, kMaxLogRatio);
    return r;
}

MethodChoice choose_method(const Stack& stack, double min_gain) {
    MethodChoice choice;
    std::vector<std::pair<Vec3, Vec3>> pairs = {
        {direction_from_degrees(30, 0), direction_from_degrees(50, 180)},
        {direction_from_degrees(10, 0), direction_from_degrees(70, 90)},
        {direction_from_degrees(60, 0), direction_from_degrees(20, 180)},
    };
    // Light from below is a different estimate for uni (another exit, another
    // X): a stack that transmits gets a pair through it each way and a
    // reflection from below.
    if (stack.transmissive()) {
        pairs.push_back({direction_from_degrees(30, 0), direction_from_degrees(140, 200)});
        pairs.push_back({direction_from_degrees(140, 200), direction_from_degrees(30, 0)});
        pairs.push_back({direction_from_degrees(150, 0), direction_from_degrees(130, 180)});
    }
    double log_sum = 0;
    std::uint64_t seed = 0x9170;
    for (const auto& [wi, wo] : pairs) {
        ++seed;
        const Estimate u = pilot(stack, wi, wo, Method::Uni, kUniPilotSamples, seed);
        const Estimate b = pilot(stack, wi, wo, Method::Bdpt, kBdptPilotSamples, seed);
        choice.diag += u.diag;
        choice.diag += b.diag;
        if (u.mean.is_black() && b.mean.is_black()) continue;
        PilotComparison cmp = compare_pilots(u, b);
        if (cmp.disagree) {
            // A disagreement is measured again, with kConfirmFactor times the
            // samples from fresh seeds, before it counts or decides: a
            // heavy-tailed estimate (the estimated f of a multiple-scattering
            // microsurface, docs/microsurface.md) can leave a short pilot's
            // mean 5 sigma off by chance, while an estimator that misses paths
            // stays short however long it runs.
            const Estimate u2 = pilot(stack, wi, wo, Method::Uni, kConfirmFactor * kUniPilotSamples, seed ^ 0xc0f1);
            const Estimate b2 = pilot(stack, wi, wo, Method::Bdpt, kConfirmFactor * kBdptPilotSamples, seed ^ 0xc0f1);
            choice.diag += u2.diag;
            choice.diag += b2.diag;
            cmp = compare_pilots(u2, b2);
        }
        if (cmp.disagree) ++choice.diag.disagreements;
        log_sum += cmp.log_gain;
        ++choice.pairs;
    }
    if (choice.pairs == 0) return choice;  // f is zero (all-delta stacks): nothing to choose
    choice.bdpt_over_uni = std::exp(log_sum / choice.pairs);
    choice.method = choice.bdpt_over_uni > min_gain ? Method::Bdpt : Method::Uni;
    return choice;
}

}  // namespace strata
