// The unidirectional position-free estimator (docs/unidirectional.md): the
// shared random walk from one side, with next-event estimation from every
// vertex that scatters, through whatever chain of delta layers lies between
// it and the exit, combined by MIS with the walk's own sampled directions
// and with the exit's light carried on through the events of X.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "strata/estimators.h"
#include "strata/mis.h"
#include "strata/specular_chain.h"

namespace strata {

namespace {

constexpr double sqr(double x) { return x * x; }

// The longest light subpath: kGlossyLightEvents events on a stack with a
// glossy interface (light trapped by total internal reflection over a bright
// glossy base makes 30-60 events at grazing light; Russian roulette ends most
// subpaths after one or two), two on any other (more only add work there).
// A bound on the strategies, not on the paths: the walk's own strategies
// reach every path, so the estimate stays unbiased.
constexpr int kGlossyLightEvents = 128;
constexpr int kLightEvents = 2;

// A density per solid angle of direction d in a slab of index eta, per unit
// horizontal momentum instead: p / (eta^2 |d.z|). The momentum eta d.xy is
// what a delta chain keeps, so densities of one segment taken at its two
// ends, in different slabs, compare directly in this measure.
inline double per_momentum(double pdf, double eta, double cos) { return pdf / (sqr(eta) * std::abs(cos)); }

// The light reflects only off glossy interfaces (is_glossy, kGlossyAlpha):
// there evaluating the interface at the walk's arrival is heavy-tailed. Off a
// rougher one a reflected light only adds work and a strategy no better than
// the others (a coated conductor with X = base, measured with the earlier
// bounce light: relative variance per sample x0.30 at base roughness 0.02,
// x0.59 at 0.05, x0.96 at 0.1, x1.31 at 0.2, for ~15-40% more time).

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
// exit's light arriving at X is carried on once per walk as a light subpath
// of interface events: X samples it (adjoint), a chain carries it to the
// next scattering interface it meets (back at X, or the end of the run it
// went into), that one samples it, and so on. The walk's vertices connect to
// every event, so any run of interface events that ends the path can be
// taken by the light instead of evaluated at the walk's arbitrary arrival.
// That matters where interfaces are glossy: off the specular direction one
// of k glossy events takes the whole deviation, and each position of it
// needs its own strategy (light trapped between two glossy interfaces by
// total internal reflection makes k large). The strategies that can produce
// a path are combined by the power heuristic, their densities compared per
// unit momentum (per_momentum).
class UniEstimator {
public:
    /// One event of the light subpath: an interface sampled the light
    /// arriving there, and `chain` carries the sampled direction on.
    struct LightEvent {
        SpecularChain chain;
        Spectrum weight{0.0};  // everything from the exit to the sampled direction, over its densities
        bool down = true;      // the sampled direction heads down
        double pdf = 0;        // the interface's density of it, per momentum
        double walk_pdf = 0;   // the walk's density there of the reverse of the light's arrival, per momentum
        // Sum over the strategies that take more of this subpath by the walk
        // (docs/unidirectional.md, "The light subpath"), per (walk density /
        // this event's density)^2 at the connecting vertex.
        double later = 0;
    };
    using LightEvents = std::array<LightEvent, kGlossyLightEvents>;

    UniEstimator(const Stack& stack, const Vec3& w_target, TransportMode mode, SpecularChain& nee_chain,
                 SpecularChain& hit_chain, LightEvents& light, std::optional<ScatteredDirection>* sampled)
        : stack_(stack), w_target_(w_target), mode_(mode), exit_top_(w_target.z > 0),
          exit_iface_(exit_top_ ? 0 : stack.num_interfaces() - 1), exit_(stack.interface(exit_iface_)),
          exit_slab_(exit_top_ ? 0 : stack.num_slabs() - 1),
          eta_exit_(stack.num_slabs() > 0 ? stack.slab(exit_slab_).ior : 1.0), nee_(nee_chain), hit_(hit_chain),
          light_(light), sampled_(sampled) {
        // X, where the exit's run of delta layers ends at a scattering interface.
        // Set whatever a walk samples: the other strategies' MIS weights depend on
        // which light events could produce a path.
        const int X = stack.num_slabs() > 0 ? stack.outer_delta_run(exit_top_).end : -1;
        if (X < 0 || !light_lobes(X)) return;
        x_iface_ = X;
        near_slab_ = exit_top_ ? X - 1 : X;
        max_light_ = kLightEvents;
        for (int i = 0; i < stack.num_interfaces(); ++i)
            if (!stack.interface(i).delta() && is_glossy(stack.desc().interfaces[std::size_t(i)]))
                max_light_ = kGlossyLightEvents;
    }

