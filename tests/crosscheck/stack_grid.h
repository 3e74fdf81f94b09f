// An enumerated grid of stack classes: every sequence of 1, 2 or 3 interfaces
// with the slabs between them drawn from a few representative kinds, so that
// tests cover the input space by design instead of by the luck of a random
// draw (random stacks made an interface smooth 20% of the time, and never met
// the first clear coat a user wrote: two smooth interfaces over a diffuse base).
//
// Interfaces (any position): smooth dielectric, rough dielectric (GGX 0.3),
// glossy dielectric (GGX 0.02), index-matched (roughness 0.3, equal IORs on
// both sides: the format makes it a pass-through, so the "rough but matched"
// path is exercised), and the rough dielectric with a multiple-scattering
// microsurface (GGX 0.3, "microsurface": "multiple": a stochastic interface,
// docs/microsurface.md). The last interface may also be a smooth conductor, a
// rough conductor (0.3), the same rough conductor scattering multiply, a
// diffuse base, or a smooth dielectric to a bottom exterior of IOR 1.33
// (water). Slabs (thickness 0.5): clear, absorbing only, scattering (grey,
// g 0.5), chromatic (per-channel sigma_t and albedo, g 0.3).
//
// IORs: exterior above 1.0, slab 0 1.5, slab 1 1.8, exterior below 1.0 (1.33
// for the water base), so that every non-matched interface really separates
// two indices (interface 1 also separates denser from lighter, with total
// internal reflection going up). A one-interface dielectric sits between 1.0
// and 1.5 (1.0 on both sides would make it index-matched). An index-matched
// interface copies its upper neighbour's index down (an interior or last one)
// or, at the top, sets the exterior above to slab 0's index.
//
// Full grid: 10 + 5·4·10 + 5·4·5·4·10 = 4210 classes, of which the 2184 of
// the kinds without multiple scattering (8 + 4·4·8 + 4·4·4·4·8) were the
// grid before it. Reduced grid (CI): every 1- and 2-interface class (210, the
// 74 with a multiple-scattering interface among them), 128 3-interface
// classes of the other kinds and 36 with a multiple-scattering interface,
// each set chosen by design (covering rules at reduced_grid() below), 374 in
// all.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "strata/material_io.h"
#include "strata/stack.h"

namespace strata::test::grid {

// Multiple: the rough dielectric scattering multiply on its microsurface;
// MultipleConductor: the rough conductor likewise.
enum class Iface {
    Smooth, Rough, Glossy, Matched, Conductor, RoughConductor, Diffuse, SmoothToWater, Multiple, MultipleConductor
};
enum class Slab { Clear, Absorbing, Scattering, Chromatic };

/// Kinds allowed above the last interface, and at the last one.
inline constexpr std::array<Iface, 5> kInnerIfaces = {Iface::Smooth, Iface::Rough, Iface::Glossy, Iface::Matched,
                                                      Iface::Multiple};
inline constexpr std::array<Iface, 10> kLastIfaces = {
    Iface::Smooth,         Iface::Rough,   Iface::Glossy,        Iface::Matched,  Iface::Conductor,
    Iface::RoughConductor, Iface::Diffuse, Iface::SmoothToWater, Iface::Multiple, Iface::MultipleConductor};
/// The kinds without a multiple-scattering microsurface (the grid before it):
/// the first 4 and 8 of the lists above.
inline constexpr std::array<Iface, 4> kClassicInnerIfaces = {Iface::Smooth, Iface::Rough, Iface::Glossy,
                                                             Iface::Matched};
inline constexpr std::array<Iface, 8> kClassicLastIfaces = {Iface::Smooth,         Iface::Rough,   Iface::Glossy,
                                                            Iface::Matched,        Iface::Conductor,
                                                            Iface::RoughConductor, Iface::Diffuse, Iface::SmoothToWater};
inline constexpr std::array<Slab, 4> kSlabs = {Slab::Clear, Slab::Absorbing, Slab::Scattering, Slab::Chromatic};

inline constexpr bool multiple_scattering(Iface f) { return f == Iface::Multiple || f == Iface::MultipleConductor; }

inline const char* name_of(Iface f) {
    switch (f) {
        case Iface::Smooth: return "smooth";
        case Iface::Rough: return "rough0.3";
        case Iface::Glossy: return "glossy0.02";
        case Iface::Matched: return "matched0.3";
        case Iface::Conductor: return "mirror";
        case Iface::RoughConductor: return "metal0.3";
        case Iface::Diffuse: return "diffuse";
        case Iface::SmoothToWater: return "smooth>1.33";
        case Iface::Multiple: return "multi0.3";
        case Iface::MultipleConductor: return "multimetal0.3";
    }
    return "?";
}
inline const char* name_of(Slab s) {
    switch (s) {
        case Slab::Clear: return "clear";
        case Slab::Absorbing: return "absorb";
        case Slab::Scattering: return "scatter";
        case Slab::Chromatic: return "chroma";
    }
    return "?";
}

/// One stack class: interfaces top to bottom, slabs[k] below interfaces[k].
struct StackClass {
    std::vector<Iface> interfaces;
    std::vector<Slab> slabs;

