#include "strata/preview/mesh.h"

#include <embree3/rtcore.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "strata/frame.h"

namespace strata::preview {

namespace {

struct DeviceRelease {
    void operator()(RTCDeviceTy* d) const { rtcReleaseDevice(d); }
};
struct SceneRelease {
    void operator()(RTCSceneTy* s) const { rtcReleaseScene(s); }
};
struct GeometryRelease {
    void operator()(RTCGeometryTy* g) const { rtcReleaseGeometry(g); }
};

constexpr std::uint8_t kHasNormals = 1, kHasUv = 2;

// A mesh before normalisation: positions and triangles, with optional
// per-corner normals and uvs (OBJ indexes them per face corner, not per vertex).
struct RawMesh {
    std::vector<Vec3> positions;
    std::vector<std::array<int, 3>> tris;
    std::vector<std::array<Vec3, 3>> corner_normals;                  // per triangle, or empty
    std::vector<std::array<std::array<double, 2>, 3>> corner_uvs;     // per triangle, or empty
    std::vector<std::uint8_t> flags;                                  // per triangle
};

std::string format_vec(const Vec3& v) {
    std::ostringstream s;
    s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
    return s.str();
}

const char* embree_error_name(RTCError e) {
    switch (e) {
        case RTC_ERROR_NONE: return "no error";
        case RTC_ERROR_UNKNOWN: return "unknown error";
        case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
        case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
        case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
        case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
        case RTC_ERROR_CANCELLED: return "cancelled";
    }
    return "unknown error";
}

// Double-precision Moller-Trumbore on the triangle Embree reported. The
// barycentrics are not tested: Embree's watertight test already decided
// that the ray hits, and a double re-test could disagree on an edge.
struct Solve {
    double t = std::numeric_limits<double>::quiet_NaN();
    double b1 = 0, b2 = 0;
    Vec3 e1, e2;
};

}  // namespace

struct TriangleMesh::Impl {
    std::string source;  // file name, for messages
    std::vector<float> vertices;          // xyz per vertex, normalised, plus padding (Embree reads 16 bytes)
    std::vector<std::uint32_t> indices;   // three per triangle
    std::vector<std::array<float, 3>> corner_normals;  // three per triangle, or empty
    std::vector<std::array<float, 2>> corner_uvs;      // three per triangle, or empty
    std::vector<std::uint8_t> flags;
    std::mutex error_mutex;
    std::string embree_message;  // the first message Embree reported
    // Declared after the buffers Embree shares, and the scene after the
    // device, so that they are released in the right order.
    std::unique_ptr<RTCDeviceTy, DeviceRelease> device;
    std::unique_ptr<RTCSceneTy, SceneRelease> scene;

    Vec3 vertex(std::uint32_t i) const {
        return {vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]};
    }
    Solve solve(unsigned prim, const Vec3& o, const Vec3& d) const {
        const Vec3 p0 = vertex(indices[3 * prim]), p1 = vertex(indices[3 * prim + 1]), p2 = vertex(indices[3 * prim + 2]);
        Solve s;
        s.e1 = p1 - p0;
        s.e2 = p2 - p0;
        const Vec3 pv = cross(d, s.e2);
        const double det = dot(s.e1, pv);
        if (det == 0 || !std::isfinite(det)) return s;
        const double inv = 1 / det;
        const Vec3 tv = o - p0;
        const Vec3 qv = cross(tv, s.e1);
        s.b1 = dot(tv, pv) * inv;
        s.b2 = dot(d, qv) * inv;
        s.t = dot(s.e2, qv) * inv;
        return s;
    }
    void check_embree(const char* step) {
        const RTCError e = rtcGetDeviceError(device.get());
        if (e == RTC_ERROR_NONE) return;
        std::lock_guard<std::mutex> lock(error_mutex);
        throw std::runtime_error(source + ": Embree: " + step + " failed (" + embree_error_name(e) +
                                 (embree_message.empty() ? "" : ": " + embree_message) + ")");
    }
};

