// Triangle meshes for the preview: an OBJ file (read by tinyobjloader) or
// triangles from memory, normalised to frame like the unit sphere and
// intersected through Embree.
//
// Embree works in float; every hit is re-solved in double on the triangle
// Embree found (Moller-Trumbore), so t, p and the tmin/tmax test are double
// precision and the renderer's ray offsets behave as on the analytic sphere.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "strata/vector.h"

namespace strata::preview {

struct MeshHit {
    double t = 0;
    Vec3 p;        ///< o + t d, in the normalised mesh space
    Vec3 ng;       ///< unit geometric normal; counter-clockwise winding is the front
    Vec3 ns;       ///< unit shading normal (interpolated vertex normals, else ng), on ng's side
    Vec3 dpdu;     ///< unit tangent, perpendicular to ns: along increasing u where there are texcoords
    double u = 0, v = 0;  ///< interpolated texcoords, 0 without them
    bool has_uv = false;
};

class TriangleMesh {
public:
    /// Every shape of the OBJ, polygons triangulated by tinyobjloader, then
    /// normalised: centred on its bounding box centre and scaled so that its
    /// bounding sphere about that centre has radius 1. Materials are ignored.
    /// Throws std::runtime_error naming the file and the problem.
    static TriangleMesh load_obj(const std::string& path);
    /// The same from memory: normals and uvs, when given, are per vertex.
    static TriangleMesh from_triangles(std::vector<Vec3> positions, std::vector<std::array<int, 3>> tris,
                                       std::vector<Vec3> normals = {},
                                       std::vector<std::array<double, 2>> uvs = {});

    TriangleMesh(TriangleMesh&&) noexcept;
    TriangleMesh& operator=(TriangleMesh&&) noexcept;
    TriangleMesh(const TriangleMesh&) = delete;
    TriangleMesh& operator=(const TriangleMesh&) = delete;
    ~TriangleMesh();

    /// Nearest hit with tmin < t < tmax (d need not be unit length).
    /// Safe from any number of threads; never allocates or throws.
    std::optional<MeshHit> intersect(const Vec3& o, const Vec3& d, double tmin, double tmax) const;
    /// Whether any hit has tmin < t < tmax; the same test as intersect.
    bool occluded(const Vec3& o, const Vec3& d, double tmin, double tmax) const;
    std::size_t triangle_count() const;
    /// The lowest y of the (normalised) mesh's triangles, where a floor under
    /// it goes. A pass over the triangles: call it once.
    double lowest_y() const;

    struct Impl;  // in mesh.cpp: Embree's scene and the buffers it shares (public for its callbacks)

private:
    explicit TriangleMesh(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace strata::preview
