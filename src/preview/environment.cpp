#include "strata/preview/environment.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "strata/constants.h"
#include "strata/frame.h"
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

// A rectangular soft box seen from the origin: half extents in tangent units.
struct SoftBox {
    Vec3 dir;
    double half_w, half_h;
    Spectrum radiance;
    double coverage(const Vec3& d) const {
        const Frame f = Frame::from_normal(normalize(dir));
        const double c = dot(d, f.n);
        if (c <= 0) return 0;
        const double a = std::abs(dot(d, f.s) / c), b = std::abs(dot(d, f.t) / c);
        const double edge = 0.02;
        return (1 - smoothstep(half_w - edge, half_w + edge, a)) * (1 - smoothstep(half_h - edge, half_h + edge, b));
    }
};

Spectrum studio_radiance(const Vec3& d) {
    // A dim grey cyclorama, brighter toward the top, darker below the horizon.
    const double y = d.y;
    Spectrum L = y > 0 ? Spectrum(0.10 + 0.25 * y) : Spectrum(0.10 + 0.04 * y);
    static const SoftBox boxes[] = {
        {{-1.0, 1.1, 1.0}, 0.35, 0.35, Spectrum{7.0, 6.8, 6.4}},   // key, upper left front
        {{1.3, 0.25, 0.6}, 0.12, 0.5, Spectrum{1.6, 1.7, 1.9}},    // fill strip, right
        {{0.2, 1.0, -1.1}, 0.6, 0.08, Spectrum{4.0, 4.0, 4.0}},    // rim strip, top back
    };
    for (const SoftBox& b : boxes) {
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

Spectrum Environment::eval(const Vec3& d) const {
    if (uniform_) return constant_;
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
    s.wi = equirect_direction(u, v);
    s.pdf = pdf_uv / (2 * kPi * kPi * sin_theta);
    s.L = eval(s.wi);
    return s;
}

double Environment::pdf(const Vec3& d) const {
    if (uniform_) return uniform_sphere_pdf();
    double u = 0, v = 0;
    equirect_coords(d, u, v);
    const double sin_theta = std::sin(v * kPi);
    if (sin_theta <= 0) return 0;
    return dist_.pdf(u, v) / (2 * kPi * kPi * sin_theta);
}

}  // namespace strata::preview
