// Triangle meshes (src/preview/mesh.cpp) against the analytic unit sphere and
// hand-computed OBJ cases. Every expected value comes from the sphere's
// geometry or from the test's own construction of the mesh, never from the
// code under test.
#include "strata/preview/mesh.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "strata/constants.h"
#include "strata/frame.h"
#include "strata/rng.h"

namespace strata::preview {
namespace {

namespace fs = std::filesystem;
constexpr double kInf = std::numeric_limits<double>::infinity();

double angle_between(const Vec3& a, const Vec3& b) {
    return std::atan2(length(cross(a, b)), dot(a, b));
}

// A UV sphere: rings along theta (from +y), segments along phi, single pole
// vertices' duplicates kept on the grid but no zero-area pole triangles.
// Triangles wind counter-clockwise seen from outside. uv = (phi / 2pi, theta / pi).
struct UvSphere {
    int rings = 0, segments = 0;
    std::vector<Vec3> positions, normals;
    std::vector<std::array<double, 2>> uvs;
    std::vector<std::array<int, 3>> tris;
    double sagitta = 0;   // 1 - min |x| over the surface: every triangle's points are >= 1 - sagitta from the centre
    double face_cap = 0;  // largest angle between a face's plane normal and its vertices (the face normal error)
};

UvSphere make_uv_sphere(int rings, int segments, double radius = 1, Vec3 centre = {}) {
    UvSphere s;
    s.rings = rings;
    s.segments = segments;
    std::vector<Vec3> unit;
    for (int j = 0; j <= rings; ++j)
        for (int i = 0; i <= segments; ++i) {
            const double theta = kPi * j / rings, phi = kTwoPi * i / segments;
            const Vec3 n{std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi)};
            unit.push_back(n);
            s.positions.push_back(centre + n * radius);
            s.normals.push_back(n);
            s.uvs.push_back({double(i) / segments, double(j) / rings});
        }
    auto at = [&](int j, int i) { return j * (segments + 1) + i; };
    for (int j = 0; j < rings; ++j)
        for (int i = 0; i < segments; ++i) {
            // a -> b runs south (increasing theta), b -> c east: (a, b, c) is
            // counter-clockwise seen from outside (d theta x d phi is outward).
            const int a = at(j, i), b = at(j + 1, i), c = at(j + 1, i + 1), d = at(j, i + 1);
            if (j != rings - 1) s.tris.push_back({a, b, c});
            if (j != 0) s.tris.push_back({a, c, d});
        }
    // Rigorous bounds from the construction: the three vertices lie in the
    // cap around their normalised centroid, so the flat triangle lies above
    // that cap's base plane.
    for (const auto& t : s.tris) {
        const Vec3 &a = unit[t[0]], &b = unit[t[1]], &c = unit[t[2]];
        const Vec3 m = normalize(a + b + c);
        const double cap = std::max({angle_between(m, a), angle_between(m, b), angle_between(m, c)});
        s.sagitta = std::max(s.sagitta, 1 - std::cos(cap));
        const Vec3 fn = normalize(cross(b - a, c - a));
        s.face_cap = std::max(s.face_cap, angle_between(fn, a));
    }
    return s;
}

struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() / ("strata-mesh-test-" + std::to_string(::getpid()));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string write(const std::string& name, const std::string& text) const {
        const std::string p = (path / name).string();
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }
};

std::string sphere_obj(const UvSphere& s, bool normals, bool uvs) {
    std::string out = "# UV sphere\nmtllib none.mtl\no sphere\nusemtl shiny\n";
    char line[160];
    for (const Vec3& p : s.positions) {
        std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p.x, p.y, p.z);
        out += line;
    }
    if (normals)
        for (const Vec3& n : s.normals) {
            std::snprintf(line, sizeof line, "vn %.17g %.17g %.17g\n", n.x, n.y, n.z);
            out += line;
        }
    if (uvs)
        for (const auto& uv : s.uvs) {
            std::snprintf(line, sizeof line, "vt %.17g %.17g\n", uv[0], uv[1]);
            out += line;
        }
    for (const auto& t : s.tris) {
        out += "f";
        for (int k : t) {
            const int i = k + 1;
            if (normals && uvs) std::snprintf(line, sizeof line, " %d/%d/%d", i, i, i);
            else if (normals) std::snprintf(line, sizeof line, " %d//%d", i, i);
            else if (uvs) std::snprintf(line, sizeof line, " %d/%d", i, i);
            else std::snprintf(line, sizeof line, " %d", i);
            out += line;
        }
        out += "\n";
    }
    return out;
}

