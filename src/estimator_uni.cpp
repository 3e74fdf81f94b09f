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

// Connects the walk's scattering vertices to w_target through the exit
// (docs/unidirectional.md). The exit's chain (SpecularChain) carries light, in
// the adjoint mode, from the exit into every slab reachable through delta
// layers; a vertex connects along each of the two directions in its slab that
// this light arrives along.
//  * Smooth (delta) exit: the direction is fixed by w_target.
//  * Rough exit: the direction is one the exit samples from w_target per
//    walk (NEE); the walk's own direction, carried to the exit through the
//    chain of its momentum, evaluates the exit's f (the walk's strategy).
// Where the exit's run of delta layers ends at a scattering interior
// interface X, the exit's light is also sampled through X once per walk (the
// deep light), and vertices beyond X connect to it: X is then sampled from
// the exit's side instead of evaluated at the walk's arbitrary arrival, which
// matters when X is glossy. The strategies that can produce a path are
// combined by the power heuristic, their densities expressed per solid angle
// at the vertices whose directions they choose.
class UniEstimator {
public:
    UniEstimator(const Stack& stack, const Vec3& w_target, TransportMode mode, SpecularChain& nee_chain,
                 SpecularChain& hit_chain, SpecularChain& deep_chain, std::optional<ScatteredDirection>* sampled)
        : stack_(stack), w_target_(w_target), mode_(mode), exit_top_(w_target.z > 0),
          exit_iface_(exit_top_ ? 0 : stack.num_interfaces() - 1), exit_(stack.interface(exit_iface_)),
          exit_slab_(exit_top_ ? 0 : stack.num_slabs() - 1),
          eta_exit_(stack.num_slabs() > 0 ? stack.slab(exit_slab_).ior : 1.0), nee_(nee_chain), hit_(hit_chain),
          deep_(deep_chain), sampled_(sampled) {
        // X, where the exit's run of delta layers ends at a scattering interior
        // interface. Set whatever a walk samples: the other strategies' MIS
        // weights depend on whether the deep light could produce a path.
        const int X = stack.num_slabs() > 0 ? stack.outer_delta_run(exit_top_).end : -1;
        if (X > 0 && X < stack.num_interfaces() - 1 && !stack.interface(X).delta()) {
            x_iface_ = X;
            deep_slab_ = exit_top_ ? X : X - 1;
            eta_deep_ = stack.slab(deep_slab_).ior;
        }
    }

    /// Presample the exit's connection direction (rough exit) or compute the
    /// fixed one (smooth exit), solve the chain for it, and the deep light.
    void prepare(Rng& rng) {
        const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
        const double eta_out = exit_top_ ? stack_.top_ior() : stack_.bottom_ior();
        if (exit_.delta()) {
            nee_weight_ = exit_.specular(w_target_.z, adjoint(mode_)).T;
            // Light from outside refracts straight in: momentum -eta_out w_target.xy.
            if (!nee_weight_.is_black()) {
                nee_.solve(stack_, exit_top_, -eta_out * w_target_.x, -eta_out * w_target_.y, adjoint(mode_), true);
                has_nee_ = true;
            }
        } else {
            const auto ws = exit_.sample(w_target_, uc, u1, u2, adjoint(mode_), Lobes::Transmission);
            if (ws && ws->pdf > 0 && ws->wi.z != 0) {
                nee_weight_ = ws->f * (std::abs(ws->wi.z) / ws->pdf);
                nee_pdf_ = ws->pdf;
                nee_cos_ = std::abs(ws->wi.z);
                nee_.solve(stack_, exit_top_, eta_exit_ * ws->wi.x, eta_exit_ * ws->wi.y, adjoint(mode_), false);
                has_nee_ = !nee_weight_.is_black();
            }
        }
        prepare_deep(rng);
    }

    void at_vertex(const WalkVertex& v) {
        if (v.delta) return;
        if (has_nee_) for_each_direction(v, [&](int slab, bool up) { connect(v, slab, up == exit_top_); });
        if (has_deep_) for_each_direction(v, [&](int slab, bool up) { connect_deep(v, slab, up == deep_down_); });
    }

    void scattered(const WalkVertex& v, const WalkScatter& s) {
        all_delta_ = all_delta_ && s.delta;
        if (s.slab < 0) {
            if (sampled_ && s.beta.is_finite()) *sampled_ = ScatteredDirection{s.w_out, s.beta, all_delta_};
            return;
        }
        if (v.delta) return;
        if (!exit_.delta()) exit_hit(v, s);
        // The last scattering vertex, for the deep light's weights at X.
        prev_pdf_ = s.pdf;
        prev_jacobian_ = sqr(stack_.slab(s.slab).ior) * std::abs(s.w_out.z);
    }

