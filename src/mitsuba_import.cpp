#include "strata/mitsuba.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>

#include "strata/material_io.h"

namespace strata {

namespace {

using pugi::xml_node;

// --- Element paths ---------------------------------------------------------
// XPath-like: `scene/bsdf[@id='paint']/bsdf[@name='surface_0']/float[@name='alpha']`.
// A step is qualified by its id, else its name, else its 1-based place among
// same-named siblings when it has any.
std::string step(xml_node n) {
    if (const auto id = n.attribute("id")) return fmt::format("{}[@id='{}']", n.name(), id.value());
    if (const auto name = n.attribute("name")) return fmt::format("{}[@name='{}']", n.name(), name.value());
    int place = 0, count = 0;
    for (xml_node s = n.parent().child(n.name()); s; s = s.next_sibling(n.name())) {
        ++count;
        if (s == n) place = count;
    }
    return count > 1 ? fmt::format("{}[{}]", n.name(), place) : std::string(n.name());
}

std::string path_of(xml_node n) {
    std::string p = step(n);
    for (xml_node a = n.parent(); a && a.type() == pugi::node_element; a = a.parent()) p = step(a) + "/" + p;
    return p;
}

[[noreturn]] void fail(xml_node n, const std::string& reason) {
    throw ImportError(fmt::format("{}: {}", path_of(n), reason));
}
[[noreturn]] void fail(xml_node n, const char* attribute, const std::string& reason) {
    throw ImportError(fmt::format("{}/@{}: {}", path_of(n), attribute, reason));
}

// --- Values ----------------------------------------------------------------
// Mitsuba separates list values by commas and/or whitespace.
std::vector<std::string> split_values(const std::string& text) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : text) {
        if (c == ',' || std::isspace(static_cast<unsigned char>(c))) {
            if (!cur.empty()) out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) out.push_back(cur);
    return out;
}

std::optional<double> parse_number(const std::string& text) {
    if (text.empty()) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

double number_attribute(xml_node n, const char* attribute) {
    const std::string text = n.attribute(attribute).value();
    const auto v = parse_number(split_values(text).size() == 1 ? split_values(text)[0] : text);
    if (!v) fail(n, attribute, fmt::format("expected a finite number, got \"{}\"", text));
    return *v;
}

// Mitsuba's named indices of refraction (src/bsdfs/ior.h), for intIOR,
// extIOR and extEta given as strings.
const std::map<std::string, double>& ior_table() {
    static const std::map<std::string, double> t = {
        {"vacuum", 1.0},          {"helium", 1.000036},   {"hydrogen", 1.000132},
        {"air", 1.000277},        {"carbon dioxide", 1.00045}, {"water", 1.3330},
        {"acetone", 1.36},        {"ethanol", 1.361},     {"carbon tetrachloride", 1.461},
        {"glycerol", 1.4729},     {"benzene", 1.501},     {"silicone oil", 1.52045},
        {"bromine", 1.661},       {"water ice", 1.31},    {"fused quartz", 1.458},
        {"pyrex", 1.470},         {"acrylic glass", 1.49}, {"polypropylene", 1.49},
        {"bk7", 1.5046},          {"sodium chloride", 1.544}, {"amber", 1.55},
        {"pet", 1.5750},          {"diamond", 2.419}};
    return t;
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// --- One Mitsuba object's parameters -------------------------------------
// Mitsuba reads properties by name and type and never complains about the
// ones it does not read; here every child must be consumed (read, or noted
// as ignored), and finish() refuses the rest, so nothing is dropped silently.
const std::set<std::string> kPropertyTags = {"float", "integer", "boolean", "string", "spectrum", "rgb", "srgb",
                                             "vector", "point", "blackbody", "transform", "matrix"};
const std::set<std::string> kObjectTags = {"bsdf", "phase", "texture", "medium", "ref", "emitter", "shape",
                                           "sampler", "film", "rfilter", "subsurface", "integrator", "sensor"};

class Params {
public:
    Params(xml_node object, std::vector<std::string>& notes) : notes_(notes) {
        for (const auto a : object.attributes()) {
            const std::string n = a.name();
            if (n != "type" && n != "id" && n != "name") fail(object, a.name(), "unknown attribute");
        }
        for (xml_node c : object.children()) {
            if (c.type() != pugi::node_element) continue;
            const std::string tag = c.name();
            if (!kPropertyTags.count(tag) && !kObjectTags.count(tag)) fail(c, "unknown element");
            if (tag == "ref") fail(c, "references are not followed: define the object inline");
            const std::string name = c.attribute("name").value();
            if (name.empty()) fail(c, "a parameter without a name attribute");
            if (!children_.emplace(name, c).second) fail(c, "given twice");
        }
    }

    bool has(const std::string& name) const { return children_.count(name) != 0; }
    /// The child called `name` (null when absent), not marked as read.
    xml_node node(const std::string& name) const {
        const auto it = children_.find(name);
        return it == children_.end() ? xml_node{} : it->second;
    }

    /// The child called `name`, marked as read; null when absent.
    xml_node take(const std::string& name) {
        const auto it = children_.find(name);
        if (it == children_.end()) return {};
        used_.insert(name);
        return it->second;
    }

    std::optional<double> float_(const std::string& name) {
        const xml_node n = property(name, {"float"});
        if (!n) return std::nullopt;
        return number_attribute(n, "value");
    }
    std::optional<long> integer(const std::string& name) {
        const xml_node n = property(name, {"integer"});
        if (!n) return std::nullopt;
        const auto parts = split_values(n.attribute("value").value());
        char* end = nullptr;
        const long v = parts.size() == 1 ? std::strtol(parts[0].c_str(), &end, 10) : 0;
        if (parts.size() != 1 || end != parts[0].c_str() + parts[0].size() || std::abs(v) > 1000000000L)
            fail(n, "value", fmt::format("expected an integer, got \"{}\"", n.attribute("value").value()));
        return v;
    }
    std::optional<bool> boolean(const std::string& name) {
        const xml_node n = property(name, {"boolean"});
        if (!n) return std::nullopt;
        const std::string v = lower(n.attribute("value").value());
        if (v != "true" && v != "false") fail(n, "value", fmt::format("expected true or false, got \"{}\"", v));
        return v == "true";
    }
    std::optional<std::string> string(const std::string& name) {
        const xml_node n = property(name, {"string"});
        if (!n) return std::nullopt;
        return std::string(n.attribute("value").value());
    }
    /// <spectrum value="v"> or three values (the plugin's RGB build reads
    /// them as RGB), <rgb value="r g b">, <srgb value="r g b" or "#rrggbb">.
    std::optional<Spectrum> spectrum(const std::string& name) {
        const xml_node n = property(name, {"spectrum", "rgb", "srgb"}, {"intent"});
        if (!n) return std::nullopt;
        const std::string tag = n.name(), text = n.attribute("value").value();
        if (tag == "srgb" && text.size() == 7 && text[0] == '#') {
            Spectrum s;
            for (int i = 0; i < 3; ++i) {
                char* end = nullptr;
                const std::string hex = text.substr(std::size_t(1 + 2 * i), 2);
                const long v = std::strtol(hex.c_str(), &end, 16);
                if (end != hex.c_str() + 2) fail(n, "value", fmt::format("expected #rrggbb, got \"{}\"", text));
                s[std::size_t(i)] = srgb_to_linear(double(v) / 255.0);
            }
            return s;
        }
        const auto values = split_values(text);
        if (tag == "spectrum" && text.find(':') != std::string::npos)
            fail(n, "value", "a sampled spectrum (wavelength:value pairs): strata's colours are RGB");
        const bool one_ok = tag == "spectrum";
        if (values.size() != 3 && !(one_ok && values.size() == 1))
            fail(n, "value",
                 fmt::format("expected {}three numbers, got \"{}\"", one_ok ? "one number or " : "", text));
        Spectrum s;
        for (std::size_t i = 0; i < 3; ++i) {
            const auto v = parse_number(values[values.size() == 1 ? 0 : i]);
            if (!v) fail(n, "value", fmt::format("expected numbers, got \"{}\"", text));
            s[i] = tag == "srgb" ? srgb_to_linear(*v) : *v;
        }
        return s;
    }
    std::optional<std::array<double, 3>> vector(const std::string& name) {
        const xml_node n = property(name, {"vector"}, {"x", "y", "z"}, false);
        if (!n) return std::nullopt;
        std::array<double, 3> v{};
        const char* axes[] = {"x", "y", "z"};
        for (int i = 0; i < 3; ++i) v[std::size_t(i)] = n.attribute(axes[i]) ? number_attribute(n, axes[i]) : 0.0;
        return v;
    }
    /// An index of refraction as Mitsuba's lookupIOR reads it: a number or
    /// the name of a tabulated material.
    double ior(const std::string& name, const std::string& fallback) {
        if (const xml_node n = node(name); n && std::string(n.name()) == "string") {
            const auto it = ior_table().find(lower(*string(name)));
            if (it == ior_table().end())
                fail(n, "value", fmt::format("no tabulated index of refraction called \"{}\"", n.attribute("value").value()));
            return it->second;
        }
        return float_(name).value_or(ior_table().at(fallback));
    }

    /// Accept an estimator setting (type-checked), recording why it has no effect.
    /// The value is read all the same, so a malformed one is still refused.
    void ignore(const std::string& name, const std::string& tag, const std::string& why) {
        const xml_node n = node(name);
        if (!n) return;
        if (tag == "float") float_(name);
        else if (tag == "integer") integer(name);
        else if (tag == "boolean") boolean(name);
        else if (tag == "string") string(name);
        else vector(name);
        notes_.push_back(fmt::format("{}: ignored: {}", path_of(n), why));
    }

    /// Refuse every child nothing read.
    void finish(const std::string& hint = "") const {
        for (const auto& [name, node] : children_)
            if (!used_.count(name)) fail(node, "unknown parameter" + hint);
    }

private:
    xml_node property(const std::string& name, const std::vector<std::string>& tags,
                      const std::vector<std::string>& extra_attributes = {}, bool has_value = true) {
        const xml_node n = take(name);
        if (!n) return n;
        const std::string tag = n.name();
        if (std::find(tags.begin(), tags.end(), tag) == tags.end()) {
            std::string expected;
            for (const auto& t : tags) expected += (expected.empty() ? "<" : " or <") + t + ">";
            fail(n, fmt::format("expected {}, got <{}>", expected, tag));
        }
        for (const auto a : n.attributes()) {
            const std::string an = a.name();
            if (an != "name" && !(has_value && an == "value") &&
                std::find(extra_attributes.begin(), extra_attributes.end(), an) == extra_attributes.end())
                fail(n, a.name(), "unknown attribute");
        }
        if (has_value && !n.attribute("value")) fail(n, "a value attribute is required");
        return n;
    }

    std::vector<std::string>& notes_;
    std::map<std::string, xml_node> children_;
    std::set<std::string> used_;
};

// Every Mitsuba BSDF reads it (a check that clamps albedos to 1).
const char* const kEnergyCheck = "a check of the values; strata validates them instead";

// Mitsuba scales the Fresnel terms by these; strata's interfaces are
// physical and have no such factor, so only the neutral value 1 passes.
void check_unit_scale(Params& p, const std::string& name) {
    if (!p.has(name)) return;
    const xml_node n = p.node(name);
    const Spectrum s = *p.spectrum(name);
    if (s != Spectrum(1.0))
        fail(n, "a scale on the Fresnel terms: strata's interfaces are physical and have none (only 1 is accepted)");
}

// Microfacet roughness as Mitsuba's MicrofacetDistribution reads it.
void read_roughness(Params& p, InterfaceDesc& d) {
    for (const char* t : {"alpha", "alphaU", "alphaV"})
        if (const xml_node n = p.node(t);
            n && std::string(n.name()) == "texture")
            fail(n, "a textured roughness: the import writes constant materials");
    const std::string dist = lower(p.string("distribution").value_or("beckmann"));
    if (dist == "beckmann") d.distribution = Distribution::Beckmann;
    else if (dist == "ggx") d.distribution = Distribution::GGX;
    else if (dist == "phong" || dist == "as")
        fail(p.node("distribution"),
             "the Phong / Ashikhmin-Shirley distribution: strata has GGX and Beckmann");
    else fail(p.node("distribution"), "value", fmt::format("unknown distribution \"{}\"", dist));
    // Mitsuba 0.6's microfacet models use the separable Smith G1 * G1.
    d.shadowing = Shadowing::Separable;
    d.alpha_x = d.alpha_y = 0.1;  // Mitsuba's default
    if (p.has("alpha")) {
        if (p.has("alphaU") || p.has("alphaV"))
            fail(p.node("alpha"), "give either alpha or alphaU/alphaV");
        d.alpha_x = d.alpha_y = *p.float_("alpha");
    } else if (p.has("alphaU") || p.has("alphaV")) {
        if (!p.has("alphaU") || !p.has("alphaV"))
            fail(p.node(p.has("alphaU") ? "alphaU" : "alphaV"),
                 "give both alphaU and alphaV");
        d.alpha_x = *p.float_("alphaU");
        d.alpha_y = *p.float_("alphaV");
    }
    // Mitsuba clamps the roughness of its rough models to 1e-4.
    d.alpha_x = std::max(d.alpha_x, 1e-4);
    d.alpha_y = std::max(d.alpha_y, 1e-4);
    p.ignore("sampleVisible", "boolean", "how the plugin samples microfacet normals; the BSDF is the same");
}

// The absolute indices of refraction on the two sides of an interface.
struct Sides {
    double above = 1.0, below = 1.0;
};

// One `surface_<i>` BSDF. `above` is the absolute index above it, or none
// for the top surface, whose outside (a dielectric's extIOR; 1 otherwise)
// becomes the stack's exterior.
InterfaceDesc read_surface(xml_node n, std::optional<double> above, Sides& sides, std::vector<std::string>& notes) {
    Params p(n, notes);
    const std::string type = n.attribute("type").value();
    p.ignore("ensureEnergyConservation", "boolean", kEnergyCheck);
    InterfaceDesc d;
    sides.above = sides.below = above.value_or(1.0);
    if (type == "dielectric" || type == "roughdielectric") {
        const double int_ior = p.ior("intIOR", "bk7"), ext_ior = p.ior("extIOR", "air");
        if (int_ior <= 0 || ext_ior <= 0 || int_ior == ext_ior)
            fail(n, "intIOR and extIOR must be positive and differ (as Mitsuba requires)");
        // The plugin uses each interface's relative index intIOR / extIOR;
        // strata's indices are absolute, so they are chained from the top.
        if (!above) sides.above = ext_ior;
        sides.below = ext_ior == sides.above ? int_ior : sides.above * int_ior / ext_ior;
        check_unit_scale(p, "specularReflectance");
        check_unit_scale(p, "specularTransmittance");
        d.kind = InterfaceDesc::Kind::Dielectric;
        if (type == "roughdielectric") read_roughness(p, d);
    } else if (type == "conductor" || type == "roughconductor") {
        d.kind = InterfaceDesc::Kind::Conductor;
        const xml_node material = p.node("material");
        const std::string preset = p.string("material").value_or("Cu");
        const double ext_eta = p.ior("extEta", "air");
        const auto eta = p.spectrum("eta"), k = p.spectrum("k");
        if (eta && k) {
            if (material) notes.push_back(fmt::format("{}: ignored: eta and k are given", path_of(material)));
            // Mitsuba's eta, k are relative to extEta; strata's are absolute
            // and divided by the index above, which gives the same ratio.
            d.eta = *eta * (sides.above / ext_eta);
            d.k = *k * (sides.above / ext_eta);
        } else if (lower(preset) == "none" && !eta && !k) {
            // eta = 0, k = 1: Fresnel reflectance 1 at every angle.
            d.conductor_from_reflectance = true;
            d.reflectance = Spectrum(1.0);
        } else {
            fail(material ? material : n,
                 fmt::format("measured conductor data (material \"{}\", Mitsuba's spectral .spd files): strata "
                             "takes RGB values; give both <spectrum name=\"eta\"> and <spectrum name=\"k\">",
                             preset));
        }
        check_unit_scale(p, "specularReflectance");
        if (type == "roughconductor") read_roughness(p, d);
    } else if (type == "diffuse") {
        d.kind = InterfaceDesc::Kind::Diffuse;
        for (const char* name : {"reflectance", "diffuseReflectance"}) {
            const xml_node c = p.node(name);
            if (c && std::string(c.name()) == "texture")
                fail(c, "a textured reflectance: the import writes constant materials");
        }
        if (p.has("reflectance") && p.has("diffuseReflectance"))
            fail(p.node("diffuseReflectance"), "give reflectance or diffuseReflectance, not both");
        d.reflectance = p.spectrum("reflectance").value_or(p.spectrum("diffuseReflectance").value_or(Spectrum(0.5)));
    } else if (type == "null") {
        // Passes light straight through: an index-matched interface.
        d.kind = InterfaceDesc::Kind::Dielectric;
    } else if (type == "normalmap" || type == "bumpmap") {
        fail(n, "type", fmt::format("{}: strata's interfaces have no shading normals", type));
    } else {
        fail(n, "type",
             fmt::format("\"{}\" has no strata interface (dielectric, roughdielectric, conductor, roughconductor, "
                         "diffuse and null do)",
                         type));
    }
    p.finish();
    return d;
}

// `phase_<i>`: the medium's Henyey-Greenstein g.
double read_phase(xml_node n, std::vector<std::string>& notes) {
    Params p(n, notes);
    const std::string type = n.attribute("type").value();
    double g = 0;
    if (type == "hg") g = p.float_("g").value_or(0.8);  // Mitsuba's default
    else if (type == "isotropic") g = 0;
    else if (type == "microflake")
        fail(n, "type", "microflake media: strata's media have a Henyey-Greenstein phase function");
    else fail(n, "type", fmt::format("\"{}\" phase function: strata has Henyey-Greenstein (hg, isotropic)", type));
    p.finish();
    return g;
}

void require_flat_normal(Params& p, const std::string& name) {
    const xml_node n = p.node(name);
    const auto v = p.vector(name);
    if (v && !((*v)[0] == 0 && (*v)[1] == 0 && (*v)[2] > 0))
        fail(n, "a tilted shading normal: strata's interfaces are flat (only (0, 0, z > 0) is accepted)");
}

MitsubaMaterial read_multilayered(xml_node bsdf, const std::string& name) {
    MitsubaMaterial m;
    m.id = bsdf.attribute("id").value();
    m.name = name;
    Params p(bsdf, m.notes);

    // Textures the plugin multiplies into its parameters, and shading
    // normals, have no place in a constant strata material.
    for (xml_node c : bsdf.children("texture")) {
        const std::string n = c.attribute("name").value();
        if (n.rfind("normal_tex_", 0) == 0) fail(c, "a normal map: strata's interfaces have no shading normals");
        for (const char* t : {"sigmaT_tex_", "albedo_tex_", "density_tex_", "orientation_tex_"})
            if (n.rfind(t, 0) == 0) fail(c, "a textured medium parameter: the import writes constant materials");
        fail(c, "unknown parameter");
    }

    // The plugin's estimator settings: they change its noise (or, for
    // maxDepth, truncate its walk), not the BSDF it estimates.
    const std::string stoch_pdf = "the plugin's stochastic pdf estimate; strata's pdf is its own, deterministic";
    const std::string roulette = "the plugin's Russian roulette; strata's walk has its own (unbiased)";
    const std::vector<std::array<std::string, 3>> estimator = {
        {"maxDepth", "integer", "the plugin's walk depth limit; strata's walk has none (unbiased, Russian roulette)"},
        {"bidir", "boolean", "the plugin's choice of uni- or bidirectional evaluation; strata picks its own (--method)"},
        {"bidirUseAnalog", "boolean", roulette},
        {"maxSurvivalProb", "float", roulette},
        {"MIS", "boolean", "MIS in the plugin's next-event estimation: its variance, not the BSDF"},
        {"multilayer", "boolean", "how the plugin samples refraction in its connections: its variance, not the BSDF"},
        {"pdf", "string", stoch_pdf},
        {"stochPdfDepth", "integer", stoch_pdf},
        {"pdfRepetitive", "integer", stoch_pdf},
        {"diffusePdf", "float", stoch_pdf}};
    for (const auto& [name, tag, why] : estimator) p.ignore(name, tag, why);
    p.ignore("ensureEnergyConservation", "boolean", kEnergyCheck);

    const long layers = p.integer("nbLayers").value_or(2);
    if (layers < 1 || layers > 64) {
        fail(p.node("nbLayers"), "value", "expected an integer in [1, 64]");
    }

    StackDesc& desc = m.desc;
    desc.name = name;
    double ior = 0;
    for (long l = 0; l < layers; ++l) {
        const std::string i = std::to_string(l);
        const xml_node surface = p.take("surface_" + i);
        if (!surface) fail(bsdf, fmt::format("missing <bsdf name=\"surface_{}\"> (nbLayers is {})", l, layers));
        if (std::string(surface.name()) != "bsdf") fail(surface, fmt::format("expected <bsdf>, got <{}>", surface.name()));
        require_flat_normal(p, "normal_" + i);
        Sides sides;
        desc.interfaces.push_back(read_surface(surface, l == 0 ? std::nullopt : std::optional<double>(ior), sides, m.notes));
        if (l == 0) desc.top_ior = sides.above;
        ior = sides.below;
        if (l == layers - 1) {
            const bool transmits = desc.interfaces.back().kind == InterfaceDesc::Kind::Dielectric;
            desc.bottom_ior = transmits ? ior : 1.0;
            break;
        }

        // The medium below surface l: unit depth, as the plugin places its
        // interfaces at z = 0, -1, -2, ...
        Slab slab;
        slab.ior = ior;
        slab.thickness = 1.0;
        const xml_node aniso = p.node("aniso_" + i);
        if (p.boolean("aniso_" + i).value_or(false))
            fail(aniso, "an anisotropic (microflake) medium: strata's media are isotropic with a Henyey-Greenstein "
                        "phase function");
        for (const std::string a : {"density_", "orientation_"})
            p.ignore(a + i, a == "density_" ? "float" : "vector",
                     "read by the plugin for anisotropic media only, and aniso_" + i + " is false");
        slab.sigma_t = p.spectrum("sigmaT_" + i).value_or(Spectrum(1.0));
        slab.albedo = p.spectrum("albedo_" + i).value_or(Spectrum(1.0));
        const xml_node phase = p.take("phase_" + i);
        if (!phase) fail(bsdf, fmt::format("missing <phase name=\"phase_{}\">: the plugin needs one for every medium", l));
        if (std::string(phase.name()) != "phase") fail(phase, fmt::format("expected <phase>, got <{}>", phase.name()));
        slab.phase = HenyeyGreenstein(read_phase(phase, m.notes));
        desc.slabs.push_back(slab);
    }
    p.finish(fmt::format(" (the plugin reads nbLayers = {} surfaces and {} media)", layers, layers - 1));

    // strata's own validation (layer order, ranges), with the BSDF's path.
    try {
        (void)parse_material(material_to_json(desc));
    } catch (const MaterialError& e) {
        fail(bsdf, fmt::format("not a valid strata material: {}", e.what()));
    }
    return m;
}

bool usable_file_name(const std::string& s) {
    if (s.empty() || s.size() > 200 || s[0] == '.') return false;
    return std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
    });
}

}  // namespace

