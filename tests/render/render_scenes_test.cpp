// The preview scenes and the renderer's variance-reduction options:
//  * geometry of the shader ball, the pane and the backdrops, probed from
//    outside by properties that any correct construction has;
//  * the white furnace in every scene without a backdrop;
//  * splitting of the entrance's delta reflection against the coin flip;
//  * adaptive sampling against fixed spp.
// Image comparisons are per pixel: two renders with different seeds have
// independent pixels of equal expectation, so the mean of their differences
// over a block of pixels is 0 within 4 of its standard errors.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "render/render_common.h"
#include "strata/constants.h"
#include "strata/preview/mesh.h"
#include "strata/preview/scene.h"
#include "support/stats.h"

namespace strata::test {
namespace {

using preview::Environment;
using preview::Hit;
using preview::Ray;
using preview::Scene;
using preview::SceneKind;
using preview::SceneOptions;

Spectrum pixel(const preview::Image& img, int x, int y) {
    const float* p = img.at(x, y);
    return {p[0], p[1], p[2]};
}

constexpr int kBlocks = 4;  // blocks per side of an image

// The whole image and every block of it: `a` minus `b` averages to 0 within
// noise; `b` empty: `a` averages to `expected`.
void expect_blocks(const preview::Image& a, const preview::Image* b, const Spectrum& expected, const std::string& what) {
    const int n = a.width, side = n / kBlocks;
    Accumulator whole;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) whole.add(b ? pixel(a, x, y) - pixel(*b, x, y) : pixel(a, x, y));
    EXPECT_TRUE(agree(whole.measured(), Measured(expected))) << what << ", whole image";
    for (int by = 0; by < kBlocks; ++by)
        for (int bx = 0; bx < kBlocks; ++bx) {
            Accumulator acc;
            for (int y = by * side; y < (by + 1) * side; ++y)
                for (int x = bx * side; x < (bx + 1) * side; ++x)
                    acc.add(b ? pixel(a, x, y) - pixel(*b, x, y) : pixel(a, x, y));
            EXPECT_TRUE(agree(acc.measured(), Measured(expected))) << what << ", block (" << bx << ", " << by << ")";
        }
}

// ------------------------------------------------------------------ geometry

std::optional<Hit> shoot(const Scene& scene, const Vec3& o, const Vec3& toward) {
    return scene.intersect(Ray{o, normalize(toward - o)});
}

TEST(PreviewScenes, ShaderBallHasAShellThreeOrthogonalFacesAndACore) {
    SceneOptions so;
    so.kind = SceneKind::Ball;
    so.backdrop = false;
    const Scene scene(so, 1.0);
    // Scan the object from the camera's side: classify every hit.
    int shell = 0, core = 0, faces = 0;
    std::vector<Vec3> face_normals;
    for (int j = 0; j < 120; ++j)
        for (int i = 0; i < 120; ++i) {
            const Vec3 o{-1.2 + 2.4 * (i + 0.5) / 120, -1.2 + 2.4 * (j + 0.5) / 120, 6.0};
            const auto h = scene.intersect(Ray{o, {0, 0, -1}});
            if (!h) continue;
            const double r = length(h->p);
            EXPECT_NEAR(length(h->n), 1.0, 1e-12);
            EXPECT_NEAR(length(h->frame.n), 1.0, 1e-12);
            if (h->object == Hit::Object::Diffuse) {
                ++core;
                EXPECT_NEAR(r, 0.6, 1e-9) << "the core is the sphere of radius 0.6";
                EXPECT_EQ(h->albedo, Spectrum(0.18));
            } else if (std::abs(r - 1) < 1e-9) {
                ++shell;
                EXPECT_NEAR(dot(h->n, h->p), 1.0, 1e-9) << "the shell's normal is radial";
            } else {
                ++faces;
                // A face of the cut: a plane through the centre, between core and shell.
                EXPECT_NEAR(dot(h->n, h->p), 0.0, 1e-9);
                EXPECT_GT(r, 0.6 - 1e-9);
                EXPECT_LT(r, 1.0 + 1e-9);
                EXPECT_GT(h->n.z, 0) << "the faces seen from the camera's side face it";
                bool known = false;
                for (const Vec3& m : face_normals) known = known || length(m - h->n) < 1e-9;
                if (!known) face_normals.push_back(h->n);
            }
        }
    EXPECT_GT(shell, 2000);
    EXPECT_GT(core, 300);
    EXPECT_GT(faces, 300);
    ASSERT_EQ(face_normals.size(), 3u) << "an octant has three faces";
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) EXPECT_NEAR(dot(face_normals[a], face_normals[b]), 0.0, 1e-9);
    // The cut opens toward the camera: its diagonal (the sum of the face
    // normals) has a positive z, and a ray down the diagonal meets the core.
    const Vec3 diagonal = normalize(face_normals[0] + face_normals[1] + face_normals[2]);
    EXPECT_GT(diagonal.z, 0.5);
    const auto down = shoot(scene, diagonal * 5.0, {0, 0, 0});
    ASSERT_TRUE(down);
    EXPECT_EQ(down->object, Hit::Object::Diffuse);
    EXPECT_NEAR(down->t, 5.0 - 0.6, 1e-9);
    // The opposite side is whole shell.
    const auto back = shoot(scene, diagonal * -5.0, {0, 0, 0});
    ASSERT_TRUE(back);
    EXPECT_EQ(back->object, Hit::Object::Material);
    EXPECT_NEAR(back->t, 4.0, 1e-9);
}

