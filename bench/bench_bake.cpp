// strata bake's default table of the car paint: 32 x 32 x 64 values of 256
// samples each (the CLI's defaults), all cores. One iteration takes tens of
// seconds; run it alone: --benchmark_filter=BM_BakeMbsdf.
#include <algorithm>
#include <string>

#include <benchmark/benchmark.h>

#include "strata/material_io.h"
#include "strata/mbsdf.h"

namespace {

void BM_BakeMbsdf_CarPaint(benchmark::State& state) {
    const strata::Stack stack(
        strata::load_material(std::string(STRATA_SOURCE_DIR) + "/examples/materials/car-paint.json"));
    strata::MbsdfBakeOptions opt;  // 32 x 64, 256 samples, uni (what auto picks for it)
    for (auto _ : state) {
        const strata::MbsdfBake b = strata::bake_mbsdf(stack, opt);
        benchmark::DoNotOptimize(b.mbsdf.reflection.rgb.data());
        state.counters["max_stderr"] = [&] {
            float m = 0;
            for (float v : b.reflection_stderr.rgb) m = std::max(m, v);
            return double(m);
        }();
    }
    state.counters["values"] = double(32 * 32 * 64);
}
BENCHMARK(BM_BakeMbsdf_CarPaint)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
