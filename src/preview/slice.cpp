// Slices through the BSDF along the plane of incidence (strata/preview/slice.h).
#include "strata/preview/slice.h"

#include "strata/preview/lobe.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "strata/constants.h"
#include "strata/vector.h"

namespace strata::preview {

Vec3 slice_direction(double t_deg, double plane_deg, bool transmission, bool wi_above) {
    const double t = t_deg * kPi / 180, phi = (plane_deg + 180) * kPi / 180;
    const double s = std::sin(t), c = std::cos(t);
    return {s * std::cos(phi), s * std::sin(phi), transmission == wi_above ? -c : c};
}

std::vector<SlicePoint> compute_slice(const Stack& stack, const SliceSettings& settings, double* seconds,
                                      Diagnostics* diag) {
    const Vec3 wi = direction_from_degrees(settings.theta_i, settings.plane);
    const int n = int(std::floor(180.0 / settings.step + 1e-9)) + 1;
    const int total = int(settings.methods.size()) * 2 * n;
    std::vector<SlicePoint> points;
    points.reserve(std::size_t(total));
    RunOptions opt;
    opt.samples = settings.samples;
    double time = 0;
    for (Method m : settings.methods) {
        opt.method = m;
        for (int side = 0; side < 2; ++side) {
            const bool trans = side == 1;
            const bool zero_side = trans && !stack.transmissive();
            for (int i = 0; i < n; ++i) {
                SlicePoint p;
                p.method = m;
                p.transmission = trans;
                p.theta_o = std::min(90.0, -90.0 + i * settings.step);
                const Vec3 wo = slice_direction(p.theta_o, settings.plane, trans, wi.z > 0);
                if (!zero_side && std::abs(p.theta_o) < 90) {
                    opt.seed = settings.seed + std::uint64_t(points.size()) * 0x9e3779b97f4a7c15ULL;
                    const Estimate est = estimate_eval(stack, wi, wo, opt);
                    if (diag) *diag += est.diag;
                    time += est.seconds;
                    p.value = est.mean * std::abs(wo.z);
                    p.stderr_ = est.stderr_ * std::abs(wo.z);
                }
                points.push_back(p);
                if (settings.progress) settings.progress(double(points.size()) / total, settings.progress_user);
            }
        }
    }
    if (seconds) *seconds = time;
    return points;
}

SliceDeltaLobes slice_delta_lobes(const Stack& stack, double theta_i, std::uint64_t seed) {
    SliceDeltaLobes d;
    const DeltaLobeEnergy energy = delta_lobe_energy(stack, direction_from_degrees(theta_i, 0), seed);
    d.reflection = energy.reflection;
    d.transmission = energy.transmission;
    // Parallel interfaces: the exit angle depends on the exterior indices only.
    const bool above = theta_i <= 90;
    const double t = (above ? theta_i : 180 - theta_i) * kPi / 180;
    const double n_in = above ? stack.top_ior() : stack.bottom_ior(), n_out = above ? stack.bottom_ior() : stack.top_ior();
    const double s = n_in / n_out * std::sin(t);
    d.theta_reflection = theta_i <= 90 ? theta_i : 180 - theta_i;
    d.theta_transmission = s < 1 ? std::asin(s) * 180 / kPi : std::numeric_limits<double>::quiet_NaN();
    return d;
}

}  // namespace strata::preview
