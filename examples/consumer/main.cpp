// A renderer's view of strata: a tiny path tracer that shades a sphere with
// a layered BSDF under an environment, using only the installed package
// (find_package(strata), target strata::strata) and C++17.
//
//   consumer MATERIAL.json [OUT.ppm]
//
// An orthographic camera looks down -z at a unit sphere. At each hit the
// BSDF is sampled in the local frame of the normal; a reflected direction
// leaves the convex sphere and sees the environment (a sky over a darker
// ground), a transmitted one is dropped (the sphere is treated as opaque).
// Prints the image's mean and exits 1 if any pixel is not finite.
#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

#include "strata/bsdf.h"
#include "strata/frame.h"
#include "strata/material_io.h"

namespace {

using strata::Spectrum;
using strata::Vec3;

Spectrum environment(const Vec3& d) {
    const double t = 0.5 * (d.y + 1.0);  // +y is up in this scene
    return d.y > 0 ? Spectrum(0.4 + 0.6 * t) : Spectrum(0.1);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s MATERIAL.json [OUT.ppm]\n", argv[0]);
        return 2;
    }
    try {
        const strata::LayeredBSDF bsdf(strata::Stack(strata::load_material(argv[1])));
        constexpr int kSize = 48, kSpp = 16;
        std::vector<Spectrum> image(std::size_t(kSize) * kSize, Spectrum(0.0));
        strata::Rng rng(7);
        bool finite = true;
        double sum = 0;
        for (int py = 0; py < kSize; ++py)
            for (int px = 0; px < kSize; ++px) {
                const double x = 2.4 * ((px + 0.5) / kSize - 0.5), y = -2.4 * ((py + 0.5) / kSize - 0.5);
                const Vec3 ray{0, 0, -1};
                Spectrum L(0.0);
                if (x * x + y * y >= 1) {
                    L = environment(ray);
                } else {
                    const Vec3 n{x, y, std::sqrt(1 - x * x - y * y)};
                    const strata::Frame frame = strata::Frame::from_normal(n);
                    const Vec3 wo = frame.to_local(-ray);
                    for (int s = 0; s < kSpp; ++s) {
                        const auto bs = bsdf.sample(wo, rng);
                        if (!bs || !bs->reflection) continue;
                        L += bs->weight * environment(frame.to_world(bs->wi)) * (1.0 / kSpp);
                    }
                }
                finite = finite && L.is_finite();
                image[std::size_t(py) * kSize + px] = L;
                sum += (L[0] + L[1] + L[2]) / 3;
            }
        if (argc > 2) {
            FILE* f = std::fopen(argv[2], "wb");
            if (!f) {
                std::fprintf(stderr, "cannot write %s\n", argv[2]);
                return 1;
            }
            std::fprintf(f, "P6 %d %d 255\n", kSize, kSize);
            for (const Spectrum& p : image)
                for (int c = 0; c < 3; ++c) {
                    const double v = std::pow(std::fmin(std::fmax(p[c], 0.0), 1.0), 1 / 2.2);
                    std::fputc(int(v * 255 + 0.5), f);
                }
            std::fclose(f);
        }
        std::printf("mean %.4f over %d pixels%s\n", sum / (kSize * kSize), kSize * kSize,
                    finite ? "" : " (NOT FINITE)");
        return finite ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "consumer: %s\n", e.what());
        return 1;
    }
}
