// The unidirectional position-free estimator (METHOD.md): a random walk from
// one side, with next-event estimation through the exit interface at every
// vertex that can see it, combined with the walk's own directions by MIS.
#include <cmath>

#include "strata/estimators.h"
#include "strata/mis.h"

namespace strata {

namespace {

// What the walk needs to know about the exit: its interface, the region of
// slabs that sees it, that region's far boundary, and one direction sampled
// from the target through the exit (the "virtual light" of NEE).
struct ExitConnection {
    int iface = 0, slab = 0, region = 0, far = 0;
    bool delta = false;
    bool top = true;
    std::optional<InterfaceSample> ws;  // ws->wi points into the stack
};

bool toward_exit(const ExitConnection& ex, const Vec3& d) { return ex.top ? d.z > 0 : d.z < 0; }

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
    const bool start_top = w_start.z > 0;
    const bool exit_top = w_target.z > 0;
    if (!stack.transmissive() && (!start_top || !exit_top)) return f;
    const int entrance = start_top ? 0 : n - 1;

    ExitConnection ex;
    ex.iface = exit_top ? 0 : n - 1;
    ex.top = exit_top;
    if (entrance == ex.iface) f += stack.interface(entrance).f(w_start, w_target, mode);
    if (n == 1 && !sampled) return f;
    if (diag) ++diag->walks;
    const Lobes outer_lobes = sampled ? Lobes::All : Lobes::Reflection;
    bool all_delta = true;
    if (n == 1) {  // sampling a single interface: one vertex, then out
        const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
        const auto s = stack.interface(0).sample(w_start, uc, u1, u2, mode, Lobes::All);
        if (s && s->pdf > 0 && s->wi.z != 0)
            *sampled = ScatteredDirection{s->wi, s->f * (std::abs(s->wi.z) / s->pdf), s->delta};
        return f;
    }

    const Interface& exit_if = stack.interface(ex.iface);
    ex.slab = exit_top ? 0 : n - 2;
    ex.region = stack.region(ex.slab);
    ex.far = exit_top ? stack.region_bottom_interface(ex.slab) : stack.region_top_interface(ex.slab);
    ex.delta = exit_if.delta();
    {
        const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
        ex.ws = exit_if.sample(w_target, uc, u1, u2, adjoint(mode), Lobes::Transmission);
        if (ex.ws && !(ex.ws->pdf > 0 && ex.ws->wi.z != 0)) ex.ws.reset();
    }
    const double exit_z = stack.depth(ex.iface);

    // Adds the contribution of leaving through the exit along the walk's own
    // direction d (sampled with density pdf, or a delta) from (slab, z).
    auto add_exit_hit = [&](const Spectrum& beta, int slab, double z, const Vec3& d, double pdf, bool delta_sample) {
        if (ex.delta || slab < 0 || stack.region(slab) != ex.region || !toward_exit(ex, d)) return;
        // The exit's f toward the target, and its density of sampling -d from the target.
        const InterfaceEval e = exit_if.evaluate(-d, w_target, mode, Lobes::All, Lobes::Transmission);
        if (e.f.is_black()) return;
        const double wt = delta_sample ? 1.0 : power_heuristic(pdf, e.pdf_rev);
        f += beta * stack.transmittance(slab, z, ex.slab, exit_z, std::abs(d.z)) * e.f * wt;
    };
    // Next-event estimation along the presampled exit direction, from a
    // vertex whose scattering value toward it is `value` (f |cos| or phase)
    // and whose own sampling density for it is `pdf`.
    auto add_nee = [&](const Spectrum& beta, const Spectrum& value, double pdf, int slab, double z) {
        const Vec3 dn = -ex.ws->wi;
        const double wt = ex.delta ? 1.0 : power_heuristic(ex.ws->pdf, pdf);
        f += beta * value * wt * stack.transmittance(slab, z, ex.slab, exit_z, std::abs(dn.z)) * ex.ws->f /
             ex.ws->pdf;
    };

    // The walk: an interface vertex at the entrance first (transmission only:
    // its reflection is the direct term above), then flights and vertices.
    Spectrum beta(1.0);
    SpectralPath spectral = SpectralPath::start(stack, rng);
    int j = entrance;    // current interface, when at one
    Vec3 wb = w_start;   // direction back along the walk, at an interface vertex
    int slab = -1;
    double z = stack.depth(entrance);
    Vec3 d;
    Lobes lobes = sampled ? Lobes::All : Lobes::Transmission;
    bool at_interface = true;
    const std::uint32_t cap = opt.safety_cap;
    for (std::uint32_t depth = 0;; ++depth) {
        if (at_interface) {
            const Interface& I = stack.interface(j);
            const bool sees_exit = j == ex.far && j != ex.iface;
            if (sees_exit && ex.ws && !I.delta()) {
                const Vec3 dn = -ex.ws->wi;
                const int s_out = slab_toward(stack, j, dn);
                if (s_out >= 0 && stack.region(s_out) == ex.region) {
                    const bool allowed = has(lobes, (wb.z * dn.z > 0) ? Lobes::Reflection : Lobes::Transmission);
                    const InterfaceEval e = allowed ? I.evaluate(wb, dn, mode, lobes) : InterfaceEval{};
                    if (!e.f.is_black()) add_nee(beta, e.f * std::abs(dn.z), e.pdf_fwd, s_out, z);
                }
            }
            const double uc = rng.next(), u1 = rng.next(), u2 = rng.next();
            const auto s = I.sample(wb, uc, u1, u2, mode, lobes);
            if (!s || !(s->pdf > 0)) break;
            beta *= s->f * (std::abs(s->wi.z) / s->pdf);
            all_delta = all_delta && s->delta;
            d = s->wi;
            slab = slab_toward(stack, j, d);
            if (slab < 0) {  // left the stack (only when sampling every outer lobe)
                if (sampled && beta.is_finite()) *sampled = ScatteredDirection{d, beta, all_delta};
                break;
            }
            if (sees_exit) add_exit_hit(beta, slab, z, d, s->pdf, s->delta);
            at_interface = false;
            if (diag) ++diag->vertices;
        }
        if (!walk_continues(beta, depth, cap, opt, rng, diag)) break;

        const Flight fl = sample_flight(stack, slab, z, d, rng, spectral);
        if (fl.kind == Flight::Kind::Lost) break;
        beta *= fl.weight;
        z = fl.z;
        if (fl.kind == Flight::Kind::Interface) {
            j = fl.interface;
            wb = -d;
            lobes = (j == 0 || j == n - 1) ? outer_lobes : Lobes::All;
            at_interface = true;
            continue;
        }
        // Medium vertex.
        slab = fl.slab;
        all_delta = false;
        if (diag) ++diag->vertices;
        const Slab& S = stack.slab(slab);
        if (ex.ws && stack.region(slab) == ex.region) {
            const double ph = S.phase.eval(d, -ex.ws->wi);
            add_nee(beta, Spectrum(ph), ph, slab, z);
        }
        const double u1 = rng.next(), u2 = rng.next();
        const Vec3 dn = S.phase.sample(d, u1, u2);
        add_exit_hit(beta, slab, z, dn, S.phase.pdf(d, dn), false);
        d = dn;
    }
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
