// The renderer-facing layered BSDF: eval, sample, pdf and eval_and_sample.
//
// Conventions (pbrt's): wo points toward the viewer, wi toward the light,
// both away from the surface, in the stack's local frame (+z up). eval
// returns f (no cosine, delta lobes excluded). sample() is BSDF sampling:
// given wo, it returns wi with weight = f |cos wi| / p. In Importance mode
// (a path traced from the light: wo is where it came from, the sampled wi
// where it goes) the calls answer for the adjoint BSDF, f*(wi, wo) =
// f(wo, wi) (docs/sampling.md, "Transport modes").
#pragma once

#include <memory>
#include <mutex>
#include <optional>

#include "strata/estimators.h"
#include "strata/pdf_model.h"
#include "strata/rng.h"
#include "strata/stack.h"

namespace strata {

/// Lobe flags, as pbrt-v4's BxDFFlags: which side and which kind.
/// Diffuse: a medium event or a diffuse interface; Glossy: other non-delta
/// interfaces; Specular: delta paths only.
enum class BSDFFlags : unsigned {
    None = 0,
    Reflection = 1,
    Transmission = 2,
    Diffuse = 4,
    Glossy = 8,
    Specular = 16,
};
constexpr BSDFFlags operator|(BSDFFlags a, BSDFFlags b) { return BSDFFlags(unsigned(a) | unsigned(b)); }
constexpr BSDFFlags operator&(BSDFFlags a, BSDFFlags b) { return BSDFFlags(unsigned(a) & unsigned(b)); }
constexpr BSDFFlags& operator|=(BSDFFlags& a, BSDFFlags b) { return a = a | b; }
/// Whether every flag of `wanted` is set in `flags`.
constexpr bool has_all(BSDFFlags flags, BSDFFlags wanted) { return (flags & wanted) == wanted; }

struct BSDFSample {
    Vec3 wi;                ///< sampled direction toward the light
    Spectrum weight{0.0};   ///< unbiased estimate of f |cos wi| / pdf
    double pdf = 0;         ///< pdf(wo, wi) of the deterministic model (0 for delta samples)
    bool delta = false;     ///< the whole walk was specular
    bool reflection = true; ///< wi on the same side as wo
    BSDFFlags flags = BSDFFlags::None;  ///< Reflection or Transmission, and Specular, Diffuse or Glossy
    /// Relative index of a transmission: the exterior index on wi's side over
    /// that on wo's side (pbrt's etap; 1 for a reflection).
    double eta = 1;
};

struct BSDFOptions {
    Method method = Method::Uni;  ///< estimator used by eval()
    WalkOptions walk;
    PdfModelOptions pdf;          ///< fit of the deterministic pdf (paid once, at construction)
    /// An opaque stack seen from below behaves as from above (wo and wi
    /// mirrored through the surface), as renderers expect of two-sided
    /// materials on single-sided geometry. Ignored for stacks that transmit.
    bool two_sided = false;
    /// albedo(): walks per row of its own table (16 rows of |cos wo|), fitted
    /// on the first albedo() call, so construction does not pay for it.
    std::uint64_t albedo_walks_per_row = 1 << 15;
};

class LayeredBSDF;

/// The BSDF calls on one stack with a pdf model fitted for another: a
/// textured material at a shading point, whose stack differs from the
/// material's in parameter values only. A light view over a stack and a
/// LayeredBSDF, both owned by the caller: building one costs nothing and
/// allocates nothing (rebuild the stack with Stack::assign). eval and sample
/// are those of the local stack, unbiased as ever; pdf is the model's, a
/// deterministic density that is the same for every strategy of a renderer's
/// MIS, which is all MIS needs (docs/sampling.md, "Textured stacks"). Every
/// LayeredBSDF call is one of these on its own stack.
class LocalBSDF {
public:
    LocalBSDF(const LayeredBSDF& material, const Stack& stack) noexcept : material_(material), stack_(stack) {}