// A ray aimed past the unit sphere: direction uniform on the sphere, offset
// (impact parameter) uniform over a disk of radius 1.25 around the centre.
struct TestRay {
    Vec3 o, d;
    double impact = 0;
};

std::vector<TestRay> outside_rays(int n, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<TestRay> rays;
    for (int k = 0; k < n; ++k) {
        const double z = 1 - 2 * rng(), phi = kTwoPi * rng();
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        const Vec3 d{r * std::cos(phi), r * std::sin(phi), z};
        const Frame f = Frame::from_normal(d);
        const double b = 1.25 * std::sqrt(rng()), a = kTwoPi * rng();
        const Vec3 offset = f.s * (b * std::cos(a)) + f.t * (b * std::sin(a));
        rays.push_back({offset - d * 3.0, d, b});
    }
    return rays;
}

// First t where the ray enters the sphere of radius R about the origin.
std::optional<double> sphere_entry(const Vec3& o, const Vec3& d, double R) {
    const double b = dot(o, d), c = dot(o, o) - R * R, disc = b * b - c;
    if (disc < 0) return std::nullopt;
    return -b - std::sqrt(disc);
}

struct SphereStats {
    int hits = 0, misses = 0, band = 0;
    double max_t_error = 0, max_ns_angle = 0;
};

// Compares a mesh built from `s` (after normalisation: the unit sphere) with
// the analytic sphere. The mesh's surface lies between radius 1 - sagitta and
// 1 (plus float rounding of the vertices), which brackets hit/miss and t.
SphereStats check_against_sphere(const TriangleMesh& mesh, const UvSphere& s, bool has_normals, bool has_uvs) {
    constexpr double kFloat = 2e-6;  // vertices are stored in float
    const double inner = 1 - s.sagitta - kFloat, outer = 1 + kFloat;
    SphereStats st;
    for (const TestRay& r : outside_rays(4000, 11)) {
        const auto hit = mesh.intersect(r.o, r.d, 0, kInf);
        EXPECT_EQ(mesh.occluded(r.o, r.d, 0, kInf), hit.has_value());
        if (r.impact > outer) {
            EXPECT_FALSE(hit) << "impact " << r.impact << " passes outside the circumscribed sphere";
            ++st.misses;
            continue;
        }
        if (r.impact >= inner) {  // the tessellation band at the silhouette: either answer
            ++st.band;
            continue;
        }
        ++st.hits;
        if (!hit) {
            ADD_FAILURE() << "impact " << r.impact << " is inside the inscribed sphere but missed";
            continue;
        }
        const double t_outer = *sphere_entry(r.o, r.d, outer), t_inner = *sphere_entry(r.o, r.d, inner);
        EXPECT_GE(hit->t, t_outer);
        EXPECT_LE(hit->t, t_inner);
        const double t_sphere = *sphere_entry(r.o, r.d, 1.0);
        st.max_t_error = std::max(st.max_t_error, std::abs(hit->t - t_sphere));
        EXPECT_NEAR(length(hit->p - (r.o + r.d * hit->t)), 0, 1e-12);
        EXPECT_GE(length(hit->p), inner);
        EXPECT_LE(length(hit->p), outer);
        // Counter-clockwise seen from outside: ng points out, against the ray.
        const Vec3 radial = normalize(hit->p);
        EXPECT_NEAR(length(hit->ng), 1, 1e-12);
        EXPECT_LT(dot(hit->ng, r.d), 0);
        EXPECT_GE(dot(hit->ng, radial), std::cos(s.face_cap) - 1e-6);
        EXPECT_NEAR(length(hit->ns), 1, 1e-12);
        EXPECT_GE(dot(hit->ns, hit->ng), 0);
        const Vec3 analytic_n = r.o + r.d * t_sphere;  // unit: on the unit sphere
        if (has_normals) {
            // Vertex normals equal the unit vertex positions, so the
            // interpolated normal is exactly the hit point's radial direction.
            EXPECT_LT(angle_between(hit->ns, radial), 1e-5);
            // And the radial directions of two points on one ray, both at
            // least `inner` from the centre, differ by at most
            // (pi/2) |p - q| / inner.
            const double bound = kPi / 2 * std::abs(hit->t - t_sphere) / inner + 1e-5;
            EXPECT_LT(angle_between(hit->ns, analytic_n), bound);
            st.max_ns_angle = std::max(st.max_ns_angle, angle_between(hit->ns, analytic_n));
        } else {
            EXPECT_NEAR(length(hit->ns - hit->ng), 0, 1e-12);
            st.max_ns_angle = std::max(st.max_ns_angle, angle_between(hit->ns, analytic_n));
        }
        EXPECT_NEAR(length(hit->dpdu), 1, 1e-12);
        EXPECT_NEAR(dot(hit->dpdu, hit->ns), 0, 1e-12);
        EXPECT_EQ(hit->has_uv, has_uvs);
        if (has_uvs) {
            // u follows phi (east), v follows theta; piecewise linear within a cell.
            double phi = std::atan2(radial.x, radial.z);
            if (phi < 0) phi += kTwoPi;
            const double theta = std::acos(std::clamp(radial.y, -1.0, 1.0));
            double du = std::abs(hit->u - phi / kTwoPi);
            du = std::min(du, 1 - du);  // the seam: u = 0 and u = 1 are the same meridian
            if (std::abs(radial.y) < 0.95) EXPECT_LT(du, 1.0 / s.segments);
            EXPECT_LT(std::abs(hit->v - theta / kPi), 1.0 / s.rings);
            const Vec3 east{std::cos(phi), 0, -std::sin(phi)};
            if (std::abs(radial.y) < 0.9) EXPECT_GT(dot(hit->dpdu, east), 0.99);
        } else {
            EXPECT_EQ(hit->u, 0);
            EXPECT_EQ(hit->v, 0);
        }
        // Beyond the entry hit the same ray leaves through the back.
        const auto exit = mesh.intersect(r.o, r.d, hit->t + 1e-6, kInf);
        EXPECT_TRUE(exit.has_value());
        if (exit) {
            EXPECT_GT(dot(exit->ng, r.d), 0);
            EXPECT_GE(dot(exit->ns, exit->ng), 0);
        }
        EXPECT_FALSE(mesh.occluded(r.o, r.d, 0, hit->t - 1e-6));
        EXPECT_TRUE(mesh.occluded(r.o, r.d, 0, hit->t + 1e-6));
        EXPECT_FALSE(mesh.intersect(r.o, r.d, 0, hit->t - 1e-6));
    }
    // The sample is large enough that all three kinds occur.
    EXPECT_GT(st.hits, 2000);
    EXPECT_GT(st.misses, 200);
    EXPECT_GT(st.band, 0);
    return st;
}