TEST(PreviewScenes, PaneAndItsWall) {
    SceneOptions so;
    so.kind = SceneKind::Pane;
    const Scene scene(so, 1.0);
    const Vec3 eye{0, 0.3, 4.2};
    const auto centre = shoot(scene, eye, {0, 0, 0});
    ASSERT_TRUE(centre);
    EXPECT_EQ(centre->object, Hit::Object::Material);
    EXPECT_NEAR(centre->t, length(eye), 1e-9);
    EXPECT_NEAR(centre->u, 0.5, 1e-9);
    EXPECT_NEAR(centre->v, 0.5, 1e-9);
    EXPECT_NEAR(std::acos(centre->n.z) * 180 / kPi, 20.0, 1e-9) << "the pane is tilted 20 degrees";
    EXPECT_NEAR(centre->n.y, 0.0, 1e-12);
    // Beside the pane, the camera sees the checkered wall at z = -1.6.
    const auto wall = shoot(scene, eye, {2.0, 1.5, -1.6});
    ASSERT_TRUE(wall);
    EXPECT_EQ(wall->object, Hit::Object::Diffuse);
    EXPECT_NEAR(wall->p.z, -1.6, 1e-12);
    EXPECT_TRUE(wall->albedo == Spectrum(0.8) || wall->albedo == Spectrum(0.08));
    // A checker: squares of 0.3 alternate.
    const auto w1 = shoot(scene, eye, {2.05, 1.55, -1.6}), w2 = shoot(scene, eye, {2.35, 1.55, -1.6});
    ASSERT_TRUE(w1 && w2);
    EXPECT_NE(w1->albedo, w2->albedo);
    so.backdrop = false;
    EXPECT_FALSE(shoot(Scene(so, 1.0), eye, {2.0, 1.5, -1.6}));
}

TEST(PreviewScenes, NeutralFloorUnderTheBallAndCheckerUnderTheSphere) {
    for (SceneKind k : {SceneKind::Ball, SceneKind::Sphere}) {
        SceneOptions so;
        so.kind = k;
        const Scene scene(so, 1.0);
        const auto floor = shoot(scene, {0, 0.9, 4.6}, {0.3, -1.0, 2.5});
        ASSERT_TRUE(floor) << scene_name(k);
        EXPECT_EQ(floor->object, Hit::Object::Diffuse);
        EXPECT_NEAR(floor->p.y, -1.0, 1e-12);
        if (k == SceneKind::Ball) EXPECT_EQ(floor->albedo, Spectrum(0.3));
        else EXPECT_TRUE(floor->albedo == Spectrum(0.42) || floor->albedo == Spectrum(0.55));
        so.backdrop = false;
        EXPECT_FALSE(shoot(Scene(so, 1.0), {0, 0.9, 4.6}, {0.3, -1.0, 2.5})) << scene_name(k);
    }
}

