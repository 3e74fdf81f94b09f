#include "strata/preview/lobe.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "strata/constants.h"
#include "strata/preview/font.h"
#include "strata/preview/view.h"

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
        for (std::size_t i = 0; i < n; ++i)
            if (std::isfinite(d.value[h][i])) {
                d.max_value = std::max(d.max_value, d.value[h][i]);
                d.max_channel = std::max(d.max_channel, d.rgb[h][i].max());
            }
    d.transmissive = transmissive;
    const DeltaLobeEnergy delta = delta_lobe_energy(stack, st.wi, st.seed);
    d.delta_reflection = delta.reflection;
    d.delta_transmission = delta.transmission;
    return d;
}

DeltaLobeEnergy delta_lobe_energy(const Stack& stack, const Vec3& wi, std::uint64_t seed) {
    RunOptions opt;
    opt.samples = 1 << 16;
    opt.seed = seed ^ 0x5bd1e995u;  // not the views' own streams
    const AlbedoEstimate a = estimate_albedo(stack, wi, opt);
    return {a.R_delta.mean, a.T_delta.mean};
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

namespace {
// The text one code point shorter, ending in "..." (UTF-8: no half characters).
std::string shortened(std::string s) {
    if (s.size() >= 3 && s.compare(s.size() - 3, 3, "...") == 0) s.resize(s.size() - 3);
    while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xc0) == 0x80) s.pop_back();
    if (!s.empty()) s.pop_back();
    return s + "...";
}
}  // namespace