void print_stats(const char* what, const UvSphere& s, const SphereStats& st) {
    std::printf("%s: %d hits, %d misses, %d in the band; sagitta bound %.3g (edge chord 1 - cos(pi/segments) = %.3g); "
                "max |t - t_sphere| %.3g, max shading-normal angle %.3g rad\n",
                what, st.hits, st.misses, st.band, s.sagitta, 1 - std::cos(kPi / s.segments), st.max_t_error,
                st.max_ns_angle);
}

TEST(MeshSphere, FromTrianglesMatchesAnalyticSphere) {
    const UvSphere s = make_uv_sphere(64, 128);
    // With 64 rings and 128 segments each triangle spans pi/64 both ways.
    EXPECT_LT(s.sagitta, 1e-3);
    for (bool normals : {false, true}) {
        const TriangleMesh mesh = TriangleMesh::from_triangles(s.positions, s.tris, normals ? s.normals : std::vector<Vec3>{});
        EXPECT_EQ(mesh.triangle_count(), s.tris.size());
        EXPECT_EQ(mesh.triangle_count(), std::size_t(2 * 64 * 128 - 2 * 128));
        const SphereStats st = check_against_sphere(mesh, s, normals, false);
        print_stats(normals ? "from_triangles, vertex normals" : "from_triangles, flat", s, st);
        if (normals) EXPECT_LT(st.max_ns_angle, 0.02);
    }
}

