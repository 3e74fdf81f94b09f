#include "strata/preview/lobe.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "strata/preview/font.h"

namespace strata::preview {

bool lobe_pixel_direction(int res, int px, int py, int h, Vec3& wo) {
    const double x = (px + 0.5) / res * 2 - 1, y = 1 - (py + 0.5) / res * 2;
    const double r2 = x * x + y * y;
    if (r2 > 1) return false;
    const double c = 1 - r2, s = std::sqrt(std::max(0.0, 1 - c * c));
    const double r = std::sqrt(r2);
    const double cx = r > 0 ? x / r : 1, cy = r > 0 ? y / r : 0;
    wo = {s * cx, s * cy, h == 0 ? c : -c};
    return true;
}

void lobe_direction_pixel(int res, const Vec3& wo, int& px, int& py, int& h) {
    h = wo.z >= 0 ? 0 : 1;
    const double c = std::abs(wo.z), r = std::sqrt(std::max(0.0, 1 - c));
    const double s = std::hypot(wo.x, wo.y);
    const double x = s > 0 ? r * wo.x / s : 0, y = s > 0 ? r * wo.y / s : 0;
    px = std::clamp(int((x + 1) / 2 * res), 0, res - 1);
    py = std::clamp(int((1 - y) / 2 * res), 0, res - 1);
}

LobeData compute_lobe(const Stack& stack, const LobeSettings& st) {
    LobeData d;
    const int res = st.resolution;
    d.resolution = res;
    const std::size_t n = std::size_t(res) * std::size_t(res);
    for (int h = 0; h < 2; ++h) {
        d.value[h].assign(n, std::numeric_limits<double>::quiet_NaN());
        d.stderr_[h].assign(n, std::numeric_limits<double>::quiet_NaN());
        d.rgb[h].assign(n, Spectrum(0.0));
    }
    const bool transmissive = stack.transmissive();
    std::atomic<int> rows_done{0};
    const int rows = 2 * res;
    tbb::parallel_for(0, rows, [&](int row) {
        const int h = row / res, py = row % res;
        for (int px = 0; px < res; ++px) {
            Vec3 wo;
            if (!lobe_pixel_direction(res, px, py, h, wo)) continue;
            const std::size_t idx = std::size_t(py) * std::size_t(res) + std::size_t(px);
            if (h == 1 && !transmissive && st.wi.z > 0) {  // nothing leaves an opaque stack's bottom
                d.value[h][idx] = d.stderr_[h][idx] = 0;
                continue;
            }
            Rng rng(st.seed, std::uint64_t(h) * n + idx);
            Spectrum sum(0.0);
            double s1 = 0, s2 = 0;
            for (int i = 0; i < st.spp; ++i) {
                Spectrum f = eval_sample(st.method, stack, st.wi, wo, rng);
                if (!f.is_finite()) f = Spectrum(0.0);
                const Spectrum v = f * std::abs(wo.z);
                sum += v;
                const double a = v.average();
                s1 += a;
                s2 += a * a;
            }
            const double m = s1 / st.spp;
            d.rgb[h][idx] = sum / double(st.spp);
            d.value[h][idx] = m;
            d.stderr_[h][idx] = st.spp > 1 ? std::sqrt(std::max(0.0, (s2 / st.spp - m * m) / (st.spp - 1))) : 0;
        }
        const int done = ++rows_done;
        if (st.progress && done % 8 == 0) st.progress(double(done) / rows, st.progress_user);
    });
    for (int h = 0; h < 2; ++h)
        for (double v : d.value[h])
            if (std::isfinite(v)) d.max_value = std::max(d.max_value, v);
    return d;
}

void colour_map(double t, float out[3]) {
    // Dark violet through red and orange to pale yellow: monotone in lightness.
    static const float stops[][3] = {{0.00f, 0.00f, 0.02f}, {0.12f, 0.05f, 0.36f}, {0.45f, 0.08f, 0.50f},
                                     {0.80f, 0.20f, 0.30f}, {0.98f, 0.55f, 0.10f}, {0.99f, 0.85f, 0.30f},
                                     {1.00f, 1.00f, 0.85f}};
    static const double at[] = {0.0, 0.15, 0.35, 0.55, 0.75, 0.9, 1.0};
    t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
    int i = 0;
    while (i < 5 && t > at[i + 1]) ++i;
    const double f = (t - at[i]) / (at[i + 1] - at[i]);
    for (int c = 0; c < 3; ++c) out[c] = float(stops[i][c] * (1 - f) + stops[i + 1][c] * f);
}

Image lobe_picture(const LobeData& d, const Vec3& wi, bool log, double decades, const std::string& title) {
    const int res = d.resolution, margin = 12, label_h = 22, bar_w = 14, tick_w = 64;
    const int W = margin + res + margin + res + margin + bar_w + tick_w, H = label_h + 14 + res + margin + 14;
    Image img(W, H);
    const float bg[3] = {0.12f, 0.12f, 0.13f}, white[3] = {0.92f, 0.92f, 0.92f}, grey[3] = {0.6f, 0.6f, 0.62f};
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) std::copy(bg, bg + 3, img.at(x, y));
    const double vmax = d.max_value > 0 ? d.max_value : 1.0;
    auto normalised = [&](double v) {
        if (!(v > 0)) return 0.0;
        if (!log) return v / vmax;
        return 1 + std::log10(v / vmax) / decades;
    };
    const int top = label_h + 14;
    for (int h = 0; h < 2; ++h) {
        const int ox = margin + h * (res + margin);
        draw_text(img, ox + (res - text_width(h ? "TRANSMISSION" : "REFLECTION", 1)) / 2, label_h + 2,
                  h ? "TRANSMISSION" : "REFLECTION", 1, grey);
        for (int py = 0; py < res; ++py)
            for (int px = 0; px < res; ++px) {
                const double v = d.value[h][std::size_t(py) * std::size_t(res) + std::size_t(px)];
                if (std::isnan(v)) continue;
                colour_map(normalised(v), img.at(ox + px, top + py));
            }
    }
    // Mark the incident direction (and, for reflection, its mirror) with small crosses.
    auto cross = [&](const Vec3& w, const float* col) {
        int px, py, h;
        lobe_direction_pixel(res, w, px, py, h);
        const int cx = margin + h * (res + margin) + px, cy = top + py;
        for (int k = -3; k <= 3; ++k)
            for (const auto& [x, y] : {std::pair{cx + k, cy}, std::pair{cx, cy + k}})
                if (x >= 0 && y >= 0 && x < W && y < H) std::copy(col, col + 3, img.at(x, y));
    };
    const float cyan[3] = {0.3f, 0.9f, 1.0f};
    cross(wi, cyan);
    // Colour bar with ticks.
    const int bx = margin + 2 * (res + margin);
    for (int y = 0; y < res; ++y) {
        float c[3];
        colour_map(1.0 - double(y) / (res - 1), c);
        for (int x = 0; x < bar_w; ++x) std::copy(c, c + 3, img.at(bx + x, top + y));
    }
    const int ticks = log ? int(std::min(decades, 6.0)) : 4;
    for (int i = 0; i <= ticks; ++i) {
        const double frac = double(i) / ticks;  // 0 at the top
        const double v = log ? vmax * std::pow(10.0, -decades * frac) : vmax * (1 - frac);
        const int y = top + int(frac * (res - 1));
        draw_text(img, bx + bar_w + 4, std::clamp(y - 3, 0, H - 7), fmt::format("{:.1E}", v), 1, white);
    }
    // The title at double size when it fits, else at single size, shortened with "..." if still too long.
    const int room = W - 2 * margin;
    const int title_scale = text_width(title, 2) <= room ? 2 : 1;
    std::string shown = title;
    while (text_width(shown, title_scale) > room && shown.size() > 3) shown = shown.substr(0, shown.size() - 4) + "...";
    draw_text(img, margin, title_scale == 2 ? 4 : 8, shown, title_scale, white);
    const std::string info = fmt::format("F COS  MAX {:.3E}  {}", d.max_value, log ? fmt::format("LOG {} DECADES", decades) : "LINEAR");
    draw_text(img, margin, H - 11, info, 1, grey);
    return img;
}

}  // namespace strata::preview
