// The unidirectional position-free estimator (docs/unidirectional.md): the
// shared random walk from one side, with next-event estimation from every
// vertex that scatters, through whatever chain of delta layers lies between
// it and the exit, combined by MIS with the walk's own sampled directions.
#include <algorithm>
#include <cmath>

#include "strata/estimators.h"
#include "strata/mis.h"
#include "strata/specular_chain.h"

namespace strata {

namespace {

constexpr double sqr(double x) { return x * x; }

// The bounce light is sampled where X is glossy (is_glossy, kGlossyAlpha):
// there evaluating X at the walk's arrival is heavy-tailed. At a rougher X it
// only adds work and a strategy no better than the others (a coated conductor
// with X = base, docs/unidirectional.md: relative variance per sample x0.30
// at base roughness 0.02, x0.59 at 0.05, x0.96 at 0.1, x1.31 at 0.2, for
// ~15-40% more time per sample).

// Connects the walk's scattering vertices to w_target through the exit
// (docs/unidirectional.md). The exit's chain (SpecularChain) carries light, in
// the adjoint mode, from the exit into every slab reachable through delta
// layers; a vertex connects along each of the two directions in its slab that
// this light arrives along.
//  * Smooth (delta) exit: the direction is fixed by w_target.
//  * Rough exit: the direction is one the exit samples from w_target per
//    walk (NEE); the walk's own direction, carried to the exit through the
//    chain of its momentum, evaluates the exit's f (the walk's strategy).
// Where the exit's run of delta layers ends at a scattering interface X, the
// exit's light arriving there is also sampled by X once per walk, each way X
// scatters it: transmitted beyond an interior X (the deep light) and, where
// X is glossy, reflected back toward the exit (the bounce light); the deep
// light that comes back to X is sampled by X once more, through it (the
// second deep light) and, glossy X, reflected by it (the reflected deep
// light). Vertices the sampled light reaches connect to it, so X is sampled
// from the exit's side instead
// of evaluated at the walk's arbitrary arrival, which matters when X is
// glossy. The strategies that can produce a path are combined by the power
// heuristic, their densities expressed per solid angle at the vertices whose
// directions they choose.
class UniEstimator {
public:
    UniEstimator(const Stack& stack, const Vec3& w_target, TransportMode mode, SpecularChain& nee_chain,
                 SpecularChain& hit_chain, SpecularChain& deep_chain, SpecularChain& deep2_chain,
                 SpecularChain& bounce_chain, SpecularChain& deep_bounce_chain,
                 std::optional<ScatteredDirection>* sampled)
        : stack_(stack), w_target_(w_target), mode_(mode), exit_top_(w_target.z > 0),
          exit_iface_(exit_top_ ? 0 : stack.num_interfaces() - 1), exit_(stack.interface(exit_iface_)),
          exit_slab_(exit_top_ ? 0 : stack.num_slabs() - 1),
          eta_exit_(stack.num_slabs() > 0 ? stack.slab(exit_slab_).ior : 1.0), nee_(nee_chain), hit_(hit_chain),
          sampled_(sampled), deep_{deep_chain}, deep2_{deep2_chain}, bounce_{bounce_chain},
          deep_bounce_{deep_bounce_chain} {
        // X, where the exit's run of delta layers ends at a scattering interface.
        // Set whatever a walk samples: the other strategies' MIS weights depend on
        // whether the lights at X could produce a path.
        const int X = stack.num_slabs() > 0 ? stack.outer_delta_run(exit_top_).end : -1;
        if (X < 0 || stack.interface(X).delta()) return;
        x_iface_ = X;
        near_slab_ = exit_top_ ? X - 1 : X;
        eta_near_ = stack.slab(near_slab_).ior;
        const InterfaceDesc& xd = stack.desc().interfaces[std::size_t(X)];
        bounce_possible_ = is_glossy(xd);
        if (X > 0 && X < stack.num_interfaces() - 1) {
            deep_slab_ = exit_top_ ? X : X - 1;
            eta_deep_ = stack.slab(deep_slab_).ior;
            // Light beyond X can come back to it when something there reflects specularly.
            const Stack::DeltaRun r = stack.delta_run_from(deep_slab_, exit_top_);
            deep2_possible_ = r.slabs > 1 || r.closed;
            deep_bounce_possible_ = deep2_possible_ && bounce_possible_;
        }
    }

