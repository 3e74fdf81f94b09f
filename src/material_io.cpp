#include "strata/material_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "strata/estimators.h"

namespace strata {

using nlohmann::json;

namespace {

constexpr std::uintmax_t kMaxFileBytes = 16u << 20;
constexpr int kMaxNesting = 64;
constexpr double kMaxRoughness = 10.0;

[[noreturn]] void fail(const std::string& path, const std::string& msg) {
    throw MaterialError(path.empty() ? msg : path + ": " + msg);
}

// A short rendering of a JSON value for messages.
std::string shown(const json& v) {
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return s;
}

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

bool is_number(const json& v) { return v.is_number() && !v.is_boolean(); }

bool in_range(double x, double lo, double hi, bool lo_open, bool hi_open) {
    return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
}

double number_in(const json& v, const std::string& path, const std::string& expected, double lo, double hi,
                 bool lo_open = false, bool hi_open = false) {
    if (!is_number(v)) fail(path, "expected " + expected + ", got " + shown(v));
    const double x = v.get<double>();
    if (!in_range(x, lo, hi, lo_open, hi_open)) fail(path, "expected " + expected + ", got " + shown(v));
    return x;
}

void check_keys(const json& obj, const std::string& path, std::initializer_list<const char*> allowed) {
    for (const auto& [key, value] : obj.items()) {
        bool ok = false;
        for (const char* a : allowed) ok = ok || key == a;
        if (ok) continue;
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(join(path, key), "unknown key (expected one of: " + list + ")");
    }
}

constexpr const char* kColourForms = "a colour \"#rrggbb\" or {\"srgb\": [r, g, b]}";

bool is_colour(const json& v) {
    return (v.is_string() && v.get<std::string>().rfind('#', 0) == 0) || (v.is_object() && v.contains("srgb"));
}

// An artist's colour, sRGB-encoded: "#rrggbb" (hex bytes / 255) or
// {"srgb": x or [r, g, b]} in [0, 1]; returned linear (srgb_to_linear).
Spectrum colour_in(const json& v, const std::string& path) {
    Spectrum s;
    if (v.is_string()) {
        const std::string text = v.get<std::string>();
        if (text.size() != 1 + 2 * kChannels)
            fail(path, fmt::format("expected a colour \"#rrggbb\" ({} hex digits after '#'), got {}", 2 * kChannels,
                                   shown(v)));
        for (std::size_t c = 0; c < kChannels; ++c) {
            int byte = 0;
            for (std::size_t i = 1 + 2 * c; i < 3 + 2 * c; ++i) {
                const char ch = text[i];
                const int digit = ch >= '0' && ch <= '9'   ? ch - '0'
                                  : ch >= 'a' && ch <= 'f' ? ch - 'a' + 10
                                  : ch >= 'A' && ch <= 'F' ? ch - 'A' + 10
                                                           : -1;
                if (digit < 0)
                    fail(path, fmt::format("expected a colour \"#rrggbb\" of hex digits 0-9, a-f, got {} (bad digit '{}')",
                                           shown(v), ch));
                byte = 16 * byte + digit;
            }
            s[c] = srgb_to_linear(byte / 255.0);
        }
        return s;
    }
    check_keys(v, path, {"srgb"});
    const json& e = v.at("srgb");
    const std::string ep = join(path, "srgb");
    const std::string what = "an sRGB-encoded value in [0, 1]";
    if (is_number(e)) return Spectrum(srgb_to_linear(number_in(e, ep, what, 0, 1)));
    if (!e.is_array() || e.size() != kChannels)
        fail(ep, fmt::format("expected {} or an array of {} such values, got {}", what, kChannels, shown(e)));
    for (std::size_t c = 0; c < kChannels; ++c)
        s[c] = srgb_to_linear(number_in(e[c], ep + "[" + std::to_string(c) + "]", what, 0, 1));
    return s;
}

Spectrum spectrum_in(const json& v, const std::string& path, const std::string& what, double lo, double hi,
                     bool lo_open = false, bool hi_open = false) {
    const std::string expected = what + " or an array of " + std::to_string(kChannels) + " such numbers";
    if (is_colour(v)) {
        const Spectrum s = colour_in(v, path);
        for (std::size_t c = 0; c < kChannels; ++c)
            if (!in_range(s[c], lo, hi, lo_open, hi_open))
                fail(path, fmt::format("expected {}; the colour {} is {:.6g} in linear channel {}", what, shown(v), s[c], c));
        return s;
    }
    if (v.is_string()) fail(path, "expected " + expected + ", or " + kColourForms + ", got " + shown(v));
    if (is_number(v)) return Spectrum(number_in(v, path, expected, lo, hi, lo_open, hi_open));
    if (!v.is_array() || v.size() != kChannels) fail(path, "expected " + expected + ", got " + shown(v));
    Spectrum s;
    for (std::size_t c = 0; c < kChannels; ++c)
        s[c] = number_in(v[c], path + "[" + std::to_string(c) + "]", what, lo, hi, lo_open, hi_open);
    return s;
}

const json* find(const json& obj, const char* key) {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}

// Named metals: absolute RGB eta, k integrated from measured spectra by
// scripts/metals.py (sources and method: docs/material-format.md).
struct NamedMetal {
    const char* name;
    double eta[3];
    double k[3];
};
static_assert(kChannels == 3, "the named-metal table is RGB");
constexpr NamedMetal kMetals[] = {
#include "metals_table.inc"
};

std::string metal_names() {
    std::string list;
    for (const NamedMetal& m : kMetals) list += (list.empty() ? "" : ", ") + std::string(m.name);
    return list;
}

const NamedMetal* find_metal(std::string name) {
    if (name == "aluminum") name = "aluminium";  // the American spelling
    for (const NamedMetal& m : kMetals)
        if (name == m.name) return &m;
    return nullptr;
}

// Where textured parameters go while parsing; null for parse_material(),
// which accepts constants only.
struct TextureSink {
    MaterialTemplate* tmpl = nullptr;
    std::string base_dir;
};

bool is_texture_object(const json& v) {
    return v.is_object() && (v.contains("texture") || v.contains("checker") || v.contains("noise"));
}

// A constant scalar or RGB value, for the a/b values of procedural textures.
Spectrum constant_in(const json& v, const std::string& path, bool scalar, const std::string& what, double lo,
                     double hi, bool lo_open, bool hi_open) {
    if (scalar) return Spectrum(number_in(v, path, what, lo, hi, lo_open, hi_open));
    return spectrum_in(v, path, what, lo, hi, lo_open, hi_open);
}

// Two positive frequencies: a number (both) or [u, v].
void pair_in(const json& v, const std::string& path, double& a, double& b) {
    if (is_number(v)) {
        a = b = number_in(v, path, "a number > 0 or [u, v]", 0, 1e6, true);
    } else if (v.is_array() && v.size() == 2) {
        a = number_in(v[0], path + "[0]", "a number > 0", 0, 1e6, true);
        b = number_in(v[1], path + "[1]", "a number > 0", 0, 1e6, true);
    } else {
        fail(path, "expected a number > 0 or [u, v], got " + shown(v));
    }
}

// A textured parameter: records it in the sink and returns its value at the
// centre of the uv square (so that the base description validates).
Spectrum read_texture(const json& v, const std::string& path, TextureSink* sink, TexturedField field, int index,
                      bool scalar, const std::string& what, double lo, double hi, bool lo_open = false,
                      bool hi_open = false) {
    if (!sink || !sink->tmpl)
        fail(path, "is a textured parameter; textures are supported by `strata render` only (`strata lobe` and "
                   "`strata slice` take --uv U,V to evaluate one point); give a constant here");
    const int kinds = int(v.contains("texture")) + int(v.contains("checker")) + int(v.contains("noise"));
    if (kinds != 1) fail(path, "give exactly one of \"texture\", \"checker\" or \"noise\"");
    Texture tex;
    if (const json* file = find(v, "texture")) {
        check_keys(v, path, {"texture", "scale", "tiling", "srgb"});
        if (!file->is_string()) fail(join(path, "texture"), "expected a PNG file name, got " + shown(*file));
        std::filesystem::path fp(file->get<std::string>());
        if (fp.is_relative()) fp = std::filesystem::path(sink->base_dir) / fp;
        bool srgb = true;
        if (const json* b = find(v, "srgb")) {
            if (!b->is_boolean()) fail(join(path, "srgb"), "expected true or false, got " + shown(*b));
            srgb = b->get<bool>();
        }
        double scale = 1, tu = 1, tv = 1;
        if (const json* sc = find(v, "scale")) scale = number_in(*sc, join(path, "scale"), "a number >= 0", 0, 1e12);
        if (const json* t = find(v, "tiling")) pair_in(*t, join(path, "tiling"), tu, tv);
        std::shared_ptr<TextureImage> img;
        try {
            img = std::make_shared<TextureImage>(read_png_texture(fp.string(), srgb));
        } catch (const std::exception& e) {
            fail(join(path, "texture"), e.what());
        }
        tex = Texture::image(std::move(img), scale, tu, tv);
    } else {
        const bool checker = v.contains("checker");
        const std::string kp = join(path, checker ? "checker" : "noise");
        const json& p = v.at(checker ? "checker" : "noise");
        check_keys(v, path, {checker ? "checker" : "noise"});
        if (!p.is_object()) fail(kp, "expected an object like {\"a\": ..., \"b\": ..., \"scale\": ...}, got " + shown(p));
        if (checker) check_keys(p, kp, {"a", "b", "scale"});
        else check_keys(p, kp, {"a", "b", "scale", "octaves", "seed"});
        const json* a = find(p, "a");
        const json* b = find(p, "b");
        if (!a || !b) fail(join(kp, a ? "b" : "a"), "missing (a procedural texture blends between \"a\" and \"b\")");
        const Spectrum va = constant_in(*a, join(kp, "a"), scalar, what, lo, hi, lo_open, hi_open);
        const Spectrum vb = constant_in(*b, join(kp, "b"), scalar, what, lo, hi, lo_open, hi_open);
        double su = 8, sv = 8;
        if (const json* sc = find(p, "scale")) pair_in(*sc, join(kp, "scale"), su, sv);
        if (checker) {
            tex = Texture::checker(va, vb, su, sv);
        } else {
            int octaves = 4;
            std::uint32_t seed = 0;
            if (const json* o = find(p, "octaves")) octaves = int(number_in(*o, join(kp, "octaves"), "an integer in [1, 12]", 1, 12));
            if (const json* sd = find(p, "seed")) seed = std::uint32_t(number_in(*sd, join(kp, "seed"), "an integer >= 0", 0, 4294967295.0));
            tex = Texture::noise(va, vb, su, octaves, seed);
        }
    }
    // Every value the texture can produce must be a valid parameter value.
    const Spectrum tlo = tex.min_value(), thi = tex.max_value();
    for (std::size_t c = 0; c < kChannels; ++c) {
        const double l = scalar ? tlo.average() : tlo[c], h = scalar ? thi.average() : thi[c];
        const bool ok = (lo_open ? l > lo : l >= lo) && (hi_open ? h < hi : h <= hi);
        if (!ok)
            fail(path, fmt::format("texture values span [{:.4g}, {:.4g}] but this parameter expects {}", l, h, what));
    }
    sink->tmpl->textures.push_back({path, field, index, scalar, tex});
    const Spectrum centre = tex.eval(0.5, 0.5);
    return scalar ? Spectrum(centre.average()) : centre;
}

void read_microfacet(const json& layer, const std::string& path, InterfaceDesc& d, TextureSink* sink, int index) {
    if (const json* r = find(layer, "roughness")) {
        const std::string rp = join(path, "roughness");
        const std::string expected = "a number >= 0 or [x, y]";
        if (is_texture_object(*r)) {
            d.alpha_x = d.alpha_y = read_texture(*r, rp, sink, TexturedField::Roughness, index, true,
                                                 fmt::format("a roughness in [0, {}]", kMaxRoughness), 0,
                                                 kMaxRoughness)[0];
        } else if (is_number(*r)) {
            d.alpha_x = d.alpha_y = number_in(*r, rp, expected, 0, std::numeric_limits<double>::max());
        } else if (r->is_array() && r->size() == 2) {
            d.alpha_x = number_in((*r)[0], rp + "[0]", "a number >= 0", 0, std::numeric_limits<double>::max());
            d.alpha_y = number_in((*r)[1], rp + "[1]", "a number >= 0", 0, std::numeric_limits<double>::max());
        } else {
            fail(rp, "expected " + expected + ", got " + shown(*r));
        }
        if (d.alpha_x > kMaxRoughness || d.alpha_y > kMaxRoughness)
            fail(rp, fmt::format("expected a roughness <= {} (alpha; 1 is already very rough), got {}", kMaxRoughness,
                                 shown(*r)));
    }
    if (const json* v = find(layer, "distribution")) {
        const std::string vp = join(path, "distribution");
        if (*v == "ggx") d.distribution = Distribution::GGX;
        else if (*v == "beckmann") d.distribution = Distribution::Beckmann;
        else fail(vp, "expected \"ggx\" or \"beckmann\", got " + shown(*v));
    }
    if (const json* v = find(layer, "shadowing")) {
        const std::string vp = join(path, "shadowing");
        if (*v == "height-correlated") d.shadowing = Shadowing::HeightCorrelated;
        else if (*v == "separable") d.shadowing = Shadowing::Separable;
        else fail(vp, "expected \"height-correlated\" or \"separable\", got " + shown(*v));
    }
    if (const json* v = find(layer, "microsurface")) {
        const std::string vp = join(path, "microsurface");
        if (*v == "single") d.microsurface = Microsurface::Single;
        else if (*v == "multiple") d.microsurface = Microsurface::Multiple;
        else fail(vp, "expected \"single\" or \"multiple\", got " + shown(*v));
        // The walk's first bounce is the height-correlated single-scattering
        // model; a separable G2 there would not be the same microsurface.
        if (d.microsurface == Microsurface::Multiple && d.shadowing != Shadowing::HeightCorrelated)
            fail(vp, "\"multiple\" needs \"shadowing\": \"height-correlated\" (the random walk on the "
                     "microsurface is height-correlated by construction)");
    }
}

double read_ior(const json& obj, const std::string& path, double fallback) {
    const json* v = find(obj, "ior");
    return v ? number_in(*v, join(path, "ior"), "a number > 0", 0, 1e3, true) : fallback;
}

double read_exterior(const json& root, const char* key) {
    const json* e = find(root, key);
    if (!e) return 1.0;
    if (!e->is_object()) fail(key, "expected an object like {\"ior\": 1.0}, got " + shown(*e));
    check_keys(*e, key, {"ior"});
    return read_ior(*e, key, 1.0);
}

bool is_interface_type(const std::string& t) { return t == "dielectric" || t == "conductor" || t == "diffuse"; }

// A spectrum parameter that may be textured.
Spectrum spectrum_param(const json& v, const std::string& path, TextureSink* sink, TexturedField field, int index,
                        const std::string& what, double lo, double hi, bool lo_open = false, bool hi_open = false) {
    if (is_texture_object(v)) return read_texture(v, path, sink, field, index, false, what, lo, hi, lo_open, hi_open);
    return spectrum_in(v, path, what, lo, hi, lo_open, hi_open);
}
double number_param(const json& v, const std::string& path, TextureSink* sink, TexturedField field, int index,
                    const std::string& expected, double lo, double hi, bool lo_open = false, bool hi_open = false) {
    if (is_texture_object(v)) return read_texture(v, path, sink, field, index, true, expected, lo, hi, lo_open, hi_open)[0];
    return number_in(v, path, expected, lo, hi, lo_open, hi_open);
}

// `ior_below`: a dielectric's "ior" shorthand, the index of the medium below it.
InterfaceDesc read_interface(const json& layer, const std::string& path, const std::string& type, TextureSink* sink,
                             int index, std::optional<double>& ior_below) {
    InterfaceDesc d;
    ior_below.reset();
    if (type == "dielectric") {
        check_keys(layer, path, {"type", "ior", "roughness", "distribution", "shadowing", "microsurface"});
        d.kind = InterfaceDesc::Kind::Dielectric;
        read_microfacet(layer, path, d, sink, index);
        if (find(layer, "ior")) ior_below = read_ior(layer, path, 1.0);
    } else if (type == "conductor") {
        check_keys(layer, path,
                   {"type", "metal", "eta", "k", "reflectance", "edge_tint", "roughness", "distribution", "shadowing",
                    "microsurface"});
        d.kind = InterfaceDesc::Kind::Conductor;
        read_microfacet(layer, path, d, sink, index);
        const json* metal = find(layer, "metal");
        const json* eta = find(layer, "eta");
        const json* k = find(layer, "k");
        const json* refl = find(layer, "reflectance");
        const json* tint = find(layer, "edge_tint");
        if (metal) {
            const std::string mp = join(path, "metal");
            for (const char* other : {"eta", "k", "reflectance", "edge_tint"})
                if (find(layer, other))
                    fail(mp, fmt::format("give either \"metal\" or \"{}\", not both (a named metal sets eta and k)",
                                         other));
            if (!metal->is_string()) fail(mp, "expected a metal name (one of: " + metal_names() + "), got " + shown(*metal));
            const NamedMetal* m = find_metal(metal->get<std::string>());
            if (!m) fail(mp, "unknown metal " + shown(*metal) + " (expected one of: " + metal_names() + ")");
            for (std::size_t c = 0; c < kChannels; ++c) {
                d.eta[c] = m->eta[c];
                d.k[c] = m->k[c];
            }
            return d;
        }
        if (refl && (eta || k)) fail(path, "give either \"eta\" and \"k\" or \"reflectance\", not both");
        if (tint && (eta || k))
            fail(join(path, "edge_tint"), "applies to a conductor given by \"reflectance\", not by \"eta\" and \"k\"");
        if (refl || !(eta || k)) {
            d.conductor_from_reflectance = true;
            d.reflectance = refl ? spectrum_param(*refl, join(path, "reflectance"), sink, TexturedField::Reflectance,
                                                  index, "a number in [0, 1]", 0, 1)
                                 : Spectrum(1.0);
            d.edge_tint = tint ? spectrum_param(*tint, join(path, "edge_tint"), sink, TexturedField::EdgeTint, index,
                                                "a number in [0, 1]", 0, 1)
                               : Spectrum(1.0);
        } else {
            d.eta = eta ? spectrum_param(*eta, join(path, "eta"), sink, TexturedField::Eta, index, "a number > 0", 0,
                                         1e3, true)
                        : Spectrum(1.0);
            d.k = k ? spectrum_param(*k, join(path, "k"), sink, TexturedField::K, index, "a number >= 0", 0, 1e3)
                    : Spectrum(0.0);
        }
    } else {
        check_keys(layer, path, {"type", "reflectance", "target_albedo"});
        d.kind = InterfaceDesc::Kind::Diffuse;
        const json* refl = find(layer, "reflectance");
        if (refl && find(layer, "target_albedo"))
            fail(join(path, "target_albedo"), "give either \"reflectance\" or \"target_albedo\" (which solves for it), not both");
        d.reflectance = refl ? spectrum_param(*refl, join(path, "reflectance"), sink, TexturedField::Reflectance,
                                              index, "a number in [0, 1]", 0, 1)
                             : Spectrum(0.5);
    }
    return d;
}

Slab read_medium(const json& layer, const std::string& path, bool last_medium, TextureSink* sink, int index) {
    check_keys(layer, path, {"type", "ior", "thickness", "sigma_t", "albedo", "g", "target_albedo"});
    if (find(layer, "albedo") && find(layer, "target_albedo"))
        fail(join(path, "target_albedo"), "give either \"albedo\" or \"target_albedo\" (which solves for it), not both");
    Slab s;
    if (const json* v = find(layer, "ior"); v && is_texture_object(*v))
        s.ior = number_param(*v, join(path, "ior"), sink, TexturedField::Ior, index, "a number > 0", 0, 1e3, true);
    else
        s.ior = read_ior(layer, path, 1.5);
    if (const json* t = find(layer, "thickness")) {
        const std::string tp = join(path, "thickness");
        if (t->is_string() && (*t == "inf" || *t == "infinite")) {
            if (!last_medium) fail(tp, "\"inf\" (semi-infinite) is only allowed for the last medium");
            s.thickness = std::numeric_limits<double>::infinity();
        } else {
            s.thickness = number_param(*t, tp, sink, TexturedField::Thickness, index, "a number >= 0 or \"inf\"", 0, 1e12);
        }
    }
    if (const json* v = find(layer, "sigma_t"))
        s.sigma_t = spectrum_param(*v, join(path, "sigma_t"), sink, TexturedField::SigmaT, index, "a number >= 0", 0, 1e12);
    if (const json* v = find(layer, "albedo"))
        s.albedo = spectrum_param(*v, join(path, "albedo"), sink, TexturedField::Albedo, index, "a number in [0, 1]", 0, 1);
    if (const json* v = find(layer, "g"))
        s.phase = HenyeyGreenstein(
            number_param(*v, join(path, "g"), sink, TexturedField::G, index, "a number in (-1, 1)", -1, 1, true, true));
    return s;
}

int max_nesting(const std::string& text) {
    int depth = 0, deepest = 0;
    bool in_string = false, escaped = false;
    for (char ch : text) {
        if (in_string) {
            if (escaped) escaped = false;
            else if (ch == '\\') escaped = true;
            else if (ch == '"') in_string = false;
            continue;
        }
        if (ch == '"') in_string = true;
        else if (ch == '[' || ch == '{') deepest = std::max(deepest, ++depth);
        else if (ch == ']' || ch == '}') --depth;
    }
    return deepest;
}

// "target_albedo" (docs/material-format.md): the diffuse base's reflectance
// or a slab's single-scattering albedo that makes the stack's reflected
// fraction at normal incidence (estimate_albedo's R, fixed seed) equal the
// target, per channel by bisection on [0, 1] (R grows with either).
struct AlbedoTarget {
    std::string path;
    bool slab = false;
    std::size_t index = 0;
    Spectrum target;
};

constexpr std::uint64_t kTargetSamples = 1 << 14;
constexpr std::uint64_t kTargetSeed = 0x7a26e7;
constexpr int kTargetIterations = 12;  // 2^-12 in the parameter: below the estimate's noise

AlbedoSolve solve_albedo_target(StackDesc& desc, const AlbedoTarget& t) {
    Spectrum& param = t.slab ? desc.slabs[t.index].albedo : desc.interfaces[t.index].reflectance;
    RunOptions opt;
    opt.samples = kTargetSamples;
    opt.seed = kTargetSeed;
    const auto albedo_at = [&](const Spectrum& p) {
        param = p;
        return estimate_albedo(Stack(desc), Vec3(0, 0, 1), opt).R;
    };
    const Estimate lo_e = albedo_at(Spectrum(0.0)), hi_e = albedo_at(Spectrum(1.0));
    const char* name = t.slab ? "albedo" : "reflectance";
    for (std::size_t c = 0; c < kChannels; ++c) {
        const double lo = lo_e.mean[c] - 4 * lo_e.stderr_[c], hi = hi_e.mean[c] + 4 * hi_e.stderr_[c];
        if (t.target[c] < lo - 1e-3 || t.target[c] > hi + 1e-3)
            fail(t.path, fmt::format("{:.4g} in channel {} is out of reach: with {} from 0 to 1 the stack's albedo at "
                                     "normal incidence goes from {:.4g} to {:.4g}",
                                     t.target[c], c, name, lo_e.mean[c], hi_e.mean[c]));
    }
    Spectrum lo(0.0), hi(1.0);
    for (int it = 0; it < kTargetIterations; ++it) {
        const Spectrum mid = 0.5 * (lo + hi);
        const Estimate e = albedo_at(mid);
        for (std::size_t c = 0; c < kChannels; ++c) (e.mean[c] < t.target[c] ? lo[c] : hi[c]) = mid[c];
    }
    const Spectrum value = 0.5 * (lo + hi);
    const Estimate e = albedo_at(value);
    return {t.path, name, t.target, value, e.mean, e.stderr_};
}

StackDesc parse_impl(const json& j, TextureSink* sink, std::vector<AlbedoSolve>* solves) {
    if (!j.is_object()) fail("", "a material must be a JSON object with a \"layers\" array, got " + shown(j));
    check_keys(j, "", {"name", "description", "top", "bottom", "layers"});
    StackDesc desc;
    if (const json* n = find(j, "name")) {
        if (!n->is_string()) fail("name", "expected a string, got " + shown(*n));
        desc.name = n->get<std::string>();
    }
    if (const json* n = find(j, "description"); n && !n->is_string())
        fail("description", "expected a string, got " + shown(*n));
    desc.top_ior = read_exterior(j, "top");
    desc.bottom_ior = read_exterior(j, "bottom");

    const json* layers = find(j, "layers");
    if (!layers) fail("layers", "missing: a material needs a \"layers\" array (interface, medium, interface, ...)");
    if (!layers->is_array() || layers->empty())
        fail("layers", "expected a non-empty array of layers, got " + shown(*layers));
    const std::size_t count = layers->size();
    // Shorthand (docs/material-format.md): two interfaces in a row get a
    // zero-thickness clear slab between them; a dielectric's "ior" is the
    // index of the medium below it (the next slab, or the bottom exterior).
    bool want_interface = true;
    std::optional<AlbedoTarget> target;
    std::optional<double> ior_below;
    std::string ior_below_path;
    for (std::size_t i = 0; i < count; ++i) {
        const std::string path = "layers[" + std::to_string(i) + "]";
        const json& layer = (*layers)[i];
        if (!layer.is_object()) fail(path, "expected an object with a \"type\", got " + shown(layer));
        const json* type = find(layer, "type");
        if (!type) fail(join(path, "type"), "missing (expected \"dielectric\", \"conductor\", \"diffuse\" or \"medium\")");
        if (!type->is_string()) fail(join(path, "type"), "expected a string, got " + shown(*type));
        const std::string t = type->get<std::string>();
        if (!is_interface_type(t) && t != "medium")
            fail(join(path, "type"), "expected \"dielectric\", \"conductor\", \"diffuse\" or \"medium\", got " + shown(*type));
        if (want_interface && t == "medium")
            fail(path, "expected an interface (dielectric, conductor or diffuse) here, got a medium: layers alternate "
                       "interface, medium, interface, ...");
        if (!want_interface && t != "medium") {
            // Two interfaces in a row: the slab between them is
            // {"type": "medium", "thickness": 0}, with the upper one's "ior".
            Slab s;
            s.thickness = 0;
            s.ior = ior_below.value_or(s.ior);
            desc.slabs.push_back(s);
            ior_below.reset();
            want_interface = true;
        }
        if (want_interface) {
            desc.interfaces.push_back(read_interface(layer, path, t, sink, int(desc.interfaces.size()), ior_below));
            ior_below_path = join(path, "ior");
            if ((t == "conductor" || t == "diffuse") && i + 1 != count)
                fail(path, "an opaque " + t + " interface must be the last layer (nothing below it can be reached)");
        } else {
            Slab s = read_medium(layer, path, i + 2 == count, sink, int(desc.slabs.size()));
            if (ior_below) {
                if (const json* mi = find(layer, "ior"); mi && !(is_number(*mi) && s.ior == *ior_below))
                    fail(ior_below_path,
                         fmt::format("{} conflicts with {}.ior = {} (a dielectric's \"ior\" is the index of the medium "
                                     "below it; give it once)",
                                     *ior_below, path, shown(*mi)));
                s.ior = *ior_below;
                ior_below.reset();
            }
            desc.slabs.push_back(s);
        }
        if (const json* ta = find(layer, "target_albedo")) {  // the readers accepted it: a diffuse base or a slab
            const std::string tp = join(path, "target_albedo");
            if (target)
                fail(tp, "only one target_albedo per material (" + target->path + " has one; the solves would interact)");
            target = AlbedoTarget{tp, !want_interface,
                                  want_interface ? desc.interfaces.size() - 1 : desc.slabs.size() - 1,
                                  spectrum_in(*ta, tp, "a number in [0, 1]", 0, 1)};
        }
        want_interface = !want_interface;
    }
    if (want_interface)
        fail("layers[" + std::to_string(count - 1) + "]",
             "the stack must end with an interface (interface, medium, ..., interface), got a medium");
    if (ior_below) {
        // The last interface's "ior" is the bottom exterior's.
        if (const json* b = find(j, "bottom"); b && b->contains("ior") && desc.bottom_ior != *ior_below)
            fail(ior_below_path, fmt::format("{} conflicts with bottom.ior = {} (a dielectric's \"ior\" is the index "
                                             "below it: here the bottom exterior's; give it once)",
                                             *ior_below, desc.bottom_ior));
        desc.bottom_ior = *ior_below;
    }
    if (target) {
        if (target->slab && desc.slabs[target->index].clear())
            fail(target->path, "a clear slab (sigma_t 0) scatters nothing: its albedo cannot change the stack's");
        if (sink && sink->tmpl && !sink->tmpl->textures.empty())
            fail(target->path, "cannot be combined with textured parameters (the solve is for one stack)");
        AlbedoSolve solve = solve_albedo_target(desc, *target);
        if (solves) solves->push_back(std::move(solve));
    }
    return desc;
}

json parse_json_text(const std::string& text, const std::string& source) {
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) fail(source, "the material file is empty");
    if (max_nesting(text) > kMaxNesting)
        fail(source, "JSON nested deeper than " + std::to_string(kMaxNesting) + " levels; not a material file");
    try {
        return json::parse(text);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e400
        fail(source, std::string("not valid JSON: ") + e.what());
    }
}

}  // namespace