    /// Presample the exit's connection direction (rough exit) or compute the
    /// fixed one (smooth exit), solve the chain for it, and the light at X.
    void prepare(Rng& rng) {
        rng_ = &rng;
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
            const auto ws = exit_.sample(w_target_, uc, u1, u2, adjoint(mode_), Lobes::Transmission, &rng);
            if (ws && ws->pdf > 0 && ws->wi.z != 0) {
                nee_weight_ = ws->f * (std::abs(ws->wi.z) / ws->pdf);
                nee_pdf_ = per_momentum(ws->pdf, eta_exit_, ws->wi.z);
                nee_.solve(stack_, exit_top_, eta_exit_ * ws->wi.x, eta_exit_ * ws->wi.y, adjoint(mode_), false);
                has_nee_ = !nee_weight_.is_black();
            }
        }
        prepare_light(rng);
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
        for (int j = 0; j < light_count_; ++j) {
            const LightEvent& L = light_[std::size_t(j)];
            if (has_above) connect_light(v, above, L.down, j);
            if (has_below) connect_light(v, below, !L.down, j);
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
        // The ratio for the light taking this vertex too, after a later one;
        // kept while the walk's scattering vertices stay at interfaces.
        const double r = light_ratio(v, s.w_out, false);
        if (r > 0) {
            // sums_[m] = sum over k < m of the products of the k newest ratios
            // squared: one more ratio in front gives 1 + r^2 sums_[m - 1].
            history_count_ = std::min(history_count_ + 1, kGlossyLightEvents);
            for (int m = history_count_ + 1; m >= 1; --m) sums_[std::size_t(m)] = 1.0 + r * r * sums_[std::size_t(m - 1)];
        } else {
            history_count_ = 0;
        }
        prev_pdf_ = per_momentum(s.pdf, stack_.slab(s.slab).ior, s.w_out.z);
    }

    Spectrum f{0.0};
    /// Work for the method choice's cost model: light events sampled, and
    /// connections to them evaluated.
    int light_events() const { return light_count_; }
    std::uint64_t light_connections = 0;

private:
    // Value and density of scattering at v along d (interface f without
    // cosine; phase per unit depth along d at a medium vertex), the walk's
    // density of d per momentum, and the light's at X of the walk's arrival
    // given d (per solid angle).
    struct VertexEval {
        Spectrum value{0.0};
        double pdf = 0, pdf_rev = 0;
    };
    // The lobes the light samples at interface i: it crosses an interior one,
    // and reflects off a glossy one; none at a delta interface (the chains
    // carry those) or at a rough or diffuse outer one.
    std::optional<Lobes> light_lobes(int i) const {
        if (stack_.interface(i).delta()) return std::nullopt;
        const bool interior = i > 0 && i < stack_.num_interfaces() - 1;
        const bool glossy = is_glossy(stack_.desc().interfaces[std::size_t(i)]);
        if (interior && glossy) return Lobes::All;
        if (interior) return Lobes::Transmission;
        if (glossy) return Lobes::Reflection;
        return std::nullopt;
    }
    VertexEval evaluate_vertex(const WalkVertex& v, int slab, const Vec3& d) const {
        const double eta = stack_.slab(slab).ior;
        if (v.medium()) {
            const double p = stack_.slab(v.slab).phase.eval(v.w_in, d);
            return {Spectrum(p / std::abs(d.z)), per_momentum(p, eta, d.z), 0.0};
        }
        const Vec3 wb = -v.w_in;
        const Lobes lobe = wb.z * d.z > 0 ? Lobes::Reflection : Lobes::Transmission;
        if (!has(v.lobes, lobe)) return {};
        const InterfaceEval e =
            stack_.interface(v.iface).evaluate(wb, d, mode_, v.lobes, light_lobes(v.iface).value_or(Lobes::All), *rng_);
        return {e.f, per_momentum(e.pdf_fwd, eta, d.z), e.pdf_rev};
    }

