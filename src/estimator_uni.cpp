// The unidirectional position-free estimator (docs/unidirectional.md): the
// shared random walk from one side, with next-event estimation from every
// vertex that scatters, through whatever chain of delta layers lies between
// it and the exit, combined by MIS with the walk's own sampled directions.
#include <cmath>

#include "strata/estimators.h"
#include "strata/mis.h"
#include "strata/specular_chain.h"

namespace strata {

namespace {

constexpr double sqr(double x) { return x * x; }

// Connects the walk's scattering vertices to w_target through the exit. The
// exit's chain (SpecularChain) carries light, in the adjoint mode, from the
// exit into every slab reachable through delta layers; a vertex connects along
// each of the two directions in its slab that this light arrives along.
//  * Smooth (delta) exit: the direction is fixed by w_target; the connection
//    is the only strategy for such paths (MIS weight 1).
//  * Rough exit: the direction is one the exit samples from w_target per
//    walk (NEE), and the walk's own direction, carried to the exit through
//    the chain of its momentum, evaluates the exit's f (the walk's strategy);
//    the power heuristic combines them with both densities expressed per
//    solid angle at the vertex.
class UniEstimator {
public:
    UniEstimator(const Stack& stack, const Vec3& w_target, TransportMode mode, SpecularChain& nee_chain,
                 SpecularChain& hit_chain, std::optional<ScatteredDirection>* sampled)
        : stack_(stack), w_target_(w_target), mode_(mode), exit_top_(w_target.z > 0),
          exit_iface_(exit_top_ ? 0 : stack.num_interfaces() - 1), exit_(stack.interface(exit_iface_)),
          exit_slab_(exit_top_ ? 0 : stack.num_slabs() - 1),
          eta_exit_(stack.num_slabs() > 0 ? stack.slab(exit_slab_).ior : 1.0),
          nee_(nee_chain), hit_(hit_chain), sampled_(sampled) {}

    /// Presample the exit's connection direction (rough exit) or compute the
    /// fixed one (smooth exit), and solve the chain for it.
    void prepare(Rng& rng) {
        const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
        const double eta_out = exit_top_ ? stack_.top_ior() : stack_.bottom_ior();
        if (exit_.delta()) {
            nee_weight_ = exit_.specular(w_target_.z, adjoint(mode_)).T;
            if (nee_weight_.is_black()) return;
            // Light from outside refracts straight in: momentum -eta_out w_target.xy.
            nee_.solve(stack_, exit_top_, -eta_out * w_target_.x, -eta_out * w_target_.y, adjoint(mode_), true);
            has_nee_ = true;
            return;
        }
        const auto ws = exit_.sample(w_target_, uc, u1, u2, adjoint(mode_), Lobes::Transmission);
        if (!ws || !(ws->pdf > 0) || ws->wi.z == 0) return;
        nee_weight_ = ws->f * (std::abs(ws->wi.z) / ws->pdf);
        nee_pdf_ = ws->pdf;
        nee_cos_ = std::abs(ws->wi.z);
        nee_.solve(stack_, exit_top_, eta_exit_ * ws->wi.x, eta_exit_ * ws->wi.y, adjoint(mode_), false);
        has_nee_ = !nee_weight_.is_black();
    }

    void at_vertex(const WalkVertex& v) {
        if (v.delta || !has_nee_) return;
        if (v.medium()) {
            connect(v, v.slab, true);
            connect(v, v.slab, false);
            return;
        }
        if (v.iface > 0) connect(v, v.iface - 1, exit_top_);                          // into the slab above
        if (v.iface < stack_.num_slabs()) connect(v, v.iface, !exit_top_);             // into the slab below
    }

    void scattered(const WalkVertex& v, const WalkScatter& s) {
        all_delta_ = all_delta_ && s.delta;
        if (s.slab < 0) {
            if (sampled_ && s.beta.is_finite()) *sampled_ = ScatteredDirection{s.w_out, s.beta, all_delta_};
            return;
        }
        if (!v.delta && !exit_.delta()) exit_hit(v, s);
    }

