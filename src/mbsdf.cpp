// MDL measured BSDF files: reader, writer and bake (docs/interchange.md).
#include "strata/mbsdf.h"

#include "strata/atomic_file.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "strata/constants.h"

namespace strata {

namespace {

// The file's fixed strings (spec 23.1, 23.2). MBSDF_DATA= is the older
// spelling of the reflection tag; readers accept it, we write the explicit one.
constexpr const char* kMagic = "NVIDIA ARC MBSDF V1\n";
constexpr const char* kTagData = "MBSDF_DATA=";
constexpr const char* kTagReflection = "MBSDF_DATA_REFLECTION=";
constexpr const char* kTagTransmission = "MBSDF_DATA_TRANSMISSION=";
constexpr std::uint32_t kTypeScalar = 0, kTypeRgb = 1;
// The MDL SDK reads header lines into a 1024-byte buffer: a longer line would
// be split, so the writer keeps every metadata line (newline included) shorter.
constexpr std::size_t kMaxLine = 1023;

bool printable(unsigned char c) { return c >= 0x20 && c <= 0x7e; }

void put_u32(std::string& out, std::uint32_t v) {
    for (int b = 0; b < 4; ++b) out.push_back(char((v >> (8 * b)) & 0xffu));  // little-endian
}
void put_f32(std::string& out, float f) {
    static_assert(sizeof(float) == 4, "IEEE-754 single precision");
    std::uint32_t v;
    std::memcpy(&v, &f, 4);
    put_u32(out, v);
}

std::string escape_value(const std::string& s) {
    std::string out;
    for (unsigned char c : s) {
        if (c == '\n') out += "\\n";
        else if (c == '"') out += "\\\"";
        else if (c == '\\') out += "\\\\";
        else out.push_back(printable(c) ? char(c) : '?');
    }
    return out;
}

std::string unescape_value(const std::string& s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '\\' && i + 1 < s.size()) {
            const char n = s[i + 1];
            if (n == 'n' || n == '"' || n == '\\') {
                out.push_back(n == 'n' ? '\n' : n);
                ++i;
                continue;
            }
        }
        out.push_back(s[i]);  // other sequences: "not allowed and ignored", kept as written
    }
    return out;
}

class Cursor {
public:
    Cursor(const std::string& bytes, const std::string& source) : b_(bytes), source_(source) {}
    bool at_end() const { return pos_ == b_.size(); }
    std::size_t left() const { return b_.size() - pos_; }
    [[noreturn]] void fail(const std::string& why) const {
        throw MbsdfError(fmt::format("{}: not a valid MBSDF file: {} (at byte {})", source_, why, pos_));
    }
    /// A line without its '\n'; a missing '\n' is a truncated file.
    std::string line() {
        const std::size_t nl = b_.find('\n', pos_);
        if (nl == std::string::npos) fail("truncated: a header line without its newline");
        std::string s = b_.substr(pos_, nl - pos_);
        pos_ = nl + 1;
        return s;
    }
    std::uint32_t u32(const char* what) {
        if (left() < 4) fail(fmt::format("truncated in the {}", what));
        std::uint32_t v = 0;
        for (int b = 0; b < 4; ++b) v |= std::uint32_t(static_cast<unsigned char>(b_[pos_ + std::size_t(b)])) << (8 * b);
        pos_ += 4;
        return v;
    }
    float f32() {
        const std::uint32_t v = u32("data");
        float f;
        std::memcpy(&f, &v, 4);
        return f;
    }

private:
    const std::string& b_;
    const std::string& source_;
    std::size_t pos_ = 0;
};

MbsdfTable read_block(Cursor& in, const char* name) {
    const std::uint32_t type = in.u32("block's value type");
    if (type != kTypeScalar && type != kTypeRgb) in.fail(fmt::format("{}: value type {} (expected 0 or 1)", name, type));
    const std::uint32_t n_theta = in.u32("block's theta resolution");
    const std::uint32_t n_phi = in.u32("block's phi resolution");
    if (n_theta == 0 || n_phi == 0) in.fail(fmt::format("{}: resolution {} x {} (must be > 0)", name, n_theta, n_phi));
    const std::uint64_t channels = type == kTypeRgb ? 3 : 1;
    // nθ² fits 64 bits; compare against what is left by division, never overflowing.
    const std::uint64_t cells = std::uint64_t(n_theta) * n_theta;
    const std::uint64_t per_cell = 4 * channels * n_phi;
    if (cells > in.left() / per_cell)
        in.fail(fmt::format("{}: truncated: {} x {} x {} values of {} bytes need more than the {} bytes left", name,
                            n_theta, n_theta, n_phi, 4 * channels, in.left()));
    if (n_theta > (1u << 20) || n_phi > (1u << 20)) in.fail("resolution too large");
    MbsdfTable t(static_cast<int>(n_theta), static_cast<int>(n_phi));
    for (std::size_t c = 0; c < t.cells(); ++c) {
        float v[3];
        for (std::uint64_t k = 0; k < channels; ++k) {
            v[k] = in.f32();
            if (!std::isfinite(v[k]) || v[k] < 0)
                in.fail(fmt::format("{}: value {} of cell {} is {} (f must be finite and >= 0)", name, k, c, v[k]));
        }
        for (int k = 0; k < 3; ++k) t.rgb[c * 3 + std::size_t(k)] = v[channels == 3 ? k : 0];
    }
    return t;
}