TEST(MeshSphere, ObjMatchesAnalyticSphere) {
    const UvSphere s = make_uv_sphere(64, 128);
    TempDir dir;
    for (bool normals : {false, true})
        for (bool uvs : {false, true}) {
            const std::string path = dir.write("sphere.obj", sphere_obj(s, normals, uvs));
            const TriangleMesh mesh = TriangleMesh::load_obj(path);
            EXPECT_EQ(mesh.triangle_count(), s.tris.size());
            const SphereStats st = check_against_sphere(mesh, s, normals, uvs);
            if (normals && uvs) print_stats("load_obj, normals and uvs", s, st);
        }
}

TEST(MeshSphere, RaysFromInsideHitTheBackFaces) {
    const UvSphere s = make_uv_sphere(32, 64);
    const TriangleMesh mesh = TriangleMesh::from_triangles(s.positions, s.tris, s.normals);
    Rng rng(5);
    for (int k = 0; k < 500; ++k) {
        const double z = 1 - 2 * rng(), phi = kTwoPi * rng(), r = std::sqrt(std::max(0.0, 1 - z * z));
        const Vec3 d{r * std::cos(phi), r * std::sin(phi), z};
        const auto hit = mesh.intersect({0, 0, 0}, d, 0, kInf);
        ASSERT_TRUE(hit);
        EXPECT_GE(hit->t, 1 - s.sagitta - 2e-6);
        EXPECT_LE(hit->t, 1 + 2e-6);
        EXPECT_GT(dot(hit->ng, d), 0);  // seen from inside, the front faces away
        EXPECT_GT(dot(hit->ns, hit->ng), 0);
    }
}

TEST(MeshSphere, OffsetRaysLeavingTheSurfaceNeverHitItAgain) {
    // The renderer's spawn rule (origin 1e-6 along the normal, t > 1e-9): on
    // a convex mesh a ray leaving a face's outer side cannot meet it again.
    const UvSphere s = make_uv_sphere(64, 128);
    const TriangleMesh mesh = TriangleMesh::from_triangles(s.positions, s.tris, s.normals);
    Rng rng(17);
    int spawned = 0;
    for (const TestRay& r : outside_rays(1500, 13)) {
        const auto hit = mesh.intersect(r.o, r.d, 0, kInf);
        if (!hit) continue;
        const Frame f = Frame::from_normal(hit->ng);
        for (int k = 0; k < 8; ++k) {
            // Cosine-ish spread including near-grazing directions.
            const double cos_t = k == 0 ? 1e-3 : rng(), phi = kTwoPi * rng();
            const double sin_t = std::sqrt(1 - cos_t * cos_t);
            const Vec3 d = f.to_world({sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t});
            EXPECT_FALSE(mesh.intersect(hit->p + hit->ng * 1e-6, d, 1e-9, kInf));
            EXPECT_FALSE(mesh.occluded(hit->p + hit->ng * 1e-6, d, 1e-9, kInf));
            ++spawned;
        }
    }
    EXPECT_GT(spawned, 5000);
}

TEST(MeshNormalisation, OffsetScaledSphereBecomesTheUnitSphere) {
    // Radius 3 about (5, -2, 1): the bounding box centre is (5, -2, 1) (the grid
    // has vertices at +-x, +-y, +-z) and the bounding radius 3.
    const UvSphere s = make_uv_sphere(64, 128, 3.0, {5, -2, 1});
    TempDir dir;
    const TriangleMesh from_obj = TriangleMesh::load_obj(dir.write("big.obj", sphere_obj(s, true, false)));
    const TriangleMesh from_memory = TriangleMesh::from_triangles(s.positions, s.tris, s.normals);
    for (const TriangleMesh* mesh : {&from_obj, &from_memory}) {
        check_against_sphere(*mesh, s, true, false);
        // Along the axes the vertices are exactly on the sphere: t = 3 - 1.
        for (const Vec3 d : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}, Vec3{0, 0, 1}}) {
            const auto hit = mesh->intersect(-d * 3.0, d, 0, kInf);
            ASSERT_TRUE(hit);
            EXPECT_NEAR(hit->t, 2.0, 1e-6);
        }
    }
}

