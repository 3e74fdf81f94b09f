#include "strata/pdf_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <variant>

#include <tbb/parallel_for.h>

#include "strata/constants.h"
#include "strata/estimators.h"

namespace strata {

namespace {

// Rows of the first-exit table over |cos wo|, and its quadrature grid per row.
constexpr int kFirstRows = 16;
// The table's rows sit evenly in sqrt(|cos wo|), from grazing to normal
// incidence: the share that leaves changes fastest near grazing.
double first_row_mu(int r) {
    const double x = double(r) / (kFirstRows - 1);
    return std::max(1e-4, x * x);
}
constexpr int kFirstGrid = 24;
// Cells of that grid where a lobe starts or stops leaving are integrated
// again on a kFirstRefine^2 grid of their own.
constexpr int kFirstRefine = 4;

// wo at |cos| = mu and azimuth phi (the xz-plane by default), on the given side.
Vec3 row_direction(double mu, bool top, double phi = 0) {
    const double s = std::sqrt(std::max(0.0, 1 - mu * mu));
    return {s * std::cos(phi), s * std::sin(phi), top ? mu : -mu};
}

// An anisotropic entry's chance of leaving at once depends on the azimuth of
// wo, not only on |cos wo|: its first-exit table gets columns over azimuth.
// The normal distribution is symmetric under x -> -x and y -> -y, so the
// azimuth folds into [0, pi/2]; columns sit evenly there, both ends included.
constexpr int kFirstAzimuths = 7;
bool anisotropic(const Interface& entry) {
    const MicrofacetDistribution* d = nullptr;
    if (const auto* i = std::get_if<DielectricInterface>(&entry.variant())) d = &i->distribution();
    if (const auto* i = std::get_if<ConductorInterface>(&entry.variant())) d = &i->distribution();
    return d && !entry.delta() && d->alpha_x() != d->alpha_y();
}
// The azimuth of w folded into [0, pi/2] (0 when w is vertical).
double folded_azimuth(const Vec3& w) { return std::atan2(std::abs(w.y), std::abs(w.x)); }

bool leaves_at_first_vertex(int num_interfaces, const Vec3& wo, const Vec3& wi) {
    return num_interfaces == 1 || wo.z * wi.z > 0;
}

// Probability that the entry's sampler, given its two direction numbers,
// returns a direction that leaves at once (a reflection; either lobe for a
// one-interface stack). The sampler picks its lobe by uc < p_reflect, so the
// expectation over uc is the lobe's probability, which the sample reports.
struct Leave {
    double p = 0;   // probability of leaving
    int lobes = 0;  // bit k: lobe k (reflection, transmission) gives a direction that leaves
};
Leave leave_probability(const Interface& entry, const Vec3& wo, double u1, double u2, bool transmission_leaves) {
    Leave l;
    for (int k = 0; k < (transmission_leaves ? 2 : 1); ++k) {
        const double uc = k == 0 ? 0.0 : std::nextafter(1.0, 0.0);  // the reflection, then the transmission
        const auto s = entry.sample(wo, uc, u1, u2, TransportMode::Radiance, Lobes::All);
        if (!s || !(s->pdf > 0) || (s->wi.z * wo.z > 0) != (k == 0)) continue;  // this lobe cannot leave
        l.p += std::min(1.0, s->lobe_probability);
        l.lobes |= 1 << k;
    }
    return l;
}

}  // namespace

PdfModel::PdfModel(const Stack& stack, const PdfModelOptions& options) : opt_(options) {
    if (opt_.rows < 2 || opt_.radial_bins < 1 || opt_.azimuth_bins < 1 || opt_.walks_per_row < 1 ||
        !(opt_.defensive > 0 && opt_.defensive < 1))
        throw std::invalid_argument("PdfModelOptions: rows >= 2, bins >= 1, walks >= 1, defensive in (0, 1)");
    num_interfaces_ = stack.num_interfaces();
    transmissive_ = stack.transmissive();
    hemis_ = transmissive_ ? 2 : 1;
    // Below the entry, anything rough or scattering gives a non-delta inner part.
    for (int i = 0; i < stack.num_interfaces(); ++i)
        if (!stack.interface(i).delta()) can_scatter_diffusely_ = true;
    for (int k = 0; k < stack.num_slabs(); ++k)
        if (!stack.slab(k).clear() && stack.slab(k).albedo.max() > 0) can_scatter_diffusely_ = true;
    fit_side(stack, top_, true);
    if (!transmissive_) return;
    // Every table is kept relative to wo (|cos wo|, wi's hemisphere and
    // azimuth relative to wo's), so a mirror-symmetric stack's side below is
    // the side above: fitting it again would only redraw the same law.
    if (mirror_symmetric(stack)) {
        bottom_ = top_;
        bottom_.entry.emplace(stack.interface(stack.num_interfaces() - 1));
        return;
    }
    fit_side(stack, bottom_, false);
}

void PdfModel::fit_side(const Stack& stack, Side& side, bool top) {
    side.enabled = true;
    const Interface& entry = stack.interface(top ? 0 : stack.num_interfaces() - 1);
    side.entry.emplace(entry);
    const int n = num_interfaces_;

    // Probability of leaving at the first vertex: a deterministic quadrature
    // over the entry interface's direction numbers, so it matches sample() in law.
    // A multiple-scattering entry's density is a stand-in (interfaces.h): a
    // mix of its single-scattering twin's sampling density, integrated here
    // as for any interface, and a cosine lobe whose leaving share is known.
    const Interface single = entry.single_scattering();
    const double diffuse = entry.diffuse_share();
    const int azimuths = anisotropic(entry) ? kFirstAzimuths : 1;
    side.p_first.assign(std::size_t(azimuths), std::vector<double>(kFirstRows, 0.0));
    tbb::parallel_for(0, kFirstRows * azimuths, [&](int cell) {
        const int r = cell % kFirstRows, column = cell / kFirstRows;
        const double phi = azimuths > 1 ? 0.5 * kPi * column / (azimuths - 1) : 0.0;
        double& p_first = side.p_first[std::size_t(column)][std::size_t(r)];
        const Vec3 wo = row_direction(first_row_mu(r), top, phi);
        if (entry.delta()) {  // a delta lobe's choice needs no direction numbers
            p_first = leave_probability(entry, wo, 0.5, 0.5, n == 1).p;
            return;
        }
        const double diffuse_leaving = n == 1 ? 1.0 : entry.diffuse_reflection_share(wo);
        // Midpoints of a grid; cells where a lobe's directions cross the
        // horizon (the integrand jumps there) again on a finer grid of their own.
        constexpr int G = kFirstGrid, F = kFirstRefine;
        std::vector<Leave> v(std::size_t(G * G));
        for (int a = 0; a < G; ++a)
            for (int b = 0; b < G; ++b) v[std::size_t(a * G + b)] = leave_probability(single, wo, (a + 0.5) / G, (b + 0.5) / G, n == 1);
        auto lobes_at = [&](int a, int b) { return v[std::size_t(std::clamp(a, 0, G - 1) * G + std::clamp(b, 0, G - 1))].lobes; };
        double sum = 0;
        for (int a = 0; a < G; ++a)
            for (int b = 0; b < G; ++b) {
                const int here = lobes_at(a, b);
                if (lobes_at(a - 1, b) == here && lobes_at(a + 1, b) == here && lobes_at(a, b - 1) == here &&
                    lobes_at(a, b + 1) == here) {
                    sum += v[std::size_t(a * G + b)].p;
                    continue;
                }
                double fine = 0;
                for (int i = 0; i < F; ++i)
                    for (int j = 0; j < F; ++j)
                        fine += leave_probability(single, wo, (a + (i + 0.5) / F) / G, (b + (j + 0.5) / F) / G, n == 1).p;
                sum += fine / (F * F);
            }
        p_first = (1.0 - diffuse) * sum / double(G * G) + diffuse * diffuse_leaving;
    });

    // Fit walks, one independent stream per row: deterministic for any thread count.
    const int R = opt_.rows, NR = opt_.radial_bins, NA = opt_.azimuth_bins;
    const std::size_t cells = std::size_t(hemis_ * NR * NA);
    side.p_inner.assign(std::size_t(R), 0.0);
    side.p_inner_delta.assign(std::size_t(R), 0.0);
    side.table.assign(std::size_t(R), std::vector<double>(cells, 0.0));
    const double uniform = 1.0 / (kTwoPi * hemis_);
    side.albedo.assign(std::size_t(R), Albedo{});
    tbb::parallel_for(0, R, [&](int r) {
        const Vec3 wo = row_direction((r + 0.5) / R, top);
        Rng rng(opt_.seed, std::uint64_t(r) * 2 + (top ? 0 : 1));
        std::vector<double>& t = side.table[std::size_t(r)];
        std::uint64_t inner = 0, inner_delta = 0;
        Albedo sum, sum2;  // sums of the weights and of their squares, per side
        for (std::uint64_t i = 0; i < opt_.walks_per_row; ++i) {
            Diagnostics d;
            const auto s = scatter_walk(stack, wo, TransportMode::Radiance, rng, opt_.walk, &d);
            if (s) {
                const bool same_side = s->w.z * wo.z > 0;
                (same_side ? sum.R : sum.T) += s->weight;
                (same_side ? sum2.R : sum2.T) += s->weight * s->weight;
            }
            // A single interface has no inner part: the first-exit density is all of it.
            if (!s || d.vertices <= 1 || n == 1) continue;  // lost, or left at the first vertex (exact part)
            if (s->delta) { ++inner_delta; continue; }
            if (!splat(t, wo, s->w)) continue;
            ++inner;
        }
        const double N = double(opt_.walks_per_row);
        auto stderr_of = [N](const Spectrum& s1, const Spectrum& s2) {
            const Spectrum m = s1 / N;
            return sqrt(map(s2 / N - m * m, [N](double v) { return std::max(0.0, v) / std::max(1.0, N - 1); }));
        };
        side.albedo[std::size_t(r)] = {sum.R / N, sum.T / N, stderr_of(sum.R, sum2.R), stderr_of(sum.T, sum2.T)};
        if (n == 1) return;
        // A floor keeps the inner lobe alive where f can be positive but no fit walk landed.
        side.p_inner[std::size_t(r)] = std::max(double(inner) / N, can_scatter_diffusely_ ? 1e-4 : 0.0);
        side.p_inner_delta[std::size_t(r)] = double(inner_delta) / N;
        // Counts to density, blur (in bin space, per hemisphere), renormalise.
        for (int h = 0; h < hemis_; ++h)
            for (int i = 0; i < NR; ++i)
                for (int a = 0; a < NA; ++a) {
                    double& v = t[std::size_t((h * NR + i) * NA + a)];
                    v = inner ? v / (double(inner) * bin_solid_angle(i, a)) : 0.0;
                }
        std::vector<double> tmp(cells);
        auto at = [&](std::vector<double>& v, int h, int i, int a) -> double& {
            i = std::clamp(i, 0, NR - 1);
            a = std::clamp(a, 0, NA - 1);  // the fold makes both azimuth ends mirror boundaries
            return v[std::size_t((h * NR + i) * NA + a)];
        };
        for (int pass = 0; pass < opt_.smoothing_passes && inner; ++pass) {
            for (int h = 0; h < hemis_; ++h)
                for (int i = 0; i < NR; ++i)
                    for (int a = 0; a < NA; ++a)
                        at(tmp, h, i, a) = (at(t, h, i - 1, a) + 2 * at(t, h, i, a) + at(t, h, i + 1, a)) / 4;
            for (int h = 0; h < hemis_; ++h)
                for (int i = 0; i < NR; ++i)
                    for (int a = 0; a < NA; ++a)
                        at(t, h, i, a) = (at(tmp, h, i, a - 1) + 2 * at(tmp, h, i, a) + at(tmp, h, i, a + 1)) / 4;
        }
        double mass = 0;
        for (int h = 0; h < hemis_; ++h)
            for (int i = 0; i < NR; ++i)
                for (int a = 0; a < NA; ++a) mass += at(t, h, i, a) * bin_solid_angle(i, a);
        for (double& v : t) v = mass > 0 ? (1 - opt_.defensive) * v / mass + opt_.defensive * uniform : uniform;
    });
}

PdfModel::TableCoordinates PdfModel::table_coordinates(const Vec3& wo, const Vec3& wi) const {
    TableCoordinates c;
    c.hemisphere = wo.z * wi.z > 0 ? 0 : 1;
    if (c.hemisphere >= hemis_ || wi.z == 0) {
        c.hemisphere = -1;
        return c;
    }
    const double ro2 = wo.x * wo.x + wo.y * wo.y;
    const double dphi = ro2 > 0 ? std::abs(std::atan2(wo.x * wi.y - wo.y * wi.x, wo.x * wi.x + wo.y * wi.y))
                                : std::abs(std::atan2(wi.y, wi.x));
    c.radial = std::sqrt(std::max(0.0, 1 - std::abs(wi.z))) * opt_.radial_bins;
    c.azimuth = dphi / kPi * opt_.azimuth_bins;
    return c;
}

bool PdfModel::splat(std::vector<double>& t, const Vec3& wo, const Vec3& wi) const {
    // Bilinear in bin space: a few hundred exits per row make a smoother table
    // spread over their four nearest bins than dropped into one.
    const TableCoordinates c = table_coordinates(wo, wi);
    if (c.hemisphere < 0) return false;
    const int NR = opt_.radial_bins, NA = opt_.azimuth_bins;
    const double x = c.radial - 0.5, y = c.azimuth - 0.5;
    const int i0 = int(std::floor(x)), a0 = int(std::floor(y));
    const double fx = x - i0, fy = y - a0;
    for (int di = 0; di < 2; ++di)
        for (int da = 0; da < 2; ++da) {
            const int i = std::clamp(i0 + di, 0, NR - 1), a = std::clamp(a0 + da, 0, NA - 1);
            t[std::size_t((c.hemisphere * NR + i) * NA + a)] += (di ? fx : 1 - fx) * (da ? fy : 1 - fy);
        }
    return true;
}

double PdfModel::bin_solid_angle(int radial, int) const {
    // cos = 1 - r^2, so a ring between r_a and r_b spans r_b^2 - r_a^2 in cos;
    // each azimuth bin covers [phi, phi + pi / NA] on both sides of the fold.
    const double ra = double(radial) / opt_.radial_bins, rb = double(radial + 1) / opt_.radial_bins;
    return 2.0 * (kPi / opt_.azimuth_bins) * (rb * rb - ra * ra);
}

int PdfModel::bin_of(const Vec3& wo, const Vec3& wi) const {
    const TableCoordinates c = table_coordinates(wo, wi);
    if (c.hemisphere < 0) return -1;
    const int i = std::min(int(c.radial), opt_.radial_bins - 1);
    const int a = std::min(int(c.azimuth), opt_.azimuth_bins - 1);
    return (c.hemisphere * opt_.radial_bins + i) * opt_.azimuth_bins + a;
}

PdfModel::Lookup PdfModel::row_lookup(double mu) const {
    const double x = std::clamp(mu * opt_.rows - 0.5, 0.0, double(opt_.rows - 1));
    Lookup l;
    l.row0 = std::min(int(x), opt_.rows - 2);
    l.row1 = l.row0 + 1;
    l.t = x - l.row0;
    return l;
}

double PdfModel::first_exit_mass(const Side& side, const Vec3& wo) const {
    const double x = std::clamp(std::sqrt(std::abs(wo.z)) * (kFirstRows - 1), 0.0, double(kFirstRows - 1));
    const int a = std::min(int(x), kFirstRows - 2);
    const double t = x - a;
    auto column = [&](std::size_t c) {
        const std::vector<double>& p = side.p_first[c];
        return (1 - t) * p[std::size_t(a)] + t * p[std::size_t(a + 1)];
    };
    const int columns = int(side.p_first.size());
    if (columns == 1) return column(0);
    const double y = std::clamp(folded_azimuth(wo) / (0.5 * kPi) * (columns - 1), 0.0, double(columns - 1));
    const int b = std::min(int(y), columns - 2);
    const double u = y - b;
    return (1 - u) * column(std::size_t(b)) + u * column(std::size_t(b + 1));
}

double PdfModel::inner_density(const Side& side, const Lookup& l, const Vec3& wo, const Vec3& wi) const {
    const int b = bin_of(wo, wi);
    if (b < 0) return 0;
    return (1 - l.t) * side.table[std::size_t(l.row0)][std::size_t(b)] +
           l.t * side.table[std::size_t(l.row1)][std::size_t(b)];
}

double PdfModel::success_probability(const Vec3& wo) const {
    if (!(wo.z != 0)) return 0;
    const Side& side = wo.z > 0 ? top_ : bottom_;
    if (!side.enabled) return 0;
    const double mu = std::abs(wo.z);
    const Lookup l = row_lookup(mu);
    auto lerp = [&](const std::vector<double>& v) { return (1 - l.t) * v[std::size_t(l.row0)] + l.t * v[std::size_t(l.row1)]; };
    return first_exit_mass(side, wo) + lerp(side.p_inner) + lerp(side.p_inner_delta);
}

PdfModel::Albedo PdfModel::albedo(const Vec3& wo) const {
    if (!(wo.z != 0) || !is_finite(wo)) return {};
    const Side& side = wo.z > 0 ? top_ : bottom_;
    if (!side.enabled) return {};
    // Rows sit at |cos wo| = (r + 0.5) / rows: interpolate between the two
    // nearest, extrapolating from the end pair within half a row of 0 and 1.
    const double x = std::abs(wo.z) * opt_.rows - 0.5;
    const int r0 = std::clamp(int(std::floor(x)), 0, opt_.rows - 2);
    const double t = x - r0;
    const Albedo& a = side.albedo[std::size_t(r0)];
    const Albedo& b = side.albedo[std::size_t(r0 + 1)];
    auto mix = [t](const Spectrum& u, const Spectrum& v) {
        return map(u * (1 - t) + v * t, [](double y) { return std::max(0.0, y); });
    };
    auto mix_err = [t](const Spectrum& u, const Spectrum& v) {
        return sqrt(u * u * ((1 - t) * (1 - t)) + v * v * (t * t));
    };
    return {mix(a.R, b.R), mix(a.T, b.T), mix_err(a.R_stderr, b.R_stderr), mix_err(a.T_stderr, b.T_stderr)};
}

double PdfModel::delta_probability(const Vec3& wo) const {
    const double S = success_probability(wo);
    if (!(S > 0)) return 0;
    const Side& side = wo.z > 0 ? top_ : bottom_;
    const double mu = std::abs(wo.z);
    const Lookup l = row_lookup(mu);
    const double inner_delta = (1 - l.t) * side.p_inner_delta[std::size_t(l.row0)] + l.t * side.p_inner_delta[std::size_t(l.row1)];
    const double first_delta = side.entry->delta() ? first_exit_mass(side, wo) : 0.0;
    return std::clamp((first_delta + inner_delta) / S, 0.0, 1.0);
}

double PdfModel::pdf(const Vec3& wo, const Vec3& wi) const {
    if (!(wo.z != 0 && wi.z != 0) || !is_finite(wo) || !is_finite(wi)) return 0;
    const Side& side = wo.z > 0 ? top_ : bottom_;
    if (!side.enabled) return 0;
    const double S = success_probability(wo);
    if (!(S > 0)) return 0;
    double p = 0;
    if (leaves_at_first_vertex(num_interfaces_, wo, wi)) p += side.entry->pdf(wo, wi, Lobes::All);
    if (num_interfaces_ > 1) {
        const Lookup l = row_lookup(std::abs(wo.z));
        const double w = (1 - l.t) * side.p_inner[std::size_t(l.row0)] + l.t * side.p_inner[std::size_t(l.row1)];
        p += w * inner_density(side, l, wo, wi);
    }
    return p / S;
}

}  // namespace strata
