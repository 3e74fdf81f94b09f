#include "strata/preview/scene.h"

#include <algorithm>
#include <cmath>

#include "strata/constants.h"

namespace strata::preview {

namespace {
constexpr double kGroundY = -1.0;
constexpr double kEps = 1e-9;
}  // namespace

std::optional<SceneKind> parse_scene(const std::string& name) {
    for (SceneKind k : {SceneKind::Sphere, SceneKind::Float, SceneKind::Probe})
        if (name == scene_name(k)) return k;
    return std::nullopt;
}

const char* scene_name(SceneKind k) {
    switch (k) {
        case SceneKind::Sphere: return "sphere";
        case SceneKind::Float: return "float";
        case SceneKind::Probe: return "probe";
    }
    return "sphere";
}

Scene::Scene(SceneKind kind, double aspect) : kind_(kind) {
    ground_ = kind == SceneKind::Sphere;
    ortho_ = kind == SceneKind::Probe;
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
    eye_ = {0, 0.9, 4.6};
    const Vec3 target{0, -0.15, 0};
    forward_ = normalize(target - eye_);
    right_ = normalize(cross(forward_, Vec3{0, 1, 0}));
    up_ = cross(right_, forward_);
    const double fov_y = 34.0 * kPi / 180.0;
    half_h_ = std::tan(fov_y / 2);
    if (aspect < 1) half_h_ /= aspect;  // keep the sphere in frame on tall films
    half_w_ = half_h_ * aspect;
}

Ray Scene::camera_ray(double fx, double fy) const {
    const double sx = (2 * fx - 1) * half_w_, sy = (1 - 2 * fy) * half_h_;
    if (ortho_) return {eye_ + right_ * sx + up_ * sy, forward_};
    return {eye_, normalize(forward_ + right_ * sx + up_ * sy)};
}

std::optional<Hit> Scene::intersect(const Ray& r) const {
    std::optional<Hit> best;
    // Unit sphere at the origin; solve |o + t d|^2 = 1 (d is unit length).
    const double b = dot(r.o, r.d), c = dot(r.o, r.o) - 1;
    const double disc = b * b - c;
    if (disc >= 0) {
        const double sq = std::sqrt(disc);
        double t = -b - sq;
        if (t <= kEps) t = -b + sq;
        if (t > kEps) {
            Hit h;
            h.object = Hit::Object::Sphere;
            h.t = t;
            h.n = normalize(r.o + r.d * t);
            h.p = h.n;  // on the unit sphere the point is its normal
            h.u = 0.5 + std::atan2(h.n.x, h.n.z) / kTwoPi;
            if (h.u >= 1) h.u -= 1;
            h.v = std::acos(std::clamp(h.n.y, -1.0, 1.0)) / kPi;
            // dp/du points along increasing azimuth; undefined at the poles.
            Vec3 s{h.n.z, 0, -h.n.x};
            const double ls = length(s);
            if (ls > 1e-9) {
                s = s / ls;
                h.frame = {s, cross(h.n, s), h.n};
            } else {
                h.frame = Frame::from_normal(h.n);
            }
            best = h;
        }
    }
    if (ground_ && r.d.y < 0) {
        const double t = (kGroundY - r.o.y) / r.d.y;
        if (t > kEps && (!best || t < best->t)) {
            Hit h;
            h.object = Hit::Object::Ground;
            h.t = t;
            h.p = r.o + r.d * t;
            h.p.y = kGroundY;
            h.n = {0, 1, 0};
            h.frame = Frame::from_normal(h.n);
            best = h;
        }
    }
    return best;
}

double Scene::ground_albedo(const Vec3& p) const {
    const long long ix = static_cast<long long>(std::floor(p.x * 1.5)), iz = static_cast<long long>(std::floor(p.z * 1.5));
    return ((ix + iz) & 1) ? 0.42 : 0.55;
}

}  // namespace strata::preview
