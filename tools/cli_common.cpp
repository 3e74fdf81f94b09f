#include "cli_common.h"

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "strata/material_io.h"

namespace strata::cli {

namespace {
double now_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t");
    const auto b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}
}  // namespace

double parse_angle(const std::string& raw, const std::string& option, double lo, double hi) {
    const std::string text = trim(raw);
    double v = 0;
    const auto* first = text.data();
    const auto* last = text.data() + text.size();
    const auto res = std::from_chars(first, last, v);
    if (text.empty() || res.ec != std::errc() || res.ptr != last)
        throw UsageError(fmt::format("{}: expected an angle in degrees, got \"{}\"", option, raw));
    if (!std::isfinite(v) || v < lo || v > hi)
        throw UsageError(fmt::format("{}: angle {} is outside [{}, {}] degrees", option, text, lo, hi));
    return v;
}

Vec3 parse_direction(const std::string& text, const std::string& option) {
    const auto comma = text.find(',');
    const double theta = parse_angle(text.substr(0, comma), option + " (theta)", 0, 180);
    const double phi = comma == std::string::npos ? 0.0 : parse_angle(text.substr(comma + 1), option + " (phi)", -360, 360);
    return direction_from_degrees(theta, phi);
}

std::uint64_t positive_count(std::int64_t n, const std::string& option) {
    if (n <= 0) throw UsageError(fmt::format("{}: expected a positive count, got {}", option, n));
    // Far beyond any useful run (days of compute), and a sure sign of a typo.
    constexpr std::int64_t kMaxCount = std::int64_t(1) << 40;
    if (n > kMaxCount) throw UsageError(fmt::format("{}: {} is too large (at most 2^40 = {})", option, n, kMaxCount));
    return std::uint64_t(n);
}

Stack load_stack(const std::string& path) {
    const StackDesc desc = load_material(path);
    try {
        return Stack(desc);
    } catch (const std::invalid_argument& e) {
        throw MaterialError(path + ": " + e.what());
    }
}

std::optional<Method> method_option(const std::string& name) {
    if (name == "auto") return std::nullopt;
    if (const auto m = parse_method(name)) return *m;
    throw UsageError(fmt::format("--method: expected auto, uni, bdpt or bdpt-naive, got \"{}\"", name));
}

Method resolve_method(const std::optional<Method>& choice, const Stack& stack, double min_gain) {
    if (choice) return *choice;
    const MethodChoice c = choose_method(stack, min_gain);
    if (c.diag.disagreements)
        std::fprintf(stderr,
                     "strata: warning: uni and bdpt disagree beyond noise on this material (%llu of %d pilot "
                     "direction pairs): one of them misses paths, which is a bug; using %s (the choice never "
                     "falls on the one that comes out short)\n",
                     static_cast<unsigned long long>(c.diag.disagreements), c.pairs,
                     std::string(method_name(c.method)).c_str());
    return c.method;
}

nlohmann::json to_json(const Spectrum& s) {
    nlohmann::json a = nlohmann::json::array();
    for (double v : s) a.push_back(v);
    return a;
}

std::string format_spectrum(const Spectrum& s) {
    std::string out;
    for (std::size_t c = 0; c < s.size(); ++c) out += fmt::format("{}{:.6g}", c ? " " : "", s[c]);
    return out;
}

Progress::Progress(bool enabled) : enabled_(enabled && isatty(STDOUT_FILENO) && isatty(STDERR_FILENO)), start_(now_seconds()) {}
Progress::~Progress() { finish(); }

void Progress::callback(double fraction, void* self) { static_cast<Progress*>(self)->update(fraction); }

void Progress::update(double fraction) {
    if (!enabled_) return;
    const double elapsed = now_seconds() - start_;
    if (elapsed < 1.0) return;
    constexpr int kWidth = 40;
    const int filled = int(fraction * kWidth);
    const double left = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
    std::string bar(std::size_t(filled), '=');
    bar.resize(kWidth, ' ');
    std::fprintf(stderr, "\r[%s] %3d%%  %.0fs left ", bar.c_str(), int(fraction * 100), left);
    std::fflush(stderr);
    drawn_ = true;
}

void Progress::finish() {
    if (drawn_) {
        std::fprintf(stderr, "\r%*s\r", 70, "");
        std::fflush(stderr);
        drawn_ = false;
    }
}

void warn_diagnostics(const Diagnostics& d) {
    if (d.depth_limited)
        std::fprintf(stderr, "strata: warning: %llu walks stopped at --max-depth (biased low)\n",
                     static_cast<unsigned long long>(d.depth_limited));
    if (d.safety_capped)
        std::fprintf(stderr, "strata: warning: %llu walks hit the safety cap of vertices (biased low)\n",
                     static_cast<unsigned long long>(d.safety_capped));
    if (d.invalid)
        std::fprintf(stderr, "strata: warning: %llu non-finite samples were discarded\n",
                     static_cast<unsigned long long>(d.invalid));
}

}  // namespace strata::cli