StackDesc parse_material(const json& j) { return parse_impl(j, nullptr, nullptr); }
StackDesc parse_material(const json& j, std::vector<AlbedoSolve>* solves) { return parse_impl(j, nullptr, solves); }

MaterialTemplate parse_material_template(const json& j, const std::string& base_dir) {
    MaterialTemplate t;
    TextureSink sink{&t, base_dir};
    t.base = parse_impl(j, &sink, nullptr);
    // The centre values validate the structure; each texture's range was checked on its own.
    return t;
}

MaterialTemplate parse_material_template_text(const std::string& text, const std::string& source,
                                              const std::string& base_dir) {
    const json j = parse_json_text(text, source);
    try {
        return parse_material_template(j, base_dir);
    } catch (const MaterialError& e) {
        throw MaterialError(source + ": " + e.what());
    }
}

void MaterialTemplate::build(double u, double v, StackDesc& out) const {
    out = base;
    for (const TexturedParameter& p : textures) {
        Spectrum val = p.texture.eval(u, v);
        if (p.scalar) val = Spectrum(val.average());
        const auto i = std::size_t(p.index);
        switch (p.field) {
            case TexturedField::Roughness: out.interfaces[i].alpha_x = out.interfaces[i].alpha_y = val[0]; break;
            case TexturedField::Eta: out.interfaces[i].eta = val; break;
            case TexturedField::K: out.interfaces[i].k = val; break;
            case TexturedField::Reflectance: out.interfaces[i].reflectance = val; break;
            case TexturedField::EdgeTint: out.interfaces[i].edge_tint = val; break;
            case TexturedField::Ior: out.slabs[i].ior = val[0]; break;
            case TexturedField::Thickness: out.slabs[i].thickness = val[0]; break;
            case TexturedField::SigmaT: out.slabs[i].sigma_t = val; break;
            case TexturedField::Albedo: out.slabs[i].albedo = val; break;
            case TexturedField::G: out.slabs[i].phase = HenyeyGreenstein(val[0]); break;
        }
    }
}

