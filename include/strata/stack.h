// A layered stack: interfaces top to bottom, separated by homogeneous slabs.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "strata/interfaces.h"
#include "strata/medium.h"

namespace strata {

/// Plain parameters of one interface, before the adjacent IORs are known.
struct InterfaceDesc {
    enum class Kind { Dielectric, Conductor, Diffuse };
    Kind kind = Kind::Dielectric;
    Distribution distribution = Distribution::GGX;
    Shadowing shadowing = Shadowing::HeightCorrelated;
    /// Dielectric and conductor: one microfacet bounce, or every order
    /// (microsurface.h; needs height-correlated shadowing).
    Microsurface microsurface = Microsurface::Single;
    double alpha_x = 0, alpha_y = 0;
    // Conductor: absolute complex IOR, or a normal-incidence reflectance and
    // edge tint (Gulbrandsen 2014, relative to the medium above: fresnel.h).
    Spectrum eta{1.0}, k{0.0};
    bool conductor_from_reflectance = false;
    // Conductor (with conductor_from_reflectance) and diffuse.
    Spectrum reflectance{1.0};
    // Conductor with conductor_from_reflectance only.
    Spectrum edge_tint{1.0};
};

/// Everything needed to build a Stack; what a material file describes.
struct StackDesc {
    std::string name;
    double top_ior = 1.0, bottom_ior = 1.0;
    std::vector<InterfaceDesc> interfaces;  ///< n >= 1, top to bottom
    std::vector<Slab> slabs;                ///< n - 1; slab k lies below interface k
};

/// Equality of every parameter, the name included, by value (0 and -0 are
/// equal): what a renderer needs to key a cache of built stacks and BSDFs.
bool operator==(const InterfaceDesc& a, const InterfaceDesc& b);
bool operator==(const Slab& a, const Slab& b);
bool operator==(const StackDesc& a, const StackDesc& b);
inline bool operator!=(const InterfaceDesc& a, const InterfaceDesc& b) { return !(a == b); }
inline bool operator!=(const Slab& a, const Slab& b) { return !(a == b); }
inline bool operator!=(const StackDesc& a, const StackDesc& b) { return !(a == b); }
/// A hash consistent with operator== (equal descriptions hash equally).
std::size_t hash_value(const StackDesc& desc);

/// The same stack with every microfacet interface at least `alpha` rough on
/// both axes (smooth ones become rough): a renderer's path regularisation,
/// trading bias for the noise of near-specular paths. alpha in [0, 1].
StackDesc regularized(const StackDesc& desc, double alpha);

/// A validated stack, immutable but for assign(), safe to share between threads.
/// Depth z is 0 at the top interface and decreases downward (+z is up).
class Stack {
public:
    /// Throws std::invalid_argument on a structurally invalid description
    /// (material_io reports the same problems with JSON key paths first).
    explicit Stack(const StackDesc& desc);
    /// The same as constructing from `desc`, reusing this stack's storage:
    /// no allocation once it has held a stack of that many layers (and a
    /// name as long). On a throw the stack is unchanged. Not while other
    /// threads read it.
    void assign(const StackDesc& desc);

    int num_interfaces() const { return int(interfaces_.size()); }
    int num_slabs() const { return int(slabs_.size()); }
    const Interface& interface(int i) const { return interfaces_[std::size_t(i)]; }
    const Slab& slab(int k) const { return slabs_[std::size_t(k)]; }
    const StackDesc& desc() const { return desc_; }
    const std::string& name() const { return desc_.name; }
    double top_ior() const { return desc_.top_ior; }
    double bottom_ior() const { return desc_.bottom_ior; }
    /// The index of the exterior medium on w's side: above for w.z > 0, else below.
    double exterior_ior(const Vec3& w) const { return w.z > 0 ? top_ior() : bottom_ior(); }