TEST(PreviewScenes, BadOptionsAreRefused) {
    SceneOptions so;
    so.core_albedo = 1.5;
    EXPECT_THROW(Scene(so, 1.0), std::invalid_argument);
    so.core_albedo = std::nan("");
    EXPECT_THROW(Scene(so, 1.0), std::invalid_argument);
    for (const char* name : {"sphere", "float", "probe", "ball", "pane"}) {
        const auto k = preview::parse_scene(name);
        ASSERT_TRUE(k) << name;
        EXPECT_STREQ(preview::scene_name(*k), name);
    }
    EXPECT_FALSE(preview::parse_scene("shaderball"));
}

// ------------------------------------------------------------------ furnace

constexpr const char* kSmoothCoatOverWhite = R"({"layers": [
    {"type": "dielectric", "roughness": 0},
    {"type": "medium", "ior": 1.5, "thickness": 0.1},
    {"type": "diffuse", "reflectance": 1}]})";
constexpr const char* kWhiteTranslucentShell = R"({"layers": [
    {"type": "dielectric", "roughness": 0},
    {"type": "medium", "ior": 1.3, "thickness": 0.3, "sigma_t": 3, "albedo": 1, "g": 0.3},
    {"type": "dielectric", "roughness": 0}]})";  // smooth: single-scattering rough interfaces lose energy (issue 11)

// Nothing absorbs and the environment is 1 everywhere: every pixel is 1,
// through the object, its far side, the core (albedo 1 here) and the cut.
TEST(PreviewScenes, WhiteFurnaceInEverySceneWithoutABackdrop) {
    for (SceneKind k : {SceneKind::Float, SceneKind::Probe, SceneKind::Ball, SceneKind::Pane})
        for (const char* json : {kSmoothCoatOverWhite, kWhiteTranslucentShell}) {
            SCOPED_TRACE(preview::scene_name(k));
            auto s = small_settings(k, 32, 8);
            s.backdrop = false;
            s.core_albedo = 1;
            const auto r = preview::render(material_from(json), Environment::uniform(Spectrum(1.0)), s);
            EXPECT_GT(r.stats.object_samples, 32u * 32u) << "the object is in the frame";
            expect_blocks(r.image, nullptr, Spectrum(1.0), json == kSmoothCoatOverWhite ? "opaque coat" : "translucent shell");
        }
}

// ---------------------------------------------------------------- splitting

TEST(PreviewScenes, SplittingTheEntranceReflectionKeepsTheMean) {
    const Environment studio = Environment::studio(128), uniform = Environment::uniform(Spectrum(1.0));
    struct Case {
        const char* name;
        const char* json;
        SceneKind scene;
    } cases[] = {
        {"smooth plastic", R"({"layers": [{"type": "dielectric", "roughness": 0},
            {"type": "medium", "ior": 1.5, "thickness": 0.2, "sigma_t": 1, "albedo": [0.9, 0.4, 0.2]},
            {"type": "diffuse", "reflectance": 0.5}]})", SceneKind::Ball},
        {"two smooth coats", R"({"layers": [{"type": "dielectric", "roughness": 0},
            {"type": "medium", "ior": 1.5, "thickness": 0.3},
            {"type": "dielectric", "roughness": 0},
            {"type": "medium", "ior": 1.8, "thickness": 0.3, "sigma_t": 0.5, "albedo": 0.0},
            {"type": "diffuse", "reflectance": [0.2, 0.5, 0.8]}]})", SceneKind::Ball},
        {"smooth sheet", R"({"layers": [{"type": "dielectric", "roughness": 0},
            {"type": "medium", "ior": 1.4, "thickness": 0.2, "sigma_t": 2, "albedo": 0.95, "g": 0.7},
            {"type": "dielectric", "roughness": 0}]})", SceneKind::Pane},
        {"smooth gold", R"({"layers": [{"type": "conductor", "metal": "gold", "roughness": 0}]})", SceneKind::Ball},
        // Under a constant environment the pixels are nearly noise-free, so
        // a weight off by the entrance's 1 - F (F = 0.18 to 1 here) shows.
        {"high-index coat, uniform light", R"({"layers": [{"type": "dielectric", "roughness": 0},
            {"type": "medium", "ior": 2.5, "thickness": 0.1},
            {"type": "diffuse", "reflectance": [0.3, 0.6, 0.9]}]})", SceneKind::Probe},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const MaterialTemplate m = material_from(c.json);
        auto s = small_settings(c.scene, 32, c.scene == SceneKind::Probe ? 64 : 16, 11);
        const Environment& env = c.scene == SceneKind::Probe ? uniform : studio;
        const auto split = preview::render(m, env, s);
        s.split_delta = false;
        s.seed = 12;
        const auto flip = preview::render(m, env, s);
        expect_blocks(split.image, &flip.image, Spectrum(0.0), "split - coin flip");
    }
}

