// Bidirectional estimator benchmarks (issue 3).
// 1. Weights: ns per eval of bdpt and bdpt-naive with the walks capped at
//    L = 4, 16, 64, 256 vertices in a thick albedo-1 slab (the cap is a
//    benchmark setting that makes paths long; it biases the estimate), with
//    Russian roulette off so that both subpaths have exactly L vertices.
// 2. Efficiency = 1 / (relative variance x time per sample), bdpt vs uni at
//    fixed direction pairs: counters "rel_var" and "efficiency" (per second;
//    bench_efficiency.h),
//    on the three stacks and on two where bdpt is the one that wins.
#include <benchmark/benchmark.h>

#include <limits>
#include <string>

#include "bench_efficiency.h"
#include "bench_stacks.h"
#include "strata/estimators.h"
#include "strata/material_io.h"

namespace {

using namespace strata;

InterfaceDesc rough(double a) {
    InterfaceDesc i;
    i.alpha_x = i.alpha_y = a;
    return i;
}
Slab medium(double ior, double thick, double sigma, double albedo, double g) {
    Slab s;
    s.ior = ior;
    s.thickness = thick;
    s.sigma_t = Spectrum(sigma);
    s.albedo = Spectrum(albedo);
    s.phase = HenyeyGreenstein(g);
    return s;
}

StackDesc long_path_slab() {
    StackDesc d;
    InterfaceDesc base;
    base.kind = InterfaceDesc::Kind::Diffuse;
    base.reflectance = Spectrum(0.9);
    d.interfaces = {rough(0.3), base};
    d.slabs = {medium(1.5, 1000.0, 1.0, 1.0, 0.0)};
    return d;
}

// A copper-like conductor of roughness alpha (0: smooth) under a coat of
// roughness coat_alpha (0: smooth), across one slab.
StackDesc coated_metal(double coat_alpha, const Slab& slab, double alpha, Spectrum eta, Spectrum k) {
    StackDesc d;
    InterfaceDesc metal = rough(alpha);
    metal.kind = InterfaceDesc::Kind::Conductor;
    metal.eta = eta;
    metal.k = k;
    d.interfaces = {rough(coat_alpha), metal};
    d.slabs = {slab};
    return d;
}
// Rough conductor under a rough coat (clear slab).
StackDesc coated_conductor() {
    return coated_metal(0.1, medium(1.5, 0.5, 0.0, 1.0, 0.0), 0.3, Spectrum({0.2, 0.9, 1.1}), Spectrum({3.9, 2.4, 2.2}));
}
// Where bdpt wins: a glossy (alpha 0.02) conductor under a smooth coat, at
// wi = 30, wo = 50 deg (off the specular direction).
StackDesc glossy_base() {
    return coated_metal(0.0, medium(1.5, 1.0, 0.0, 1.0, 0.0), 0.02, Spectrum({0.2, 0.9, 1.1}),
                        Spectrum({3.9, 2.4, 2.2}));
}
// Thin transmissive sheet.
StackDesc thin_sheet() {
    StackDesc d;
    d.interfaces = {rough(0.2), rough(0.2)};
    d.slabs = {medium(1.5, 0.1, 1.0, 0.9, 0.3)};
    return d;
}

void BM_Weights(benchmark::State& state, Method m) {
    static const Stack stack(long_path_slab());
    WalkOptions opt;
    opt.max_depth = int(state.range(0));
    opt.russian_roulette = false;  // both subpaths get exactly max_depth vertices
    Rng rng(7);
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(45, 180);
    Spectrum sum(0.0);
    for (auto _ : state) {
        sum += eval_sample(m, stack, wi, wo, rng, opt);
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_Weights, bdpt, Method::Bdpt)->Arg(4)->Arg(16)->Arg(64)->Arg(256)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Weights, bdpt_naive, Method::BdptNaive)->Arg(4)->Arg(16)->Arg(64)->Arg(256)->Unit(benchmark::kMicrosecond);

using strata_bench::Pick;  // bench_efficiency.h

const Vec3 kWi = direction_from_degrees(30, 0), kWo = direction_from_degrees(45, 180);
void BM_Eff_ThickBright(benchmark::State& s, Pick p) { strata_bench::measure(s, strata_bench::m4_thick_bright(), p, kWi, kWo); }
void BM_Eff_CoatedConductor(benchmark::State& s, Pick p) { strata_bench::measure(s, coated_conductor(), p, kWi, kWo); }
void BM_Eff_CoatedConductorM3(benchmark::State& s, Pick p) {
    strata_bench::measure(s, strata_bench::m3_coated_conductor(), p, kWi, kWo);
}
void BM_Eff_ThinSheet(benchmark::State& s, Pick p) {
    strata_bench::measure(s, thin_sheet(), p, kWi, direction_from_degrees(150, 30));
}
void BM_Eff_GlossyBase(benchmark::State& s, Pick p) {
    strata_bench::measure(s, glossy_base(), p, kWi, direction_from_degrees(50, 180));
}
void BM_Eff_CarPaint(benchmark::State& s, Pick p) {
    strata_bench::measure(s, load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/car-paint.json"), p, kWi,
                          direction_from_degrees(50, 180));
}
// i.i.d. per sample (uni, bdpt) and as estimate_eval runs them: RQMC, with
// `auto-rqmc` the default eval (estimates of 2^16 samples: 6 uni, 2 bdpt).
#define STRATA_EFF(B, N_BDPT, E_BDPT)                                                \
    BENCHMARK_CAPTURE(B, uni, Pick::Uni)->Iterations(400000);                        \
    BENCHMARK_CAPTURE(B, bdpt, Pick::Bdpt)->Iterations(N_BDPT);                      \
    BENCHMARK_CAPTURE(B, uni-rqmc, Pick::UniRqmc)->Iterations(6);                    \
    BENCHMARK_CAPTURE(B, bdpt-rqmc, Pick::BdptRqmc)->Iterations(E_BDPT);             \
    BENCHMARK_CAPTURE(B, auto-rqmc, Pick::AutoRqmc)->Iterations(6)
STRATA_EFF(BM_Eff_ThickBright, 40000, 1);
STRATA_EFF(BM_Eff_CoatedConductor, 100000, 2);
STRATA_EFF(BM_Eff_CoatedConductorM3, 100000, 2);
STRATA_EFF(BM_Eff_ThinSheet, 100000, 2);
STRATA_EFF(BM_Eff_GlossyBase, 100000, 2);
STRATA_EFF(BM_Eff_CarPaint, 40000, 1);
#undef STRATA_EFF

}  // namespace
