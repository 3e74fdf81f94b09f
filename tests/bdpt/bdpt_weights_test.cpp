// The bidirectional MIS weights on random paths of random stacks:
// - the subpath densities the walk records equal those recomputed from geometry;
// - efficient O(1) weights == naive O(n) weights == brute-force path pdfs;
// - the weights of every strategy that can produce a path sum to 1.
#include <gtest/gtest.h>

#include <cmath>

#include "random_stacks.h"
#include "strata/bdpt.h"

namespace strata {
namespace {

using bdpt::Connection;
using bdpt::Subpath;
using bdpt::Vertex;

bool outer(const Stack& st, int i) { return i == 0 || i == st.num_interfaces() - 1; }

// Brute force: every strategy's absolute path pdf, as products over edges.
double brute_force_weight(const bdpt::PathPdfs& p, int s, int u) {
    const int n = p.n();
    auto pdf = [&](int c, int uu) -> long double {
        const std::size_t e = std::size_t(c - 1);
        const bool possible = uu == 0 ? !p.delta[std::size_t(c)] : !p.delta[e];
        if (!possible) return 0;
        long double v = uu == 0 ? p.a[e] : p.b[e];
        for (int j = 1; j < c; ++j) v *= (long double)p.a[std::size_t(j - 1)] * p.alpha[std::size_t(j - 1)];
        for (int j = c + 1; j < n; ++j) v *= (long double)p.b[std::size_t(j - 1)] * p.beta[std::size_t(j - 1)];
        return v;
    };
    long double sum = 0;
    for (int c = 1; c < n; ++c) sum += pdf(c, 0) + pdf(c, 1);
    return double(pdf(s, u) / sum);
}

// A joined path in path order: vertex k (0-based) with d_{k} in and d_{k+1} out.
struct PathVertex {
    Vertex geo;  // iface, slab, z, delta
    Vec3 din, dout;
};

std::vector<PathVertex> join(const Subpath& A, const Subpath& B, int s, int t, const Connection& c) {
    std::vector<PathVertex> path;
    for (int k = 0; k < s; ++k) path.push_back({A[std::size_t(k)], A[std::size_t(k)].w_in, k + 1 < s ? A[std::size_t(k)].w_out : c.d});
    for (int k = t - 1; k >= 0; --k) {
        const Vertex& v = B[std::size_t(k)];
        path.push_back({v, k + 1 < t ? -v.w_out : c.d, -v.w_in});
    }
    return path;
}

// Subpaths of a strategy with junction c, rebuilt from geometry alone.
void split(const Stack& st, const std::vector<PathVertex>& path, int c, Subpath& A, Subpath& B) {
    const int n = int(path.size());
    auto make = [&](const PathVertex& pv, bool first, const Vec3& w_in, const Vec3& w_out) {
        Vertex v;
        v.iface = pv.geo.iface;
        v.slab = pv.geo.slab;
        v.z = pv.geo.z;
        v.delta = pv.geo.delta;
        v.lobes = first ? Lobes::Transmission : (v.iface >= 0 && outer(st, v.iface) ? Lobes::Reflection : Lobes::All);
        v.w_in = w_in;
        v.w_out = w_out;
        v.has_out = true;
        return v;
    };
    A.clear();
    B.clear();
    for (int k = 0; k < c; ++k) A.push_back(make(path[std::size_t(k)], k == 0, path[std::size_t(k)].din, path[std::size_t(k)].dout));
    for (int k = n - 1; k >= c; --k)
        B.push_back(make(path[std::size_t(k)], k == n - 1, -path[std::size_t(k)].dout, -path[std::size_t(k)].din));
    bdpt::fill_forward_pdfs(st, A);
    bdpt::fill_reverse_pdfs(st, A);
    bdpt::fill_forward_pdfs(st, B);
    bdpt::fill_reverse_pdfs(st, B);
}

bool close(double a, double b, double rel) { return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)) + 1e-300; }