    Spectrum f{0.0};

private:
    // NEE from v into `slab`, heading toward the exit or away from it.
    void connect(const WalkVertex& v, int slab, bool toward_exit) {
        // The walk heading toward the exit meets the exit's light heading away from it.
        if (!SpecularChain::may_carry(stack_, exit_top_, slab, toward_exit)) return;
        const Spectrum C = nee_.weight(stack_, slab, v.z, toward_exit);
        if (C.is_black()) return;
        const Vec3 d = -nee_.direction(stack_, slab, toward_exit);
        Spectrum value;
        double pdf;
        if (v.medium()) {
            pdf = stack_.slab(v.slab).phase.eval(v.w_in, d);
            value = Spectrum(pdf / std::abs(d.z));  // a medium vertex: phase per unit depth along d
        } else {
            const Vec3 wb = -v.w_in;
            if (!has(v.lobes, wb.z * d.z > 0 ? Lobes::Reflection : Lobes::Transmission)) return;
            const InterfaceEval e = stack_.interface(v.iface).evaluate(wb, d, mode_, v.lobes);
            value = e.f;
            pdf = e.pdf_fwd;
        }
        if (value.is_black()) return;
        double wt = 1.0;
        if (!exit_.delta()) {
            const double eta = stack_.slab(slab).ior;
            wt = power_heuristic(nee_pdf_ * sqr(eta) * std::abs(d.z) / (sqr(eta_exit_) * nee_cos_), pdf);
        }
        f += v.beta * value * C * nee_weight_ * wt;
    }

    // The walk's own direction from v, carried to a rough exit by the chain
    // of its momentum, evaluating the exit toward w_target.
    void exit_hit(const WalkVertex& v, const WalkScatter& s) {
        const Vec3& d = s.w_out;
        const bool toward_exit = (d.z > 0) == exit_top_;
        if (!SpecularChain::may_carry(stack_, exit_top_, s.slab, toward_exit)) return;
        const double eta = stack_.slab(s.slab).ior;
        hit_.solve(stack_, exit_top_, -eta * d.x, -eta * d.y, adjoint(mode_), false);
        if (!hit_.reaches(s.slab)) return;
        // The exit first: most directions cannot leave it (total internal reflection).
        const Vec3 de = -hit_.direction(stack_, exit_slab_, true);  // arriving at the exit
        const InterfaceEval e = exit_.evaluate(-de, w_target_, mode_, Lobes::All, Lobes::Transmission);
        if (e.f.is_black()) return;
        const Spectrum C = hit_.weight(stack_, s.slab, v.z, toward_exit);
        if (C.is_black()) return;
        // The exit samples -de per solid angle there; per solid angle at the
        // vertex that is times d(omega_e)/d(omega) = eta^2 |d.z| / (eta_e^2 |de.z|).
        const double pdf_exit = e.pdf_rev * sqr(eta) * std::abs(d.z) / (sqr(eta_exit_) * std::abs(de.z));
        const double wt = power_heuristic(s.pdf, pdf_exit);
        // The chain is adjoint; the walk's own refractions differ by (eta / eta_exit)^2 in total.
        f += s.beta * C * e.f * (sqr(eta / eta_exit_) * wt);
    }

