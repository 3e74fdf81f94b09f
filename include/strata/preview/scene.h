// The built-in preview scenes: an object carrying the material, seen by a
// fixed camera, with an optional backdrop and, in the shader ball, a grey
// Lambertian reference core.
//
// Objects (every surface is a thin sheet: the top of the stack faces out,
// and light that passes through meets the far side from below the stack):
//  * the unit sphere; uv: u = azimuth / 2pi around +y (u = 0.5 faces the
//    camera), v = polar angle from +y / pi; shading frame: n outward, s along
//    increasing u (dp/du), so anisotropic roughness runs along latitude lines;
//  * the shader ball: the unit sphere with one octant cut away toward the
//    camera, the cut's three flat quarter-annulus faces carrying the material
//    too, and inside the cut the reference core (radius 0.6). The shell keeps
//    the sphere's uv; a face's uv is the point's two in-plane coordinates;
//  * a flat square pane (1.8 x 1.8, normal tilted 20 degrees from the
//    camera), uv across its square, in front of a patterned wall;
//  * a triangle mesh (--mesh), normalised into the unit sphere's bound.
// Backdrops: the sphere scene's soft checkered ground (round 1), a neutral
// grey floor under the ball and the mesh, the pane's checkered wall.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "strata/frame.h"
#include "strata/spectrum.h"
#include "strata/vector.h"

namespace strata::preview {

class TriangleMesh;

struct Ray {
    Vec3 o, d;
};

struct Hit {
    /// Material: the layered material; Diffuse: a one-sided Lambertian
    /// surface of the scene (backdrop, core) with albedo `albedo`.
    enum class Object { Material, Diffuse } object = Object::Material;
    double t = 0;
    Vec3 p, n;       ///< position and outward geometric normal (the top of the stack)
    Frame frame;     ///< shading frame (n = the shading normal, outward)
    double u = 0, v = 0;
    Spectrum albedo{0.0};  ///< Diffuse only
};

enum class SceneKind {
    Sphere,  ///< "sphere": the sphere on a checkered ground plane, pinhole camera
    Float,   ///< "float": the sphere alone, same camera
    Probe,   ///< "probe": the object alone, orthographic camera that the unit sphere exactly fills
    Ball,    ///< "ball": the shader ball with its core on a neutral floor (the default)
    Pane,    ///< "pane": a flat pane in front of a checkered wall, for transmission
};
std::optional<SceneKind> parse_scene(const std::string& name);
const char* scene_name(SceneKind k);
/// "sphere, float, probe, ball or pane", for messages.
const char* scene_names();

struct SceneOptions {
    SceneKind kind = SceneKind::Ball;
    bool backdrop = true;        ///< false: the object (and core) alone under the environment
    double core_albedo = 0.18;   ///< the shader ball's reference core (photographic mid grey)
    /// Replaces the sphere or the ball (not the pane) when set.
    std::shared_ptr<const TriangleMesh> mesh;
};

class Scene {
public:
    /// Throws std::invalid_argument for a mesh in the pane scene or a core albedo outside [0, 1].
    Scene(const SceneOptions& options, double aspect);
    SceneKind kind() const { return opt_.kind; }
    /// Camera ray through film point (fx, fy) in [0, 1)^2, (0, 0) top left.
    Ray camera_ray(double fx, double fy) const;
    std::optional<Hit> intersect(const Ray& r) const;
    bool occluded(const Ray& r) const { return intersect(r).has_value(); }

private:
    enum class Object { Sphere, Ball, Pane, Mesh };
    std::optional<Hit> intersect_object(const Ray& r) const;
    std::optional<Hit> intersect_backdrop(const Ray& r) const;
    SceneOptions opt_;
    Object object_ = Object::Sphere;
    bool ortho_ = false;
    Vec3 eye_, forward_, right_, up_;
    double half_w_ = 1, half_h_ = 1;
    double floor_y_ = -1;  ///< the floor under the object: y = -1, or the mesh's lowest point
};

}  // namespace strata::preview
