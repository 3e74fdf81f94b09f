// Cost of the renderer-facing calls: ns per sample(), pdf() and eval() on the examples.
#include <map>
#include <memory>
#include <string>
#include <unordered_map>

#include <benchmark/benchmark.h>

#include "strata/bsdf.h"
#include "strata/material_io.h"

namespace {

const strata::LayeredBSDF& bsdf_for(const std::string& name) {
    static std::map<std::string, std::unique_ptr<strata::LayeredBSDF>> cache;
    auto& p = cache[name];
    if (!p) p = std::make_unique<strata::LayeredBSDF>(
                strata::Stack(strata::load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json")));
    return *p;
}

void BM_Sample(benchmark::State& state, const char* name) {
    const auto& b = bsdf_for(name);
    strata::Rng rng(1, 2);
    const strata::Vec3 wo = strata::direction_from_degrees(40, 0);
    for (auto _ : state) benchmark::DoNotOptimize(b.sample(wo, rng));
}
// The renderer-shaped call: sample values given, the walk's stream seeded by hashing them and wo.
void BM_SampleFromValues(benchmark::State& state, const char* name) {
    const auto& b = bsdf_for(name);
    strata::Rng rng(1, 2);
    const strata::Vec3 wo = strata::direction_from_degrees(40, 0);
    for (auto _ : state) {
        const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
        benchmark::DoNotOptimize(b.sample(wo, uc, u1, u2));
    }
}
void BM_Pdf(benchmark::State& state, const char* name) {
    const auto& b = bsdf_for(name);
    strata::Rng rng(1, 2);
    const strata::Vec3 wo = strata::direction_from_degrees(40, 0);
    for (auto _ : state) {
        const double t = rng.next() * 3.14159, p = rng.next() * 6.28318;
        benchmark::DoNotOptimize(b.pdf(wo, strata::spherical_direction(t, p)));
    }
}
void BM_FitPdfModel(benchmark::State& state, const char* name) {
    const strata::Stack st(strata::load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json"));
    for (auto _ : state) benchmark::DoNotOptimize(strata::PdfModel(st));
}

// Construction for a renderer (issue 12), first time: the stack and the pdf
// fit, which is nearly all of it.
void BM_ConstructBSDF(benchmark::State& state, const char* name) {
    const strata::StackDesc desc =
        strata::load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json");
    for (auto _ : state) benchmark::DoNotOptimize(strata::LayeredBSDF(strata::Stack(desc)));
}
// Round 1's larger fit (docs/sampling.md), for the trade-off against the default.
void BM_ConstructBSDFLargeFit(benchmark::State& state, const char* name) {
    const strata::StackDesc desc =
        strata::load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json");
    strata::BSDFOptions o;
    o.pdf = strata::PdfModelOptions::large();
    for (auto _ : state) benchmark::DoNotOptimize(strata::LayeredBSDF(strata::Stack(desc), o));
}
// Cached: a renderer's lookup of a material it has built, by StackDesc's hash and ==.
void BM_CachedBSDF(benchmark::State& state, const char* name) {
    const strata::StackDesc desc =
        strata::load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json");
    std::unordered_map<strata::StackDesc, std::unique_ptr<strata::LayeredBSDF>> cache;
    cache.emplace(desc, std::make_unique<strata::LayeredBSDF>(strata::Stack(desc)));
    for (auto _ : state) benchmark::DoNotOptimize(cache.find(desc)->second.get());
}

}  // namespace

// The fit runs in parallel: wall time on the machine's cores, and the CPU time of all threads.
#define STRATA_CONSTRUCT(label, name)                                                                        \
    BENCHMARK_CAPTURE(BM_ConstructBSDF, label, name)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()
STRATA_CONSTRUCT(plastic, "plastic");
STRATA_CONSTRUCT(rough_plastic, "rough-plastic");
STRATA_CONSTRUCT(coated_gold, "coated-gold");
STRATA_CONSTRUCT(lacquered_copper, "lacquered-copper");
STRATA_CONSTRUCT(car_paint, "car-paint");
STRATA_CONSTRUCT(translucent_sheet, "translucent-sheet");
STRATA_CONSTRUCT(semi_infinite, "semi-infinite");
BENCHMARK_CAPTURE(BM_ConstructBSDFLargeFit, car_paint, "car-paint")
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(2);
BENCHMARK_CAPTURE(BM_CachedBSDF, car_paint, "car-paint");
BENCHMARK_CAPTURE(BM_Sample, rough_plastic, "rough-plastic");
BENCHMARK_CAPTURE(BM_Sample, car_paint, "car-paint");
BENCHMARK_CAPTURE(BM_SampleFromValues, rough_plastic, "rough-plastic");
BENCHMARK_CAPTURE(BM_SampleFromValues, car_paint, "car-paint");
BENCHMARK_CAPTURE(BM_Pdf, rough_plastic, "rough-plastic");
BENCHMARK_CAPTURE(BM_Pdf, car_paint, "car-paint");
BENCHMARK_CAPTURE(BM_FitPdfModel, rough_plastic, "rough-plastic")->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
