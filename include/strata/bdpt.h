// Building blocks of the bidirectional position-free estimator (issue 3),
// exposed so that tests can rebuild paths and check the MIS weights.
//
// Naming: the "A" subpath starts at wo (the viewer) in Radiance mode, the "B"
// subpath at wi (the light) in Importance mode. A full path of n vertices
// v_1..v_n runs from wo's entrance (v_1 = A_1) to wi's entrance (v_n = B_1);
// strategy (s, t, u), s + t = n, joins A_s to B_t along the direction sampled
// at A_s (u = 0) or at B_t (u = 1). docs/bdpt-weights.md derives the weights.
#pragma once

#include <cstdint>
#include <vector>

#include "strata/estimators.h"

namespace strata::bdpt {

/// One vertex of a subpath, described in that subpath's own direction of travel.
struct Vertex {
    Spectrum beta = Spectrum(1.0);  ///< throughput on arrival, before this vertex scatters
    double z = 0;            ///< depth
    int iface = -1;          ///< interface index, or -1 for a medium vertex
    int slab = -1;           ///< slab of a medium vertex
    Lobes lobes = Lobes::All;  ///< lobes both walks may sample here
    bool delta = false;      ///< the scattering here is a delta (smooth interface)
    bool has_out = false;    ///< a direction was sampled here
    Vec3 w_in;               ///< propagation direction of arrival
    Vec3 w_out;              ///< propagation direction sampled here (when has_out)
    Spectrum f_out{0.0};     ///< value of that sample: interface f (delta coefficient) or phase
    double pdf_fwd_dir = 0;    ///< density (delta: lobe probability) of w_out here
    double pdf_fwd_depth = 1;  ///< density / probability of reaching this vertex from the previous one
    double pdf_rev_dir = 0;    ///< the other walk's density here of -w_in, arriving along -w_out
    double pdf_rev_depth = 0;  ///< density / probability of reaching this vertex from the next one
    bool medium() const { return iface < 0; }
};
using Subpath = std::vector<Vertex>;

/// Vertex caps per subpath for the estimator (kept below the walk's safety
/// cap: connections cost O(n_i n_o), or O(n^3) with naive weights). A
/// subpath stopped there is counted in Diagnostics::safety_capped.
inline constexpr std::uint32_t kSubpathCap = 1024;
inline constexpr std::uint32_t kNaiveSubpathCap = 256;

/// Trace a subpath entering along -w_start (Russian roulette, the walk's
/// lobe restrictions of eval_walk), then fill its reverse densities.
/// `path` is cleared and reused, so a caller-kept buffer never reallocates
/// once it has grown. At most min(opt.safety_cap, subpath_cap) vertices.
void trace_subpath(const Stack& stack, const Vec3& w_start, TransportMode mode, Rng& rng, const WalkOptions& opt,
                   Subpath& path, Diagnostics* diag = nullptr, std::uint32_t subpath_cap = kSubpathCap);

/// Density a walk at v, arriving along w_in, gives to leaving along w_out
/// (the lobe probability when v is a delta interface).
double direction_pdf(const Stack& stack, const Vertex& v, const Vec3& w_in, const Vec3& w_out);
/// Density (medium) or probability (interface) that a flight from `from`
/// along d ends at `to`; 0 when `to` is not ahead in the same region.
double depth_pdf(const Stack& stack, const Vertex& from, const Vertex& to, const Vec3& d);
/// Recompute every density of a subpath from its geometry (depths, kinds,
/// directions); trace_subpath gives the same values from its samples.
void fill_forward_pdfs(const Stack& stack, Subpath& path);
void fill_reverse_pdfs(const Stack& stack, Subpath& path);

/// One connection A_s -- B_t (1-based counts) with direction choice u.
struct Connection {
    bool valid = false;  ///< the strategy can produce a path here
    Vec3 d;              ///< propagation direction from A_s to B_t
    Spectrum value{0.0};  ///< unweighted estimate f(y)/p_{s,t,u}(y)
    double a = 0, b = 0;          ///< direction densities of d at A_s (A's sampler) and of -d at B_t (B's)
    double alpha = 0, beta = 0;   ///< depth densities of B_t from A_s along d, and of A_s from B_t
    double rev_a = 0, rev_b = 0;  ///< reverse direction densities at A_s and B_t given d
};
/// With skip_black, a connection whose value is zero is reported invalid
/// before its densities are computed (the estimator's fast path). rng feeds
/// the estimate of a stochastic interface at the evaluated end.
Connection connect(const Stack& stack, const Subpath& A, int s, const Subpath& B, int t, int u, Rng& rng,
                   bool skip_black = false);

/// What a connection at X_m needs of the subpath's running sum M_{m-2}
/// (docs/bdpt-weights.md): the strategies with their junction inside X sum,
/// relative to the connection, to rev_conn * inv_edge * (fwd + rev_dir * rev).
struct SideTerm {
    double inv_edge = 0;  ///< 1 / (density of sampling edge m-1 from X's side)
    double fwd = 0;       ///< X's direction density at X_{m-1}, masked when X_m is a delta
    double rev = 0;       ///< 1 (0 when X_{m-1} is a delta) plus the carried sum of the edges before
};
using RunningSums = std::vector<SideTerm>;  ///< entry m-1 for X_m; entry 0 unused
/// Per-subpath precomputation of the O(n_i n_o) weights, O(size).
void running_sums(const Subpath& X, RunningSums& T);
/// Balance-heuristic weight of a valid connection in O(1), from the running sums.
double weight(const Subpath& A, const RunningSums& TA, const Subpath& B, const RunningSums& TB, int s, int t, int u,
              const Connection& c);

/// The densities of every edge of the joined path v_1..v_n (index j = 1..n-1
/// stored at j-1): a, alpha for the A-direction sampling of edge j, b, beta
/// for the B-direction one; delta per vertex (index k-1).
struct PathPdfs {
    std::vector<double> a, alpha, b, beta;
    std::vector<char> delta;
    int n() const { return int(delta.size()); }
};
void path_pdfs(const Subpath& A, const Subpath& B, int s, int t, const Connection& c, PathPdfs& out);
/// The naive weight: the sum over all 2(n-1) strategies, O(n) per weight.
double weight_naive(const PathPdfs& p, int s, int u);

/// One bidirectional estimate of f(wi, wo) (what eval_bdpt returns).
Spectrum estimate(const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng, const WalkOptions& opt,
                  Diagnostics* diag, bool naive_weights);

}  // namespace strata::bdpt
