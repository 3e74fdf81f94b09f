// Cost of building a stack per shading point (textured materials): the
// template's description at (u, v), then the Stack. Target: < 1 us for 3 layers.
#include <string>

#include <benchmark/benchmark.h>

#include "strata/bsdf.h"
#include "strata/material_io.h"
#include "strata/stack.h"

namespace {

strata::MaterialTemplate textured_tiles() {
    return strata::load_material_template(std::string(STRATA_SOURCE_DIR) + "/examples/materials/textured-tiles.json");
}

void BM_StackFromDesc_3Layer(benchmark::State& state) {
    const strata::MaterialTemplate t = textured_tiles();
    for (auto _ : state) {
        strata::Stack s(t.base);
        benchmark::DoNotOptimize(&s);
    }
}
BENCHMARK(BM_StackFromDesc_3Layer);

void BM_TemplateAtUv_3Layer(benchmark::State& state) {
    const strata::MaterialTemplate t = textured_tiles();
    strata::StackDesc desc;
    double u = 0.1;
    for (auto _ : state) {
        u += 0.618034;
        if (u > 1) u -= 1;
        t.build(u, 0.37, desc);
        benchmark::DoNotOptimize(&desc);
    }
}
BENCHMARK(BM_TemplateAtUv_3Layer);

void BM_TemplateToStack_3Layer(benchmark::State& state) {
    const strata::MaterialTemplate t = textured_tiles();
    strata::StackDesc desc;
    double u = 0.1;
    for (auto _ : state) {
        u += 0.618034;
        if (u > 1) u -= 1;
        t.build(u, 0.37, desc);
        strata::Stack s(desc);
        benchmark::DoNotOptimize(&s);
    }
}
BENCHMARK(BM_TemplateToStack_3Layer);

// A renderer's textured shading point: the template at uv into a scratch
// description, rebuilt into a scratch stack in place, and the material's
// calls on it (LocalBSDF, the material's pdf model): no pdf fit, no allocation.
void BM_ShadingPointAssign_3Layer(benchmark::State& state) {
    const strata::MaterialTemplate t = textured_tiles();
    const strata::LayeredBSDF material(strata::Stack(t.base));
    strata::StackDesc desc = t.base;
    strata::Stack scratch(t.base);
    double u = 0.1;
    for (auto _ : state) {
        u += 0.618034;
        if (u > 1) u -= 1;
        t.build(u, 0.37, desc);
        scratch.assign(desc);
        const strata::LocalBSDF at = material.at(scratch);
        benchmark::DoNotOptimize(&at);
    }
}
BENCHMARK(BM_ShadingPointAssign_3Layer);

}  // namespace