// Splitting exists to remove the coin flip's noise from the coat's
// reflection: on a smooth coat over black, the only randomness left at
// the camera vertex is the pixel position and the environment sample.
TEST(PreviewScenes, SplittingRemovesTheCoinFlipsNoise) {
    const MaterialTemplate m = material_from(R"({"layers": [{"type": "dielectric", "roughness": 0},
        {"type": "medium", "ior": 1.5, "thickness": 0.1}, {"type": "diffuse", "reflectance": 0}]})");
    auto s = small_settings(SceneKind::Probe, 32, 4);
    auto spread = [&](bool split) {
        s.split_delta = split;
        const auto r = preview::render(m, Environment::studio(128), s);
        Accumulator acc;
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x)
                if (r.coverage[std::size_t(y) * 32 + std::size_t(x)] == 1) {
                    const Spectrum a = pixel(r.image, x, y), b = pixel(r.image, std::min(x + 1, 31), y);
                    acc.add((a - b) * (a - b));
                }
        return acc.mean()[0];
    };
    EXPECT_LT(spread(true), 0.5 * spread(false)) << "neighbouring pixels differ less with splitting";
}

// ------------------------------------------------------------------ meshes

// A UV sphere of `rings` x 2 rings, counter-clockwise seen from outside, with
// its exact normals at the vertices.
std::shared_ptr<const preview::TriangleMesh> uv_sphere(int rings) {
    std::vector<Vec3> p;
    std::vector<std::array<int, 3>> tris;
    const int segs = 2 * rings;
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j <= segs; ++j) {
            const double theta = kPi * i / rings, phi = kTwoPi * j / segs;
            p.push_back({std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)});
        }
    auto at = [&](int i, int j) { return i * (segs + 1) + j; };
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segs; ++j) {
            // Seen from outside with +y up, phi runs clockwise: (i, j), (i, j+1), (i+1, j) turns counter-clockwise.
            if (i > 0) tris.push_back({at(i, j), at(i, j + 1), at(i + 1, j)});
            if (i < rings - 1) tris.push_back({at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)});
        }
    std::vector<Vec3> normals = p;
    return std::make_shared<const preview::TriangleMesh>(
        preview::TriangleMesh::from_triangles(std::move(p), std::move(tris), std::move(normals)));
}

