#include "strata/preview/environment.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "strata/constants.h"
#include "strata/sampling.h"

namespace strata::preview {

Vec3 equirect_direction(double u, double v) {
    const double phi = (u - 0.5) * kTwoPi, theta = v * kPi;
    const double s = std::sin(theta);
    return {s * std::sin(phi), std::cos(theta), -s * std::cos(phi)};
}

void equirect_coords(const Vec3& d, double& u, double& v) {
    u = 0.5 + std::atan2(d.x, -d.z) / kTwoPi;
    if (u >= 1) u -= 1;
    if (u < 0) u += 1;
    v = std::acos(std::clamp(d.y, -1.0, 1.0)) / kPi;
}

Environment Environment::uniform(const Spectrum& radiance) {
    Environment e;
    e.uniform_ = true;
    e.constant_ = radiance;
    return e;
}

Environment Environment::from_image(Image img) {
    if (img.width < 1 || img.height < 1) throw std::runtime_error("empty environment image");
    Environment e;
    e.uniform_ = false;
    // Weight = mean channel value times sin(theta): the solid angle of a texel row.
    std::vector<double> w(std::size_t(img.width) * std::size_t(img.height));
    for (int y = 0; y < img.height; ++y) {
        const double s = std::sin(kPi * (y + 0.5) / img.height);
        for (int x = 0; x < img.width; ++x) {
            const float* p = img.at(x, y);
            float* q = img.at(x, y);
            for (int c = 0; c < 3; ++c) q[c] = std::isfinite(p[c]) ? std::max(0.0f, p[c]) : 0.0f;
            w[std::size_t(y) * std::size_t(img.width) + std::size_t(x)] = (q[0] + q[1] + q[2]) / 3.0 * s;
        }
    }
    e.dist_ = Distribution2D(w, img.width, img.height);
    e.img_ = std::move(img);
    return e;
}

namespace {
double smoothstep(double a, double b, double x) {
    const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

// A soft box seen from the origin: a rounded rectangle on the plane one unit
// along dir, half extents in tangent units, its width horizontal. Its edge
// fades over `soft` (in the same units) so reflections show a soft outline.
struct SoftBox {
    Vec3 dir;
    double half_w, half_h, soft;
    Spectrum radiance;
    double coverage(const Vec3& d) const {
        const Vec3 n = normalize(dir);
        // Width along the horizon (x for a light straight overhead), height up the box.
        const Vec3 across = std::abs(n.y) > 0.999 ? Vec3{1, 0, 0} : normalize(cross(Vec3{0, 1, 0}, n));
        const Vec3 up = cross(n, across);
        const double c = dot(d, n);
        if (c <= 0) return 0;
        const double a = std::abs(dot(d, across) / c) / half_w, b = std::abs(dot(d, up) / c) / half_h;
        // A superellipse |a|^4 + |b|^4 = 1: a rectangle with rounded corners.
        const double r = std::sqrt(std::sqrt(a * a * a * a + b * b * b * b));
        const double e = soft / std::min(half_w, half_h);
        return 1 - smoothstep(1 - e, 1 + e, r);
    }
};

// The studio's layout; docs/render.md lists it. Camera at +z looking along
// -z, +x to its right.
const SoftBox kStudioBoxes[] = {
    {{-1.0, 0.75, 1.0}, 0.55, 0.65, 0.10, Spectrum{3.9, 3.7, 3.4}},  // key: big, upper front-left, warm
    {{1.0, 0.2, 0.55}, 0.50, 0.70, 0.12, Spectrum{0.95, 1.0, 1.1}},   // fill: big, dimmer, right, cool
    {{0.3, 0.7, -1.0}, 1.10, 0.14, 0.06, Spectrum{2.6, 2.6, 2.6}},    // rim strip: behind and above
    {{0.0, 1.0, 0.0}, 0.30, 0.30, 0.08, Spectrum{1.4, 1.4, 1.4}},     // top: straight overhead
};

// The cyclorama: a dark floor below the horizon, a bright band along it,
// fading to a mid grey overhead.
Spectrum studio_backdrop(double y) {
    const double band = 0.30 * std::exp(-(y / 0.10) * (y / 0.10));
    const double sky = 0.16 + 0.06 * (1 - smoothstep(0.0, 0.6, y));  // 0.22 at the horizon, 0.16 overhead
    const double ground = 0.035 + 0.185 * smoothstep(-0.3, 0.0, y);  // meets the sky's 0.22 at the horizon
    return Spectrum((y >= 0 ? sky : ground) + band);
}

Spectrum studio_radiance(const Vec3& d) {
    Spectrum L = studio_backdrop(d.y);
    for (const SoftBox& b : kStudioBoxes) {
        const double c = b.coverage(d);
        if (c > 0) L = L * (1 - c) + b.radiance * c;
    }
    return L;
}
}  // namespace

Environment Environment::studio(int width) {
    const int w = std::max(8, width), h = std::max(4, width / 2);
    Image img(w, h);
    constexpr int kSuper = 3;  // anti-aliased box edges
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Spectrum sum(0.0);
            for (int j = 0; j < kSuper; ++j)
                for (int i = 0; i < kSuper; ++i)
                    sum += studio_radiance(equirect_direction((x + (i + 0.5) / kSuper) / w, (y + (j + 0.5) / kSuper) / h));
            img.set(x, y, sum / double(kSuper * kSuper));
        }
    return from_image(std::move(img));
}

Environment Environment::from_spec(const std::string& spec) {
    if (spec == "studio") return studio();
    if (spec.rfind("uniform:", 0) == 0) {
        const std::string body = spec.substr(8);
        Spectrum s;
        std::size_t pos = 0, count = 0;
        double vals[3] = {0, 0, 0};
        while (count < 3) {
            const std::size_t comma = body.find(',', pos);
            const std::string part = body.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
            char* end = nullptr;
            const double v = std::strtod(part.c_str(), &end);
            if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v) || v < 0)
                throw std::runtime_error("--env: expected uniform:R,G,B with numbers >= 0, got \"" + spec + "\"");
            vals[count++] = v;
            if (comma == std::string::npos) break;
            pos = comma + 1;
        }
        if (count == 1) vals[1] = vals[2] = vals[0];
        else if (count != 3 || body.find(',', pos) != std::string::npos)
            throw std::runtime_error("--env: expected uniform:R,G,B (or uniform:V), got \"" + spec + "\"");
        for (std::size_t c = 0; c < kChannels; ++c) s[c] = vals[c % 3];
        return uniform(s);
    }
    try {
        return from_image(read_environment_image(spec));
    } catch (const std::exception& e) {
        throw std::runtime_error(std::string("--env: ") + e.what());
    }
}