    const Stack& stack() const { return stack_; }
    BSDFFlags flags() const;
    Spectrum eval(const Vec3& wi, const Vec3& wo, Rng& rng,
                  TransportMode mode = TransportMode::Radiance) const noexcept;
    std::optional<BSDFSample> sample(const Vec3& wo, Rng& rng,
                                     TransportMode mode = TransportMode::Radiance) const noexcept;
    std::optional<BSDFSample> sample(const Vec3& wo, double uc, double u1, double u2,
                                     TransportMode mode = TransportMode::Radiance) const noexcept;
    double pdf(const Vec3& wo, const Vec3& wi, TransportMode mode = TransportMode::Radiance) const noexcept;
    double delta_probability(const Vec3& wo) const noexcept;
    /// The delta reflection of the interface that wo meets first, when that
    /// interface is smooth and reflects: the mirror direction, its
    /// reflectance R, and the probability p with which sample() takes it at
    /// the entrance. sample(wo, uc, u1, u2) with uc >= p never takes it, and
    /// then weighs the rest by 1 / (1 - p). A renderer can therefore split:
    /// trace wi with weight R, and sample(wo, p + (1 - p) u, ...) with its
    /// weight times 1 - p; the sum is unbiased (docs/render.md, "Splitting").
    struct EntranceReflection {
        Vec3 wi;
        Spectrum R{0.0};
        double probability = 0;
    };
    std::optional<EntranceReflection> entrance_reflection(const Vec3& wo,
                                                          TransportMode mode = TransportMode::Radiance) const noexcept;
    PdfModel::Albedo albedo(const Vec3& wo) const noexcept;
    struct EvalAndSample {
        Spectrum f{0.0};                  ///< eval estimate toward wi_light
        std::optional<BSDFSample> sample; ///< a BSDF sample for wo
    };
    EvalAndSample eval_and_sample(const Vec3& wi_light, const Vec3& wo, Rng& rng) const noexcept;

private:
    // A direction as the calls see it: normalised, and mirrored below an
    // opaque two-sided stack; `flip` says whether it was mirrored.
    struct Local {
        Vec3 w;
        bool flip = false;
        bool ok = false;
    };
    Local local(const Vec3& w) const noexcept;
    BSDFSample to_bsdf_sample(const Vec3& wo, const ScatteredDirection& s, bool flip) const;

    const LayeredBSDF& material_;
    const Stack& stack_;
};

/// Immutable and thread-safe: every call takes a caller-owned Rng.
///
/// Directions: any finite non-zero vector is accepted and normalised. A NaN,
/// infinite or zero direction, or one exactly in the surface plane (z = 0),
/// gives f = 0, pdf = 0 and no sample, as does a wo below an opaque stack
/// (unless two_sided). The calls are noexcept. They allocate only to grow
/// per-thread storage (the uni chains, bdpt's subpaths) the first times a
/// thread meets a longer walk or a larger stack; a failed allocation there
/// terminates.
class LayeredBSDF {
public:
    explicit LayeredBSDF(Stack stack, BSDFOptions options = {});

    const Stack& stack() const { return stack_; }
    const BSDFOptions& options() const { return options_; }

    /// The stack's lobes, over both sides.
    BSDFFlags flags() const { return flags_; }
    /// The smallest roughness of the interfaces that scatter (min_roughness).
    double roughness() const { return min_roughness(stack_); }
    /// The same material with every microfacet interface at least `alpha`
    /// rough (regularized), same options. Builds a new BSDF, pdf fit included.
    LayeredBSDF regularized(double alpha) const { return LayeredBSDF(Stack(strata::regularized(stack_.desc(), alpha)), options_); }