StackDesc MaterialTemplate::at(double u, double v) const {
    StackDesc d;
    build(u, v, d);
    return d;
}

StackDesc parse_material_text(const std::string& text, const std::string& source) {
    return parse_material_text(text, source, nullptr);
}

StackDesc parse_material_text(const std::string& text, const std::string& source, std::vector<AlbedoSolve>* solves) {
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) fail(source, "the material file is empty");
    if (max_nesting(text) > kMaxNesting)
        fail(source, "JSON nested deeper than " + std::to_string(kMaxNesting) + " levels; not a material file");
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e400
        fail(source, std::string("not valid JSON: ") + e.what());
    }
    try {
        return parse_material(j, solves);
    } catch (const MaterialError& e) {
        throw MaterialError(source + ": " + e.what());
    }
}

namespace {
std::string read_material_file(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) fail(path, "no such file");
    if (fs::is_directory(status)) fail(path, "is a directory, not a material file");
    if (!fs::is_regular_file(status)) fail(path, "is not a regular file");
    const auto size = fs::file_size(path, ec);
    if (ec) fail(path, "cannot read its size: " + ec.message());
    if (size > kMaxFileBytes)
        fail(path, fmt::format("is {} bytes; material files are limited to {} bytes", size, kMaxFileBytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot be opened for reading");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) fail(path, "read error");
    return ss.str();
}
}  // namespace

StackDesc load_material(const std::string& path) { return load_material(path, nullptr); }
StackDesc load_material(const std::string& path, std::vector<AlbedoSolve>* solves) {
    return parse_material_text(read_material_file(path), path, solves);
}

MaterialTemplate load_material_template(const std::string& path) {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    return parse_material_template_text(read_material_file(path), path, dir.empty() ? "." : dir);
}

json material_to_json(const StackDesc& desc) {
    auto spec = [](const Spectrum& s) {
        json a = json::array();
        for (double v : s) a.push_back(v);
        return a;
    };
    auto rough = [](const InterfaceDesc& d, json& o) {
        if (d.alpha_x == d.alpha_y) o["roughness"] = d.alpha_x;
        else o["roughness"] = {d.alpha_x, d.alpha_y};
        o["distribution"] = d.distribution == Distribution::GGX ? "ggx" : "beckmann";
        o["shadowing"] = d.shadowing == Shadowing::HeightCorrelated ? "height-correlated" : "separable";
        if (d.microsurface == Microsurface::Multiple) o["microsurface"] = "multiple";
    };
    json j;
    if (!desc.name.empty()) j["name"] = desc.name;
    j["top"] = {{"ior", desc.top_ior}};
    j["bottom"] = {{"ior", desc.bottom_ior}};
    json layers = json::array();
    for (std::size_t i = 0; i < desc.interfaces.size(); ++i) {
        const InterfaceDesc& d = desc.interfaces[i];
        json o;
        switch (d.kind) {
            case InterfaceDesc::Kind::Dielectric: o["type"] = "dielectric"; rough(d, o); break;
            case InterfaceDesc::Kind::Conductor:
                o["type"] = "conductor";
                rough(d, o);
                if (d.conductor_from_reflectance) {
                    o["reflectance"] = spec(d.reflectance);
                    o["edge_tint"] = spec(d.edge_tint);
                } else {
                    o["eta"] = spec(d.eta);
                    o["k"] = spec(d.k);
                }
                break;
            case InterfaceDesc::Kind::Diffuse: o["type"] = "diffuse"; o["reflectance"] = spec(d.reflectance); break;
        }
        layers.push_back(o);
        if (i < desc.slabs.size()) {
            const Slab& s = desc.slabs[i];
            json m = {{"type", "medium"}, {"ior", s.ior}, {"sigma_t", spec(s.sigma_t)}, {"albedo", spec(s.albedo)},
                      {"g", s.phase.g()}};
            if (s.infinite()) m["thickness"] = "inf";
            else m["thickness"] = s.thickness;
            layers.push_back(m);
        }
    }
    j["layers"] = layers;
    return j;
}

}  // namespace strata