void write_block(std::string& out, const char* tag, const MbsdfTable& t) {
    if (t.n_theta < 1 || t.n_phi < 1 || t.rgb.size() != t.cells() * 3)
        throw MbsdfError(fmt::format("write_mbsdf: a table of {} x {} with {} values", t.n_theta, t.n_phi, t.rgb.size()));
    out += tag;
    out += '\n';
    put_u32(out, kTypeRgb);
    put_u32(out, std::uint32_t(t.n_theta));
    put_u32(out, std::uint32_t(t.n_phi));
    for (float v : t.rgb) {
        if (!std::isfinite(v) || v < 0) throw MbsdfError(fmt::format("write_mbsdf: value {} (f must be finite and >= 0)", v));
        put_f32(out, v);
    }
}

// Linear interpolation weights between cell centres on one axis of n cells
// over [0, range]: the lower node and the weight of the upper one, clamped.
struct AxisWeight {
    int i0 = 0, i1 = 0;
    double t = 0;
};
AxisWeight axis_weight(double a, double range, int n) {
    const double x = a / range * double(n) - 0.5;
    AxisWeight w;
    if (!(x > 0)) return w;  // before the first centre (or NaN): clamp
    if (x >= double(n - 1)) {
        w.i0 = w.i1 = n - 1;
        return w;
    }
    w.i0 = int(std::floor(x));
    w.i1 = w.i0 + 1;
    w.t = x - double(w.i0);
    return w;
}

}  // namespace

MbsdfAngles mbsdf_angles(const Vec3& wi, const Vec3& wo) {
    MbsdfAngles a;
    // Transmission: wi's mirror image above the surface, (x, y, |z|).
    a.theta_i = std::acos(std::clamp(std::abs(wi.z), 0.0, 1.0));
    a.theta_o = std::acos(std::clamp(wo.z, 0.0, 1.0));
    // |phi_o - phi_i| folded into [0, pi]; 0 when either direction is vertical.
    a.delta_phi = std::atan2(std::abs(wi.x * wo.y - wi.y * wo.x), wi.x * wo.x + wi.y * wo.y);
    return a;
}

Spectrum MbsdfTable::value(int ti, int to, int p) const {
    const float* v = at(ti, to, p);
    Spectrum s;
    for (std::size_t c = 0; c < Spectrum::kChannels; ++c) s[c] = double(v[c % 3]);
    return s;
}

void MbsdfTable::set(int ti, int to, int p, const Spectrum& s) {
    float* v = at(ti, to, p);
    for (std::size_t c = 0; c < 3; ++c) v[c] = float(s[c % Spectrum::kChannels]);
}

double MbsdfTable::theta(int j) const { return (double(j) + 0.5) * (0.5 * kPi) / double(n_theta); }
double MbsdfTable::delta_phi(int k) const { return (double(k) + 0.5) * kPi / double(n_phi); }

Spectrum MbsdfTable::lookup(const MbsdfAngles& a) const {
    const AxisWeight wi = axis_weight(a.theta_i, 0.5 * kPi, n_theta);
    const AxisWeight wo = axis_weight(a.theta_o, 0.5 * kPi, n_theta);
    const AxisWeight wp = axis_weight(a.delta_phi, kPi, n_phi);
    Spectrum sum(0.0);
    for (int di = 0; di < 2; ++di)
        for (int dout = 0; dout < 2; ++dout)
            for (int dp = 0; dp < 2; ++dp) {
                const double w = (di ? wi.t : 1 - wi.t) * (dout ? wo.t : 1 - wo.t) * (dp ? wp.t : 1 - wp.t);
                if (w == 0) continue;
                sum += w * value(di ? wi.i1 : wi.i0, dout ? wo.i1 : wo.i0, dp ? wp.i1 : wp.i0);
            }
    return sum;
}

Spectrum Mbsdf::eval(const Vec3& wi, const Vec3& wo) const {
    if (wo.z < 0) return Spectrum(0.0);  // the viewer is always above
    const bool transmit = wi.z < 0;
    if (transmit ? !has_transmission : !has_reflection) return Spectrum(0.0);
    return (transmit ? transmission : reflection).lookup(mbsdf_angles(wi, wo));
}

