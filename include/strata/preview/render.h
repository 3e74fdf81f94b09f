// The preview path tracer: a strata material on the preview object, lit by
// an environment, with multiple bounces, Russian roulette and MIS between
// BSDF sampling (LayeredBSDF::sample, weighted with its deterministic pdf)
// and environment sampling (LayeredBSDF::eval + pdf).
//
// Determinism: every pixel owns a PCG32 stream (seed, pixel index) and its
// samples are summed in order, so the image depends on the seed alone, never
// on the thread count or the tile schedule.
//
// Splitting: at the first vertex of a camera path on the material, a smooth
// entrance's delta reflection is traced deterministically and the rest of the
// BSDF sampled without it, instead of a Fresnel coin flip choosing one.
//
// Adaptive sampling (noise > 0): a pilot of pilot_spp samples per pixel, from
// a stream of its own, sets each pixel's count; the image is the mean of that
// many fresh samples, so the count never depends on the samples averaged and
// the image stays unbiased. The pilot's samples are not in the image.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "strata/bsdf.h"
#include "strata/estimators.h"
#include "strata/material_io.h"
#include "strata/preview/environment.h"
#include "strata/preview/image.h"
#include "strata/preview/scene.h"

namespace strata::preview {

struct RenderSettings {
    int width = 512, height = 512;
    int spp = 16;
    int threads = 0;  ///< 0 = all cores
    std::uint64_t seed = 1;
    Method method = Method::Uni;
    SceneKind scene = SceneKind::Ball;
    bool backdrop = true;          ///< false: the scene's ground, floor or wall removed
    double core_albedo = 0.18;     ///< the shader ball's reference core
    std::shared_ptr<const TriangleMesh> mesh;  ///< replaces the sphere or the ball when set
    bool split_delta = true;       ///< splitting of the entrance's delta reflection (unbiased either way)
    double noise = 0;              ///< adaptive: target relative standard error per pixel (0 = off: spp everywhere)
    int pilot_spp = 16;            ///< adaptive: pilot samples per pixel (spent on the decision only)
    int max_bounces = 0;  ///< 0 = unlimited (Russian roulette only); otherwise a biased cap
    int bsdf_evals = 1;   ///< eval estimates averaged per environment sample (noise of the stochastic eval)
    PdfModelOptions pdf;  ///< fit of the MIS pdf (once per render)
    ProgressFn progress = nullptr;
    void* progress_user = nullptr;
};

struct RenderStats {
    double seconds = 0;
    double setup_seconds = 0;          ///< one-time part of seconds: the MIS pdf fit
    double samples_per_second = 0;     ///< camera samples (paths) per second
    Spectrum object_mean{0.0};         ///< mean radiance of camera samples whose primary ray hits the object
    std::uint64_t object_samples = 0;
    std::uint64_t shading_points = 0;  ///< path vertices on the layered object
    std::uint64_t bsdf_queries = 0;    ///< walks at those vertices: eval estimates and samples (one for both when eval_and_sample serves them)
    std::uint64_t bounce_capped = 0;   ///< paths stopped by max_bounces (bias)
    double mean_spp = 0;               ///< samples per pixel in the image, averaged (spp unless adaptive)
    std::uint64_t pilot_samples = 0;   ///< adaptive: samples spent on the pilot
    double converged_fraction = 1;     ///< adaptive: pixels whose count met the target under the spp cap
    double bsdf_queries_per_shading_point() const {
        return shading_points ? double(bsdf_queries) / double(shading_points) : 0.0;
    }
};

struct RenderResult {
    Image image;                   ///< linear radiance, mean per pixel
    std::vector<float> coverage;   ///< per pixel: fraction of samples whose primary ray hits the object
    Image object_radiance;         ///< per pixel: mean radiance over the samples that hit the object
    std::vector<std::uint32_t> samples;  ///< per pixel: samples in its mean
    RenderStats stats;
};

/// Render `material` (textured or not). Throws std::invalid_argument on bad settings.
RenderResult render(const MaterialTemplate& material, const Environment& env, const RenderSettings& settings);

}  // namespace strata::preview
