// The renderer-facing layered BSDF: eval, sample, pdf and eval_and_sample.
//
// Conventions (pbrt's): wo points toward the viewer, wi toward the light,
// both away from the surface, in the stack's local frame (+z up). eval
// returns f (no cosine, delta lobes excluded). sample() is radiance-mode
// BSDF sampling: given wo, it returns wi with weight = f |cos wi| / p.
#pragma once

#include <optional>

#include "strata/estimators.h"
#include "strata/pdf_model.h"
#include "strata/rng.h"
#include "strata/stack.h"

namespace strata {

struct BSDFSample {
    Vec3 wi;                ///< sampled direction toward the light
    Spectrum weight{0.0};   ///< unbiased estimate of f |cos wi| / pdf
    double pdf = 0;         ///< pdf(wo, wi) of the deterministic model (0 for delta samples)
    bool delta = false;     ///< the whole walk was specular
    bool reflection = true; ///< wi on the same side as wo
};

struct BSDFOptions {
    Method method = Method::Uni;  ///< estimator used by eval()
    WalkOptions walk;
    PdfModelOptions pdf;          ///< fit of the deterministic pdf (paid once, at construction)
};

/// Immutable and thread-safe: every call takes a caller-owned Rng.
class LayeredBSDF {
public:
    explicit LayeredBSDF(Stack stack, BSDFOptions options = {});

    const Stack& stack() const { return stack_; }
    const BSDFOptions& options() const { return options_; }

    /// One unbiased sample of f(wi, wo).
    Spectrum eval(const Vec3& wi, const Vec3& wo, Rng& rng) const;
    /// Sample wi given wo (radiance mode).
    std::optional<BSDFSample> sample(const Vec3& wo, Rng& rng) const;
    /// The same from a renderer's own sample values (pbrt's Sample_f(wo, uc,
    /// u)): uc chooses the entrance's lobe and (u1, u2) its direction, so a
    /// stratified or QMC sampler stratifies the first event; the walk's
    /// further random numbers come from a stream seeded by hashes of wo and
    /// of (uc, u1, u2). A function of its arguments: equal inputs give
    /// bit-identical results. Values are clamped into [0, 1).
    std::optional<BSDFSample> sample(const Vec3& wo, double uc, double u1, double u2) const;
    /// A deterministic density over wi, close to what sample() draws, for MIS.
    /// It integrates to 1 - delta_probability(wo) over the sphere (delta
    /// samples carry no density; see docs/sampling.md).
    double pdf(const Vec3& wo, const Vec3& wi) const;
    /// Share of sample() results for wo that are delta (fully specular).
    double delta_probability(const Vec3& wo) const;
    const PdfModel& pdf_model() const { return model_; }

    struct EvalAndSample {
        Spectrum f{0.0};                  ///< eval estimate toward wi_light
        std::optional<BSDFSample> sample; ///< a BSDF sample for wo
    };
    /// Both at once, sharing work where the estimator allows it.
    EvalAndSample eval_and_sample(const Vec3& wi_light, const Vec3& wo, Rng& rng) const;

private:
    BSDFSample to_bsdf_sample(const Vec3& wo, const ScatteredDirection& s) const;

    Stack stack_;
    BSDFOptions options_;
    PdfModel model_;
};

}  // namespace strata