    Spectrum f{0.0};

private:
    // The slabs a vertex can connect into, with the walk heading up or down.
    template <class Fn>
    void for_each_direction(const WalkVertex& v, Fn fn) const {
        if (v.medium()) {
            fn(v.slab, true);
            fn(v.slab, false);
            return;
        }
        if (v.iface > 0) fn(v.iface - 1, true);
        if (v.iface < stack_.num_slabs()) fn(v.iface, false);
    }

    // Value and density of scattering at v along d (interface f without
    // cosine; phase per unit depth along d at a medium vertex), and the
    // reverse density of `rev` lobes (for the deep light's weights at X).
    struct VertexEval {
        Spectrum value{0.0};
        double pdf = 0, pdf_rev = 0;
    };
    VertexEval evaluate_vertex(const WalkVertex& v, const Vec3& d) const {
        if (v.medium()) {
            const double p = stack_.slab(v.slab).phase.eval(v.w_in, d);
            return {Spectrum(p / std::abs(d.z)), p, p};
        }
        const Vec3 wb = -v.w_in;
        if (!has(v.lobes, wb.z * d.z > 0 ? Lobes::Reflection : Lobes::Transmission)) return {};
        const InterfaceEval e = stack_.interface(v.iface).evaluate(wb, d, mode_, v.lobes, Lobes::Transmission);
        return {e.f, e.pdf_fwd, e.pdf_rev};
    }

    // The exit side's density of the direction d (walk heading toward the
    // exit in `slab`), per solid angle there: the exit's sample carried
    // through the chain, d(omega_e)/d(omega) = eta^2 |d.z| / (eta_e^2 |de.z|).
    double exit_density(double exit_pdf, double exit_cos, int slab, const Vec3& d) const {
        return exit_pdf * sqr(stack_.slab(slab).ior) * std::abs(d.z) / (sqr(eta_exit_) * exit_cos);
    }

    // The deep light's density of the walk's arrival at X (wb, in X's far
    // slab), per solid angle at the walk's last scattering vertex: X samples wb
    // from the exit side's direction, carried back to that vertex.
    double deep_density(double x_rev_pdf, const Vec3& wb) const {
        return x_rev_pdf * prev_jacobian_ / (sqr(eta_deep_) * std::abs(wb.z));
    }
    // Whether a walk at X arrived from beyond it after a scattering vertex: the
    // paths the deep light can produce too.
    bool deep_path(const WalkVertex& v) const {
        return x_iface_ >= 0 && v.iface == x_iface_ && prev_pdf_ > 0 && slab_toward(stack_, x_iface_, -v.w_in) == deep_slab_;
    }

    // NEE from v into `slab`, heading toward the exit or away from it.
    [[gnu::always_inline]] inline void connect(const WalkVertex& v, int slab, bool toward_exit) {
        // The walk heading toward the exit meets the exit's light heading away from it.
        if (!SpecularChain::may_carry(stack_, exit_top_, slab, toward_exit)) return;
        const Spectrum C = nee_.weight(stack_, slab, v.z, toward_exit);
        if (C.is_black()) return;
        const Vec3 d = -nee_.direction(stack_, slab, toward_exit);
        const VertexEval e = evaluate_vertex(v, d);
        if (e.value.is_black()) return;
        double wt = 1.0;
        const double q = exit_.delta() ? 1.0 : exit_density(nee_pdf_, nee_cos_, slab, d);
        if (deep_path(v)) {
            // Densities of the (last vertex, X) directions: the walk's and the exit's (this
            // strategy), the walk's at both (rough exit), and the deep light's.
            const double c = prev_pdf_ * q, a = exit_.delta() ? 0.0 : prev_pdf_ * e.pdf,
                         s = q * deep_density(e.pdf_rev, -v.w_in);
            wt = c * c / (a * a + c * c + s * s);
        } else if (!exit_.delta()) {
            wt = power_heuristic(q, e.pdf);
        }
        f += v.beta * e.value * C * nee_weight_ * wt;
    }