Image lobe_picture(const LobeData& d, const Vec3& wi, const LobeStyle& style, const std::string& title) {
    const int res = d.resolution;
    // One text size for every label of the picture, in proportion to the
    // disks (13 px at the default --res 128), never below a legible 10 px.
    const int font_px = std::clamp(int(std::lround(res / 10.0)), 10, 40);
    const int line = text_height(font_px), margin = std::max(6, font_px / 2), gap = std::max(2, font_px / 5);
    auto width = [&](const std::string& s) { return text_width(s, font_px); };
    // The hemispheres light leaves through: both when the stack transmits,
    // else only wi's side.
    std::vector<int> disks;
    for (int h = 0; h < 2; ++h)
        if (d.transmissive || (h == 0) == (wi.z >= 0)) disks.push_back(h);
    const std::string tick_sample = "1.0e-10";
    const int bar_w = std::max(7, font_px / 2), tick_w = width(tick_sample) + 2 * gap;
    // Each disk sits centred in a slot wide enough for its label.
    const int slot = std::max(res, std::max(width("Reflection"), width("Transmission")));
    const double vmax = style.false_colour ? d.max_value : d.max_channel;
    const std::string info =
        fmt::format("f cos max {:.2e}, {}{}", vmax, style.log ? fmt::format("log, {:g} decades", style.decades) : "linear",
                    style.false_colour ? ", channel mean" : "");
    const double dr = d.delta_reflection.average(), dt = d.delta_transmission.average();
    const std::string delta = dr > 0 || dt > 0
                                  ? fmt::format("specular R {:.1f}%, T {:.1f}% (not shown)", 100 * dr, 100 * dt)
                                  : std::string("no specular lobes");
    const int W = std::max(margin + int(disks.size()) * (slot + margin) + bar_w + tick_w + margin,
                           2 * margin + std::max(width(info), width(delta)));
    const int top = margin + 2 * line + gap;           // below the title and the disk labels
    const int text_top = top + res + (line + 1) / 2 + gap;  // below the bar's last tick label
    const int H = text_top + 2 * line + margin / 2;
    Image img(W, H);
    auto text = [&](int x, int y, const std::string& s, const float colour[3]) {
        draw_text(img, x, y, s, font_px, colour, TextEncoding::Srgb);  // the picture is display-referred
    };
    const float bg[3] = {0.12f, 0.12f, 0.13f}, white[3] = {0.92f, 0.92f, 0.92f}, grey[3] = {0.6f, 0.6f, 0.62f};
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) std::copy(bg, bg + 3, img.at(x, y));
    const double peak = vmax > 0 ? vmax : 1.0;
    auto brightness = [&](double v) {  // the scale: [0, 1]
        if (!(v > 0)) return 0.0;
        if (!style.log) return std::min(v / peak, 1.0);
        return std::clamp(1 + std::log10(v / peak) / style.decades, 0.0, 1.0);
    };
    // A pixel's display colour (sRGB-encoded, in [0, 1]).
    auto shade = [&](const Spectrum& rgb, double mean, float out[3]) {
        if (style.false_colour) return colour_map(brightness(mean), out);
        const double m = std::max({rgb[0], rgb[1 % kChannels], rgb[2 % kChannels], 0.0});
        double lin[3] = {0, 0, 0};
        if (m > 0) {
            if (style.log) {
                // The hue of the pixel at the brightness of the scale.
                const double b = brightness(m);
                for (int c = 0; c < 3; ++c) lin[c] = std::max(rgb[std::size_t(c) % kChannels], 0.0) / m * b;
            } else {
                const double in[3] = {rgb[0] / peak, rgb[1 % kChannels] / peak, rgb[2 % kChannels] / peak};
                apply_view(View{}, in, lin);
            }
        }
        for (int c = 0; c < 3; ++c) out[c] = float(to_srgb8(lin[c])) / 255.0f;
    };
    for (std::size_t k = 0; k < disks.size(); ++k) {
        const int h = disks[k], sx = margin + int(k) * (slot + margin), ox = sx + (slot - res) / 2;
        const bool reflect = (h == 0) == (wi.z >= 0);
        const std::string label = reflect ? "Reflection" : "Transmission";
        text(sx + (slot - width(label)) / 2, top - line, label, grey);
        for (int py = 0; py < res; ++py)
            for (int px = 0; px < res; ++px) {
                const std::size_t i = std::size_t(py) * std::size_t(res) + std::size_t(px);
                if (std::isnan(d.value[h][i])) continue;
                shade(d.rgb[h][i], d.value[h][i], img.at(ox + px, top + py));
            }
        // Rings of equal theta (30 and 60 degrees): radius sqrt(1 - cos theta) of the equal-area map.
        for (double theta : {30.0, 60.0}) {
            const double r = std::sqrt(1 - std::cos(theta * kPi / 180)) * res / 2;
            const int steps = int(8 * r) + 16;
            for (int j = 0; j < steps; j += 3) {  // dotted
                const double a = 2 * kPi * j / steps;
                const int x = ox + int(std::lround(res / 2.0 + r * std::cos(a) - 0.5));
                const int y = top + int(std::lround(res / 2.0 + r * std::sin(a) - 0.5));
                if (x >= 0 && y >= 0 && x < W && y < H) std::copy(grey, grey + 3, img.at(x, y));
            }
        }
    }
    // Mark the incident direction with a small cross where its disk is shown.
    {
        int px, py, h;
        lobe_direction_pixel(res, wi, px, py, h);
        const auto it = std::find(disks.begin(), disks.end(), h);
        if (it != disks.end()) {
            const int cx = margin + int(it - disks.begin()) * (slot + margin) + (slot - res) / 2 + px, cy = top + py;
            const float cyan[3] = {0.3f, 0.9f, 1.0f};
            const int arm = std::max(3, font_px / 4);
            for (int k = -arm; k <= arm; ++k)
                for (const auto& [x, y] : {std::pair{cx + k, cy}, std::pair{cx, cy + k}})
                    if (x >= 0 && y >= 0 && x < W && y < H) std::copy(cyan, cyan + 3, img.at(x, y));
        }
    }
    // The scale bar: grey for true colour (brightness), the colour map for false colour.
    const int bx = margin + int(disks.size()) * (slot + margin);
    for (int y = 0; y < res; ++y) {
        const double v = style.log ? peak * std::pow(10.0, -style.decades * y / (res - 1.0)) : peak * (1 - y / (res - 1.0));
        float c[3];
        shade(Spectrum(v), v, c);
        for (int x = 0; x < bar_w; ++x) std::copy(c, c + 3, img.at(bx + x, top + y));
    }
    const int ticks = style.log ? int(std::min(style.decades, 6.0)) : 4;
    for (int i = 0; i <= ticks; ++i) {
        const double frac = double(i) / ticks;  // 0 at the top
        const double v = style.log ? peak * std::pow(10.0, -style.decades * frac) : peak * (1 - frac);
        const int y = top + int(frac * (res - 1));
        text(bx + bar_w + gap, std::clamp(y - line / 2, 0, H - line), fmt::format("{:.1e}", v), white);
    }
    // The title, shortened with "..." when it does not fit.
    const int room = W - 2 * margin;
    std::string shown = title;
    while (width(shown) > room && shown.size() > 3) shown = shortened(shown);
    text(margin, margin, shown, white);
    text(margin, text_top, info, grey);
    // The delta lobes, which the disks cannot show.
    text(margin, text_top + line, delta, grey);
    return img;
}

Image lobe_picture(const LobeData& data, const Vec3& wi, bool log, double decades, const std::string& title) {
    return lobe_picture(data, wi, LobeStyle{log, decades, true}, title);
}

}  // namespace strata::preview
