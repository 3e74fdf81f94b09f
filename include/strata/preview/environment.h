// Distant lighting for the preview: a constant, an equirectangular image
// (importance-sampled by its pixel values times sin theta), or the built-in
// procedural studio, which is baked into such an image.
//
// World frame: +y is up; the camera looks along -z. Equirectangular (u, v):
// v = theta / pi from +y, u = 0.5 + atan2(x, -z) / (2 pi), so the centre of
// the image is the direction straight behind the preview object.
//
// An environment may be rotated about +y (for turntables): a positive angle
// turns it counter-clockwise seen from above, so what lay toward +x moves
// toward -z. eval, sample and pdf all see the rotated lighting.
#pragma once

#include <string>

#include "strata/preview/distribution.h"
#include "strata/preview/image.h"
#include "strata/spectrum.h"
#include "strata/vector.h"

namespace strata::preview {

struct EnvSample {
    Vec3 wi;           ///< toward the light, world frame
    Spectrum L{0.0};   ///< radiance arriving from wi
    double pdf = 0;    ///< solid-angle density
};

class Environment {
public:
    static Environment uniform(const Spectrum& radiance);
    static Environment from_image(Image img);
    static Environment studio(int width = 512);
    /// "studio", "uniform:R,G,B" (or "uniform:V") or an .hdr/.exr file.
    /// Throws std::runtime_error naming the option value.
    static Environment from_spec(const std::string& spec);

    Spectrum eval(const Vec3& d) const;
    EnvSample sample(double u1, double u2) const;
    double pdf(const Vec3& d) const;
    bool is_uniform() const { return uniform_; }
    /// The un-rotated map (eval of direction d reads it at rotate(d, -rotation())).
    const Image& image() const { return img_; }

    /// A copy turned by a further angle about +y (radians; see above).
    Environment rotated(double radians) const;
    /// The total rotation about +y, in (-pi, pi].
    double rotation() const { return rotation_; }

private:
    Vec3 to_map(const Vec3& d) const;    // world direction -> the map's own frame
    Vec3 from_map(const Vec3& d) const;  // and back

    bool uniform_ = true;
    double rotation_ = 0, cos_ = 1, sin_ = 0;
    Spectrum constant_{1.0};
    Image img_;
    Distribution2D dist_;
};

/// Direction <-> equirectangular coordinates (see the frame note above).
Vec3 equirect_direction(double u, double v);
void equirect_coords(const Vec3& d, double& u, double& v);

}  // namespace strata::preview
