// The preview renderer: each example material in its preview scene against
// a Lambertian in the same scene (equal spp, one thread, so CPU time is the
// cost), and the adaptive sampler's time to --noise 0.01.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <cmath>

#include "strata/constants.h"
#include "strata/material_io.h"
#include "strata/preview/mesh.h"
#include "strata/preview/render.h"

namespace {

using strata::preview::SceneKind;

struct Example {
    const char* name;
    SceneKind scene;
};
// The Lambertian reference in each scene; transmissive examples in the pane scene.
const std::vector<Example> kExamples = {
    {"lambertian", SceneKind::Ball},      {"plastic", SceneKind::Ball},
    {"rough-plastic", SceneKind::Ball},   {"coated-gold", SceneKind::Ball},
    {"lacquered-copper", SceneKind::Ball}, {"car-paint", SceneKind::Ball},
    {"semi-infinite", SceneKind::Ball},   {"textured-tiles", SceneKind::Ball},
    {"translucent-sheet", SceneKind::Pane}, {"lambertian", SceneKind::Pane},
    {"pastel-satin", SceneKind::Ball},    {"frosted-glass", SceneKind::Pane},
};

strata::MaterialTemplate example(const std::string& name) {
    if (name == "lambertian")
        return strata::parse_material_template_text(R"({"layers": [{"type": "diffuse", "reflectance": 0.5}]})");
    return strata::load_material_template(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + name + ".json");
}

strata::preview::RenderSettings settings(SceneKind scene, int size, int spp) {
    strata::preview::RenderSettings s;
    s.width = s.height = size;
    s.spp = spp;
    s.threads = 1;
    s.scene = scene;
    return s;
}

const strata::preview::Environment& studio() {
    static const strata::preview::Environment env = strata::preview::Environment::studio();
    return env;
}

void BM_RenderExample(benchmark::State& state) {
    const Example& e = kExamples[std::size_t(state.range(0))];
    state.SetLabel(std::string(e.name) + (e.scene == SceneKind::Pane ? " (pane)" : " (ball)"));
    const strata::MaterialTemplate m = example(e.name);
    const auto s = settings(e.scene, 64, 8);
    for (auto _ : state) benchmark::DoNotOptimize(strata::preview::render(m, studio(), s).stats.object_mean);
    state.counters["paths"] = benchmark::Counter(64.0 * 64 * 8, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RenderExample)->DenseRange(0, int(kExamples.size()) - 1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// Time to a relative standard error per pixel of range(1) percent (1 is the
// issue's --noise 0.01; the cap of 4096 spp is the CLI's default), pilot
// included; counters: spp spent per pixel, share of pixels that met the target.
void BM_AdaptiveToNoise(benchmark::State& state) {
    static const Example cases[] = {{"car-paint", SceneKind::Ball}, {"rough-plastic", SceneKind::Ball},
                                    {"translucent-sheet", SceneKind::Pane}};
    const Example& e = cases[state.range(0)];
    state.SetLabel(std::string(e.name) + ", noise " + std::to_string(state.range(1)) + "%");
    const strata::MaterialTemplate m = example(e.name);
    auto s = settings(e.scene, 32, 4096);
    s.noise = double(state.range(1)) / 100.0;
    strata::preview::RenderStats st;
    for (auto _ : state) st = strata::preview::render(m, studio(), s).stats;
    state.counters["mean_spp"] = st.mean_spp;
    state.counters["converged"] = st.converged_fraction;
}
BENCHMARK(BM_AdaptiveToNoise)->ArgsProduct({{0, 1, 2}, {1, 5}})->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime();

// Triangle meshes: building Embree's BVH, and one incoherent ray, on a UV
// sphere of rings x 2 rings (4 rings (rings - 1) triangles: 101,760 at 160).
strata::preview::TriangleMesh uv_sphere(int rings) {
    std::vector<strata::Vec3> p;
    std::vector<std::array<int, 3>> tris;
    const int segs = 2 * rings;
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j <= segs; ++j) {
            const double theta = strata::kPi * i / rings, phi = strata::kTwoPi * j / segs;
            p.push_back({std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)});
        }
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segs; ++j) {
            const int a = i * (segs + 1) + j, b = a + 1, c = a + segs + 1, d = c + 1;
            if (i > 0) tris.push_back({a, b, c});
            if (i < rings - 1) tris.push_back({b, d, c});
        }
    return strata::preview::TriangleMesh::from_triangles(std::move(p), std::move(tris));
}

void BM_MeshBuild(benchmark::State& state) {
    for (auto _ : state) benchmark::DoNotOptimize(uv_sphere(int(state.range(0))).triangle_count());
}
BENCHMARK(BM_MeshBuild)->Arg(160)->Unit(benchmark::kMillisecond);

void BM_MeshIntersect(benchmark::State& state) {
    const auto mesh = uv_sphere(160);
    strata::Rng rng(5, 6);
    for (auto _ : state) {
        // A ray from a random point on a sphere of radius 3 toward a random point within the unit ball's bound.
        const double z = 2 * rng.next() - 1, phi = strata::kTwoPi * rng.next(), r = std::sqrt(1 - z * z);
        const strata::Vec3 o{3 * r * std::cos(phi), 3 * z, 3 * r * std::sin(phi)};
        const strata::Vec3 t{rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5};
        benchmark::DoNotOptimize(mesh.intersect(o, t - o, 0, 1e30));
    }
}
BENCHMARK(BM_MeshIntersect);

}  // namespace