namespace {

// What the filter needs to decide a candidate in double precision. The
// Embree context comes first, so the pointer Embree hands back is ours.
struct QueryContext {
    RTCIntersectContext rtc;  // first: the filter casts Embree's context pointer back to the whole
    const TriangleMesh::Impl* mesh;
    Vec3 o, d;
    double tmin, tmax;
    QueryContext(const TriangleMesh::Impl* m, const Vec3& o_, const Vec3& d_, double tmin_, double tmax_)
        : mesh(m), o(o_), d(d_), tmin(tmin_), tmax(tmax_) {
        rtcInitIntersectContext(&rtc);
    }
};

// Embree tests in float with a slightly wider interval; this keeps only the
// candidates whose double-precision t is inside (tmin, tmax).
void keep_in_double_range(const RTCFilterFunctionNArguments* args) {
    const auto* q = reinterpret_cast<const QueryContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const double t = q->mesh->solve(RTCHitN_primID(args->hit, args->N, i), q->o, q->d).t;
        if (!(t > q->tmin && t < q->tmax)) args->valid[i] = 0;
    }
}

void record_embree_error(void* user, RTCError, const char* message) {
    auto* impl = static_cast<TriangleMesh::Impl*>(user);
    std::lock_guard<std::mutex> lock(impl->error_mutex);
    if (impl->embree_message.empty() && message) impl->embree_message = message;
}

// Float interval for Embree around the double one: wide enough that float
// rounding of o, d and t never drops a hit the double test would keep.
constexpr double kFloatMargin = 1e-4;

RTCRayHit make_ray(const Vec3& o, const Vec3& d, double tmin, double tmax) {
    RTCRayHit rh;
    rh.ray.org_x = static_cast<float>(o.x);
    rh.ray.org_y = static_cast<float>(o.y);
    rh.ray.org_z = static_cast<float>(o.z);
    rh.ray.dir_x = static_cast<float>(d.x);
    rh.ray.dir_y = static_cast<float>(d.y);
    rh.ray.dir_z = static_cast<float>(d.z);
    rh.ray.tnear = static_cast<float>(std::max(0.0, tmin - kFloatMargin * (1 + std::abs(tmin))));
    const double far = tmax + kFloatMargin * (1 + std::abs(tmax));
    rh.ray.tfar = far >= std::numeric_limits<float>::max() ? std::numeric_limits<float>::infinity()
                                                           : static_cast<float>(far);
    rh.ray.time = 0;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return rh;
}

bool valid_query(const Vec3& o, const Vec3& d, double tmin, double tmax) {
    return is_finite(o) && is_finite(d) && dot(d, d) > 0 && !std::isnan(tmin) && !std::isnan(tmax) && tmin < tmax;
}

