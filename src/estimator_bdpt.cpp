// The bidirectional position-free estimator (paper supplement, Eqs. 1-13):
// a subpath from wo (Radiance) and one from wi (Importance), every pair of
// vertices joined along either vertex's sampled direction, balance-heuristic
// weights in O(1) per connection from per-subpath running sums. The
// derivation, and where the printed recursion is wrong: docs/bdpt-weights.md.
#include <algorithm>
#include <cmath>

#include "strata/bdpt.h"

namespace strata::bdpt {

namespace {

// Slab a direction d leaves vertex v into, and the slab it arrives at v from.
int depart_slab(const Stack& stack, const Vertex& v, const Vec3& d) {
    return v.medium() ? v.slab : slab_toward(stack, v.iface, d);
}
int arrive_slab(const Stack& stack, const Vertex& v, const Vec3& d) {
    return v.medium() ? v.slab : slab_toward(stack, v.iface, -d);
}

// Value of scattering at a non-delta vertex v, arriving along w_in and
// leaving along w_out (interface f without cosine, in the walk's mode, or the
// phase function), with its density and that of the reverse move (arriving
// along -w_out, leaving along -w_in), from one evaluation.
struct EndEval {
    Spectrum f{0.0};
    double pdf = 0, pdf_rev = 0;
};
inline EndEval evaluate_end(const Stack& stack, const Vertex& v, const Vec3& w_in, const Vec3& w_out, TransportMode mode,
                            Rng& rng) {
    if (v.medium()) {
        // The phase function depends on the angle only, and it is its own density.
        const double p = stack.slab(v.slab).phase.eval(w_in, w_out);
        return {Spectrum(p), p, p};
    }
    const InterfaceEval e = stack.interface(v.iface).evaluate(-w_in, w_out, mode, v.lobes, v.lobes, rng);
    return {e.f, e.pdf_fwd, e.pdf_rev};
}

// Edge k (1-based) of a subpath joins X_k and X_{k+1}: the density with which
// X sampled it, and the one the other walk would give it.
double fwd_edge(const Subpath& X, int k) { return X[k - 1].pdf_fwd_dir * X[k].pdf_fwd_depth; }
// Sum of the two direction densities of a junction on edge k, each masked
// when the strategy would have to evaluate a delta vertex (impossible).
double junction(bool delta_near, bool delta_far, double fwd_dir, double rev_dir) {
    return (delta_far ? 0.0 : fwd_dir) + (delta_near ? 0.0 : rev_dir);
}

// Sum over the strategies whose junction lies inside X, relative to the
// connection at X_m (docs/bdpt-weights.md, Eq. S): rev_conn is the other
// walk's density of the connection edge (direction and depth of X_m),
// rev_dir the other walk's direction density at X_m given the connection.
double side_sum(const RunningSums& T, int m, double rev_conn, double rev_dir) {
    if (m == 1) return 0;
    const SideTerm& e = T[std::size_t(m - 1)];
    return rev_conn * e.inv_edge * (e.fwd + rev_dir * e.rev);
}

}  // namespace

double direction_pdf(const Stack& stack, const Vertex& v, const Vec3& w_in, const Vec3& w_out) {
    if (v.medium()) return stack.slab(v.slab).phase.pdf(w_in, w_out);
    const Interface& I = stack.interface(v.iface);
    return v.delta ? delta_lobe_probability(I, -w_in, w_out, v.lobes) : I.pdf(-w_in, w_out, v.lobes);
}

double depth_pdf(const Stack& stack, const Vertex& from, const Vertex& to, const Vec3& d) {
    if (!((to.z - from.z) * d.z > 0)) return 0;
    const int sa = depart_slab(stack, from, d), sb = arrive_slab(stack, to, d);
    if (sa < 0 || sb < 0 || stack.region(sa) != stack.region(sb)) return 0;
    return flight_pdf(stack, sa, from.z, sb, to.z, d, !to.medium());
}

void fill_forward_pdfs(const Stack& stack, Subpath& path) {
    for (std::size_t k = 0; k < path.size(); ++k) {
        Vertex& v = path[k];
        if (v.has_out) v.pdf_fwd_dir = direction_pdf(stack, v, v.w_in, v.w_out);
        v.pdf_fwd_depth = k == 0 ? 1.0 : depth_pdf(stack, path[k - 1], v, path[k - 1].w_out);
    }
}

void fill_reverse_pdfs(const Stack& stack, Subpath& path) {
    for (std::size_t k = 0; k < path.size(); ++k) {
        Vertex& v = path[k];
        // The other walk never samples at X_1: it is the far end of every path.
        v.pdf_rev_dir = (k > 0 && v.has_out) ? direction_pdf(stack, v, -v.w_out, -v.w_in) : 0.0;
        v.pdf_rev_depth = k + 1 < path.size() ? depth_pdf(stack, path[k + 1], v, -v.w_out) : 0.0;
    }
}

namespace {
// Records the shared walk's vertices as a subpath.
struct SubpathRecorder {
    Subpath& path;
    void at_vertex(const WalkVertex& w) {
        Vertex v;
        v.beta = w.beta;
        v.z = w.z;
        v.iface = w.iface;
        v.slab = w.slab;
        v.lobes = w.lobes;
        v.delta = w.delta;
        v.w_in = w.w_in;
        v.pdf_fwd_depth = w.pdf_depth;
        path.push_back(v);
    }
    void scattered(const WalkVertex&, const WalkScatter& s) {
        Vertex& v = path.back();
        v.w_out = s.w_out;
        v.f_out = s.f;
        v.pdf_fwd_dir = s.pdf;
        v.has_out = true;
    }
};
}  // namespace

void trace_subpath(const Stack& stack, const Vec3& w_start, TransportMode mode, Rng& rng, const WalkOptions& opt,
                   Subpath& path, Diagnostics* diag, std::uint32_t subpath_cap) {
    path.clear();
    SubpathRecorder rec{path};
    random_walk(stack, w_start, mode, WalkPurpose::Estimate, rng, opt, std::min(opt.safety_cap, subpath_cap), diag,
                rec);
    fill_reverse_pdfs(stack, path);
}

namespace {
// The body of connect(), inlined into the estimator's O(n_i n_o) loop.
[[gnu::always_inline]] inline bool connect_pair(const Stack& stack, const Subpath& A, int s, const Subpath& B, int t,
                                                int u, Connection& c, bool skip_black, Rng& rng) {
    // c is only written once the pair passes the geometric checks: most pairs
    // fail them, and they should cost no more than the checks.
    const Vertex& x = A[std::size_t(s - 1)];
    const Vertex& y = B[std::size_t(t - 1)];
    // The evaluated end must not be a delta; the sampled end must have sampled.
    if (u == 0 ? (!x.has_out || y.delta) : (!y.has_out || x.delta)) return false;
    const Vec3 d = u == 0 ? x.w_out : -y.w_out;
    if (!((y.z - x.z) * d.z > 0)) return false;  // wrong way in depth, or zero gap
    const int sa = depart_slab(stack, x, d), sb = arrive_slab(stack, y, d);
    if (sa < 0 || sb < 0 || stack.region(sa) != stack.region(sb)) return false;
    c.valid = false;
    c.d = d;
    // The sampled end keeps its recorded value and densities (the reverse one
    // of its own sample is exactly rev here); the evaluated end needs one
    // evaluation for its value and both of its densities.
    Spectrum fa, fb;
    if (u == 0) {
        fa = x.f_out;
        c.a = x.pdf_fwd_dir;
        c.rev_a = s >= 2 ? x.pdf_rev_dir : 0.0;
        const EndEval e = evaluate_end(stack, y, y.w_in, -d, TransportMode::Importance, rng);
        fb = e.f;
        c.b = e.pdf;
        c.rev_b = t >= 2 ? e.pdf_rev : 0.0;
    } else {
        fb = y.f_out;
        c.b = y.pdf_fwd_dir;
        c.rev_b = t >= 2 ? y.pdf_rev_dir : 0.0;
        const EndEval e = evaluate_end(stack, x, x.w_in, d, TransportMode::Radiance, rng);
        fa = e.f;
        c.a = e.pdf;
        c.rev_a = s >= 2 ? e.pdf_rev : 0.0;
    }
    const double q = u == 0 ? c.a : c.b;
    if (!(q > 0) || (skip_black && (fa.is_black() || fb.is_black()))) return false;
    const double mu = std::abs(d.z);
    const SegmentTransport seg = segment_transport(stack, sa, x.z, sb, y.z, d, x.medium(), y.medium());
    // Position-free geometry term: |cos| at each interface end, 1/|cos| per depth measure.
    const double G_over_q = (x.medium() ? 1.0 : mu) * (y.medium() ? 1.0 : mu) / (mu * q);
    c.value = x.beta * fa * seg.tr * fb * y.beta * G_over_q;
    if (skip_black && c.value.is_black()) return false;  // nothing to weight
    c.alpha = seg.pdf_ab;
    c.beta = seg.pdf_ba;
    c.valid = true;
    return true;
}
}  // namespace

Connection connect(const Stack& stack, const Subpath& A, int s, const Subpath& B, int t, int u, Rng& rng,
                   bool skip_black) {
    Connection c;
    connect_pair(stack, A, s, B, t, u, c, skip_black, rng);
    return c;
}

void running_sums(const Subpath& X, RunningSums& T) {
    // M_k = Q_k + rev_k / fwd_{k-1} * M_{k-1}: every junction on edges 1..k,
    // relative to the one on edge k (defined while X_{k+1} has sampled).
    // T[m-1] folds what a connection at X_m needs from it into three numbers.
    T.assign(X.size(), SideTerm{});
    double M = 0;  // M_{m-2}
    for (std::size_t m = 2; m <= X.size(); ++m) {
        const Vertex& xm = X[m - 1];
        const Vertex& xp = X[m - 2];
        SideTerm& e = T[m - 1];
        e.inv_edge = 1.0 / fwd_edge(X, int(m) - 1);
        e.fwd = xm.delta ? 0.0 : xp.pdf_fwd_dir;
        const double carry = m >= 3 ? xp.pdf_rev_depth / fwd_edge(X, int(m) - 2) * M : 0.0;
        e.rev = (xp.delta ? 0.0 : 1.0) + carry;
        // M_{m-1}, for the next vertex.
        if (m < X.size() && xm.has_out)
            M = junction(xp.delta, xm.delta, xp.pdf_fwd_dir, xm.pdf_rev_dir) + xm.pdf_rev_dir * carry;
        else
            M = 0;
    }
}

namespace {
[[gnu::always_inline]] inline double weight_of(const Subpath& A, const RunningSums& TA, const Subpath& B,
                                               const RunningSums& TB, int s, int t, int u, const Connection& c) {
    const bool dx = A[std::size_t(s - 1)].delta, dy = B[std::size_t(t - 1)].delta;
    const double here = junction(dx, dy, c.a, c.b);
    const double sum = here + side_sum(TA, s, c.b * c.beta, c.rev_a) + side_sum(TB, t, c.a * c.alpha, c.rev_b);
    const double q = u == 0 ? c.a : c.b;
    return sum > 0 ? q / sum : 0.0;
}
}  // namespace

double weight(const Subpath& A, const RunningSums& TA, const Subpath& B, const RunningSums& TB, int s, int t, int u,
              const Connection& c) {
    return weight_of(A, TA, B, TB, s, t, u, c);
}

void path_pdfs(const Subpath& A, const Subpath& B, int s, int t, const Connection& c, PathPdfs& p) {
    const int n = s + t;
    p.a.assign(std::size_t(n - 1), 0.0);
    p.alpha.assign(std::size_t(n - 1), 0.0);
    p.b.assign(std::size_t(n - 1), 0.0);
    p.beta.assign(std::size_t(n - 1), 0.0);
    p.delta.assign(std::size_t(n), 0);
    for (int k = 1; k <= s; ++k) p.delta[std::size_t(k - 1)] = A[std::size_t(k - 1)].delta;
    for (int k = 1; k <= t; ++k) p.delta[std::size_t(n - k)] = B[std::size_t(k - 1)].delta;
    for (int j = 1; j < s; ++j) {  // edges inside A: A_j -> A_{j+1}
        const Vertex& vj = A[std::size_t(j - 1)];
        const Vertex& vn = A[std::size_t(j)];
        p.a[std::size_t(j - 1)] = vj.pdf_fwd_dir;
        p.alpha[std::size_t(j - 1)] = vn.pdf_fwd_depth;
        p.b[std::size_t(j - 1)] = j + 1 == s ? c.rev_a : vn.pdf_rev_dir;
        p.beta[std::size_t(j - 1)] = vj.pdf_rev_depth;
    }
    p.a[std::size_t(s - 1)] = c.a;
    p.alpha[std::size_t(s - 1)] = c.alpha;
    p.b[std::size_t(s - 1)] = c.b;
    p.beta[std::size_t(s - 1)] = c.beta;
    for (int j = s + 1; j < n; ++j) {  // edges inside B: v_j = B_{n+1-j}, v_{j+1} = B_{n-j}
        const Vertex& vj = B[std::size_t(n - j)];
        const Vertex& vn = B[std::size_t(n - j - 1)];
        p.b[std::size_t(j - 1)] = vn.pdf_fwd_dir;
        p.beta[std::size_t(j - 1)] = vj.pdf_fwd_depth;
        p.a[std::size_t(j - 1)] = n + 1 - j == t ? c.rev_b : vj.pdf_rev_dir;
        p.alpha[std::size_t(j - 1)] = vn.pdf_rev_depth;
    }
}

double weight_naive(const PathPdfs& p, int s, int u) {
    // Path pdf of strategy (c, u'): prod_{j<c} a_j alpha_j * prod_{j>c} b_j beta_j * q_{c,u'}.
    // Sum every strategy's pdf relative to p_{s,u}, moving the junction one edge at a time.
    const int n = p.n();
    auto Q = [&](int c) {
        const std::size_t e = std::size_t(c - 1);
        return (p.delta[std::size_t(c)] ? 0.0 : p.a[e]) + (p.delta[e] ? 0.0 : p.b[e]);
    };
    const std::size_t e = std::size_t(s - 1);
    const double q = u == 0 ? (p.delta[std::size_t(s)] ? 0.0 : p.a[e]) : (p.delta[e] ? 0.0 : p.b[e]);
    if (!(q > 0)) return 0;
    double sum = Q(s), ratio = 1;
    for (int c = s + 1; c < n; ++c) {
        ratio *= p.a[std::size_t(c - 2)] * p.alpha[std::size_t(c - 2)] / (p.b[std::size_t(c - 1)] * p.beta[std::size_t(c - 1)]);
        sum += ratio * Q(c);
    }
    ratio = 1;
    for (int c = s - 1; c >= 1; --c) {
        ratio *= p.b[std::size_t(c)] * p.beta[std::size_t(c)] / (p.a[std::size_t(c - 1)] * p.alpha[std::size_t(c - 1)]);
        sum += ratio * Q(c);
    }
    return q / sum;
}

Spectrum estimate(const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng, const WalkOptions& opt,
                  Diagnostics* diag, bool naive_weights) {
    Spectrum f(0.0);
    if (!(wi.z != 0 && wo.z != 0) || !is_finite(wi) || !is_finite(wo)) return f;
    const int n = stack.num_interfaces();
    if (!stack.transmissive() && (wi.z < 0 || wo.z < 0)) return f;
    // One-vertex paths: the entrance interface alone, when both sides share it.
    const int entrance = wo.z > 0 ? 0 : n - 1, exit = wi.z > 0 ? 0 : n - 1;
    if (entrance == exit) f += stack.interface(entrance).f(wo, wi, TransportMode::Radiance, rng);
    if (n == 1) return f;

    // Per-thread buffers: no allocation per sample once they have grown.
    thread_local Subpath A, B;
    thread_local RunningSums MA, MB;
    thread_local PathPdfs P;
    // Connections cost O(n_i n_o) (O(n^3) with naive weights): a tighter cap
    // than the walk's keeps one sample's time bounded. It is biased like the
    // walk's safety cap, and counted the same way.
    const std::uint32_t cap = naive_weights ? kNaiveSubpathCap : kSubpathCap;
    trace_subpath(stack, wo, TransportMode::Radiance, rng, opt, A, diag, cap);
    trace_subpath(stack, wi, TransportMode::Importance, rng, opt, B, diag, cap);
    if (!naive_weights) {
        running_sums(A, MA);
        running_sums(B, MB);
    }
    const int na = int(A.size()), nb = int(B.size());
    std::uint64_t contributed = 0;
    Connection c;
    for (int s = 1; s <= na; ++s)
        for (int t = 1; t <= nb; ++t)
            for (int u = 0; u < 2; ++u) {
                if (!connect_pair(stack, A, s, B, t, u, c, true, rng)) continue;
                double w;
                if (naive_weights) {
                    path_pdfs(A, B, s, t, c, P);
                    w = weight_naive(P, s, u);
                } else {
                    w = weight_of(A, MA, B, MB, s, t, u, c);
                }
                f += c.value * w;
                ++contributed;
            }
    if (diag) diag->connections += contributed;
    if (!f.is_finite()) {
        if (diag) ++diag->invalid;
        return Spectrum(0.0);
    }
    return f;
}

}  // namespace strata::bdpt

namespace strata {

Spectrum eval_bdpt(const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng, const WalkOptions& opt,
                   Diagnostics* diag) {
    return bdpt::estimate(stack, wi, wo, rng, opt, diag, false);
}

Spectrum eval_bdpt_naive(const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng, const WalkOptions& opt,
                         Diagnostics* diag) {
    return bdpt::estimate(stack, wi, wo, rng, opt, diag, true);
}

}  // namespace strata
