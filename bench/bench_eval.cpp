// ns per eval sample (single thread) for the example materials and the
// issue's reference coated diffuse.
#include <benchmark/benchmark.h>

#include <string>

#include "strata/estimators.h"
#include "strata/material_io.h"

namespace {

using namespace strata;

StackDesc coated_diffuse() {
    // Rough coat alpha 0.3, scattering slab of optical depth 0.5, albedo 0.8, g 0.3, diffuse base 0.6.
    StackDesc d;
    InterfaceDesc coat;
    coat.alpha_x = coat.alpha_y = 0.3;
    InterfaceDesc base;
    base.kind = InterfaceDesc::Kind::Diffuse;
    base.reflectance = Spectrum(0.6);
    Slab slab;
    slab.ior = 1.5;
    slab.thickness = 0.5;
    slab.sigma_t = Spectrum(1.0);
    slab.albedo = Spectrum(0.8);
    slab.phase = HenyeyGreenstein(0.3);
    d.interfaces = {coat, base};
    d.slabs = {slab};
    return d;
}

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
    static const Stack stack(coated_diffuse());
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