// Checks, normalisation and the Embree scene.
std::unique_ptr<TriangleMesh::Impl> build(const std::string& source, RawMesh raw) {
    auto fail = [&](const std::string& what) { return std::runtime_error(source + ": " + what); };
    if (raw.tris.empty()) throw fail("no triangles");
    if (raw.positions.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw fail("too many vertices");
    const int nv = static_cast<int>(raw.positions.size());
    for (std::size_t i = 0; i < raw.positions.size(); ++i)
        if (!is_finite(raw.positions[i]))
            throw fail("vertex " + std::to_string(i + 1) + " is not finite " + format_vec(raw.positions[i]));
    // The bounds of the vertices the triangles use (unused vertices do not frame).
    constexpr double kInf = std::numeric_limits<double>::infinity();
    Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
    for (std::size_t f = 0; f < raw.tris.size(); ++f)
        for (int idx : raw.tris[f]) {
            if (idx < 0 || idx >= nv)
                throw fail("triangle " + std::to_string(f + 1) + ": vertex index " + std::to_string(idx) +
                           " out of range (" + std::to_string(nv) + " vertices)");
            const Vec3& p = raw.positions[static_cast<std::size_t>(idx)];
            lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
            hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
        }
    const Vec3 centre = (lo + hi) * 0.5;
    double radius = 0;
    for (const auto& tri : raw.tris)
        for (int idx : tri) radius = std::max(radius, length(raw.positions[static_cast<std::size_t>(idx)] - centre));
    if (!(radius > 0)) throw fail("degenerate mesh: all vertices are at one point " + format_vec(centre));
    if (!std::isfinite(radius) || !std::isfinite(1 / radius)) throw fail("the mesh's extent is not representable");
    for (std::size_t f = 0; f < raw.corner_normals.size(); ++f)
        for (const Vec3& n : raw.corner_normals[f])
            if (!is_finite(n)) throw fail("triangle " + std::to_string(f + 1) + ": normal is not finite " + format_vec(n));
    for (std::size_t f = 0; f < raw.corner_uvs.size(); ++f)
        for (const auto& uv : raw.corner_uvs[f])
            if (!std::isfinite(uv[0]) || !std::isfinite(uv[1]))
                throw fail("triangle " + std::to_string(f + 1) + ": texcoord is not finite");

    auto impl = std::make_unique<TriangleMesh::Impl>();
    impl->source = source;
    impl->vertices.resize(3 * raw.positions.size() + 1, 0.0f);
    for (std::size_t i = 0; i < raw.positions.size(); ++i) {
        const Vec3 p = (raw.positions[i] - centre) / radius;
        impl->vertices[3 * i] = static_cast<float>(p.x);
        impl->vertices[3 * i + 1] = static_cast<float>(p.y);
        impl->vertices[3 * i + 2] = static_cast<float>(p.z);
    }
    impl->indices.reserve(3 * raw.tris.size());
    for (const auto& tri : raw.tris)
        for (int idx : tri) impl->indices.push_back(static_cast<std::uint32_t>(idx));
    // Normals are directions: the uniform scale leaves them unchanged.
    impl->corner_normals.reserve(3 * raw.corner_normals.size());
    for (const auto& tri : raw.corner_normals)
        for (const Vec3& n : tri)
            impl->corner_normals.push_back({static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)});
    impl->corner_uvs.reserve(3 * raw.corner_uvs.size());
    for (const auto& tri : raw.corner_uvs)
        for (const auto& uv : tri) impl->corner_uvs.push_back({static_cast<float>(uv[0]), static_cast<float>(uv[1])});
    impl->flags = std::move(raw.flags);
    impl->flags.resize(raw.tris.size(), 0);

    impl->device.reset(rtcNewDevice(nullptr));
    if (!impl->device)
        throw fail(std::string("Embree: cannot create a device (") + embree_error_name(rtcGetDeviceError(nullptr)) + ")");
    rtcSetDeviceErrorFunction(impl->device.get(), record_embree_error, impl.get());
    impl->scene.reset(rtcNewScene(impl->device.get()));
    impl->check_embree("rtcNewScene");
    rtcSetSceneFlags(impl->scene.get(), RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(impl->scene.get(), RTC_BUILD_QUALITY_HIGH);
    {
        std::unique_ptr<RTCGeometryTy, GeometryRelease> geom(rtcNewGeometry(impl->device.get(), RTC_GEOMETRY_TYPE_TRIANGLE));
        impl->check_embree("rtcNewGeometry");
        rtcSetSharedGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, impl->vertices.data(), 0,
                                   3 * sizeof(float), raw.positions.size());
        rtcSetSharedGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, impl->indices.data(), 0,
                                   3 * sizeof(std::uint32_t), raw.tris.size());
        rtcSetGeometryIntersectFilterFunction(geom.get(), keep_in_double_range);
        rtcSetGeometryOccludedFilterFunction(geom.get(), keep_in_double_range);
        rtcCommitGeometry(geom.get());
        rtcAttachGeometry(impl->scene.get(), geom.get());
        impl->check_embree("building the geometry");
    }
    rtcCommitScene(impl->scene.get());
    impl->check_embree("rtcCommitScene");
    return impl;
}

// Does nothing: materials are not the preview's business (the stack is).
class IgnoreMaterials : public tinyobj::MaterialReader {
public:
    bool operator()(const std::string&, std::vector<tinyobj::material_t>*, std::map<std::string, int>*, std::string*,
                    std::string*) override {
        return true;
    }
};

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ' || s.back() == '.')) s.pop_back();
    for (auto& c : s)
        if (c == '\n') c = ' ';
    return s;
}

}  // namespace