Environment Environment::rotated(double radians) const {
    Environment e = *this;
    // Kept in (-pi, pi] so that whole turns give back exactly the original frame.
    double a = std::remainder(rotation_ + radians, kTwoPi);
    if (a <= -kPi) a += kTwoPi;
    e.rotation_ = a;
    e.cos_ = std::cos(a);
    e.sin_ = std::sin(a);
    return e;
}

// Rotation by +angle about +y takes the map's direction m to the world's
// R m (right-handed: +x toward -z); a world direction reads the map at R^T d.
Vec3 Environment::from_map(const Vec3& m) const {
    return {cos_ * m.x + sin_ * m.z, m.y, -sin_ * m.x + cos_ * m.z};
}
Vec3 Environment::to_map(const Vec3& d) const {
    return {cos_ * d.x - sin_ * d.z, d.y, sin_ * d.x + cos_ * d.z};
}

Spectrum Environment::eval(const Vec3& world) const {
    if (uniform_) return constant_;
    const Vec3 d = to_map(world);
    double u = 0, v = 0;
    equirect_coords(d, u, v);
    // Nearest texel: the radiance is then exactly proportional to the sampling density.
    const int x = std::clamp(int(u * img_.width), 0, img_.width - 1);
    const int y = std::clamp(int(v * img_.height), 0, img_.height - 1);
    const float* p = img_.at(x, y);
    Spectrum s;
    for (std::size_t c = 0; c < kChannels; ++c) s[c] = p[c % 3];
    return s;
}

EnvSample Environment::sample(double u1, double u2) const {
    EnvSample s;
    if (uniform_) {
        s.wi = sample_uniform_sphere(u1, u2);
        s.L = constant_;
        s.pdf = uniform_sphere_pdf();
        return s;
    }
    double u = 0, v = 0, pdf_uv = 0;
    dist_.sample(u1, u2, u, v, pdf_uv);
    const double sin_theta = std::sin(v * kPi);
    if (sin_theta <= 0 || pdf_uv <= 0) return s;
    s.wi = from_map(equirect_direction(u, v));
    s.pdf = pdf_uv / (2 * kPi * kPi * sin_theta);
    s.L = eval(s.wi);
    return s;
}

double Environment::pdf(const Vec3& world) const {
    if (uniform_) return uniform_sphere_pdf();
    double u = 0, v = 0;
    equirect_coords(to_map(world), u, v);
    const double sin_theta = std::sin(v * kPi);
    if (sin_theta <= 0) return 0;
    return dist_.pdf(u, v) / (2 * kPi * kPi * sin_theta);
}

}  // namespace strata::preview
