// Renderer versus library. An orthographic camera that the unit sphere
// exactly fills sees every point of the disk uniformly; at disk radius r the
// view direction makes mu = cos theta = sqrt(1 - r^2) with the normal, and
// the area element 2 r dr / 1 equals 2 mu dmu. Under a uniform environment
// of radiance 1 with nothing else in the scene an opaque material reflects
// L(mu) = R(mu), its directional albedo (reciprocity), so the mean over the
// object is 2 * integral_0^1 R(mu) mu dmu, computed here from the library's
// estimate_albedo by Gauss-Legendre quadrature in mu.
#include <cmath>

#include <gtest/gtest.h>

#include "reference/gauss_legendre.h"
#include "render/render_common.h"
#include "support/stats.h"

namespace strata::test {
namespace {

void expect_albedo_match(const std::string& file) {
    const MaterialTemplate m = load_material_template(std::string(STRATA_SOURCE_DIR) + "/examples/materials/" + file);
    const Stack stack(m.base);
    ASSERT_FALSE(stack.transmissive());
    const auto q = ref::gauss_legendre(10, 0, 1);
    Spectrum ref(0.0), ref_var(0.0);
    for (std::size_t k = 0; k < q.x.size(); ++k) {
        const double mu = q.x[k];
        const Vec3 w{std::sqrt(1 - mu * mu), 0, mu};
        const AlbedoEstimate a = run_albedo(stack, w, 1 << 15, 100 + k);
        ref += a.R.mean * (2 * mu * q.w[k]);
        ref_var += a.R.stderr_ * a.R.stderr_ * (4 * mu * mu * q.w[k] * q.w[k]);
    }
    auto s = small_settings(preview::SceneKind::Probe, 40, 16);
    const auto r = preview::render(m, preview::Environment::uniform(Spectrum(1.0)), s);
    // Standard error of the coverage-weighted object mean from the spread of
    // pixel values (conservative: it includes the variation across the disk).
    const std::size_t n = r.coverage.size();
    double wsum = 0;
    Spectrum dev2(0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const double c = r.coverage[i];
        if (c == 0) continue;
        const float* p = &r.object_radiance.rgb[3 * i];
        const Spectrum d = Spectrum{p[0], p[1], p[2]} - r.stats.object_mean;
        dev2 += d * d * (c * c);
        wsum += c;
    }
    const Spectrum render_se = sqrt(dev2) / wsum;
    EXPECT_TRUE(agree(Measured(r.stats.object_mean, render_se), Measured(ref, sqrt(ref_var)))) << file;
}

TEST(RenderVersusLibrary, RoughPlastic) { expect_albedo_match("rough-plastic.json"); }
TEST(RenderVersusLibrary, CoatedGold) { expect_albedo_match("coated-gold.json"); }

}  // namespace
}  // namespace strata::test