    /// Presample the exit's connection direction (rough exit) or compute the
    /// fixed one (smooth exit), solve the chain for it, and the lights at X.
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
        prepare_x_lights(rng);
    }

    void at_vertex(const WalkVertex& v) {
        if (v.delta) return;
        // Into each slab the vertex can scatter into: the one above (heading up)
        // and the one below (heading down). A walk heading up meets light heading
        // down, which is light heading away from its source when that lies above.
        const int above = v.medium() ? v.slab : v.iface - 1, below = v.medium() ? v.slab : v.iface;
        const bool has_above = above >= 0, has_below = below < stack_.num_slabs();
        if (has_nee_) {
            if (has_above) connect(v, above, exit_top_);
            if (has_below) connect(v, below, !exit_top_);
        }
        for (const XLight* L : {&deep_, &bounce_})
            if (L->on) {
                if (has_above) connect_x(v, above, L->down, *L);
                if (has_below) connect_x(v, below, !L->down, *L);
            }
        for (const XLight* L : {&deep2_, &deep_bounce_})
            if (L->on) {
                if (has_above) connect_second(v, above, L->down, *L);
                if (has_below) connect_second(v, below, !L->down, *L);
            }
    }

    void scattered(const WalkVertex& v, const WalkScatter& s) {
        all_delta_ = all_delta_ && s.delta;
        diffuse_ = diffuse_ || scatters_diffusely(stack_, v);
        if (s.slab < 0) {
            if (sampled_ && s.beta.is_finite()) *sampled_ = ScatteredDirection{s.w_out, s.beta, all_delta_, diffuse_};
            return;
        }
        if (v.delta) return;
        if (!exit_.delta()) exit_hit(v, s);
        // The last two scattering vertices, for the weights at X.
        prev2_pdf_ = prev_pdf_;
        prev2_jacobian_ = prev_jacobian_;
        prev_pdf_ = s.pdf;
        prev_jacobian_ = sqr(stack_.slab(s.slab).ior) * std::abs(s.w_out.z);
        prev_second_ = 0;
        if (deep2_possible_ && v.iface == x_iface_ && prev2_pdf_ > 0 && s.slab == deep_slab_) {
            // X left toward the deep light's side after a scattering vertex: crossed from
            // the exit's side, the second deep light's density of the arrival; reflected
            // on the far side, the reflected deep light's; per solid angle at the vertex
            // before (see connect_second).
            const Vec3 wb = -v.w_in;
            const int from = slab_toward(stack_, x_iface_, wb);
            if (const double eta = second_light_eta(from); eta > 0) {
                const Lobes lobe = from == near_slab_ ? Lobes::Transmission : Lobes::Reflection;
                prev_second_ = stack_.interface(x_iface_).pdf(s.w_out, wb, lobe) * prev2_jacobian_ /
                               (sqr(eta) * std::abs(wb.z));
            }
        }
    }

    Spectrum f{0.0};

private:
    // The exit's light sampled at X by one of X's lobes, carried on by a chain.
    struct XLight {
        SpecularChain& chain;
        bool on = false;
        bool down = true;      // the sampled direction heads down
        Spectrum weight{0.0};  // everything from the exit to the sampled direction, over its density
        double pdf = 0;        // X's density of the sampled direction
        double cos = 1;        // its |cos|
        double eta = 1;        // index of the slab it enters
        double walk_pdf = 0;   // the walk's density at X of turning the reverse of it toward the exit's light
    };

    // Value and density of scattering at v along d (interface f without
    // cosine; phase per unit depth along d at a medium vertex), and the
    // reverse density of the lobe d -> -v.w_in (what a light sampled at this
    // interface from d would give the walk's arrival).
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
        const Lobes lobe = wb.z * d.z > 0 ? Lobes::Reflection : Lobes::Transmission;
        if (!has(v.lobes, lobe)) return {};
        const InterfaceEval e = stack_.interface(v.iface).evaluate(wb, d, mode_, v.lobes, lobe);
        return {e.f, e.pdf_fwd, e.pdf_rev};
    }