std::string Mbsdf::meta(const std::string& key) const {
    for (const auto& [k, v] : metadata)
        if (k == key) return v;
    return "";
}

Mbsdf parse_mbsdf(const std::string& bytes, const std::string& source) {
    Cursor in(bytes, source);
    const std::size_t magic_len = std::strlen(kMagic);
    if (bytes.compare(0, magic_len, kMagic) != 0) in.fail("the header is not \"NVIDIA ARC MBSDF V1\"");
    in.line();
    Mbsdf m;
    std::string tag;
    for (;;) {
        if (in.at_end()) in.fail("no data block");
        std::string l = in.line();
        if (l == kTagData || l == kTagReflection || l == kTagTransmission) {
            tag = l;
            break;
        }
        for (unsigned char c : l)
            if (!printable(c)) in.fail(fmt::format("a metadata line with the non-printable byte 0x{:02x}", unsigned(c)));
        const std::size_t eq = l.find("=\"");
        if (eq == std::string::npos || eq == 0 || l.size() < eq + 3 || l.back() != '"')
            in.fail(fmt::format("a header line that is neither key=\"value\" nor a data tag: \"{}\"", l.substr(0, 80)));
        m.metadata.emplace_back(l.substr(0, eq), unescape_value(l.substr(eq + 2, l.size() - eq - 3)));
    }
    if (tag != kTagTransmission) {
        m.reflection = read_block(in, "reflection");
        m.has_reflection = true;
        if (!in.at_end()) {
            tag = in.line();
            if (tag != kTagTransmission)
                in.fail(fmt::format("after the reflection block: \"{}\" (expected {} or the end)", tag.substr(0, 80),
                                    kTagTransmission));
        }
    }
    if (tag == kTagTransmission) {  // the first block, or the one after reflection
        m.transmission = read_block(in, "transmission");
        m.has_transmission = true;
    }
    if (!in.at_end()) in.fail(fmt::format("{} bytes after the last data block", in.left()));
    return m;
}

Mbsdf read_mbsdf(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw MbsdfError(fmt::format("{}: cannot open", path));
    std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (f.bad()) throw MbsdfError(fmt::format("{}: read error", path));
    return parse_mbsdf(bytes, path);
}

std::string serialize_mbsdf(const Mbsdf& m) {
    if (!m.has_reflection && !m.has_transmission) throw MbsdfError("write_mbsdf: no data block");
    std::string out = kMagic;
    for (const auto& [k, v] : m.metadata) {
        if (k.empty()) throw MbsdfError("write_mbsdf: an empty metadata key");
        for (unsigned char c : k)
            if (!printable(c) || c == '=' || c == '"' || c == ' ')
                throw MbsdfError(fmt::format("write_mbsdf: metadata key \"{}\" (printable ASCII without =, \" or spaces)", k));
        std::string value = escape_value(v);
        // Keep the line within the SDK's buffer; never cut an escape in half.
        const std::size_t room = kMaxLine - 1 - (k.size() + 3);  // '=', two quotes; the newline is the 1
        if (k.size() + 4 > kMaxLine) throw MbsdfError(fmt::format("write_mbsdf: metadata key of {} bytes", k.size()));
        if (value.size() > room) {
            value.resize(room);
            std::size_t slashes = 0;
            for (auto it = value.rbegin(); it != value.rend() && *it == '\\'; ++it) ++slashes;
            if (slashes % 2) value.pop_back();
        }
        out += k + "=\"" + value + "\"\n";
    }
    if (m.has_reflection) write_block(out, kTagReflection, m.reflection);
    if (m.has_transmission) write_block(out, kTagTransmission, m.transmission);
    return out;
}

void write_mbsdf(const std::string& path, const Mbsdf& m) {
    try {
        write_file_atomically(path, serialize_mbsdf(m));
    } catch (const std::runtime_error& e) {
        throw MbsdfError(e.what());
    }
}

std::string mbsdf_anisotropy(const Stack& stack) {
    const StackDesc& d = stack.desc();
    for (std::size_t i = 0; i < d.interfaces.size(); ++i) {
        const InterfaceDesc& f = d.interfaces[i];
        // Interfaces and media alternate in the file: interface i is layers[2i].
        if (f.kind != InterfaceDesc::Kind::Diffuse && f.alpha_x != f.alpha_y)
            return fmt::format("layers[{}]: anisotropic roughness [{}, {}] (the MBSDF format is isotropic)", 2 * i,
                               f.alpha_x, f.alpha_y);
    }
    return "";
}

