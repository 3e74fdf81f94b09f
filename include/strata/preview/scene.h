// The built-in preview scenes: a unit sphere carrying the material, seen by
// a fixed camera, optionally resting on a grey checkered ground plane.
//
// The sphere's uv: u = azimuth / 2pi around +y (u = 0.5 faces the camera),
// v = polar angle from +y / pi. Its shading frame: n outward (the top of the
// stack faces outward), s along increasing u (dp/du), so anisotropic
// roughness runs along the latitude lines.
#pragma once

#include <optional>
#include <string>

#include "strata/frame.h"
#include "strata/vector.h"

namespace strata::preview {

struct Ray {
    Vec3 o, d;
};

struct Hit {
    enum class Object { Sphere, Ground } object = Object::Sphere;
    double t = 0;
    Vec3 p, n;       ///< position and outward geometric normal
    Frame frame;     ///< shading frame (n = outward normal)
    double u = 0, v = 0;
};

enum class SceneKind {
    Sphere,  ///< "sphere": sphere on a ground plane, pinhole camera (default)
    Float,   ///< "float": the sphere alone, same camera
    Probe,   ///< "probe": the sphere alone, orthographic camera that it exactly fills
};
std::optional<SceneKind> parse_scene(const std::string& name);
const char* scene_name(SceneKind k);

class Scene {
public:
    explicit Scene(SceneKind kind, double aspect);
    SceneKind kind() const { return kind_; }
    /// Camera ray through film point (fx, fy) in [0, 1)^2, (0, 0) top left.
    Ray camera_ray(double fx, double fy) const;
    std::optional<Hit> intersect(const Ray& r) const;
    bool occluded(const Ray& r) const { return intersect(r).has_value(); }
    /// Ground albedo at a point (a soft checker, so reflections read well).
    double ground_albedo(const Vec3& p) const;

private:
    SceneKind kind_;
    bool ground_ = true, ortho_ = false;
    Vec3 eye_, forward_, right_, up_;
    double half_w_ = 1, half_h_ = 1;
};

}  // namespace strata::preview