    /// One unbiased sample of f(wi, wo) (Importance: of the adjoint, f(wo, wi)).
    Spectrum eval(const Vec3& wi, const Vec3& wo, Rng& rng,
                  TransportMode mode = TransportMode::Radiance) const noexcept {
        return at(stack_).eval(wi, wo, rng, mode);
    }
    /// Sample wi given wo; the weight is f |cos wi| / p in `mode`.
    std::optional<BSDFSample> sample(const Vec3& wo, Rng& rng,
                                     TransportMode mode = TransportMode::Radiance) const noexcept {
        return at(stack_).sample(wo, rng, mode);
    }
    /// The same from a renderer's own sample values (pbrt's Sample_f(wo, uc,
    /// u)): uc chooses the entrance's lobe and (u1, u2) its direction, so a
    /// stratified or QMC sampler stratifies the first event; the walk's
    /// further random numbers come from a stream seeded by hashes of wo and
    /// of (uc, u1, u2). A function of its arguments: equal inputs give
    /// bit-identical results. Values are clamped into [0, 1).
    std::optional<BSDFSample> sample(const Vec3& wo, double uc, double u1, double u2,
                                     TransportMode mode = TransportMode::Radiance) const noexcept {
        return at(stack_).sample(wo, uc, u1, u2, mode);
    }
    /// A deterministic density over wi, close to what sample() draws, for MIS.
    /// It integrates to 1 - delta_probability(wo) over the sphere (delta
    /// samples carry no density; see docs/sampling.md). The same in both
    /// modes: the walks differ only in their weights (and, through Russian
    /// roulette, which reads them, slightly in where they end).
    double pdf(const Vec3& wo, const Vec3& wi, TransportMode mode = TransportMode::Radiance) const noexcept {
        return at(stack_).pdf(wo, wi, mode);
    }
    /// Share of sample() results for wo that are delta (fully specular).
    double delta_probability(const Vec3& wo) const noexcept { return at(stack_).delta_probability(wo); }
    /// The entrance's own delta reflection, for splitting (LocalBSDF::entrance_reflection).
    std::optional<LocalBSDF::EntranceReflection> entrance_reflection(
        const Vec3& wo, TransportMode mode = TransportMode::Radiance) const noexcept {
        return at(stack_).entrance_reflection(wo, mode);
    }
    /// Directional albedo seen from wo (a denoiser's albedo AOV, pbrt's rho):
    /// the integral of f(wi, wo) |cos wi| over wi on wo's side (R) and on the
    /// other side (T), delta lobes included. Deterministic, a table lookup:
    /// the table (PdfModel::albedo of a fit with albedo_walks_per_row walks
    /// per row, about 1% standard error) is built on the first call, once
    /// for all threads and copies; a renderer that wants albedo AOVs pays
    /// 0.2-1 s then, one that does not never pays it.
    PdfModel::Albedo albedo(const Vec3& wo) const noexcept { return at(stack_).albedo(wo); }
    /// The fit albedo() reads (built on first use).
    const PdfModel& albedo_model() const noexcept;
    const PdfModel& pdf_model() const { return model_; }
    /// This material's calls on another stack of the same shape (a textured
    /// material at a shading point), with this one's pdf model.
    LocalBSDF at(const Stack& local) const noexcept { return LocalBSDF(*this, local); }

    using EvalAndSample = LocalBSDF::EvalAndSample;
    /// Both at once, sharing work where the estimator allows it.
    EvalAndSample eval_and_sample(const Vec3& wi_light, const Vec3& wo, Rng& rng) const noexcept {
        return at(stack_).eval_and_sample(wi_light, wo, rng);
    }

private:
    Stack stack_;
    BSDFOptions options_;
    PdfModel model_;
    BSDFFlags flags_ = BSDFFlags::None;
    struct LazyAlbedo {
        std::once_flag once;
        std::optional<PdfModel> model;
    };
    std::shared_ptr<LazyAlbedo> albedo_ = std::make_shared<LazyAlbedo>();
};

/// The lobes of a stack over both sides (what LayeredBSDF::flags reports).
BSDFFlags stack_flags(const Stack& stack);

}  // namespace strata