MbsdfBake bake_mbsdf(const Stack& stack, const MbsdfBakeOptions& opt) {
    if (const std::string why = mbsdf_anisotropy(stack); !why.empty()) throw MbsdfError(why);
    if (opt.n_theta < 1 || opt.n_phi < 1 || opt.samples < 1)
        throw MbsdfError(fmt::format("bake_mbsdf: resolution {} x {}, {} samples", opt.n_theta, opt.n_phi, opt.samples));
    const auto t0 = std::chrono::steady_clock::now();
    const int nt = opt.n_theta, np = opt.n_phi;
    MbsdfBake out;
    Mbsdf& m = out.mbsdf;
    m.has_reflection = true;
    m.has_transmission = stack.transmissive();
    m.reflection = out.reflection_stderr = MbsdfTable(nt, np);
    if (m.has_transmission) m.transmission = out.transmission_stderr = MbsdfTable(nt, np);

    // Tasks: reflection once per unordered (ti <= to) pair and delta_phi,
    // its value serving both orders (exactly reciprocal); then every
    // transmission cell. Estimate e's seed is seed * golden + e.
    const std::uint64_t pairs = std::uint64_t(nt) * std::uint64_t(nt + 1) / 2;
    const std::uint64_t refl_tasks = pairs * std::uint64_t(np);
    const std::uint64_t trans_tasks = m.has_transmission ? std::uint64_t(nt) * std::uint64_t(nt) * std::uint64_t(np) : 0;
    const std::uint64_t tasks = refl_tasks + trans_tasks;
    std::vector<std::pair<int, int>> pair_of(static_cast<std::size_t>(pairs));
    for (int ti = 0, k = 0; ti < nt; ++ti)
        for (int to = ti; to < nt; ++to) pair_of[std::size_t(k++)] = {ti, to};

    const MbsdfTable& grid = m.reflection;
    auto estimate = [&](const Vec3& wi, const Vec3& wo, std::uint64_t samples, std::uint64_t index) {
        RunOptions ro;
        ro.samples = samples;
        ro.seed = opt.seed * 0x9e3779b97f4a7c15ULL + index;
        ro.method = opt.method;
        ro.walk = opt.walk;
        return estimate_eval(stack, wi, wo, ro);
    };
    std::mutex mutex;  // diagnostics (sums: order-independent) and progress
    std::atomic<std::uint64_t> done{0};
    tbb::parallel_for(std::uint64_t(0), tasks, [&](std::uint64_t task) {
        Diagnostics diag;
        if (task < refl_tasks) {
            const auto [ta, tb] = pair_of[std::size_t(task / std::uint64_t(np))];
            const int p = int(task % std::uint64_t(np));
            // Direction a at azimuth 0, b at delta_phi; both orders of (wi, wo).
            const Vec3 a = spherical_direction(grid.theta(ta), 0.0);
            const Vec3 b = spherical_direction(grid.theta(tb), grid.delta_phi(p));
            const std::uint64_t n1 = (opt.samples + 1) / 2, n2 = opt.samples / 2;
            const Estimate e1 = estimate(a, b, n1, 2 * task);
            Spectrum mean = e1.mean * double(n1), var = e1.stderr_ * e1.stderr_ * double(n1 * n1);
            diag += e1.diag;
            if (n2 > 0) {
                const Estimate e2 = estimate(b, a, n2, 2 * task + 1);
                mean += e2.mean * double(n2);
                var += e2.stderr_ * e2.stderr_ * double(n2 * n2);
                diag += e2.diag;
            }
            const double n = double(opt.samples);
            mean /= n;
            const Spectrum se = sqrt(var) / n;
            for (const auto& [ti, to] : {std::pair{ta, tb}, std::pair{tb, ta}}) {
                m.reflection.set(ti, to, p, mean);
                out.reflection_stderr.set(ti, to, p, se);
            }
        } else {
            const std::uint64_t c = task - refl_tasks;
            const int ti = int(c / std::uint64_t(nt * np)), to = int(c / std::uint64_t(np) % std::uint64_t(nt));
            const int p = int(c % std::uint64_t(np));
            // The light below: the mirror image of a direction at (theta_i, 0).
            Vec3 wi = spherical_direction(grid.theta(ti), 0.0);
            wi.z = -wi.z;
            const Vec3 wo = spherical_direction(grid.theta(to), grid.delta_phi(p));
            const Estimate e = estimate(wi, wo, opt.samples, 2 * refl_tasks + c);
            m.transmission.set(ti, to, p, e.mean);
            out.transmission_stderr.set(ti, to, p, e.stderr_);
            diag = e.diag;
        }
        const std::uint64_t finished = ++done;
        std::unique_lock lock(mutex);
        out.diag += diag;
        if (opt.progress) opt.progress(double(finished) / double(tasks), opt.progress_user);
    });
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace strata