    /// Readable, e.g. "smooth|clear|rough0.3|scatter|diffuse".
    std::string name() const {
        std::string s;
        for (std::size_t i = 0; i < interfaces.size(); ++i) {
            if (i) s += std::string("|") + name_of(slabs[i - 1]) + "|";
            s += name_of(interfaces[i]);
        }
        return s;
    }
    /// The name with only [A-Za-z0-9_] (gtest parameter names): '|' -> '_', '.' -> 'p', '>' -> "_to".
    std::string test_name() const {
        std::string out;
        for (char c : name()) {
            if (c == '|') out += '_';
            else if (c == '.') out += 'p';
            else if (c == '>') out += "_to";
            else out += c;
        }
        return out;
    }

    /// Only specular paths exist (smooth or pass-through interfaces, no
    /// scattering slab): f is exactly zero everywhere, and so must every
    /// estimate of it be.
    bool all_delta() const {
        for (Iface f : interfaces)
            if (f == Iface::Rough || f == Iface::Glossy || f == Iface::RoughConductor || f == Iface::Diffuse ||
                multiple_scattering(f))
                return false;
        for (Slab s : slabs)
            if (s == Slab::Scattering || s == Slab::Chromatic) return false;
        return true;
    }
    bool opaque_base() const {
        const Iface last = interfaces.back();
        return last == Iface::Conductor || last == Iface::RoughConductor || last == Iface::MultipleConductor ||
               last == Iface::Diffuse;
    }
    /// Some interface scatters multiply on its microsurface.
    bool multiple() const {
        for (Iface f : interfaces)
            if (multiple_scattering(f)) return true;
        return false;
    }

    nlohmann::json json() const {
        using nlohmann::json;
        const std::size_t n = interfaces.size();
        // Indices down the stack: ior[0] above, ior[k + 1] in slab k, ior[n] below.
        std::vector<double> ior(n + 1);
        ior[0] = 1.0;
        for (std::size_t k = 0; k + 1 < n; ++k) ior[k + 1] = k == 0 ? 1.5 : 1.8;
        ior[n] = interfaces.back() == Iface::SmoothToWater ? 1.33 : (n == 1 ? 1.5 : 1.0);
        // Matched interfaces copy the index above them downward, in order, so a
        // run of them shares one index; a matched top instead lifts slab 0's up.
        for (std::size_t i = 0; i < n; ++i)
            if (interfaces[i] == Iface::Matched) {
                if (i == 0 && n > 1) ior[0] = ior[1];
                else ior[i + 1] = ior[i];
            }
        json layers = json::array();
        for (std::size_t i = 0; i < n; ++i) {
            if (i > 0) layers.push_back(slab_json(slabs[i - 1], ior[i]));
            layers.push_back(interface_json(interfaces[i]));
        }
        return {{"name", name()}, {"top", {{"ior", ior[0]}}}, {"bottom", {{"ior", ior[n]}}}, {"layers", layers}};
    }
    StackDesc desc() const { return parse_material(json()); }