    // At an interface vertex v reached from an earlier scattering vertex and
    // leaving along d: the light's density of the walk's arrival (v's
    // interface sampling it from d) over the walk's own, per momentum; 0 where
    // the light cannot scatter so. The light's first event is at X only
    // (`first`). rev, when known, is the interface's density of the arrival
    // given d, per solid angle.
    double light_ratio(const WalkVertex& v, const Vec3& d, bool first, double rev = -1) const {
        if (v.medium() || !(prev_pdf_ > 0) || (first && v.iface != x_iface_)) return 0;
        const std::optional<Lobes> lobes = light_lobes(v.iface);
        if (!lobes) return 0;
        const Vec3 wb = -v.w_in;
        const int from = slab_toward(stack_, v.iface, wb);
        if (from < 0) return 0;
        if (rev < 0) rev = stack_.interface(v.iface).pdf(d, wb, *lobes);
        return per_momentum(rev, stack_.slab(from).ior, wb.z) / prev_pdf_;
    }
    // Sum of (p_t' / p_t)^2 over the strategies t' that leave more of the
    // path's tail to the light: the first takes the vertex at hand (ratio r),
    // each further one also the walk's previous interface vertex, at most
    // `terms` of them.
    double earlier(double r, int terms) const {
        if (!(r > 0) || terms <= 0) return 0;
        return r * r * sums_[std::size_t(std::min(terms, history_count_ + 1))];
    }

    // NEE from v into `slab`, heading toward the exit or away from it.
    [[gnu::always_inline]] inline void connect(const WalkVertex& v, int slab, bool toward_exit) {
        // The walk heading toward the exit meets the exit's light heading away from it.
        if (!SpecularChain::may_carry(stack_, exit_top_, slab, toward_exit)) return;
        const Spectrum C = nee_.weight(stack_, slab, v.z, toward_exit);
        if (C.is_black()) return;
        const Vec3 d = -nee_.direction(stack_, slab, toward_exit);
        const VertexEval e = evaluate_vertex(v, slab, d);
        if (e.value.is_black()) return;
        // The other strategies: the walk's own direction into a rough exit, and
        // the light taking v (at X) and the walk's interface vertices before it.
        const double later = exit_.delta() ? 0.0 : sqr(e.pdf / nee_pdf_);
        const double wt = 1.0 / (1.0 + later + earlier(light_ratio(v, d, true, e.pdf_rev), max_light_));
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
        const InterfaceEval e = exit_.evaluate(-de, w_target_, mode_, Lobes::All, Lobes::Transmission, *rng_);
        if (e.f.is_black()) return;
        const Spectrum C = hit_.weight(stack_, s.slab, v.z, toward_exit);
        if (C.is_black()) return;
        // NEE (the exit's density over the walk's), then the light as well.
        const double r = per_momentum(e.pdf_rev, eta_exit_, de.z) / per_momentum(s.pdf, eta, d.z);
        const double wt = 1.0 / (1.0 + sqr(r) * (1.0 + earlier(light_ratio(v, d, true), max_light_)));
        // The chain is adjoint; the walk's own refractions differ by (eta / eta_exit)^2 in total.
        f += s.beta * C * e.f * (sqr(eta / eta_exit_) * wt);
    }