// The mesh path (Embree, interpolated normals, its own frames) against the
// analytic sphere: over the pixels that both fully cover, the images agree
// within noise. The 96-ring tessellation moves the surface by under 6e-4 and
// its interpolated normals are the exact ones at the vertices, both far
// below the noise of these renders.
TEST(PreviewScenes, TessellatedSphereRendersAsTheAnalyticSphere) {
    const auto mesh = uv_sphere(96);
    const MaterialTemplate m = material_from(R"({"layers": [{"type": "dielectric", "roughness": 0.2},
        {"type": "medium", "ior": 1.5, "thickness": 0.3, "sigma_t": 1, "albedo": [0.9, 0.5, 0.3], "g": 0.3},
        {"type": "diffuse", "reflectance": 0.5}]})");
    const Environment studio = Environment::studio(128);
    for (SceneKind k : {SceneKind::Probe, SceneKind::Float}) {
        SCOPED_TRACE(preview::scene_name(k));
        auto s = small_settings(k, 32, 16, 31);
        const auto sphere = preview::render(m, studio, s);
        s.mesh = mesh;
        s.seed = 32;
        const auto tess = preview::render(m, studio, s);
        Accumulator diff;
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) {
                const std::size_t i = std::size_t(y) * 32 + std::size_t(x);
                if (sphere.coverage[i] == 1 && tess.coverage[i] == 1) diff.add(pixel(sphere.image, x, y) - pixel(tess.image, x, y));
            }
        ASSERT_GT(diff.count(), 300u);
        EXPECT_TRUE(agree(diff.measured(), Measured(Spectrum(0.0)))) << "sphere - tessellated sphere";
    }
    // And in the white furnace, alone.
    auto s = small_settings(SceneKind::Probe, 32, 8);
    s.mesh = mesh;
    const auto r = preview::render(material_from(kSmoothCoatOverWhite), Environment::uniform(Spectrum(1.0)), s);
    expect_blocks(r.image, nullptr, Spectrum(1.0), "mesh furnace");
    // The floor goes under the mesh's lowest point (here the sphere's, -1).
    SceneOptions so;
    so.kind = SceneKind::Ball;
    so.mesh = mesh;
    const auto floor = shoot(Scene(so, 1.0), {0, 0.9, 4.6}, {0.3, -1.0, 2.5});
    ASSERT_TRUE(floor);
    EXPECT_EQ(floor->object, Hit::Object::Diffuse);
    EXPECT_NEAR(floor->p.y, -1.0, 1e-6);
    so.kind = SceneKind::Pane;
    EXPECT_THROW(Scene(so, 1.0), std::invalid_argument) << "a mesh does not replace the pane";
}

// ------------------------------------------------------------ adaptive

TEST(PreviewScenes, AdaptiveSamplingKeepsTheMeanAndSpendsWhereTheNoiseIs) {
    const MaterialTemplate m = material_from(R"({"layers": [{"type": "dielectric", "roughness": 0.15},
        {"type": "medium", "ior": 1.5, "thickness": 0.3, "sigma_t": 1, "albedo": [0.9, 0.5, 0.3], "g": 0.3},
        {"type": "diffuse", "reflectance": 0.5}]})");
    const Environment studio = Environment::studio(128);
    auto s = small_settings(SceneKind::Ball, 32, 64, 21);
    s.noise = 0.05;
    s.pilot_spp = 8;
    const auto adaptive = preview::render(m, studio, s);
    EXPECT_GT(adaptive.stats.mean_spp, 1.0);
    EXPECT_LT(adaptive.stats.mean_spp, 64.0);
    EXPECT_EQ(adaptive.stats.pilot_samples, 8u * 32u * 32u);
    // The counts follow the noise: the sky above the ball (the studio's
    // smooth gradient) needs far fewer samples than the ball's centre.
    const auto count = [&](int x, int y) { return adaptive.samples[std::size_t(y) * 32 + std::size_t(x)]; };
    EXPECT_LT(count(2, 1), count(16, 16));
    // The same seed gives the same image.
    const auto again = preview::render(m, studio, s);
    EXPECT_EQ(std::memcmp(adaptive.image.rgb.data(), again.image.rgb.data(), adaptive.image.rgb.size() * sizeof(float)), 0);

    s.noise = 0;
    s.spp = 16;
    s.seed = 22;
    const auto fixed = preview::render(m, studio, s);
    expect_blocks(adaptive.image, &fixed.image, Spectrum(0.0), "adaptive - fixed");
}

TEST(PreviewScenes, AdaptiveSettingsAreChecked) {
    auto s = small_settings(SceneKind::Probe, 8, 4);
    s.noise = -1;
    EXPECT_THROW(preview::render(material_from(kSmoothCoatOverWhite), Environment::uniform(Spectrum(1.0)), s),
                 std::invalid_argument);
    s.noise = 0.01;
    s.pilot_spp = 1;
    EXPECT_THROW(preview::render(material_from(kSmoothCoatOverWhite), Environment::uniform(Spectrum(1.0)), s),
                 std::invalid_argument);
}

}  // namespace
}  // namespace strata::test