    /// Depth of interface i.
    double depth(int i) const { return depth_[std::size_t(i)]; }
    /// True when light can leave through the bottom (last interface a
    /// dielectric and no semi-infinite slab).
    bool transmissive() const { return transmissive_; }
    /// True when some path can scatter (a non-delta interface or a slab that
    /// scatters): otherwise every path is specular and f, which excludes
    /// delta lobes, is zero everywhere.
    bool scatters() const { return scatters_; }
    /// True when some slab's extinction differs between channels.
    bool chromatic() const { return chromatic_; }
    /// Slabs joined by index-matched interfaces form one region, crossed by a
    /// single free flight. Connections (NEE, bidirectional) stay in a region.
    int region(int slab) const { return region_[std::size_t(slab)]; }
    /// The non-index-matched (or outer) interfaces bounding a slab's region.
    int region_top_interface(int slab) const { return region_top_[std::size_t(slab)]; }
    int region_bottom_interface(int slab) const { return region_bottom_[std::size_t(slab)]; }
    /// Index of the slab on the given side (+1 above, -1 below) of interface
    /// i, or -1 for an exterior.
    int slab_above(int i) const { return i - 1; }
    int slab_below(int i) const { return i < num_slabs() ? i : -1; }
    /// The run of slabs light entering `slab` heading down (or up) can reach
    /// through delta interfaces alone, `slab` included: it ends at the first
    /// non-delta interface, an outer interface or a semi-infinite slab.
    /// `closed`: the interface ending it is a delta one (a smooth outer
    /// dielectric or conductor, or an index-matched outer interface), so
    /// light can come back from it specularly.
    struct DeltaRun {
        int slabs = 0;
        bool closed = false;
        int end = -1;  ///< the interface that ends the run (-1: a semi-infinite slab)
    };
    DeltaRun delta_run_from(int slab, bool down) const;
    /// delta_run_from for light entering through the top or bottom outer interface (cached).
    int delta_run(bool from_top) const { return delta_run_[from_top ? 0 : 1].slabs; }
    bool delta_run_closed(bool from_top) const { return delta_run_[from_top ? 0 : 1].closed; }
    const DeltaRun& outer_delta_run(bool from_top) const { return delta_run_[from_top ? 0 : 1]; }
    /// Per-channel optical depth from the top down to depth z inside slab k.
    Spectrum optical_depth(int slab, double z) const;
    /// Transmittance between two depths of one region along a direction with |cos| = mu.
    Spectrum transmittance(int slab_a, double z_a, int slab_b, double z_b, double abs_cos) const;

private:
    StackDesc desc_;
    std::vector<Interface> interfaces_;
    std::vector<Slab> slabs_;
    std::vector<double> depth_;
    std::vector<int> region_, region_top_, region_bottom_;
    std::vector<Spectrum> tau_top_;  ///< optical depth at the top of each slab
    DeltaRun delta_run_[2];
    bool transmissive_ = false;
    bool chromatic_ = false;
    bool scatters_ = false;
};

/// The deepest interface light can meet: the last one, or the one above a
/// semi-infinite slab.
int last_reachable_interface(const Stack& stack);
/// The smallest roughness (on either axis) of the interfaces light can meet
/// that scatter it: 0 when one is smooth, 1 for a diffuse one; index-matched
/// interfaces, which let light through unchanged, do not count. 1 when none
/// scatters.
double min_roughness(const Stack& stack);
/// True when the stack is its own mirror image through a horizontal plane:
/// light from below meets what light from above meets, in the same order.
/// Only all-dielectric transmissive stacks qualify (a conductor or a diffuse
/// base is lit from above only): equal exterior indices, interface i equal to
/// interface n - 1 - i, slab k equal to slab m - 1 - k. Everything a stack
/// determines is then the same from either side, up to that reflection.
bool mirror_symmetric(const Stack& stack);

}  // namespace strata

namespace std {
template <>
struct hash<strata::StackDesc> {
    std::size_t operator()(const strata::StackDesc& d) const { return strata::hash_value(d); }
};
}  // namespace std