    // The exit side's density of the direction d (walk heading toward the
    // exit in `slab`), per solid angle there: the exit's sample carried
    // through the chain, d(omega_e)/d(omega) = eta^2 |d.z| / (eta_e^2 |de.z|).
    double exit_density(double exit_pdf, double exit_cos, int slab, const Vec3& d) const {
        return exit_pdf * sqr(stack_.slab(slab).ior) * std::abs(d.z) / (sqr(eta_exit_) * exit_cos);
    }
    // A light's density of its direction at X, per solid angle at a vertex
    // connecting to it along d in `slab`.
    double light_density(const XLight& L, int slab, const Vec3& d) const {
        return L.pdf * sqr(stack_.slab(slab).ior) * std::abs(d.z) / (sqr(L.eta) * L.cos);
    }
    // The density a light at X gives the walk's arrival there (wb, pointing
    // back into a slab of index eta), per solid angle at the walk's last
    // scattering vertex: X's density of wb carried back to that vertex.
    double arrival_density(double x_rev_pdf, double eta, const Vec3& wb) const {
        return x_rev_pdf * prev_jacobian_ / (sqr(eta) * std::abs(wb.z));
    }

    // Which light at X could also have produced the walk's last step, when v
    // is X itself reached after a scattering vertex and scatters toward the
    // exit: arriving from beyond X (crossing it), the deep light; from the
    // exit's side (reflecting), the bounce light.
    enum class AtX : std::uint8_t { None, Deep, Bounce };
    AtX at_x(const WalkVertex& v) const {
        if (x_iface_ < 0 || v.iface != x_iface_ || !(prev_pdf_ > 0)) return AtX::None;
        const int from = slab_toward(stack_, x_iface_, -v.w_in);
        if (from == near_slab_) return bounce_possible_ ? AtX::Bounce : AtX::None;
        return from == deep_slab_ && deep_slab_ >= 0 ? AtX::Deep : AtX::None;
    }
    // A walk at X that arrived from slab `from` and leaves toward the deep
    // side could also have been produced by a light that met X twice: crossing
    // X from the exit's side, the second deep light; reflecting on the deep
    // side, the reflected deep light. The index of the slab of that arrival,
    // or 0 when no such light exists.
    double second_light_eta(int from) const {
        if (from == near_slab_) return eta_near_;
        return from == deep_slab_ && deep_bounce_possible_ ? eta_deep_ : 0.0;
    }
    // Power-heuristic weight of the walk's last step toward the exit (NEE or
    // the walk's own direction) at v: `mine` and `other` are this strategy's
    // and the other one's densities of the (last vertex, v) directions, q the
    // exit side's density of the direction toward the exit, and x_rev X's
    // reverse density of the arrival when v is X.
    double weight_at(const WalkVertex& v, double mine, double other, double q, double x_rev) const {
        const AtX x = at_x(v);
        if (x == AtX::None) return power_heuristic(mine, other);
        const double eta = x == AtX::Deep ? eta_deep_ : eta_near_;
        const double s = q * arrival_density(x_rev, eta, -v.w_in);
        const double fourth = x == AtX::Deep ? s * prev_second_ : 0.0;
        const double common = fourth > 0 ? prev2_pdf_ : 1.0;
        return deep_weight(prev_pdf_ * mine, prev_pdf_ * other, s, fourth, common);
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
        // This strategy's density at v is the exit's (1 for a smooth exit, where
        // only NEE can produce the path); the walk's own is e.pdf (rough exit).
        const double q = exit_.delta() ? 1.0 : exit_density(nee_pdf_, nee_cos_, slab, d);
        const double other = exit_.delta() ? 0.0 : e.pdf;
        const double wt = exit_.delta() && at_x(v) == AtX::None ? 1.0 : weight_at(v, q, other, q, e.pdf_rev);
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
        double x_rev = 0;
        if (at_x(v) != AtX::None) {
            const Vec3 wb = -v.w_in;
            x_rev = stack_.interface(v.iface).pdf(d, wb, wb.z * d.z > 0 ? Lobes::Reflection : Lobes::Transmission);
        }
        const double wt = weight_at(v, s.pdf, q, q, x_rev);
        // The chain is adjoint; the walk's own refractions differ by (eta / eta_exit)^2 in total.
        f += s.beta * C * e.f * (sqr(eta / eta_exit_) * wt);
    }