    // The walk's own direction from v, carried to a rough exit by the chain
    // of its momentum, evaluating the exit toward w_target.
    [[gnu::always_inline]] inline void exit_hit(const WalkVertex& v, const WalkScatter& s) {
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
        const double q = exit_density(e.pdf_rev, std::abs(de.z), s.slab, d);
        double wt;
        if (deep_path(v)) {
            const double a = prev_pdf_ * s.pdf, c = prev_pdf_ * q,
                         sd = q * deep_density(stack_.interface(v.iface).pdf(d, -v.w_in, Lobes::Transmission), -v.w_in);
            wt = a * a / (a * a + c * c + sd * sd);
        } else {
            wt = power_heuristic(s.pdf, q);
        }
        // The chain is adjoint; the walk's own refractions differ by (eta / eta_exit)^2 in total.
        f += s.beta * C * e.f * (sqr(eta / eta_exit_) * wt);
    }

    // The deep light: where the exit's run ends at a scattering interior
    // interface X, the exit's light arriving there is sampled through X
    // (adjoint, transmission) and carried on by a second chain.
    void prepare_deep(Rng& rng) {
        if (x_iface_ < 0) return;
        const int X = x_iface_;
        const int near = exit_top_ ? X - 1 : X;  // X's slab on the exit's side
        const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
        if (!has_nee_ || !nee_.reaches(near)) return;
        const Spectrum at_x = nee_.weight(stack_, near, stack_.depth(X), true);
        if (at_x.is_black()) return;
        const Vec3 dx = nee_.direction(stack_, near, true);  // the light's direction arriving at X
        const Interface& I = stack_.interface(X);
        const auto xs = I.sample(-dx, uc, u1, u2, adjoint(mode_), Lobes::Transmission);
        if (!xs || !(xs->pdf > 0) || xs->wi.z == 0 || slab_toward(stack_, X, xs->wi) != deep_slab_) return;
        deep_weight_ = nee_weight_ * at_x * xs->f * (std::abs(xs->wi.z) / xs->pdf);
        if (deep_weight_.is_black()) return;
        deep_pdf_ = xs->pdf;
        deep_cos_ = std::abs(xs->wi.z);
        deep_down_ = xs->wi.z < 0;
        // The exit side's density of X's direction toward the exit (-dx), and the
        // walk's own, arriving along -xs->wi: the other strategies for these paths.
        x_exit_q_ = exit_.delta() ? 1.0 : exit_density(nee_pdf_, nee_cos_, near, -dx);
        x_walk_pdf_ = exit_.delta() ? 0.0 : I.pdf(xs->wi, -dx, Lobes::All);
        deep_.solve_from(stack_, deep_slab_, deep_down_, eta_deep_ * xs->wi.x, eta_deep_ * xs->wi.y, adjoint(mode_),
                         false);
        has_deep_ = true;
    }

    // NEE from v beyond X to the deep light.
    void connect_deep(const WalkVertex& v, int slab, bool toward_x) {
        const Spectrum C = deep_.weight(stack_, slab, v.z, toward_x);
        if (C.is_black()) return;
        const Vec3 d = -deep_.direction(stack_, slab, toward_x);
        const VertexEval e = evaluate_vertex(v, d);
        if (e.value.is_black()) return;
        // Densities of the (v, X) directions: this strategy's, the walk's with the
        // exit's at X, and the walk's at both (rough exit).
        const double s = x_exit_q_ * deep_pdf_ * sqr(stack_.slab(slab).ior) * std::abs(d.z) / (sqr(eta_deep_) * deep_cos_);
        const double c = e.pdf * x_exit_q_, a = e.pdf * x_walk_pdf_;
        const double wt = s * s / (a * a + c * c + s * s);
        f += v.beta * e.value * C * deep_weight_ * wt;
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
    SpecularChain& deep_;
    std::optional<ScatteredDirection>* sampled_;
    bool has_nee_ = false;
    Spectrum nee_weight_{0.0};  // the exit's adjoint weight f |cos| / p of the connection direction
    double nee_pdf_ = 0, nee_cos_ = 1;
    // The deep light (prepare_deep). x_iface_ is set whenever the stack has an X,
    // whatever this walk's sample: the weights of the other strategies need it.
    int x_iface_ = -1, deep_slab_ = -1;
    bool has_deep_ = false, deep_down_ = true;
    Spectrum deep_weight_{0.0};
    double eta_deep_ = 1, deep_pdf_ = 0, deep_cos_ = 1, x_exit_q_ = 0, x_walk_pdf_ = 0;
    // The walk's last scattering vertex: its density, and eta^2 |cos| of its direction.
    double prev_pdf_ = 0, prev_jacobian_ = 0;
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
    thread_local SpecularChain nee_chain, hit_chain, deep_chain;
    if (n > 1) f += through_chain(stack, w_start, w_target, mode, hit_chain);
    UniEstimator est(stack, w_target, mode, nee_chain, hit_chain, deep_chain, sampled);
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
