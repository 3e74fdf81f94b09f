#include "strata/interchange.h"

#include <cmath>

#include <fmt/format.h>

#include "strata/fresnel.h"

namespace strata {

namespace {

const char* kind_name(InterfaceDesc::Kind k) {
    switch (k) {
        case InterfaceDesc::Kind::Dielectric: return "dielectric";
        case InterfaceDesc::Kind::Conductor: return "conductor";
        case InterfaceDesc::Kind::Diffuse: return "diffuse";
    }
    return "?";
}

// pbrt-v4 has one microfacet model: Trowbridge-Reitz (GGX) with the
// height-correlated Smith G2.
void require_pbrt_microfacets(const InterfaceDesc& d, int index) {
    if (d.kind == InterfaceDesc::Kind::Diffuse) return;
    if (d.distribution != Distribution::GGX)
        throw ExportError(fmt::format("layers[{}]: Beckmann roughness (pbrt-v4 has GGX only)", 2 * index));
    if (d.shadowing != Shadowing::HeightCorrelated)
        throw ExportError(
            fmt::format("layers[{}]: separable shadowing (pbrt-v4 has height-correlated Smith only)", 2 * index));
    if (d.microsurface == Microsurface::Multiple && !(d.alpha_x < kSmoothAlpha && d.alpha_y < kSmoothAlpha))
        throw ExportError(fmt::format(
            "layers[{}]: a multiple-scattering microsurface (pbrt-v4's microfacets scatter once)", 2 * index));
}

void add_roughness(PbrtMaterial& m, const std::string& prefix, const InterfaceDesc& d) {
    if (d.alpha_x == d.alpha_y) {
        m.parameters.push_back({"float", prefix + "roughness", {d.alpha_x}});
    } else {
        m.parameters.push_back({"float", prefix + "uroughness", {d.alpha_x}});
        m.parameters.push_back({"float", prefix + "vroughness", {d.alpha_y}});
    }
}

std::vector<double> rgb(const Spectrum& s) { return {s[0], s[1], s[2]}; }

}  // namespace

const PbrtParameter* PbrtMaterial::find(const std::string& name) const {
    for (const auto& p : parameters)
        if (p.name == name) return &p;
    return nullptr;
}

std::string PbrtMaterial::statement() const {
    std::string out = fmt::format("Material \"{}\"", type);
    for (const auto& p : parameters) {
        out += fmt::format("\n    \"{} {}\" ", p.type, p.name);
        if (p.type == "bool") {
            out += p.values.at(0) != 0 ? "true" : "false";
            continue;
        }
        out += "[";
        for (std::size_t i = 0; i < p.values.size(); ++i) {
            if (i) out += " ";
            // Shortest text that reads back as the same double; integers as integers.
            out += p.type == "integer" ? fmt::format("{:.0f}", p.values[i]) : fmt::format("{}", p.values[i]);
        }
        out += "]";
    }
    return out + "\n";
}

PbrtMaterial to_pbrt(const StackDesc& desc, const PbrtExportOptions& options) {
    if (options.maxdepth < 1 || options.nsamples < 1) throw ExportError("maxdepth and nsamples must be at least 1");
    const std::size_t n = desc.interfaces.size();
    if (n != 2 || desc.slabs.size() != 1)
        throw ExportError(fmt::format(
            "{} interfaces and {} slabs: pbrt-v4's coateddiffuse and coatedconductor are one coat, one slab and "
            "one base",
            n, desc.slabs.size()));
    const InterfaceDesc& coat = desc.interfaces[0];
    const InterfaceDesc& base = desc.interfaces[1];
    const Slab& slab = desc.slabs[0];
    if (slab.infinite()) throw ExportError("layers[1]: a semi-infinite slab (pbrt-v4's thickness is finite)");
    if (slab.sigma_t.max() != slab.sigma_t.min())
        throw ExportError(
            "layers[1]: a chromatic sigma_t (pbrt-v4's thickness is one optical depth for all wavelengths)");
    if (coat.kind != InterfaceDesc::Kind::Dielectric)
        throw ExportError(fmt::format("layers[0]: a {} coat (pbrt-v4's coat is a dielectric)", kind_name(coat.kind)));
    if (base.kind == InterfaceDesc::Kind::Dielectric)
        throw ExportError("layers[2]: a dielectric base transmits (pbrt-v4's coated materials are opaque)");
    require_pbrt_microfacets(coat, 0);
    require_pbrt_microfacets(base, 1);

    // pbrt's indices are relative to the medium outside the coat.
    const double coat_eta = slab.ior / desc.top_ior;
    PbrtMaterial m;
    const bool diffuse = base.kind == InterfaceDesc::Kind::Diffuse;
    m.type = diffuse ? "coateddiffuse" : "coatedconductor";
    if (diffuse) {
        m.parameters.push_back({"rgb", "reflectance", rgb(base.reflectance)});
        add_roughness(m, "", coat);
        m.parameters.push_back({"float", "eta", {coat_eta}});
    } else {
        add_roughness(m, "interface.", coat);
        m.parameters.push_back({"float", "interface.eta", {coat_eta}});
        add_roughness(m, "conductor.", base);
        // pbrt divides the conductor's eta and k by the coat's eta; strata's
        // are the conductor's against the slab (docs/interchange.md).
        Spectrum eta = base.eta / desc.top_ior, k = base.k / desc.top_ior;
        if (base.conductor_from_reflectance) {
            if (base.reflectance.max() >= 1.0)
                throw ExportError(
                    "layers[2]: a perfect mirror given by reflectance 1 (pbrt-v4 needs a finite eta and k)");
            // The Gulbrandsen index against the slab (fresnel.h), times the coat's.
            for (std::size_t c = 0; c < Spectrum::size(); ++c) {
                const ComplexIor n = conductor_ior_from_artist(base.reflectance[c], base.edge_tint[c]);
                eta[c] = n.eta * coat_eta;
                k[c] = n.k * coat_eta;
            }
        }
        m.parameters.push_back({"rgb", "conductor.eta", rgb(eta)});
        m.parameters.push_back({"rgb", "conductor.k", rgb(k)});
    }
    // pbrt's slab: sigma_t = 1 with the thickness as optical depth.
    m.parameters.push_back({"float", "thickness", {slab.sigma_t[0] * slab.thickness}});
    // A clear slab scatters nothing whatever its albedo; 0 spares pbrt the free-flight sampling.
    m.parameters.push_back({"rgb", "albedo", rgb(slab.clear() ? Spectrum(0.0) : slab.albedo)});
    m.parameters.push_back({"float", "g", {slab.phase.g()}});
    m.parameters.push_back({"integer", "maxdepth", {double(options.maxdepth)}});
    m.parameters.push_back({"integer", "nsamples", {double(options.nsamples)}});
    m.parameters.push_back({"bool", "remaproughness", {0.0}});
    return m;
}

}  // namespace strata