TEST(MeshObj, QuadIsTriangulatedAndTexcoordsInterpolate) {
    TempDir dir;
    // The unit square in z = 0 (counter-clockwise seen from +z) with
    // texcoords u = 2x, v = 1 - y; a material library that does not exist.
    const std::string path = dir.write("quad.obj",
                                       "mtllib missing.mtl\nusemtl red\n"
                                       "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                       "vt 0 1\nvt 2 1\nvt 2 0\nvt 0 0\n"
                                       "f 1/1 2/2 3/3 4/4\n");
    const TriangleMesh mesh = TriangleMesh::load_obj(path);
    EXPECT_EQ(mesh.triangle_count(), 2u);
    // Normalised: centre (0.5, 0.5, 0), bounding radius sqrt(1/2).
    const double r = std::sqrt(0.5);
    auto to_mesh = [&](double x, double y) { return Vec3{(x - 0.5) / r, (y - 0.5) / r, 0}; };
    for (const auto& [x, y] : {std::pair{0.25, 0.75}, std::pair{0.8, 0.1}}) {
        const auto hit = mesh.intersect(to_mesh(x, y) + Vec3{0, 0, 5}, {0, 0, -1}, 0, kInf);
        ASSERT_TRUE(hit);
        EXPECT_NEAR(hit->t, 5, 1e-12);
        EXPECT_NEAR(hit->p.x, to_mesh(x, y).x, 1e-6);
        EXPECT_NEAR(hit->p.y, to_mesh(x, y).y, 1e-6);
        EXPECT_TRUE(hit->has_uv);
        EXPECT_NEAR(hit->u, 2 * x, 1e-6);
        EXPECT_NEAR(hit->v, 1 - y, 1e-6);
        EXPECT_NEAR(hit->ng.z, 1, 1e-12);
        EXPECT_NEAR(hit->ns.z, 1, 1e-12);
        EXPECT_NEAR(hit->dpdu.x, 1, 1e-6);  // u grows with x
    }
    EXPECT_FALSE(mesh.intersect(to_mesh(1.05, 0.5) + Vec3{0, 0, 5}, {0, 0, -1}, 0, kInf));
    // Oblique rays: t is solved in double, so the point lands on z = 0 to
    // double rounding (a float t would leave it ~1e-8 off the plane).
    for (const Vec3 d : {normalize(Vec3{0.1, 0.2, -1}), normalize(Vec3{-0.31, 0.17, -0.7}), normalize(Vec3{0.05, -0.4, -0.3})}) {
        const Vec3 o = to_mesh(0.5, 0.5) + Vec3{0, 0, 0.37} - d * (0.13 / std::abs(d.z));
        const auto hit = mesh.intersect(o, d, 0, kInf);
        ASSERT_TRUE(hit);
        EXPECT_NEAR(hit->t, o.z / -d.z, 1e-14);
        EXPECT_NEAR(hit->p.z, 0, 1e-15);
    }
    // From below, the geometric normal still faces +z and ns stays on its side.
    const auto below = mesh.intersect(to_mesh(0.5, 0.5) - Vec3{0, 0, 2}, {0, 0, 1}, 0, kInf);
    ASSERT_TRUE(below);
    EXPECT_NEAR(below->t, 2, 1e-12);
    EXPECT_NEAR(below->ng.z, 1, 1e-12);
}

TEST(MeshObj, PolygonsAndGroupsAreTriangulated) {
    TempDir dir;
    // A regular hexagon of radius 1 about the origin (already normalised:
    // bounding box centre 0, bounding radius 1), then a second object.
    std::string text = "o hexagon\n";
    for (int k = 0; k < 6; ++k)
        text += "v " + std::to_string(std::cos(kPi / 3 * k)) + " " + std::to_string(std::sin(kPi / 3 * k)) + " 0\n";
    // Two small triangles at z = +-0.5 keep the centre and the radius.
    text += "f 1 2 3 4 5 6\no above\nv 0 0 0.5\nv 0.1 0 0.5\nv 0 0.1 0.5\nf 7 8 9\n"
            "o below\nv 0 0 -0.5\nv 0 0.1 -0.5\nv 0.1 0 -0.5\nf -3 -2 -1\n";
    const TriangleMesh mesh = TriangleMesh::load_obj(dir.write("hexagon.obj", text));
    EXPECT_EQ(mesh.triangle_count(), 4u + 2u);
    Rng rng(3);
    for (int k = 0; k < 200; ++k) {
        const double a = kTwoPi * rng();
        // Inside the inscribed circle (sqrt(3)/2): hit; outside the circumcircle: miss.
        const Vec3 in{0.85 * std::cos(a), 0.85 * std::sin(a), 0}, out{1.01 * std::cos(a), 1.01 * std::sin(a), 0};
        const auto hit = mesh.intersect(in + Vec3{0, 0, -3}, {0, 0, 1}, 0, kInf);
        ASSERT_TRUE(hit);
        EXPECT_NEAR(hit->t, 3, 1e-6);
        EXPECT_GT(hit->ng.z, 0.999);
        EXPECT_FALSE(hit->has_uv);
        EXPECT_FALSE(mesh.intersect(out + Vec3{0, 0, -3}, {0, 0, 1}, 0, kInf));
    }
    // The small triangle above the hexagon's centre.
    const auto first = mesh.intersect({0.02, 0.02, 3}, {0, 0, -1}, 0, kInf);
    ASSERT_TRUE(first);
    EXPECT_NEAR(first->t, 2.5, 1e-6);
}