TEST(BdptWeights, RecordedDensitiesMatchGeometry) {
    Rng gen(2024);
    int checked = 0;
    for (int trial = 0; trial < 40; ++trial) {
        const Stack st(test::random_stack_desc(gen));
        Rng rng(7, std::uint64_t(trial));
        for (int rep = 0; rep < 20; ++rep) {
            const Vec3 w = spherical_direction(std::acos(0.05 + 0.9 * rng.next()), 6.28 * rng.next());
            Subpath P;
            bdpt::trace_subpath(st, w, rep % 2 ? TransportMode::Importance : TransportMode::Radiance, rng, {}, P);
            Subpath Q = P;
            bdpt::fill_forward_pdfs(st, Q);
            for (std::size_t k = 0; k < P.size(); ++k) {
                if (P[k].has_out) EXPECT_TRUE(close(P[k].pdf_fwd_dir, Q[k].pdf_fwd_dir, 1e-9)) << P[k].pdf_fwd_dir << " " << Q[k].pdf_fwd_dir;
                EXPECT_TRUE(close(P[k].pdf_fwd_depth, Q[k].pdf_fwd_depth, 1e-9)) << P[k].pdf_fwd_depth << " " << Q[k].pdf_fwd_depth;
                ++checked;
            }
        }
    }
    EXPECT_GT(checked, 1000);
}

TEST(BdptWeights, EfficientNaiveAndBruteForceAgreeAndSumToOne) {
    Rng gen(99);
    int connections = 0, long_paths = 0, delta_paths = 0;
    Subpath A, B, A2, B2;
    bdpt::RunningSums MA, MB, MA2, MB2;
    bdpt::PathPdfs P;
    for (int trial = 0; trial < 60; ++trial) {
        const Stack st(test::random_stack_desc(gen));
        Rng rng(11, std::uint64_t(trial));
        for (int rep = 0; rep < 6; ++rep) {
            const Vec3 wo = spherical_direction(std::acos(0.05 + 0.9 * rng.next()), 6.28 * rng.next());
            Vec3 wi = spherical_direction(std::acos(0.05 + 0.9 * rng.next()), 6.28 * rng.next());
            if (st.transmissive() && rep % 2) wi = -wi;
            bdpt::trace_subpath(st, wo, TransportMode::Radiance, rng, {}, A);
            bdpt::trace_subpath(st, wi, TransportMode::Importance, rng, {}, B);
            bdpt::running_sums(A, MA);
            bdpt::running_sums(B, MB);
            for (int s = 1; s <= int(A.size()); ++s)
                for (int t = 1; t <= int(B.size()); ++t)
                    for (int u = 0; u < 2; ++u) {
                        const Connection c = bdpt::connect(st, A, s, B, t, u, rng);
                        if (!c.valid) continue;
                        ASSERT_TRUE(c.value.is_finite());
                        const double we = bdpt::weight(A, MA, B, MB, s, t, u, c);
                        bdpt::path_pdfs(A, B, s, t, c, P);
                        const double wn = bdpt::weight_naive(P, s, u);
                        const double wb = brute_force_weight(P, s, u);
                        ASSERT_TRUE(std::isfinite(we));
                        EXPECT_GT(we, 0.0);
                        EXPECT_LE(we, 1.0 + 1e-12);
                        EXPECT_TRUE(close(we, wn, 1e-9)) << "s=" << s << " t=" << t << " u=" << u << " " << we << " vs " << wn;
                        EXPECT_TRUE(close(wn, wb, 1e-9)) << "s=" << s << " t=" << t << " u=" << u << " " << wn << " vs " << wb;
                        ++connections;
                        if (s + t >= 8) ++long_paths;
                        bool any_delta = false;
                        for (char d : P.delta) any_delta |= d != 0;
                        delta_paths += any_delta;

                        // Every strategy of this very path, rebuilt from its geometry.
                        if (connections % 7 != 0) continue;
                        const auto path = join(A, B, s, t, c);
                        double sum = 0, own = -1;
                        for (int cc = 1; cc < s + t; ++cc) {
                            split(st, path, cc, A2, B2);
                            bdpt::running_sums(A2, MA2);
                            bdpt::running_sums(B2, MB2);
                            for (int uu = 0; uu < 2; ++uu) {
                                const Connection c2 = bdpt::connect(st, A2, cc, B2, s + t - cc, uu, rng);
                                if (!c2.valid) continue;
                                const double w2 = bdpt::weight(A2, MA2, B2, MB2, cc, s + t - cc, uu, c2);
                                sum += w2;
                                if (cc == s && uu == u) own = w2;
                            }
                        }
                        EXPECT_TRUE(close(sum, 1.0, 1e-9)) << "sum of weights " << sum << " n=" << s + t;
                        EXPECT_TRUE(close(own, we, 1e-9)) << own << " vs " << we;
                    }
        }
    }
    EXPECT_GT(connections, 2000);
    EXPECT_GT(long_paths, 100);
    EXPECT_GT(delta_paths, 50);
}

}  // namespace
}  // namespace strata