TriangleMesh::TriangleMesh(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TriangleMesh::TriangleMesh(TriangleMesh&&) noexcept = default;
TriangleMesh& TriangleMesh::operator=(TriangleMesh&&) noexcept = default;
TriangleMesh::~TriangleMesh() = default;

TriangleMesh TriangleMesh::load_obj(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw std::runtime_error(path + ": is a folder, not an OBJ file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open (" + std::strerror(errno) + ")");
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    IgnoreMaterials no_materials;
    if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, &no_materials, /*triangulate=*/true,
                          /*default_vcols_fallback=*/false))
        throw std::runtime_error(path + ": not a readable OBJ file (tinyobjloader: " + trimmed(err) + ")");
    if (in.bad()) throw std::runtime_error(path + ": read error");

    RawMesh raw;
    const std::size_t nv = attrib.vertices.size() / 3, nn = attrib.normals.size() / 3, nt = attrib.texcoords.size() / 2;
    raw.positions.reserve(nv);
    for (std::size_t i = 0; i < nv; ++i)
        raw.positions.push_back({attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]});
    bool any_normals = false, any_uvs = false;
    for (const auto& shape : shapes)
        for (const auto& idx : shape.mesh.indices) {
            any_normals = any_normals || idx.normal_index >= 0;
            any_uvs = any_uvs || idx.texcoord_index >= 0;
        }
    auto bad_index = [&](const char* what, int idx, std::size_t count) {
        return std::runtime_error(path + ": " + what + " index " + std::to_string(idx) + " out of range (" +
                                  std::to_string(count) + " in the file)");
    };
    for (const auto& shape : shapes) {
        const auto& mesh = shape.mesh;
        std::size_t first = 0;
        for (unsigned char fv : mesh.num_face_vertices) {
            // triangulate = true: every face is a triangle (lines and points are not faces).
            if (fv != 3 || first + 3 > mesh.indices.size()) {
                first += fv;
                continue;
            }
            std::array<int, 3> tri{};
            std::array<Vec3, 3> normals{};
            std::array<std::array<double, 2>, 3> uvs{};
            std::uint8_t flags = kHasNormals | kHasUv;
            for (int c = 0; c < 3; ++c) {
                const tinyobj::index_t& idx = mesh.indices[first + static_cast<std::size_t>(c)];
                // tinyobjloader turns relative (negative) indices into absolute
                // ones but leaves those that point outside the file as they are.
                if (idx.vertex_index < 0 || static_cast<std::size_t>(idx.vertex_index) >= nv)
                    throw bad_index("vertex", idx.vertex_index, nv);
                tri[static_cast<std::size_t>(c)] = idx.vertex_index;
                if (idx.normal_index >= 0) {
                    const auto k = static_cast<std::size_t>(idx.normal_index);
                    if (k >= nn) throw bad_index("normal", idx.normal_index, nn);
                    normals[static_cast<std::size_t>(c)] = {attrib.normals[3 * k], attrib.normals[3 * k + 1],
                                                            attrib.normals[3 * k + 2]};
                } else {
                    flags &= static_cast<std::uint8_t>(~kHasNormals);
                }
                if (idx.texcoord_index >= 0) {
                    const auto k = static_cast<std::size_t>(idx.texcoord_index);
                    if (k >= nt) throw bad_index("texcoord", idx.texcoord_index, nt);
                    uvs[static_cast<std::size_t>(c)] = {attrib.texcoords[2 * k], attrib.texcoords[2 * k + 1]};
                } else {
                    flags &= static_cast<std::uint8_t>(~kHasUv);
                }
            }
            raw.tris.push_back(tri);
            if (any_normals) raw.corner_normals.push_back(normals);
            if (any_uvs) raw.corner_uvs.push_back(uvs);
            raw.flags.push_back(flags & ((any_normals ? kHasNormals : 0) | (any_uvs ? kHasUv : 0)));
            first += fv;
        }
    }
    return TriangleMesh(build(path, std::move(raw)));
}

TriangleMesh TriangleMesh::from_triangles(std::vector<Vec3> positions, std::vector<std::array<int, 3>> tris,
                                          std::vector<Vec3> normals, std::vector<std::array<double, 2>> uvs) {
    const std::string source = "mesh from memory";
    if (!normals.empty() && normals.size() != positions.size())
        throw std::runtime_error(source + ": " + std::to_string(normals.size()) + " normals for " +
                                 std::to_string(positions.size()) + " vertices");
    if (!uvs.empty() && uvs.size() != positions.size())
        throw std::runtime_error(source + ": " + std::to_string(uvs.size()) + " texcoords for " +
                                 std::to_string(positions.size()) + " vertices");
    RawMesh raw;
    const std::uint8_t flags = (normals.empty() ? 0 : kHasNormals) | (uvs.empty() ? 0 : kHasUv);
    // Corner attributes are copied only for triangles whose indices are valid;
    // build() reports the others.
    const auto valid = [&](const std::array<int, 3>& t) {
        return std::all_of(t.begin(), t.end(), [&](int i) { return i >= 0 && static_cast<std::size_t>(i) < positions.size(); });
    };
    for (const auto& t : tris) {
        const bool ok = valid(t);
        if (!normals.empty()) {
            std::array<Vec3, 3> n{};
            if (ok)
                for (std::size_t c = 0; c < 3; ++c) n[c] = normals[static_cast<std::size_t>(t[c])];
            raw.corner_normals.push_back(n);
        }
        if (!uvs.empty()) {
            std::array<std::array<double, 2>, 3> uv{};
            if (ok)
                for (std::size_t c = 0; c < 3; ++c) uv[c] = uvs[static_cast<std::size_t>(t[c])];
            raw.corner_uvs.push_back(uv);
        }
        raw.flags.push_back(flags);
    }
    raw.positions = std::move(positions);
    raw.tris = std::move(tris);
    return TriangleMesh(build(source, std::move(raw)));
}