TEST(MeshObj, NegativeIndicesAreRelative) {
    TempDir dir;
    // Each face refers to the three vertices just before it; the second
    // triangle lies at x > 0, the first at x < 0 (both in z = 0).
    const TriangleMesh mesh = TriangleMesh::load_obj(dir.write("relative.obj",
                                                               "v -1 -1 0\nv -0.1 -1 0\nv -1 1 0\nf -3 -2 -1\n"
                                                               "v 0.1 -1 0\nv 1 -1 0\nv 1 1 0\nf -3 -2 -1\n"));
    EXPECT_EQ(mesh.triangle_count(), 2u);
    // Bounding box [-1, 1] x [-1, 1]: centre 0, radius sqrt(2).
    const double s = 1 / std::sqrt(2.0);
    EXPECT_TRUE(mesh.intersect({-0.8 * s, -0.8 * s, 1}, {0, 0, -1}, 0, kInf));
    EXPECT_TRUE(mesh.intersect({0.8 * s, -0.8 * s, 1}, {0, 0, -1}, 0, kInf));
    EXPECT_FALSE(mesh.intersect({0, 0.5 * s, 1}, {0, 0, -1}, 0, kInf));
    EXPECT_FALSE(mesh.intersect({-0.5 * s, 0.9 * s, 1}, {0, 0, -1}, 0, kInf));
}

// Runs f, expecting std::runtime_error whose message contains every piece.
template <class F>
void expect_error(F&& f, const std::vector<std::string>& pieces) {
    try {
        f();
        ADD_FAILURE() << "no exception; expected one mentioning " << pieces.front();
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        for (const auto& piece : pieces) EXPECT_NE(msg.find(piece), std::string::npos) << "'" << msg << "' lacks '" << piece << "'";
    }
}