    static nlohmann::json interface_json(Iface f) {
        const nlohmann::json eta = {0.2, 0.92, 1.1}, k = {3.9, 2.45, 2.14};  // copper
        switch (f) {
            case Iface::Smooth:
            case Iface::SmoothToWater: return {{"type", "dielectric"}, {"roughness", 0}};
            case Iface::Rough:
            case Iface::Matched: return {{"type", "dielectric"}, {"roughness", 0.3}};
            case Iface::Glossy: return {{"type", "dielectric"}, {"roughness", 0.02}};
            case Iface::Conductor: return {{"type", "conductor"}, {"eta", eta}, {"k", k}, {"roughness", 0}};
            case Iface::RoughConductor: return {{"type", "conductor"}, {"eta", eta}, {"k", k}, {"roughness", 0.3}};
            case Iface::Diffuse: return {{"type", "diffuse"}, {"reflectance", {0.8, 0.65, 0.5}}};
            case Iface::Multiple: return {{"type", "dielectric"}, {"roughness", 0.3}, {"microsurface", "multiple"}};
            case Iface::MultipleConductor:
                return {{"type", "conductor"}, {"eta", eta}, {"k", k}, {"roughness", 0.3}, {"microsurface", "multiple"}};
        }
        return {};
    }
    static nlohmann::json slab_json(Slab s, double ior) {
        nlohmann::json j = {{"type", "medium"}, {"ior", ior}, {"thickness", 0.5}};
        switch (s) {
            case Slab::Clear: j["sigma_t"] = 0; break;
            case Slab::Absorbing: j["sigma_t"] = 0.8; j["albedo"] = 0; break;
            case Slab::Scattering: j["sigma_t"] = 1.0; j["albedo"] = 0.9; j["g"] = 0.5; break;
            case Slab::Chromatic:
                j["sigma_t"] = {0.3, 0.8, 1.6};
                j["albedo"] = {0.9, 0.7, 0.95};
                j["g"] = 0.3;
                break;
        }
        return j;
    }
};

/// Every class of 1, 2 and 3 interfaces (4210), shortest first.
inline std::vector<StackClass> full_grid() {
    std::vector<StackClass> out;
    for (Iface l : kLastIfaces) out.push_back({{l}, {}});
    for (Iface a : kInnerIfaces)
        for (Slab s : kSlabs)
            for (Iface l : kLastIfaces) out.push_back({{a, l}, {s}});
    for (Iface a : kInnerIfaces)
        for (Slab s : kSlabs)
            for (Iface b : kInnerIfaces)
                for (Slab t : kSlabs)
                    for (Iface l : kLastIfaces) out.push_back({{a, b, l}, {s, t}});
    return out;
}

/// The CI grid: all 1- and 2-interface classes (those with a multiple-
/// scattering interface included), and two designed sets of 3-interface
/// classes I0|S0|I1|S1|I2.
///
/// Classic (128 classes, no multiple-scattering interface): the lower triple
/// (I1, S1, I2) runs over all 4·4·8 = 128 combinations, with indices (a, b, c)
/// into kClassicInnerIfaces, kSlabs, kClassicLastIfaces; the upper pair is a
/// cyclic (Latin) function of them:
///     S0 = kSlabs[(b + c + 2) % 4],  I0 = kClassicInnerIfaces[(a + b + 2c) % 4].
/// Covering rule (checked by StackGridDesign.ReducedGridCovers): every combination of
///  - the two adjacent (interface, slab, interface) triples, (I0, S0, I1) and
///    (I1, S1, I2), appears at least once (for fixed a, (S0, I0) takes all 16
///    values as (b, c) runs: for fixed S0, c runs over 0..7 and I0 = S0 + a + c - 2);
///  - the types at any two of the five positions appears at least once, in
///    particular every (interface position, slab position) pair.
/// 128 is the least any such design can have (the lower triple alone needs it).
/// The constant 2 (any constant keeps the rule) puts the first clear coat a
/// user reported, smooth|clear|smooth|clear|diffuse, into the grid.
///
/// Multiple scattering (36 classes), one block per place a multiple-scattering
/// kind can take, with indices into kInnerIfaces, kSlabs and kLastIfaces:
///  - I1 = multi0.3, the interior interface lit from both sides (16): for
///    b0, b1 in 0..3 and r = 4 b0 + b1, S0 = kSlabs[b0], S1 = kSlabs[b1],
///    I0 = kInnerIfaces[r % 5], I2 = kLastIfaces[r % 10];
///  - I0 = multi0.3 (10): for r in 0..9, S0 = kSlabs[r % 4],
///    I1 = kInnerIfaces[(r + 1) % 5], S1 = kSlabs[(r + r / 4) % 4], I2 = kLastIfaces[r];
///  - I2 = multi0.3 (5): for r in 0..4, I0 = kInnerIfaces[(2r + 2) % 5],
///    S0 = kSlabs[r % 4], I1 = kInnerIfaces[r], S1 = kSlabs[(r + 2) % 4];
///  - I2 = multimetal0.3 (5): for r in 0..4, I0 = kInnerIfaces[(2r + 3) % 5],
///    S0 = kSlabs[(r + 1) % 4], I1 = kInnerIfaces[(r + 2) % 5], S1 = kSlabs[(r + 3) % 4].
/// Covering rule (checked by StackGridDesign.ReducedGridCovers): for each
/// multiple-scattering kind at each position it can take, every type at every
/// other position appears with it at least once, and an interior multi0.3
/// meets every pair of slab types (S0, S1). The 36 are distinct, and none is a
/// classic class. (The two-interface classes already hold every adjacent
/// triple with a multiple-scattering interface below a slab.)
inline std::vector<StackClass> reduced_grid() {
    std::vector<StackClass> out;
    for (const StackClass& c : full_grid())
        if (c.interfaces.size() < 3) out.push_back(c);
    for (std::size_t a = 0; a < 4; ++a)
        for (std::size_t b = 0; b < 4; ++b)
            for (std::size_t c = 0; c < 8; ++c)
                out.push_back({{kClassicInnerIfaces[(a + b + 2 * c) % 4], kClassicInnerIfaces[a], kClassicLastIfaces[c]},
                               {kSlabs[(b + c + 2) % 4], kSlabs[b]}});
    const auto& I = kInnerIfaces;
    const auto& L = kLastIfaces;
    const auto& S = kSlabs;
    for (std::size_t b0 = 0; b0 < 4; ++b0)
        for (std::size_t b1 = 0; b1 < 4; ++b1) {
            const std::size_t r = 4 * b0 + b1;
            out.push_back({{I[r % 5], Iface::Multiple, L[r % 10]}, {S[b0], S[b1]}});
        }
    for (std::size_t r = 0; r < 10; ++r)
        out.push_back({{Iface::Multiple, I[(r + 1) % 5], L[r]}, {S[r % 4], S[(r + r / 4) % 4]}});
    for (std::size_t r = 0; r < 5; ++r)
        out.push_back({{I[(2 * r + 2) % 5], I[r], Iface::Multiple}, {S[r % 4], S[(r + 2) % 4]}});
    for (std::size_t r = 0; r < 5; ++r)
        out.push_back({{I[(2 * r + 3) % 5], I[(r + 2) % 5], Iface::MultipleConductor}, {S[(r + 1) % 4], S[(r + 3) % 4]}});
    return out;
}

}  // namespace strata::test::grid
