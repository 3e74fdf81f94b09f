// ns per eval sample (single thread) for the example materials and the
// issue's reference coated diffuse.
#include <benchmark/benchmark.h>

#include <string>

#include "bench_stacks.h"
#include "strata/estimators.h"
#include "strata/material_io.h"

namespace {

using namespace strata;

void run_eval(benchmark::State& state, const Stack& stack) {
    Rng rng(7);
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(45, 180);
    Spectrum sum(0.0);
    for (auto _ : state) {
        sum += eval_uni(stack, wi, wo, rng);
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_EvalUni_CoatedDiffuse(benchmark::State& state) {
    static const Stack stack(strata_bench::m1_coated_diffuse());  // M1, bench_stacks.h
    run_eval(state, stack);
}
BENCHMARK(BM_EvalUni_CoatedDiffuse);

void BM_EvalUni_Example(benchmark::State& state, const std::string& file) {
    const Stack stack(load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + file));
    run_eval(state, stack);
}
BENCHMARK_CAPTURE(BM_EvalUni_Example, plastic, std::string("plastic.json"));
BENCHMARK_CAPTURE(BM_EvalUni_Example, rough_plastic, std::string("rough-plastic.json"));
BENCHMARK_CAPTURE(BM_EvalUni_Example, lacquered_copper, std::string("lacquered-copper.json"));
BENCHMARK_CAPTURE(BM_EvalUni_Example, coated_gold, std::string("coated-gold.json"));
BENCHMARK_CAPTURE(BM_EvalUni_Example, car_paint, std::string("car-paint.json"));
BENCHMARK_CAPTURE(BM_EvalUni_Example, translucent_sheet, std::string("translucent-sheet.json"));
BENCHMARK_CAPTURE(BM_EvalUni_Example, semi_infinite, std::string("semi-infinite.json"));

}  // namespace
