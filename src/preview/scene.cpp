#include "strata/preview/scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "strata/constants.h"
#include "strata/preview/mesh.h"

namespace strata::preview {

namespace {
constexpr double kFloorY = -1.0;         // every object rests on it (bounding sphere of radius 1)
constexpr double kEps = 1e-9;
constexpr double kCoreRadius = 0.6;
constexpr double kNeutralFloor = 0.3;    // a plain mid-dark grey: the object, not the floor, holds the eye
constexpr double kPaneHalf = 0.9;
constexpr double kPaneTilt = 20.0 * kPi / 180.0;
constexpr double kWallZ = -1.6;
constexpr double kWallHalfW = 5.0, kWallBottom = -4.0, kWallTop = 5.0;
constexpr double kWallSquare = 0.3;      // checker period of the pane's wall, in scene units

struct Basis {
    Vec3 a[3];
};

// The shader ball's cut: the octant {p . e_k > 0 for k = 1..3} of a basis
// turned so that the octant's diagonal points up, right and toward the
// camera, which then looks into the cut and sees all three faces.
Basis cut_basis() {
    const Vec3 from = normalize(Vec3{1, 1, 1}), to = normalize(Vec3{0.3, 0.45, 1.0});
    const Vec3 axis = cross(from, to);
    const double s = length(axis), c = dot(from, to);
    const Vec3 k = axis / s;
    auto rotate = [&](const Vec3& v) {  // Rodrigues' rotation of v about k by the angle from `from` to `to`
        return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
    };
    return {{rotate({1, 0, 0}), rotate({0, 1, 0}), rotate({0, 0, 1})}};
}
const Basis& cut() {
    static const Basis b = cut_basis();
    return b;
}
bool in_cut(const Vec3& p) {
    const Basis& b = cut();
    return dot(p, b.a[0]) > 0 && dot(p, b.a[1]) > 0 && dot(p, b.a[2]) > 0;
}

// Both roots of |o + t d|^2 = radius^2 (d unit length), t0 <= t1.
bool sphere_roots(const Ray& r, double radius, double& t0, double& t1) {
    const double b = dot(r.o, r.d), c = dot(r.o, r.o) - radius * radius;
    const double disc = b * b - c;
    if (disc < 0) return false;
    const double sq = std::sqrt(disc);
    t0 = -b - sq;
    t1 = -b + sq;
    return true;
}

Frame frame_from(const Vec3& n, Vec3 s) {
    s = s - n * dot(s, n);
    const double ls = length(s);
    if (!(ls > 1e-9)) return Frame::from_normal(n);
    s = s / ls;
    return {s, cross(n, s), n};
}

void sphere_uv(const Vec3& n, double& u, double& v) {
    u = 0.5 + std::atan2(n.x, n.z) / kTwoPi;
    if (u >= 1) u -= 1;
    v = std::acos(std::clamp(n.y, -1.0, 1.0)) / kPi;
}

// A point of the unit sphere carrying the material.
Hit unit_sphere_hit(const Ray& r, double t) {
    Hit h;
    h.t = t;
    h.n = normalize(r.o + r.d * t);
    h.p = h.n;  // on the unit sphere the point is its normal
    sphere_uv(h.n, h.u, h.v);
    h.frame = frame_from(h.n, {h.n.z, 0, -h.n.x});  // dp/du: along increasing azimuth
    return h;
}

// A point of the scenery: one-sided Lambertian, facing n.
Hit diffuse_hit(double t, const Vec3& p, const Vec3& n, double albedo) {
    Hit h;
    h.object = Hit::Object::Diffuse;
    h.t = t;
    h.p = p;
    h.n = n;
    h.frame = Frame::from_normal(n);
    h.albedo = Spectrum(albedo);
    return h;
}

void keep_nearest(std::optional<Hit>& best, const Hit& h) {
    if (!best || h.t < best->t) best = h;
}

double checker(double a, double b, double period, double dark, double light) {
    const long long i = static_cast<long long>(std::floor(a / period)), j = static_cast<long long>(std::floor(b / period));
    return ((i + j) & 1) ? dark : light;
}
}  // namespace

std::optional<SceneKind> parse_scene(const std::string& name) {
    for (SceneKind k : {SceneKind::Sphere, SceneKind::Float, SceneKind::Probe, SceneKind::Ball, SceneKind::Pane})
        if (name == scene_name(k)) return k;
    return std::nullopt;
}

const char* scene_name(SceneKind k) {
    switch (k) {
        case SceneKind::Sphere: return "sphere";
        case SceneKind::Float: return "float";
        case SceneKind::Probe: return "probe";
        case SceneKind::Ball: return "ball";
        case SceneKind::Pane: return "pane";
    }
    return "ball";
}

const char* scene_names() { return "sphere, float, probe, ball or pane"; }

Scene::Scene(const SceneOptions& options, double aspect) : opt_(options) {
    if (!(opt_.core_albedo >= 0 && opt_.core_albedo <= 1))
        throw std::invalid_argument("core albedo must be in [0, 1]");
    const SceneKind k = opt_.kind;
    if (opt_.mesh && k == SceneKind::Pane) throw std::invalid_argument("a mesh replaces the sphere or the ball, not the pane");
    floor_y_ = opt_.mesh ? opt_.mesh->lowest_y() : kFloorY;
    object_ = opt_.mesh ? Object::Mesh : k == SceneKind::Ball ? Object::Ball : k == SceneKind::Pane ? Object::Pane : Object::Sphere;
    // Scenes without a backdrop of their own have none to switch off.
    if (k == SceneKind::Float || k == SceneKind::Probe) opt_.backdrop = false;
    ortho_ = k == SceneKind::Probe;
    if (ortho_) {
        eye_ = {0, 0, 10};
        forward_ = {0, 0, -1};
        right_ = {1, 0, 0};
        up_ = {0, 1, 0};
        // The unit sphere exactly fills the shorter side of the film.
        half_h_ = aspect >= 1 ? 1.0 : 1.0 / aspect;
        half_w_ = half_h_ * aspect;
        return;
    }
    Vec3 target{0, -0.15, 0};
    eye_ = {0, 0.9, 4.6};
    if (k == SceneKind::Pane) {  // straight at the pane, a little above: the wall shows through and around it
        eye_ = {0, 0.3, 4.2};
        target = {0, 0, 0};
    }
    forward_ = normalize(target - eye_);
    right_ = normalize(cross(forward_, Vec3{0, 1, 0}));
    up_ = cross(right_, forward_);
    const double fov_y = 34.0 * kPi / 180.0;
    half_h_ = std::tan(fov_y / 2);
    if (aspect < 1) half_h_ /= aspect;  // keep the object in frame on tall films
    half_w_ = half_h_ * aspect;
}

Ray Scene::camera_ray(double fx, double fy) const {
    const double sx = (2 * fx - 1) * half_w_, sy = (1 - 2 * fy) * half_h_;
    if (ortho_) return {eye_ + right_ * sx + up_ * sy, forward_};
    return {eye_, normalize(forward_ + right_ * sx + up_ * sy)};
}

std::optional<Hit> Scene::intersect(const Ray& r) const {
    std::optional<Hit> best = intersect_object(r);
    if (opt_.backdrop)
        if (const auto b = intersect_backdrop(r)) keep_nearest(best, *b);
    return best;
}

std::optional<Hit> Scene::intersect_object(const Ray& r) const {
    std::optional<Hit> best;
    double t0 = 0, t1 = 0;
    switch (object_) {
        case Object::Sphere:
            if (sphere_roots(r, 1.0, t0, t1)) {
                const double t = t0 > kEps ? t0 : t1;
                if (t > kEps) best = unit_sphere_hit(r, t);
            }
            return best;
        case Object::Ball: {
            // The shell: the first root outside the cut.
            if (sphere_roots(r, 1.0, t0, t1))
                for (double t : {t0, t1})
                    if (t > kEps && !in_cut(r.o + r.d * t)) {
                        best = unit_sphere_hit(r, t);
                        break;
                    }
            // The cut's faces: on the plane p . e_k = 0, the two other
            // coordinates positive, between the core and the shell. The
            // solid lies on the -e_k side, so e_k is the outward normal.
            const Basis& b = cut();
            for (int k = 0; k < 3; ++k) {
                const Vec3& n = b.a[k];
                const double dn = dot(r.d, n);
                if (std::abs(dn) < 1e-12) continue;
                const double t = -dot(r.o, n) / dn;
                if (!(t > kEps) || (best && t >= best->t)) continue;
                const Vec3 p = r.o + r.d * t;
                const Vec3 &ea = b.a[(k + 1) % 3], &eb = b.a[(k + 2) % 3];
                const double a = dot(p, ea), c = dot(p, eb), rr = a * a + c * c;
                if (a <= 0 || c <= 0 || rr >= 1 || rr <= kCoreRadius * kCoreRadius) continue;
                Hit h;
                h.t = t;
                h.p = p;
                h.n = n;
                h.frame = frame_from(n, ea);
                h.u = a;
                h.v = c;
                best = h;
            }
            // The reference core, a whole sphere: outside the cut it lies
            // inside the shell, where light that the material transmits meets it.
            if (sphere_roots(r, kCoreRadius, t0, t1)) {
                const double t = t0 > kEps ? t0 : t1;
                if (t > kEps && (!best || t < best->t)) {
                    const Vec3 p = r.o + r.d * t;
                    best = diffuse_hit(t, p, normalize(p), opt_.core_albedo);
                }
            }
            return best;
        }
        case Object::Pane: {
            const Vec3 n{-std::sin(kPaneTilt), 0, std::cos(kPaneTilt)}, s{std::cos(kPaneTilt), 0, std::sin(kPaneTilt)};
            const double dn = dot(r.d, n);
            if (std::abs(dn) < 1e-12) return best;
            const double t = -dot(r.o, n) / dn;
            if (!(t > kEps)) return best;
            const Vec3 p = r.o + r.d * t;
            const double a = dot(p, s), c = p.y;
            if (std::abs(a) > kPaneHalf || std::abs(c) > kPaneHalf) return best;
            Hit h;
            h.t = t;
            h.p = p;
            h.n = n;
            h.frame = frame_from(n, s);
            h.u = (a + kPaneHalf) / (2 * kPaneHalf);
            h.v = (kPaneHalf - c) / (2 * kPaneHalf);
            best = h;
            return best;
        }
        case Object::Mesh: {
            const auto m = opt_.mesh->intersect(r.o, r.d, kEps, 1e30);
            if (!m) return best;
            Hit h;
            h.t = m->t;
            h.p = m->p;
            h.n = m->ng;
            h.frame = frame_from(m->ns, m->dpdu);
            if (m->has_uv) {
                h.u = m->u;
                h.v = m->v;
            } else {
                sphere_uv(normalize(m->p), h.u, h.v);  // the sphere's mapping, so textures still land
            }
            best = h;
            return best;
        }
    }
    return best;
}

std::optional<Hit> Scene::intersect_backdrop(const Ray& r) const {
    std::optional<Hit> best;
    if (opt_.kind == SceneKind::Pane) {
        if (r.d.z >= 0) return best;  // the wall faces +z
        const double t = (kWallZ - r.o.z) / r.d.z;
        if (!(t > kEps)) return best;
        const Vec3 p = r.o + r.d * t;
        if (std::abs(p.x) > kWallHalfW || p.y < kWallBottom || p.y > kWallTop) return best;
        best = diffuse_hit(t, {p.x, p.y, kWallZ}, {0, 0, 1}, checker(p.x, p.y, kWallSquare, 0.08, 0.8));
        return best;
    }
    const double floor_y = floor_y_;
    if (r.d.y >= 0) return best;
    const double t = (floor_y - r.o.y) / r.d.y;
    if (!(t > kEps)) return best;
    Vec3 p = r.o + r.d * t;
    p.y = floor_y;
    // Round 1's soft checker in the sphere scene, so reflections read; a plain floor elsewhere.
    best = diffuse_hit(t, p, {0, 1, 0}, opt_.kind == SceneKind::Sphere ? checker(p.x, p.z, 1 / 1.5, 0.42, 0.55) : kNeutralFloor);
    return best;
}

}  // namespace strata::preview