    // The light subpath: the exit's light arriving at X from the exit's side,
    // sampled there (light_lobes), carried by a chain to the next interface
    // that scatters it (back where it scattered, or the end of the run it
    // went into: one of the two, chosen by weight), sampled there, and so on,
    // up to max_light_ events or Russian roulette. The choice is not in the MIS weights (no
    // density is; the weights only need to sum to one over the strategies
    // that can produce a path), only in the event's weight.
    void prepare_light(Rng& rng) {
        if (x_iface_ < 0 || !has_nee_ || !nee_.reaches(near_slab_)) return;
        Spectrum carried = nee_weight_ * nee_.weight(stack_, near_slab_, stack_.depth(x_iface_), true);
        Vec3 arriving = nee_.direction(stack_, near_slab_, true);  // the light's direction arriving at X
        int at = x_iface_, from = near_slab_;
        // The density of the light's arrival at its previous event (the exit's
        // sample; a smooth exit has no other strategy) and the later terms there.
        double prev_pdf = nee_pdf_, prev_later = exit_.delta() ? 0.0 : 1.0;
        for (int j = 0; j < max_light_ && !carried.is_black(); ++j) {
            const std::optional<Lobes> lobes = light_lobes(at);
            if (!lobes) return;
            const Interface& I = stack_.interface(at);
            const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
            const auto xs = I.sample(-arriving, uc, u1, u2, adjoint(mode_), *lobes, &rng);
            if (!xs || !(xs->pdf > 0) || xs->wi.z == 0) return;
            const int slab = slab_toward(stack_, at, xs->wi);
            if (slab < 0) return;
            LightEvent& L = light_[std::size_t(j)];
            L.weight = carried * xs->f * (std::abs(xs->wi.z) / xs->pdf);
            if (L.weight.is_black()) return;
            const double eta = stack_.slab(slab).ior;
            L.down = xs->wi.z < 0;
            L.pdf = per_momentum(xs->pdf, eta, xs->wi.z);
            const Lobes walk_lobes = inner_lobes(stack_, at, sampled_ ? WalkPurpose::Sample : WalkPurpose::Estimate);
            L.walk_pdf = per_momentum(I.pdf(xs->wi, -arriving, walk_lobes), stack_.slab(from).ior, arriving.z);
            L.later = 1.0 + (prev_later > 0 ? sqr(L.walk_pdf / prev_pdf) * prev_later : 0.0);
            L.chain.solve_from(stack_, slab, L.down, eta * xs->wi.x, eta * xs->wi.y, adjoint(mode_), false);
            light_count_ = j + 1;
            if (!L.chain.reaches(slab)) return;
            // Where it scatters next: back at `at`, or at the far end of its run.
            const Spectrum back = L.chain.weight(stack_, slab, stack_.depth(at), false);
            const Stack::DeltaRun run = stack_.delta_run_from(slab, L.down);
            const int last = L.down ? slab + run.slabs - 1 : slab - run.slabs + 1;
            const bool far_ok = run.end >= 0 && !run.closed && L.chain.reaches(last);
            const Spectrum ahead = far_ok ? L.chain.weight(stack_, last, stack_.depth(run.end), true) : Spectrum(0.0);
            const double pb = back.max(), pa = ahead.max();
            if (!(pb + pa > 0)) return;
            if (rng.next() * (pb + pa) < pb) {
                carried = L.weight * back / (pb / (pb + pa));
                arriving = L.chain.direction(stack_, slab, false);
                from = slab;
            } else {
                carried = L.weight * ahead / (pa / (pb + pa));
                arriving = L.chain.direction(stack_, last, true);
                at = run.end;
                from = last;
            }
            // Russian roulette against the first event's weight: light that leaks
            // out (a few percent back from a smooth coat) stops soon, light
            // trapped by total internal reflection goes on.
            const double q = std::min(1.0, carried.max() / light_[0].weight.max());
            if (!(q > 0) || rng.next() >= q) return;
            carried /= q;
            prev_pdf = L.pdf;
            prev_later = L.later;
        }
    }

