#include "strata/material_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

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

double number_in(const json& v, const std::string& path, const std::string& expected, double lo, double hi,
                 bool lo_open = false, bool hi_open = false) {
    if (!is_number(v)) fail(path, "expected " + expected + ", got " + shown(v));
    const double x = v.get<double>();
    const bool ok = std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
    if (!ok) fail(path, "expected " + expected + ", got " + shown(v));
    return x;
}

Spectrum spectrum_in(const json& v, const std::string& path, const std::string& what, double lo, double hi,
                     bool lo_open = false, bool hi_open = false) {
    const std::string expected = what + " or an array of " + std::to_string(kChannels) + " such numbers";
    if (is_number(v)) return Spectrum(number_in(v, path, expected, lo, hi, lo_open, hi_open));
    if (!v.is_array() || v.size() != kChannels) fail(path, "expected " + expected + ", got " + shown(v));
    Spectrum s;
    for (std::size_t c = 0; c < kChannels; ++c)
        s[c] = number_in(v[c], path + "[" + std::to_string(c) + "]", what, lo, hi, lo_open, hi_open);
    return s;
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

const json* find(const json& obj, const char* key) {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}

void read_microfacet(const json& layer, const std::string& path, InterfaceDesc& d) {
    if (const json* r = find(layer, "roughness")) {
        const std::string rp = join(path, "roughness");
        const std::string expected = "a number >= 0 or [x, y]";
        if (is_number(*r)) {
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

InterfaceDesc read_interface(const json& layer, const std::string& path, const std::string& type) {
    InterfaceDesc d;
    if (type == "dielectric") {
        check_keys(layer, path, {"type", "roughness", "distribution", "shadowing"});
        d.kind = InterfaceDesc::Kind::Dielectric;
        read_microfacet(layer, path, d);
    } else if (type == "conductor") {
        check_keys(layer, path, {"type", "eta", "k", "reflectance", "roughness", "distribution", "shadowing"});
        d.kind = InterfaceDesc::Kind::Conductor;
        read_microfacet(layer, path, d);
        const json* eta = find(layer, "eta");
        const json* k = find(layer, "k");
        const json* refl = find(layer, "reflectance");
        if (refl && (eta || k)) fail(path, "give either \"eta\" and \"k\" or \"reflectance\", not both");
        if (refl || !(eta || k)) {
            d.conductor_from_reflectance = true;
            d.reflectance = refl ? spectrum_in(*refl, join(path, "reflectance"), "a number in [0, 1]", 0, 1)
                                 : Spectrum(1.0);
        } else {
            d.eta = eta ? spectrum_in(*eta, join(path, "eta"), "a number > 0", 0, 1e3, true) : Spectrum(1.0);
            d.k = k ? spectrum_in(*k, join(path, "k"), "a number >= 0", 0, 1e3) : Spectrum(0.0);
        }
    } else {
        check_keys(layer, path, {"type", "reflectance"});
        d.kind = InterfaceDesc::Kind::Diffuse;
        const json* refl = find(layer, "reflectance");
        d.reflectance = refl ? spectrum_in(*refl, join(path, "reflectance"), "a number in [0, 1]", 0, 1)
                             : Spectrum(0.5);
    }
    return d;
}

Slab read_medium(const json& layer, const std::string& path, bool last_medium) {
    check_keys(layer, path, {"type", "ior", "thickness", "sigma_t", "albedo", "g"});
    Slab s;
    s.ior = read_ior(layer, path, 1.5);
    if (const json* t = find(layer, "thickness")) {
        const std::string tp = join(path, "thickness");
        if (t->is_string() && (*t == "inf" || *t == "infinite")) {
            if (!last_medium) fail(tp, "\"inf\" (semi-infinite) is only allowed for the last medium");
            s.thickness = std::numeric_limits<double>::infinity();
        } else {
            s.thickness = number_in(*t, tp, "a number >= 0 or \"inf\"", 0, 1e12);
        }
    }
    if (const json* v = find(layer, "sigma_t")) s.sigma_t = spectrum_in(*v, join(path, "sigma_t"), "a number >= 0", 0, 1e12);
    if (const json* v = find(layer, "albedo")) s.albedo = spectrum_in(*v, join(path, "albedo"), "a number in [0, 1]", 0, 1);
    if (const json* v = find(layer, "g")) s.phase = HenyeyGreenstein(number_in(*v, join(path, "g"), "a number in (-1, 1)", -1, 1, true, true));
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

}  // namespace

StackDesc parse_material(const json& j) {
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
    for (std::size_t i = 0; i < count; ++i) {
        const std::string path = "layers[" + std::to_string(i) + "]";
        const json& layer = (*layers)[i];
        if (!layer.is_object()) fail(path, "expected an object with a \"type\", got " + shown(layer));
        const json* type = find(layer, "type");
        if (!type) fail(join(path, "type"), "missing (expected \"dielectric\", \"conductor\", \"diffuse\" or \"medium\")");
        if (!type->is_string()) fail(join(path, "type"), "expected a string, got " + shown(*type));
        const std::string t = type->get<std::string>();
        const bool want_interface = i % 2 == 0;
        if (!is_interface_type(t) && t != "medium")
            fail(join(path, "type"), "expected \"dielectric\", \"conductor\", \"diffuse\" or \"medium\", got " + shown(*type));
        if (want_interface && t == "medium")
            fail(path, "expected an interface (dielectric, conductor or diffuse) here, got a medium: layers alternate "
                       "interface, medium, interface, ...");
        if (!want_interface && t != "medium")
            fail(path, "expected a medium here, got a " + t + " interface: layers alternate interface, medium, interface, ...");
        if (want_interface) {
            desc.interfaces.push_back(read_interface(layer, path, t));
            if ((t == "conductor" || t == "diffuse") && i + 1 != count)
                fail(path, "an opaque " + t + " interface must be the last layer (nothing below it can be reached)");
        } else {
            desc.slabs.push_back(read_medium(layer, path, i + 2 == count));
        }
    }
    if (count % 2 == 0)
        fail("layers[" + std::to_string(count - 1) + "]",
             "the stack must end with an interface (interface, medium, ..., interface), got a medium");
    return desc;
}

StackDesc parse_material_text(const std::string& text, const std::string& source) {
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) fail(source, "the material file is empty");
    if (max_nesting(text) > kMaxNesting)
        fail(source, "JSON nested deeper than " + std::to_string(kMaxNesting) + " levels; not a material file");
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        fail(source, std::string("not valid JSON: ") + e.what());
    }
    try {
        return parse_material(j);
    } catch (const MaterialError& e) {
        throw MaterialError(source + ": " + e.what());
    }
}

StackDesc load_material(const std::string& path) {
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
    return parse_material_text(ss.str(), path);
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
                if (d.conductor_from_reflectance) o["reflectance"] = spec(d.reflectance);
                else { o["eta"] = spec(d.eta); o["k"] = spec(d.k); }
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