double TriangleMesh::lowest_y() const {
    double y = 1;
    for (const std::uint32_t i : impl_->indices) y = std::min(y, double(impl_->vertex(i).y));
    return y;
}

std::size_t TriangleMesh::triangle_count() const { return impl_->indices.size() / 3; }

std::optional<MeshHit> TriangleMesh::intersect(const Vec3& o, const Vec3& d, double tmin, double tmax) const {
    if (!valid_query(o, d, tmin, tmax)) return std::nullopt;
    QueryContext q(impl_.get(), o, d, tmin, tmax);
    RTCRayHit rh = make_ray(o, d, tmin, tmax);
    rtcIntersect1(impl_->scene.get(), &q.rtc, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;

    const unsigned prim = rh.hit.primID;
    const Solve s = impl_->solve(prim, o, d);
    MeshHit h;
    h.t = s.t;  // the filter accepted only finite t in range
    h.p = o + d * s.t;
    h.ng = normalize(cross(s.e1, s.e2));
    // Barycentrics for interpolation, clamped onto the triangle (an edge
    // hit can be a hair outside in double).
    double b1 = std::clamp(s.b1, 0.0, 1.0), b2 = std::clamp(s.b2, 0.0, 1.0);
    if (b1 + b2 > 1) {
        const double sum = b1 + b2;
        b1 /= sum;
        b2 /= sum;
    }
    const double b0 = 1 - b1 - b2;
    const std::uint8_t flags = impl_->flags[prim];

    h.ns = h.ng;
    if (flags & kHasNormals) {
        const auto* n = &impl_->corner_normals[3 * std::size_t{prim}];
        const Vec3 ni{b0 * n[0][0] + b1 * n[1][0] + b2 * n[2][0], b0 * n[0][1] + b1 * n[1][1] + b2 * n[2][1],
                      b0 * n[0][2] + b1 * n[1][2] + b2 * n[2][2]};
        const double len = length(ni);
        if (len > 0 && std::isfinite(len)) h.ns = dot(ni, h.ng) < 0 ? -ni / len : ni / len;
    }

    Vec3 tangent;
    if (flags & kHasUv) {
        const auto* uv = &impl_->corner_uvs[3 * std::size_t{prim}];
        h.has_uv = true;
        h.u = b0 * uv[0][0] + b1 * uv[1][0] + b2 * uv[2][0];
        h.v = b0 * uv[0][1] + b1 * uv[1][1] + b2 * uv[2][1];
        // dp/du from the triangle's uv differences: e = du dpdu + dv dpdv.
        const double du1 = double{uv[1][0]} - uv[0][0], dv1 = double{uv[1][1]} - uv[0][1];
        const double du2 = double{uv[2][0]} - uv[0][0], dv2 = double{uv[2][1]} - uv[0][1];
        const double det = du1 * dv2 - dv1 * du2;
        if (det != 0) tangent = (s.e1 * dv2 - s.e2 * dv1) / det;
    }
    // Perpendicular to ns, so (dpdu, ns x dpdu, ns) is a shading frame.
    tangent = tangent - h.ns * dot(tangent, h.ns);
    const double lt = length(tangent);
    h.dpdu = lt > 1e-12 && std::isfinite(lt) ? tangent / lt : Frame::from_normal(h.ns).s;
    return h;
}

bool TriangleMesh::occluded(const Vec3& o, const Vec3& d, double tmin, double tmax) const {
    if (!valid_query(o, d, tmin, tmax)) return false;
    QueryContext q(impl_.get(), o, d, tmin, tmax);
    RTCRayHit rh = make_ray(o, d, tmin, tmax);
    rtcOccluded1(impl_->scene.get(), &q.rtc, &rh.ray);
    // Embree marks an occluded ray by setting tfar to -inf.
    return rh.ray.tfar < 0;
}

}  // namespace strata::preview
