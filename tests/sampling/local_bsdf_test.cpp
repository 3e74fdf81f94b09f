// Textured stacks at shading-point cost (issue 12): Stack::assign rebuilds a
// stack in place, LocalBSDF runs a material's calls on it with the
// material's pdf model. Checks: the same answers as a BSDF built from that
// stack by hand, unbiased MIS under the shared pdf, and no heap allocation
// at a shading point once the scratch storage has grown.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "strata/bsdf.h"
#include "strata/material_io.h"
#include "support/stats.h"

// Every heap allocation of this test executable, counted.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace strata::test {
namespace {

// A car-paint-like material and the same shape with other values, as a
// texture would give at another uv.
StackDesc paint(double coat_alpha, double base_reflectance, double sigma_t) {
    return parse_material_text(R"({"layers": [
        {"type": "dielectric", "roughness": )" + std::to_string(coat_alpha) + R"(},
        {"type": "medium", "ior": 1.5, "thickness": 0.5, "sigma_t": )" + std::to_string(sigma_t) +
                               R"(, "albedo": [0.9, 0.3, 0.2], "g": 0.4},
        {"type": "diffuse", "reflectance": )" + std::to_string(base_reflectance) + R"(}]})");
}

constexpr double kTwoPi = 6.283185307179586;
// The power heuristic, written here: the test needs only that the two
// weights of a direction sum to one.
double weight(double mine, double other) { return mine * mine / (mine * mine + other * other); }

BSDFOptions quick_options() {
    BSDFOptions o;
    o.pdf.walks_per_row = 1 << 12;
    return o;
}

TEST(LocalBSDF, MatchesABsdfBuiltFromTheSameStack) {
    const LayeredBSDF material(Stack(paint(0.1, 0.5, 1.0)), quick_options());
    const StackDesc here = paint(0.3, 0.8, 2.0);
    Stack local(material.stack().desc());
    local.assign(here);
    const LayeredBSDF by_hand(Stack(here), quick_options());
    const LocalBSDF at = material.at(local);
    EXPECT_EQ(at.flags(), by_hand.flags());
    Rng dirs(3, 4);
    for (int i = 0; i < 200; ++i) {
        const Vec3 wo = direction_from_degrees(80 * dirs.next(), 360 * dirs.next());
        const Vec3 wi = direction_from_degrees(80 * dirs.next(), 360 * dirs.next());
        Rng a(i, 1), b(i, 1);
        EXPECT_EQ(at.eval(wi, wo, a), by_hand.eval(wi, wo, b));
        const auto sa = at.sample(wo, a), sb = by_hand.sample(wo, b);
        ASSERT_EQ(bool(sa), bool(sb));
        if (sa) {
            EXPECT_EQ(sa->wi, sb->wi);
            EXPECT_EQ(sa->weight, sb->weight);
            // The density is the material's model, the same for every strategy
            // (up to the rounding of normalising wi once more).
            const double p = sa->delta ? 0.0 : material.pdf(wo, sa->wi);
            EXPECT_NEAR(sa->pdf, p, 1e-12 * p);
        }
        const double u = dirs.next();
        const auto va = at.sample(wo, u, 0.3, 0.7), vb = by_hand.sample(wo, u, 0.3, 0.7);
        ASSERT_EQ(bool(va), bool(vb));
        if (va) EXPECT_EQ(va->weight, vb->weight);
        EXPECT_EQ(at.pdf(wo, wi), material.pdf(wo, wi));
    }
}