    // Sample X (adjoint) with `lobe` from light arriving along `arriving`,
    // carrying `carried`, into `slab`, and solve L's chain from there.
    void sample_x_light(XLight& L, const Vec3& arriving, const Spectrum& carried, Lobes lobe, int slab, double eta,
                        double uc, double u1, double u2) {
        const Interface& I = stack_.interface(x_iface_);
        const auto xs = I.sample(-arriving, uc, u1, u2, adjoint(mode_), lobe);
        if (!xs || !(xs->pdf > 0) || xs->wi.z == 0 || slab_toward(stack_, x_iface_, xs->wi) != slab) return;
        L.weight = carried * xs->f * (std::abs(xs->wi.z) / xs->pdf);
        if (L.weight.is_black()) return;
        L.pdf = xs->pdf;
        L.cos = std::abs(xs->wi.z);
        L.down = xs->wi.z < 0;
        L.eta = eta;
        // The walk samples an outer interface's reflection only, unless it also samples the way out.
        const bool outer = x_iface_ == 0 || x_iface_ == stack_.num_interfaces() - 1;
        L.walk_pdf = I.pdf(xs->wi, -arriving, outer && !sampled_ ? Lobes::Reflection : Lobes::All);
        L.chain.solve_from(stack_, slab, L.down, eta * xs->wi.x, eta * xs->wi.y, adjoint(mode_), false);
        L.on = true;
    }

    // The lights at X: the exit's light arriving at X sampled through it (the
    // deep light, interior X only) and reflected by it (the bounce light); and
    // where the deep light can come back to X, the second deep light.
    void prepare_x_lights(Rng& rng) {
        if (x_iface_ < 0 || (deep_slab_ < 0 && !bounce_possible_)) return;
        const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
        const double vc = rng.next(), v1 = rng.next(), v2 = rng.next();
        if (!has_nee_ || !nee_.reaches(near_slab_)) return;
        const Spectrum at_x = nee_.weight(stack_, near_slab_, stack_.depth(x_iface_), true);
        if (at_x.is_black()) return;
        const Vec3 dx = nee_.direction(stack_, near_slab_, true);  // the light's direction arriving at X
        // The exit side's density of X's direction toward the exit (-dx): the
        // walk's strategy at X for these paths.
        x_exit_q_ = exit_.delta() ? 1.0 : exit_density(nee_pdf_, nee_cos_, near_slab_, -dx);
        const Spectrum carried = nee_weight_ * at_x;
        if (deep_slab_ >= 0)
            sample_x_light(deep_, dx, carried, Lobes::Transmission, deep_slab_, eta_deep_, uc, u1, u2);
        if (bounce_possible_)
            sample_x_light(bounce_, dx, carried, Lobes::Reflection, near_slab_, eta_near_, vc, v1, v2);
        if (!deep2_possible_) return;
        const double wc = rng.next(), w1 = rng.next(), w2 = rng.next();
        const double bc = rng.next(), b1 = rng.next(), b2 = rng.next();
        if (!deep_.on || !deep_.chain.reaches(deep_slab_)) return;
        const Spectrum back = deep_.chain.weight(stack_, deep_slab_, stack_.depth(x_iface_), false);
        if (back.is_black()) return;
        const Vec3 db = deep_.chain.direction(stack_, deep_slab_, false);  // heading back to X
        const Spectrum returned = deep_.weight * back;
        sample_x_light(deep2_, db, returned, Lobes::Transmission, near_slab_, eta_near_, wc, w1, w2);
        if (deep_bounce_possible_)
            sample_x_light(deep_bounce_, db, returned, Lobes::Reflection, deep_slab_, eta_deep_, bc, b1, b2);
    }

    // The walk's density at X of turning L's reverse toward the exit's light,
    // then the exit's density (a rough exit only: the walk's strategy there).
    double walk_through(const XLight& L) const { return exit_.delta() ? 0.0 : L.walk_pdf; }