    const Stack& stack_;
    Vec3 w_target_;
    TransportMode mode_;
    bool exit_top_;
    int exit_iface_;
    const Interface& exit_;
    int exit_slab_;
    double eta_exit_;
    SpecularChain& nee_;
    SpecularChain& hit_;
    std::optional<ScatteredDirection>* sampled_;
    bool has_nee_ = false;
    Spectrum nee_weight_{0.0};  // the exit's adjoint weight f |cos| / p of the connection direction
    double nee_pdf_ = 0, nee_cos_ = 1;
    bool all_delta_ = true;
};

// Paths whose only scattering vertex is a rough exit, reached from a smooth
// entrance through delta layers only: the direction at the exit is fixed by
// w_start, so their sum is exact (a direct term through the chain).
Spectrum through_chain(const Stack& stack, const Vec3& w_start, const Vec3& w_target, TransportMode mode,
                       SpecularChain& chain) {
    const int n = stack.num_interfaces(), m = stack.num_slabs();
    const bool top = w_start.z > 0;
    const Interface& entrance = stack.interface(top ? 0 : n - 1);
    const int exit_iface = w_target.z > 0 ? 0 : n - 1;
    const Interface& exit = stack.interface(exit_iface);
    if (n < 2 || (top ? 0 : n - 1) == exit_iface || !entrance.delta() || exit.delta()) return Spectrum(0.0);
    const Spectrum in = entrance.specular(w_start.z, mode).T;
    if (in.is_black()) return in;
    const double eta_out = top ? stack.top_ior() : stack.bottom_ior();
    chain.solve(stack, top, -eta_out * w_start.x, -eta_out * w_start.y, mode, true);
    const int last = top ? m - 1 : 0;  // the slab against the exit
    if (!chain.reaches(last)) return Spectrum(0.0);
    const Spectrum C = chain.weight(stack, last, stack.depth(exit_iface), true);
    if (C.is_black()) return C;
    const Vec3 d = chain.direction(stack, last, true);
    return in * C * exit.f(-d, w_target, mode);
}

}  // namespace

Spectrum walk_with_nee(const Stack& stack, const Vec3& w_start, const Vec3& w_target, TransportMode mode, Rng& rng,
                       const WalkOptions& opt, Diagnostics* diag, std::optional<ScatteredDirection>* sampled);

// The walk behind eval_walk and eval_and_scatter. With `sampled` set, it also
// samples every lobe of the outer interfaces and reports where it leaves the
// stack: the same walk then both estimates f toward w_target and samples a
// direction (the estimate stays unbiased: leaving is one more way to end).
Spectrum walk_with_nee(const Stack& stack, const Vec3& w_start, const Vec3& w_target, TransportMode mode, Rng& rng,
                       const WalkOptions& opt, Diagnostics* diag, std::optional<ScatteredDirection>* sampled) {
    Spectrum f(0.0);
    if (sampled) sampled->reset();
    if (!(w_start.z != 0 && w_target.z != 0) || !is_finite(w_start) || !is_finite(w_target)) return f;
    const int n = stack.num_interfaces();
    const bool start_top = w_start.z > 0, exit_top = w_target.z > 0;
    if (!stack.transmissive() && (!start_top || !exit_top)) return f;
    const int entrance = start_top ? 0 : n - 1, exit = exit_top ? 0 : n - 1;
    // Direct term: the entrance's own non-delta lobe when it is also the exit.
    if (entrance == exit) f += stack.interface(entrance).f(w_start, w_target, mode);
    if (n == 1 && !sampled) return f;

    // Per-thread chain storage: no allocation per sample once grown.
    thread_local SpecularChain nee_chain, hit_chain;
    if (n > 1) f += through_chain(stack, w_start, w_target, mode, hit_chain);
    UniEstimator est(stack, w_target, mode, nee_chain, hit_chain, sampled);
    if (n > 1) est.prepare(rng);
    const WalkPurpose purpose = sampled ? WalkPurpose::Sample : WalkPurpose::Estimate;
    random_walk(stack, w_start, mode, purpose, rng, opt, opt.safety_cap, diag, est);
    f += est.f;
    if (!f.is_finite()) {
        if (diag) ++diag->invalid;
        return Spectrum(0.0);
    }
    return f;
}

Spectrum eval_walk(const Stack& stack, const Vec3& w_start, const Vec3& w_target, TransportMode mode, Rng& rng,
                   const WalkOptions& opt, Diagnostics* diag) {
    return walk_with_nee(stack, w_start, w_target, mode, rng, opt, diag, nullptr);
}

Spectrum eval_and_scatter(const Stack& stack, const Vec3& wi_light, const Vec3& wo, Rng& rng,
                          std::optional<ScatteredDirection>& sampled, const WalkOptions& opt, Diagnostics* diag) {
    return walk_with_nee(stack, wo, wi_light, TransportMode::Radiance, rng, opt, diag, &sampled);
}

Spectrum eval_uni(const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng, const WalkOptions& opt,
                  Diagnostics* diag) {
    return eval_walk(stack, wo, wi, TransportMode::Radiance, rng, opt, diag);
}

}  // namespace strata