std::vector<MitsubaMaterial> import_mitsuba(const std::string& xml_text, const std::string& source) {
    pugi::xml_document doc;
    const pugi::xml_parse_result parsed = doc.load_buffer(xml_text.data(), xml_text.size());
    if (!parsed)
        throw ImportError(fmt::format("{}not well-formed XML at byte {}: {}", source.empty() ? "" : source + ": ",
                                      parsed.offset, parsed.description()));
    std::vector<xml_node> found;
    for (const pugi::xpath_node& x : doc.select_nodes("//bsdf[@type='multilayered']")) found.push_back(x.node());
    if (found.empty())
        throw ImportError(fmt::format("{}: no <bsdf type=\"multilayered\"> in the scene", doc.document_element().name()));

    std::vector<MitsubaMaterial> out;
    std::set<std::string> names;
    for (std::size_t i = 0; i < found.size(); ++i) {
        const xml_node b = found[i];
        const std::string id = b.attribute("id").value();
        const std::string name = b.attribute("id") ? id : fmt::format("bsdf_{}", i);
        if (!usable_file_name(name))
            fail(b, "id", "not usable as a file name (letters, digits, '_', '-' and '.', not starting with '.')");
        if (!names.insert(name).second)
            fail(b, "id", fmt::format("a second material named \"{}\" (the output files would collide)", name));
        out.push_back(read_multilayered(b, name));
    }
    return out;
}

}  // namespace strata
