// Small 3D vector value type (double precision throughout: the bidirectional
// weights are checked to 1e-9 relative).
#pragma once

#include <cmath>
#include <optional>

namespace strata {

struct Vec3 {
    double x = 0, y = 0, z = 0;

    constexpr Vec3() = default;
    constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}

    constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    constexpr Vec3 operator-() const { return {-x, -y, -z}; }
    constexpr Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
    constexpr Vec3 operator/(double s) const { return {x / s, y / s, z / s}; }
    constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
    // Spelled out rather than defaulted: the public headers are C++17 as well.
    constexpr bool operator==(const Vec3& o) const { return x == o.x && y == o.y && z == o.z; }
    constexpr bool operator!=(const Vec3& o) const { return !(*this == o); }
    friend constexpr Vec3 operator*(double s, const Vec3& v) { return v * s; }
};

constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3& v) { return std::sqrt(dot(v, v)); }
inline Vec3 normalize(const Vec3& v) { return v / length(v); }
inline bool is_finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
/// A caller's direction made unit, for the entry points that accept any
/// length: w / |w| when w is finite and non-zero, else nothing.
inline std::optional<Vec3> unit_direction(const Vec3& w) {
    if (!is_finite(w)) return std::nullopt;
    const double len = length(w);
    if (!(len > 0)) return std::nullopt;
    return w / len;
}

/// Mirror reflection of w about the normal n (both pointing away from the surface).
constexpr Vec3 reflect(const Vec3& w, const Vec3& n) { return 2.0 * dot(w, n) * n - w; }

/// Direction from spherical angles in radians: theta from +z, phi from +x.
inline Vec3 spherical_direction(double theta, double phi) {
    const double s = std::sin(theta);
    return {s * std::cos(phi), s * std::sin(phi), std::cos(theta)};
}
/// Direction from angles in degrees (the command line's convention).
inline Vec3 direction_from_degrees(double theta_deg, double phi_deg) {
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    return spherical_direction(theta_deg * kDeg, phi_deg * kDeg);
}

}  // namespace strata
