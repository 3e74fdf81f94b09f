// What the multiple-scattering microsurface (microsurface.h, Heitz et al.
// 2016) costs against the single-scattering one.
// 1. One interface event: ns per DielectricInterface::sample and ::evaluate
//    (with the caller's Rng, as the walk calls them) on a lone GGX dielectric
//    between air and IOR 1.5, lit from above (wo at 30 deg) and from inside
//    (wo at 150 deg), at alpha 0.1, 0.3 and 1.0; the same for a copper-like
//    conductor at alpha 0.3. evaluate() cycles through 1024 fixed directions
//    spread uniformly over the sphere (both lobes), so its cost is an
//    average over wi. Counters: "weight", the mean sample weight f |cos| / pdf
//    (the interface's albedo R + T: below 1 for the single model, which drops
//    what scatters twice), and, for the multiple model, "bounces", the mean
//    length of the walk (measured before the timed loop).
// 2. Efficiency of eval on the README's M1 (a rough coat of alpha 0.3 over a
//    scattering slab and a diffuse base, bench_stacks.h) with the coat's
//    microsurface single or multiple: bench_efficiency.h's counters.
#include <benchmark/benchmark.h>

#include <vector>

#include "bench_efficiency.h"
#include "bench_stacks.h"
#include "strata/estimators.h"
#include "strata/interfaces.h"
#include "strata/microsurface.h"
#include "strata/sampling.h"

namespace {

using namespace strata;

Microsurface model(const benchmark::State& s) { return s.range(0) ? Microsurface::Multiple : Microsurface::Single; }
double alpha(const benchmark::State& s) { return double(s.range(1)) / 100.0; }
MicrofacetDistribution ggx(double a) { return {Distribution::GGX, a, a, Shadowing::HeightCorrelated}; }
Vec3 incident(bool inside) { return direction_from_degrees(inside ? 150.0 : 30.0, 0.0); }
const Spectrum kCopperEta({0.2, 0.92, 1.1}), kCopperK({3.9, 2.45, 2.14});

const std::vector<Vec3>& sphere_directions() {
    static const std::vector<Vec3> dirs = [] {
        std::vector<Vec3> d;
        Rng rng(5, 3);
        for (int i = 0; i < 1024; ++i) d.push_back(sample_uniform_sphere(rng.next(), rng.next()));
        return d;
    }();
    return dirs;
}

// Mean walk length from wo, untimed.
void count_bounces(benchmark::State& state, const MicrofacetDistribution& D, const microsurface::Facets& facets,
                   const Vec3& wo) {
    Rng rng(17);
    double bounces = 0;
    const int n = 1 << 16;
    for (int i = 0; i < n; ++i) bounces += microsurface::sample(D, facets, wo, rng.next(), rng.next(), rng.next(), rng).bounces;
    state.counters["bounces"] = bounces / n;
}

template <class I>
void sample_events(benchmark::State& state, const I& interface, const Vec3& wo) {
    Rng rng(7);
    double weight = 0, n = 0;
    for (auto _ : state) {
        const auto s = interface.sample(wo, rng.next(), rng.next(), rng.next(), TransportMode::Importance, Lobes::All, &rng);
        if (s && s->pdf > 0) weight += s->f.average() * std::abs(s->wi.z) / s->pdf;
        n += 1;
        benchmark::DoNotOptimize(weight);
    }
    state.counters["weight"] = weight / n;
    state.SetItemsProcessed(state.iterations());
}

template <class I>
void evaluate_events(benchmark::State& state, const I& interface, const Vec3& wo) {
    const std::vector<Vec3>& dirs = sphere_directions();
    Rng rng(7);
    Spectrum sum(0.0);
    std::size_t i = 0;
    for (auto _ : state) {
        const InterfaceEval e = interface.evaluate(wo, dirs[i++ & 1023], TransportMode::Radiance, Lobes::All, Lobes::All, rng);
        sum += e.f;
        benchmark::DoNotOptimize(sum);
        benchmark::DoNotOptimize(e.pdf_rev);
    }
    state.SetItemsProcessed(state.iterations());
}

DielectricInterface dielectric(const benchmark::State& s) { return {1.0, 1.5, ggx(alpha(s)), model(s)}; }
ConductorInterface conductor(const benchmark::State& s) { return {kCopperEta, kCopperK, ggx(alpha(s)), model(s)}; }

// Arguments: multiple (0: single, 1: multiple), alpha in hundredths, inside (0: wo from air, 1: from the glass).
void BM_MsDielectricSample(benchmark::State& state) {
    const bool inside = state.range(2) != 0;
    if (model(state) == Microsurface::Multiple) count_bounces(state, ggx(alpha(state)), {}, incident(inside));
    sample_events(state, dielectric(state), incident(inside));
}
void BM_MsDielectricEvaluate(benchmark::State& state) {
    evaluate_events(state, dielectric(state), incident(state.range(2) != 0));
}
void BM_MsConductorSample(benchmark::State& state) {
    if (model(state) == Microsurface::Multiple)
        count_bounces(state, ggx(alpha(state)), {false, 1.0, 1.0, kCopperEta, kCopperK}, incident(false));
    sample_events(state, conductor(state), incident(false));
}
void BM_MsConductorEvaluate(benchmark::State& state) { evaluate_events(state, conductor(state), incident(false)); }

BENCHMARK(BM_MsDielectricSample)->ArgsProduct({{0, 1}, {10, 30, 100}, {0, 1}})->ArgNames({"multiple", "alpha_pct", "inside"});
BENCHMARK(BM_MsDielectricEvaluate)->ArgsProduct({{0, 1}, {10, 30, 100}, {0, 1}})->ArgNames({"multiple", "alpha_pct", "inside"});
BENCHMARK(BM_MsConductorSample)->ArgsProduct({{0, 1}, {30}})->ArgNames({"multiple", "alpha_pct"});
BENCHMARK(BM_MsConductorEvaluate)->ArgsProduct({{0, 1}, {30}})->ArgNames({"multiple", "alpha_pct"});

// M1 at wi = 30, wo = 45 deg (phi 180), as BM_Eff_* in bench_bdpt.cpp.
void BM_MsEffM1(benchmark::State& state, Microsurface coat, Method m) {
    strata_bench::efficiency(state, strata_bench::m1_coated_diffuse(coat), m, direction_from_degrees(30, 0),
                             direction_from_degrees(45, 180));
}
BENCHMARK_CAPTURE(BM_MsEffM1, single_uni, Microsurface::Single, Method::Uni)->Iterations(400000);
BENCHMARK_CAPTURE(BM_MsEffM1, multiple_uni, Microsurface::Multiple, Method::Uni)->Iterations(400000);
BENCHMARK_CAPTURE(BM_MsEffM1, single_bdpt, Microsurface::Single, Method::Bdpt)->Iterations(100000);
BENCHMARK_CAPTURE(BM_MsEffM1, multiple_bdpt, Microsurface::Multiple, Method::Bdpt)->Iterations(100000);

}  // namespace
