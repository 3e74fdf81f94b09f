// Estimators of a stack's BSDF f(wi, wo) and of its albedo.
//
// Convention: wi points toward the light, wo toward the viewer, both away
// from the surface (+z is the top of the stack). f is per steradian with no
// cosine, delta lobes excluded; radiance transport.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "strata/diagnostics.h"
#include "strata/rng.h"
#include "strata/stack.h"
#include "strata/walk.h"

namespace strata {

enum class Method { Uni, Bdpt, BdptNaive };
std::string_view method_name(Method m);
std::optional<Method> parse_method(std::string_view name);

/// One unbiased unidirectional sample of f(wi, wo). The walk runs in Radiance
/// mode from the more grazing of `wo` and `wi` (from `wo` for a reflection
/// off a smooth outer interface, and on ties; from `wi` it estimates f(wo, wi)
/// and applies reciprocity, docs/unidirectional.md) and connects to the other
/// by next-event estimation through the exit interface, combined by MIS with
/// the walk's own directions.
Spectrum eval_uni(const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng,
                  const WalkOptions& opt = {}, Diagnostics* diag = nullptr);

/// The same estimate from an explicit start direction and transport mode:
/// Radiance from wo toward wi, or Importance from wi toward wo. Both estimate
/// the same radiance-convention f(wi, wo); tests check that they agree.
Spectrum eval_walk(const Stack& stack, const Vec3& w_start, const Vec3& w_target, TransportMode mode,
                   Rng& rng, const WalkOptions& opt = {}, Diagnostics* diag = nullptr);

/// One sample of f by the bidirectional estimator (issue 3): camera and
/// light subpaths joined by every connection, balance-heuristic weights in
/// O(n_i n_o). eval_bdpt_naive computes the same weights in O(n^3) (oracle).
Spectrum eval_bdpt(const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng, const WalkOptions& opt = {},
                   Diagnostics* diag = nullptr);
Spectrum eval_bdpt_naive(const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng,
                         const WalkOptions& opt = {}, Diagnostics* diag = nullptr);

/// One sample of f with the chosen method.
Spectrum eval_sample(Method method, const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng,
                     const WalkOptions& opt = {}, Diagnostics* diag = nullptr);

/// Roughness (on either axis) below which an interface counts as glossy:
/// there evaluating it at a direction the walk chose arbitrarily is
/// heavy-tailed, and uni's light subpath reflects off it as well as crossing
/// it (docs/unidirectional.md).
inline constexpr double kGlossyAlpha = 0.1;
/// A microfacet interface (not diffuse) rougher than smooth but below
/// kGlossyAlpha on either axis; callers skip delta interfaces first.
inline bool is_glossy(const InterfaceDesc& d) {
    return d.kind != InterfaceDesc::Kind::Diffuse && std::min(d.alpha_x, d.alpha_y) < kGlossyAlpha;
}

/// The more efficient of `uni` and `bdpt` for a stack, by a deterministic
/// pilot (src/method_choice.cpp, docs/bdpt-weights.md): at fixed direction
/// pairs (with light from below too when the stack transmits) and fixed seeds,
/// each estimator's relative variance times its cost, where cost is the work
/// it counted (vertices, contributing connections) weighted by per-item costs
/// measured once. Counted work rather than time keeps the choice a function
/// of the stack alone. bdpt is picked when it is at least `min_gain` times as
/// efficient: near ties go to uni, the cheaper per sample (a renderer, whose
/// eval is one of several sources of noise, should ask for more). Costs
/// ~0.1 s of CPU.
///
/// The choice cannot fall on a wrong answer: an estimator whose pilot mean is
/// zero where the other's is not, or lower beyond noise (5 combined standard
/// errors), cannot win a pair. Such a disagreement is a bug in one of them;
/// it is counted in diag.disagreements, and the CLI warns.
struct MethodChoice {
    Method method = Method::Uni;
    /// Geometric mean over the pilot pairs of efficiency(bdpt) / efficiency(uni).
    double bdpt_over_uni = 0;
    int pairs = 0;  ///< pilot pairs where f is not zero
    Diagnostics diag;  ///< the pilots' counters, and the pairs where they disagreed
};
/// eval, lobe, slice: the loosest rule that keeps `auto` within 10% of the
/// better estimator when the pilot is right (issue 14); 1.1 rather than 1
/// leaves near ties to uni.
inline constexpr double kEvalMinGain = 1.1;
inline constexpr double kRenderMinGain = 4.0;  ///< the preview renderer's BSDF
MethodChoice choose_method(const Stack& stack, double min_gain = kEvalMinGain);


/// A walk that scatters through the stack until it leaves it.
struct ScatteredDirection {
    Vec3 w;           ///< exit direction, pointing away from the stack
    Spectrum weight;  ///< f |cos| / p along the walk (unbiased)
    bool delta = false;  ///< every vertex of the walk was specular
    bool diffuse = false;  ///< some vertex scattered diffusely (a medium event or a diffuse interface)
};
/// Trace a walk entering along -w_start in the given mode. Radiance mode
/// from wo samples incident directions wi (a renderer's BSDF sampling);
/// Importance mode from wi follows the light (albedo). `entrance`, when
/// given, supplies the sample values of the first interface event.
std::optional<ScatteredDirection> scatter_walk(const Stack& stack, const Vec3& w_start, TransportMode mode,
                                               Rng& rng, const WalkOptions& opt = {}, Diagnostics* diag = nullptr,
                                               const EntranceSample* entrance = nullptr);

/// One walk from wo (Radiance mode) that both estimates f(wi_light, wo), as
/// eval_uni does, and samples an exit direction, as scatter_walk does: the
/// paper's evalAndSample, for a path tracer's next-event estimation. Both
/// outputs are unbiased; `sampled` is empty when the walk is absorbed.
Spectrum eval_and_scatter(const Stack& stack, const Vec3& wi_light, const Vec3& wo, Rng& rng,
                          std::optional<ScatteredDirection>& sampled, const WalkOptions& opt = {},
                          Diagnostics* diag = nullptr);

/// A Monte Carlo mean with its standard error.
struct Estimate {
    Spectrum mean{0.0}, stderr_{0.0};
    std::uint64_t samples = 0;
    double seconds = 0;
    Diagnostics diag;
};

/// choose_method's rule for one pilot pair: log of the efficiency gain of
/// bdpt over uni (clamped to +-50, which a zero or short estimator gets
/// against it), and whether the two means disagree beyond noise.
struct PilotComparison {
    double log_gain = 0;
    bool disagree = false;
};
PilotComparison compare_pilots(const Estimate& uni, const Estimate& bdpt);

/// Progress callback: fraction done in [0, 1]. Called from one thread.
using ProgressFn = void (*)(double fraction, void* user);
/// RunOptions::qmc_dims by default: the walk's leading draws (the exit and
/// light presamples, the entrance, the first vertices below it), where
/// stratification pays (docs/rqmc.md has the measurements).
inline constexpr std::uint32_t kDefaultQmcDims = 24;
struct RunOptions {
    std::uint64_t samples = 1 << 16;
    std::uint64_t seed = 1;
    Method method = Method::Uni;
    WalkOptions walk;
    /// Randomised quasi-Monte Carlo in estimate_eval (docs/rqmc.md): the
    /// first qmc_dims values each sample draws come from Owen-scrambled
    /// (0,2)-sequences, one per pair of dimensions, the rest from its PCG
    /// stream. The samples form replicates (independent randomisations) of
    /// up to 1024 points, at least 64 of them when there are 128 samples or
    /// more (below that, plain Monte Carlo), and the standard error comes
    /// from the spread of the replicates' means. 0 is plain Monte Carlo; at
    /// most qmc::kMaxDims (32) are used.
    std::uint32_t qmc_dims = kDefaultQmcDims;
    ProgressFn progress = nullptr;
    void* progress_user = nullptr;
};

/// Average of `samples` eval samples, in parallel. The result depends on the
/// seed only, not on the number of threads. wi and wo may have any length
/// (they are normalised); a NaN, infinite or zero one gives 0 (as does
/// estimate_albedo's).
Estimate estimate_eval(const Stack& stack, const Vec3& wi, const Vec3& wo, const RunOptions& opt);

struct AlbedoEstimate {
    Estimate R, T;  ///< reflected and transmitted fractions, delta parts included
    /// The parts of R and T carried by fully specular walks (the delta
    /// lobes that f and eval leave out), from the same walks.
    Estimate R_delta, T_delta;
};
/// Fractions of light arriving from wi (pointing toward the light) that
/// return to wi's side (R, reflected) and that cross to the other side (T,
/// transmitted), for light from above (wi.z > 0) or from below alike.
AlbedoEstimate estimate_albedo(const Stack& stack, const Vec3& wi, const RunOptions& opt);

}  // namespace strata