    // NEE from v to the light's event j, heading away from X (or, after a
    // delta reflection, back toward it).
    void connect_light(const WalkVertex& v, int slab, bool away, int j) {
        const LightEvent& L = light_[std::size_t(j)];
        const Spectrum C = L.chain.weight(stack_, slab, v.z, away);
        if (C.is_black()) return;
        const Vec3 d = -L.chain.direction(stack_, slab, away);
        const VertexEval e = evaluate_vertex(v, slab, d);
        ++light_connections;
        if (e.value.is_black()) return;
        // The walk taking the light's events from this one on, and the light
        // taking v and the walk's vertices before it at X (j + 1 events so far).
        const double later = sqr(e.pdf / L.pdf) * L.later;
        const double wt = 1.0 / (1.0 + later + earlier(light_ratio(v, d, false, e.pdf_rev), max_light_ - j - 1));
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
    LightEvents& light_;
    std::optional<ScatteredDirection>* sampled_;
    // The walk's generator, for the estimates of stochastic interfaces (set by prepare()).
    Rng* rng_ = nullptr;
    bool has_nee_ = false;
    Spectrum nee_weight_{0.0};  // the exit's adjoint weight f |cos| / p of the connection direction
    double nee_pdf_ = 0;        // the exit's density of it, per momentum
    // X, where the light's first event is, and the slab on the exit's side of
    // it. Set whenever the stack has an X, whatever this walk samples: the
    // weights of the other strategies need them.
    int x_iface_ = -1, near_slab_ = -1;
    int max_light_ = 0, light_count_ = 0;
    // The walk's last scattering vertex's density per momentum, and the
    // light ratios (light_ratio) of its interface vertices since the last
    // medium vertex: how many, and the sums `earlier` needs (sums_[1] = 1).
    double prev_pdf_ = 0;
    int history_count_ = 0;
    std::array<double, kGlossyLightEvents + 2> sums_{0.0, 1.0};
    bool all_delta_ = true, diffuse_ = false;
};

// Paths whose only scattering vertex is a rough exit, reached from a smooth
// entrance through delta layers only: the direction at the exit is fixed by
// w_start, so their sum is exact (a direct term through the chain).
Spectrum through_chain(const Stack& stack, const Vec3& w_start, const Vec3& w_target, TransportMode mode,
                       SpecularChain& chain, Rng& rng) {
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
    return in * C * exit.f(-d, w_target, mode, rng);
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
    if (entrance == exit) f += stack.interface(entrance).f(w_start, w_target, mode, rng);
    if (n == 1 && !sampled) return f;

    // Per-thread chain storage: no allocation per sample once grown.
    thread_local SpecularChain nee_chain, hit_chain;
    thread_local UniEstimator::LightEvents light;
    if (n > 1) f += through_chain(stack, w_start, w_target, mode, hit_chain, rng);
    UniEstimator est(stack, w_target, mode, nee_chain, hit_chain, light, sampled);
    if (n > 1) est.prepare(rng);
    const WalkPurpose purpose = sampled ? WalkPurpose::Sample : WalkPurpose::Estimate;
    // An estimate keeps roulette's survivors at the threshold: its variance
    // per sample fell 2-2.7x on M1, M2, M4 and the glossy base (M3 level)
    // for 0-30% more time (docs/unidirectional.md, "Russian roulette"). The
    // renderer's shared walk keeps the classic rule: it pays per sample.
    random_walk(stack, w_start, mode, purpose, rng, opt, opt.safety_cap, diag, est, nullptr,
                sampled ? kClassicSurvivor : kThresholdSurvivor);
    if (diag) {
        diag->vertices += std::uint64_t(est.light_events());
        diag->connections += est.light_connections;
    }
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
    // f is known from either end (reciprocity: f(wi, wo) = f(wo, wi) eta_o^2 /
    // eta_i^2, the exterior indices on wo's and wi's sides), so the walk
    // starts from the more grazing of the two directions, except for a
    // reflection off a smooth outer interface. A walk entering near the normal
    // reaches the directions near and beyond the critical angle, which grazing
    // light feeds at once, only by rare large deviations, and its connections
    // toward a grazing target are then heavy-tailed (docs/unidirectional.md,
    // "Which end the walk starts from").
    if (std::abs(wi.z) < std::abs(wo.z)) {
        if (wi.z * wo.z > 0) {
            const Interface& shared = stack.interface(wo.z > 0 ? 0 : stack.num_interfaces() - 1);
            if (!shared.delta()) return eval_walk(stack, wi, wo, TransportMode::Radiance, rng, opt, diag);
        } else if (wi.z * wo.z < 0) {
            const double eta_i = stack.exterior_ior(wi), eta_o = stack.exterior_ior(wo);
            return eval_walk(stack, wi, wo, TransportMode::Radiance, rng, opt, diag) * (eta_o * eta_o / (eta_i * eta_i));
        }
    }
    return eval_walk(stack, wo, wi, TransportMode::Radiance, rng, opt, diag);
}

}  // namespace strata