TEST(MeshErrors, EachProblemIsNamedWithTheFile) {
    TempDir dir;
    const std::string missing = (dir.path / "nope.obj").string();
    expect_error([&] { TriangleMesh::load_obj(missing); }, {missing, "cannot open"});
    expect_error([&] { TriangleMesh::load_obj(dir.path.string()); }, {dir.path.string(), "folder"});
    static const char junk[] = "\x7f" "ELF\x01\x02\xff\xfe binary junk\n\x00\x01";
    const std::string garbage = dir.write("garbage.obj", std::string(junk, sizeof junk - 1));
    expect_error([&] { TriangleMesh::load_obj(garbage); }, {garbage, "no triangles"});
    const std::string zero_index = dir.write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    expect_error([&] { TriangleMesh::load_obj(zero_index); }, {zero_index, "tinyobjloader", "line 4"});
    const std::string no_faces = dir.write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n");
    expect_error([&] { TriangleMesh::load_obj(no_faces); }, {no_faces, "no triangles"});
    // tinyobjloader reads "nan" as 0, but an overflowing number as infinity.
    const std::string infinite = dir.write("inf.obj", "v 0 0 0\nv 1e400 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_error([&] { TriangleMesh::load_obj(infinite); }, {infinite, "vertex 2", "not finite"});
    const std::string one_point = dir.write("point.obj", "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3\n");
    expect_error([&] { TriangleMesh::load_obj(one_point); }, {one_point, "degenerate"});
    const std::string out_of_range = dir.write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    expect_error([&] { TriangleMesh::load_obj(out_of_range); }, {out_of_range, "vertex index", "out of range"});
    const std::string relative_out = dir.write("relrange.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -5 -2 -1\n");
    expect_error([&] { TriangleMesh::load_obj(relative_out); }, {relative_out, "vertex index", "out of range"});
    const std::string normal_out = dir.write("nrange.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n");
    expect_error([&] { TriangleMesh::load_obj(normal_out); }, {normal_out, "normal index", "out of range"});
}

TEST(MeshErrors, FromTrianglesChecksTheSame) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<Vec3> tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    expect_error([&] { TriangleMesh::from_triangles(tri, {}); }, {"no triangles"});
    expect_error([&] { TriangleMesh::from_triangles({{0, 0, 0}, {nan, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}); },
                 {"vertex 2", "not finite"});
    expect_error([&] { TriangleMesh::from_triangles({{2, 2, 2}, {2, 2, 2}, {2, 2, 2}}, {{0, 1, 2}}); }, {"degenerate"});
    expect_error([&] { TriangleMesh::from_triangles(tri, {{0, 1, 3}}); }, {"triangle 1", "index 3", "out of range"});
    expect_error([&] { TriangleMesh::from_triangles(tri, {{0, -1, 2}}); }, {"index -1", "out of range"});
    expect_error([&] { TriangleMesh::from_triangles(tri, {{0, 1, 2}}, {{0, 0, 1}}); }, {"1 normals for 3 vertices"});
    expect_error([&] { TriangleMesh::from_triangles(tri, {{0, 1, 2}}, {}, {{0, 0}}); }, {"1 texcoords for 3 vertices"});
}

TEST(MeshQueries, ConcurrentQueriesGiveTheSameAnswers) {
    const UvSphere s = make_uv_sphere(48, 96);
    const TriangleMesh mesh = TriangleMesh::from_triangles(s.positions, s.tris, s.normals, s.uvs);
    const std::vector<TestRay> rays = outside_rays(3000, 21);
    struct Answer {
        bool hit = false, occluded = false;
        double t = 0, u = 0;
        Vec3 ns;
    };
    auto answer_all = [&](std::vector<Answer>& out) {
        out.resize(rays.size());
        for (std::size_t k = 0; k < rays.size(); ++k) {
            const auto h = mesh.intersect(rays[k].o, rays[k].d, 0, kInf);
            out[k] = {h.has_value(), mesh.occluded(rays[k].o, rays[k].d, 0, kInf), h ? h->t : 0, h ? h->u : 0,
                      h ? h->ns : Vec3{}};
        }
    };
    std::vector<Answer> serial;
    answer_all(serial);
    std::vector<std::vector<Answer>> parallel(4);
    {
        std::vector<std::thread> threads;
        for (auto& p : parallel) threads.emplace_back([&] { answer_all(p); });
        for (auto& t : threads) t.join();
    }
    int hits = 0;
    for (std::size_t k = 0; k < rays.size(); ++k) {
        hits += serial[k].hit;
        EXPECT_EQ(serial[k].hit, serial[k].occluded);
        for (const auto& p : parallel) {
            EXPECT_EQ(p[k].hit, serial[k].hit);
            EXPECT_EQ(p[k].occluded, serial[k].occluded);
            EXPECT_EQ(p[k].t, serial[k].t);
            EXPECT_EQ(p[k].u, serial[k].u);
            EXPECT_EQ(p[k].ns, serial[k].ns);
        }
    }
    EXPECT_GT(hits, 1000);
}

TEST(MeshQueries, MovedMeshStillAnswers) {
    const UvSphere s = make_uv_sphere(16, 32);
    TriangleMesh a = TriangleMesh::from_triangles(s.positions, s.tris);
    TriangleMesh b = std::move(a);
    const auto hit = b.intersect({0, 0, 3}, {0, 0, -1}, 0, kInf);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->t, 2, 1e-6);  // (0, 0, 1) is a vertex
    EXPECT_FALSE(b.intersect({0, 0, 3}, {0, 0, -1}, 0, 1.5));
    // Past the front vertex, the ray leaves through (0, 0, -1) at t = 4.
    EXPECT_TRUE(b.occluded({0, 0, 3}, {0, 0, -1}, 2.5, kInf));
    const auto back = b.intersect({0, 0, 3}, {0, 0, -1}, 2.5, kInf);
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->t, 4, 1e-6);
}

}  // namespace
}  // namespace strata::preview