// MIS with the shared pdf stays unbiased: light sampling (uniform over the
// hemisphere, a constant sky) and BSDF sampling, power heuristic with the
// material's model, against BSDF sampling alone. The local stack differs
// much from the one the model was fitted for.
TEST(LocalBSDF, MisUnderTheSharedPdfIsUnbiased) {
    const LayeredBSDF material(Stack(paint(0.05, 0.2, 0.3)), quick_options());
    const Stack local(paint(0.4, 0.9, 3.0));
    const LocalBSDF at = material.at(local);
    const Vec3 wo = direction_from_degrees(35, 0);
    Accumulator mis, plain;
    Rng rng(9, 10);
    for (int i = 0; i < 200000; ++i) {
        // Light sampling: uniform hemisphere, density 1 / (2 pi).
        const double z = rng.next(), phi = kTwoPi * rng.next(), r = std::sqrt(std::max(0.0, 1 - z * z));
        const Vec3 wl{r * std::cos(phi), r * std::sin(phi), z};
        const double pl = 1 / kTwoPi;
        Spectrum est = at.eval(wl, wo, rng) * (z / pl) * weight(pl, at.pdf(wo, wl));
        const auto s = at.sample(wo, rng);
        Spectrum alone(0.0);
        if (s && s->reflection) {
            alone = s->weight;
            est += s->weight * (s->delta ? 1.0 : weight(s->pdf, pl));
        }
        mis.add(est);
        plain.add(alone);
    }
    EXPECT_TRUE(agree(mis.measured(), plain.measured()));
    EXPECT_GT(plain.mean()[0], 0.1);
}

TEST(StackAssign, MatchesConstructionAndKeepsTheStackOnAThrow) {
    const StackDesc a = paint(0.1, 0.5, 1.0), b = paint(0.3, 0.8, 2.0);
    Stack s(a);
    s.assign(b);
    const Stack fresh(b);
    EXPECT_EQ(s.desc(), b);
    for (int i = 0; i < s.num_interfaces(); ++i) EXPECT_EQ(s.depth(i), fresh.depth(i));
    EXPECT_EQ(s.transmissive(), fresh.transmissive());
    const Vec3 wi = direction_from_degrees(30, 0), wo = direction_from_degrees(50, 180);
    for (int i = 0; i < 100; ++i) {
        Rng r1(i, 2), r2(i, 2);
        EXPECT_EQ(eval_uni(s, wi, wo, r1), eval_uni(fresh, wi, wo, r2));
    }
    StackDesc bad = b;
    bad.interfaces[0].kind = InterfaceDesc::Kind::Conductor;  // opaque, and not the last
    EXPECT_THROW(s.assign(bad), std::invalid_argument);
    EXPECT_EQ(s.desc(), b);
    bad = b;
    bad.slabs.clear();
    EXPECT_THROW(s.assign(bad), std::invalid_argument);
    EXPECT_EQ(s.desc(), b);
}

// A renderer's shading point of a textured material: rebuild the scratch
// stack, take the material's calls on it. Once the scratch storage and the
// per-thread walk storage have grown, nothing allocates.
TEST(LocalBSDF, AShadingPointAllocatesNothing) {
    const LayeredBSDF material(Stack(paint(0.1, 0.5, 1.0)), quick_options());
    Stack scratch(material.stack().desc());
    StackDesc desc = material.stack().desc();
    Rng rng(5, 6);
    auto shade = [&](int i) {
        desc.interfaces[0].alpha_x = desc.interfaces[0].alpha_y = 0.05 + 0.01 * (i % 20);
        desc.slabs[0].sigma_t = Spectrum(0.5 + 0.1 * (i % 7));
        scratch.assign(desc);
        const LocalBSDF at = material.at(scratch);
        const Vec3 wo = direction_from_degrees(40, 10 * i);
        double sum = at.eval(direction_from_degrees(20, 0), wo, rng)[0] + at.pdf(wo, direction_from_degrees(60, 0));
        if (const auto s = at.sample(wo, rng)) sum += s->weight[1];
        return sum;
    };
    double total = 0;
    for (int i = 0; i < 2000; ++i) total += shade(i);  // warm-up: storage grows
    const long before = g_allocations.load();
    for (int i = 0; i < 2000; ++i) total += shade(i);
    EXPECT_EQ(g_allocations.load() - before, 0);
    EXPECT_TRUE(std::isfinite(total));
}

}  // namespace
}  // namespace strata::test
