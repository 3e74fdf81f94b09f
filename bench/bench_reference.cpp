// The four reference materials of the performance issues (bench_stacks.h:
// M1 coated diffuse, M2 smooth plastic, M3 coated conductor, M4 thick bright
// coat) at wi = (30 deg, 0), wo = (45 deg, 180), each with uni, bdpt and the
// default method (`auto`: choose_method's pick for the stack, made before the
// timed loop), each per sample (eval_sample, i.i.d.) and, as `strata eval`
// runs them, by estimate_eval's RQMC (the `-rqmc` cases, docs/rqmc.md; the
// variance is the replicates'). `auto-rqmc` is the default eval. Counters from bench_efficiency.h (rel_var, us_per_sample,
// efficiency, mean) and "x_pbrt": the efficiency over pbrt-v4's LayeredBxDF
// on the same material and directions, from the figures quoted in issue 14
// (another machine and run, so a ratio to remeasure, not a side-by-side
// measurement). Run: build/strata-bench --benchmark_filter=BM_Reference
#include <benchmark/benchmark.h>

#include "bench_efficiency.h"
#include "bench_stacks.h"
#include "strata/estimators.h"

namespace {

using namespace strata;

/// pbrt-v4's ns per sample and per-sample relative variance (issue 14).
struct PbrtFigures {
    double ns, rel_var;
};

using strata_bench::Pick;

void reference(benchmark::State& state, const StackDesc& desc, PbrtFigures pbrt, Pick pick) {
    strata_bench::measure(state, desc, pick, direction_from_degrees(30, 0), direction_from_degrees(45, 180));
    const double pbrt_efficiency = 1.0 / (pbrt.rel_var * pbrt.ns * 1e-9);
    state.counters["x_pbrt"] = state.counters["efficiency"].value / pbrt_efficiency;
}

constexpr PbrtFigures kPbrtM1{890, 0.226}, kPbrtM2{244, 0.281}, kPbrtM3{1464, 0.102}, kPbrtM4{1084, 0.640};

void BM_Reference_M1(benchmark::State& s, Pick p) { reference(s, strata_bench::m1_coated_diffuse(), kPbrtM1, p); }
void BM_Reference_M2(benchmark::State& s, Pick p) { reference(s, strata_bench::m2_smooth_plastic(), kPbrtM2, p); }
void BM_Reference_M3(benchmark::State& s, Pick p) { reference(s, strata_bench::m3_coated_conductor(), kPbrtM3, p); }
void BM_Reference_M4(benchmark::State& s, Pick p) { reference(s, strata_bench::m4_thick_bright(), kPbrtM4, p); }

// Fixed iteration counts: the relative variance needs many samples (M4's
// heavy tail most), and each run is then one timed loop of known length.
// The RQMC cases count estimates of 2^16 samples: 6 (uni) or 2 (bdpt).
#define STRATA_REFERENCE(M, N_UNI, N_BDPT, E_BDPT)                                        \
    BENCHMARK_CAPTURE(BM_Reference_##M, uni, Pick::Uni)->Iterations(N_UNI);              \
    BENCHMARK_CAPTURE(BM_Reference_##M, uni-rqmc, Pick::UniRqmc)->Iterations(6);         \
    BENCHMARK_CAPTURE(BM_Reference_##M, bdpt, Pick::Bdpt)->Iterations(N_BDPT);            \
    BENCHMARK_CAPTURE(BM_Reference_##M, bdpt-rqmc, Pick::BdptRqmc)->Iterations(E_BDPT);  \
    BENCHMARK_CAPTURE(BM_Reference_##M, auto, Pick::Auto)->Iterations(N_UNI);            \
    BENCHMARK_CAPTURE(BM_Reference_##M, auto-rqmc, Pick::AutoRqmc)->Iterations(6)
STRATA_REFERENCE(M1, 400000, 100000, 2);
STRATA_REFERENCE(M2, 400000, 100000, 2);
STRATA_REFERENCE(M3, 400000, 100000, 2);
STRATA_REFERENCE(M4, 400000, 40000, 1);
#undef STRATA_REFERENCE

}  // namespace