    // NEE from v to the deep or the bounce light, heading away from X (or,
    // after a specular reflection, back toward it).
    void connect_x(const WalkVertex& v, int slab, bool away, const XLight& L) {
        const Spectrum C = L.chain.weight(stack_, slab, v.z, away);
        if (C.is_black()) return;
        const Vec3 d = -L.chain.direction(stack_, slab, away);
        const VertexEval e = evaluate_vertex(v, d);
        if (e.value.is_black()) return;
        // Densities of the (v, X) directions: this strategy's, the walk's with the
        // exit's at X, and the walk's at both (rough exit).
        const double s = x_exit_q_ * light_density(L, slab, d);
        const double c = e.pdf * x_exit_q_, a = e.pdf * walk_through(L);
        // At X itself after a scattering vertex, toward the deep light: crossed from
        // the exit's side, the second deep light can produce the path too; reflected
        // on the far side, the reflected deep light.
        double c2 = 0;
        const Vec3 wb = -v.w_in;
        if (&L == &deep_ && deep2_possible_ && v.iface == x_iface_ && prev_pdf_ > 0)
            if (const double eta = second_light_eta(slab_toward(stack_, x_iface_, wb)); eta > 0)
                c2 = s * arrival_density(e.pdf_rev, eta, wb);
        const double wt = deep_weight(s, a, c, c2, c2 > 0 ? prev_pdf_ : 1.0);
        f += v.beta * e.value * C * L.weight * wt;
    }

    // Power heuristic weight of the first of four strategies' densities, the
    // first three sharing the factor `common` that the fourth lacks.
    static double deep_weight(double mine, double o1, double o2, double fourth, double common) {
        const double m = mine * common, a = o1 * common, b = o2 * common;
        const double sum = m * m + a * a + b * b + fourth * fourth;
        return sum > 0 ? m * m / sum : 0.0;
    }

    // NEE from v to a light that met X twice: the deep light come back to X
    // from beyond it (after a specular reflection there, e.g. off a smooth
    // mirror) and sampled by X again, through it toward the exit (the second
    // deep light, L = deep2_) or reflected back beyond it (the reflected deep
    // light, L = deep_bounce_). Densities of the (v, X's first event, X's
    // second event) directions, in the walk's order: this strategy's (X
    // sampled at both), the deep light's (X's first event evaluated), the
    // walk's to X and on through its first event with the exit's light at the
    // second, and the walk's at all three (rough exit).
    void connect_second(const WalkVertex& v, int slab, bool away, const XLight& L) {
        const Spectrum C = L.chain.weight(stack_, slab, v.z, away);
        if (C.is_black()) return;
        const Vec3 d = -L.chain.direction(stack_, slab, away);
        const VertexEval e = evaluate_vertex(v, d);
        if (e.value.is_black()) return;
        const double light = x_exit_q_ * deep_.pdf;  // the exit's light sampled through X's last crossing
        const double mine = light * light_density(L, slab, d);
        const double b = e.pdf * light, c = e.pdf * L.walk_pdf * x_exit_q_, a = e.pdf * L.walk_pdf * walk_through(deep_);
        const double wt = deep_weight(mine, b, c, a, 1.0);
        f += v.beta * e.value * C * L.weight * wt;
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
    // X and its slabs on the exit's side (near) and beyond it (deep, an
    // interior X only). Set whenever the stack has an X, whatever this walk
    // samples: the weights of the other strategies need them.
    int x_iface_ = -1, near_slab_ = -1, deep_slab_ = -1;
    double eta_near_ = 1, eta_deep_ = 1;
    bool deep2_possible_ = false, bounce_possible_ = false, deep_bounce_possible_ = false;
    double x_exit_q_ = 0;  // the exit side's density of X's direction toward the exit
    XLight deep_, deep2_, bounce_, deep_bounce_;
    // The walk's last two scattering vertices: their densities, eta^2 |cos| of
    // their directions, and, when the last one left X toward the deep side
    // (crossing it or reflecting there), the density that the second or the
    // reflected deep light gives the arrival there.
    double prev_pdf_ = 0, prev_jacobian_ = 0, prev2_pdf_ = 0, prev2_jacobian_ = 0, prev_second_ = 0;
    bool all_delta_ = true, diffuse_ = false;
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
    thread_local SpecularChain nee_chain, hit_chain, deep_chain, deep2_chain, bounce_chain, deep_bounce_chain;
    if (n > 1) f += through_chain(stack, w_start, w_target, mode, hit_chain);
    UniEstimator est(stack, w_target, mode, nee_chain, hit_chain, deep_chain, deep2_chain, bounce_chain,
                     deep_bounce_chain, sampled);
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
