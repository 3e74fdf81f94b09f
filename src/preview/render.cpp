#include "strata/preview/render.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "strata/constants.h"
#include "strata/mis.h"
#include "strata/sampling.h"

namespace strata::preview {

namespace {

constexpr int kTile = 16;
constexpr int kSafetyBounces = 1024;  // hard cap when max_bounces = 0 (counted)
constexpr int kRouletteStart = 3;
constexpr double kRayEps = 1e-6;

Ray spawn(const Vec3& p, const Vec3& n, const Vec3& d) {
    return {p + n * (dot(d, n) > 0 ? kRayEps : -kRayEps), d};
}

struct TileCounters {
    std::uint64_t shading_points = 0, bsdf_queries = 0, capped = 0;
};

// The material at one shading point: the shared LayeredBSDF, or for a
// textured material its calls on the stack built at the hit's uv (LocalBSDF:
// the MIS pdf stays the one fitted for the template's centre value).
// `desc` and `local` are the caller's scratch, reused: no allocation per hit
// once they have grown.
struct Scratch {
    StackDesc desc;
    std::optional<Stack> local;
};

struct Tracer {
    const Scene& scene;
    const Environment& env;
    const LayeredBSDF& base;
    const MaterialTemplate& material;
    const RenderSettings& settings;

    // Where a path stands between vertices.
    struct PathState {
        Ray ray;
        Spectrum beta{1.0};
        double prev_pdf = 0;
        bool prev_delta = true;  // the camera ray is a "delta" sample: no MIS against the environment
        int bounce = 0;
        bool may_split = true;   // splitting happens once per camera path, at its first material vertex
    };

    // One camera path; returns its radiance.
    Spectrum trace(const Ray& camera, Rng& rng, Scratch& scratch, TileCounters& tc, bool& hit_object) const {
        PathState p;
        p.ray = camera;
        p.may_split = settings.split_delta;
        return trace(p, rng, scratch, tc, &hit_object);
    }

    Spectrum trace(PathState p, Rng& rng, Scratch& scratch, TileCounters& tc, bool* hit_object) const {
        Spectrum L(0.0);
        const int cap = settings.max_bounces > 0 ? settings.max_bounces : kSafetyBounces;
        for (;; ++p.bounce) {
            const std::optional<Hit> hit = scene.intersect(p.ray);
            if (hit_object && p.bounce == 0) *hit_object = hit && hit->object == Hit::Object::Material;
            if (!hit) {
                const Spectrum Le = env.eval(p.ray.d);
                const double w = p.prev_delta ? 1.0 : power_heuristic(p.prev_pdf, env.pdf(p.ray.d));
                L += p.beta * Le * w;
                break;
            }
            if (p.bounce >= cap) {
                ++tc.capped;
                break;
            }
            const Vec3 wo_world = -p.ray.d;
            if (hit->object == Hit::Object::Diffuse) {
                // One-sided Lambertian scenery: NEE + cosine sampling, MIS.
                if (dot(wo_world, hit->n) <= 0) break;
                const EnvSample es = env.sample(rng(), rng());
                const double cos_l = dot(es.wi, hit->n);
                if (es.pdf > 0 && cos_l > 0 && !es.L.is_black() && !scene.occluded(spawn(hit->p, hit->n, es.wi))) {
                    const double pb = cos_l * kInvPi;
                    L += p.beta * es.L * hit->albedo * (kInvPi * cos_l * power_heuristic(es.pdf, pb) / es.pdf);
                }
                const Vec3 d = hit->frame.to_world(sample_cosine_hemisphere(rng(), rng()));
                p.beta *= hit->albedo;
                p.prev_pdf = cosine_hemisphere_pdf(dot(d, hit->n));
                p.prev_delta = false;
                p.ray = spawn(hit->p, hit->n, d);
            } else {
                if (material.textured()) {
                    material.build(hit->u, hit->v, scratch.desc);
                    if (scratch.local) scratch.local->assign(scratch.desc);
                    else scratch.local.emplace(scratch.desc);
                }
                const LocalBSDF bsdf = base.at(material.textured() ? *scratch.local : base.stack());
                const Vec3 wo = hit->frame.to_local(wo_world);
                ++tc.shading_points;
                // Environment sampling: the light's direction, when unoccluded.
                const EnvSample es = env.sample(rng(), rng());
                std::optional<Vec3> light;
                if (es.pdf > 0 && !es.L.is_black()) {
                    const Vec3 wi = hit->frame.to_local(es.wi);
                    if (wi.z != 0 && !scene.occluded(spawn(hit->p, hit->n, es.wi))) light = wi;
                }
                const Spectrum beta_in = p.beta;
                auto add_light = [&](const Spectrum& f) {
                    if (!light || f.is_black()) return;
                    const double w = power_heuristic(es.pdf, bsdf.pdf(wo, *light));
                    L += beta_in * f * es.L * (std::abs(light->z) * w / es.pdf);
                };
                // BSDF sampling continues the path. Splitting: the entrance's
                // delta reflection as a branch of its own (weight R), and the
                // rest sampled with the entrance's reflection excluded (its
                // weight times 1 - p), instead of one coin flip between them.
                std::optional<LocalBSDF::EntranceReflection> split;
                if (p.may_split) split = bsdf.entrance_reflection(wo);
                p.may_split = false;
                // Without a split and with one eval per light sample (the
                // default), one walk both estimates f toward the light and
                // samples the path on (eval_and_sample): one BSDF query per
                // shading point instead of two. (A split walk cannot serve the
                // light: excluding the entrance's reflection scales its
                // connections, not the exact terms, by 1 / (1 - p). bdpt has
                // no walk to share: there the two calls stay, in the same order.)
                const bool shared = light && !split && settings.bsdf_evals == 1 && base.options().method == Method::Uni;
                if (light && !shared) {
                    Spectrum f(0.0);
                    for (int k = 0; k < settings.bsdf_evals; ++k) f += bsdf.eval(*light, wo, rng);
                    tc.bsdf_queries += std::uint64_t(settings.bsdf_evals);
                    add_light(f / double(settings.bsdf_evals));
                }
                std::optional<BSDFSample> bs;
                double rest = 1;
                ++tc.bsdf_queries;
                if (split) {
                    PathState mirror = p;
                    mirror.ray = spawn(hit->p, hit->n, normalize(hit->frame.to_world(split->wi)));
                    mirror.beta = p.beta * split->R;
                    mirror.prev_delta = true;
                    ++mirror.bounce;
                    if (!mirror.beta.is_black()) L += continue_path(mirror, rng, scratch, tc);
                    rest = 1 - split->probability;
                    if (!(rest > 0)) break;
                    const double uc = split->probability + rest * rng();
                    const double u1 = rng(), u2 = rng();
                    bs = bsdf.sample(wo, uc, u1, u2);
                } else if (shared) {
                    const auto both = bsdf.eval_and_sample(*light, wo, rng);
                    add_light(both.f);
                    bs = both.sample;
                } else {
                    bs = bsdf.sample(wo, rng);
                }
                if (!bs || bs->weight.is_black()) break;
                p.beta *= bs->weight * rest;
                p.prev_pdf = bs->pdf;
                p.prev_delta = bs->delta;
                p.ray = spawn(hit->p, hit->n, normalize(hit->frame.to_world(bs->wi)));
            }
            if (p.bounce + 1 >= kRouletteStart && !roulette(p.beta, rng)) break;
        }
        return L;
    }

    // A branch starts where its parent's vertex ended: roulette first, as the
    // parent's path would have, then the loop from the next intersection.
    Spectrum continue_path(PathState p, Rng& rng, Scratch& scratch, TileCounters& tc) const {
        if (p.bounce >= kRouletteStart && !roulette(p.beta, rng)) return Spectrum(0.0);
        return trace(p, rng, scratch, tc, nullptr);
    }

    static bool roulette(Spectrum& beta, Rng& rng) {
        const double q = std::min(1.0, beta.max());
        if (!(q > 0) || rng() >= q) return false;
        beta /= q;
        return true;
    }
};

// Samples of one pixel, summed in order.
struct PixelSums {
    Spectrum sum{0.0}, object_sum{0.0};
    std::uint32_t hits = 0;
    double y_sum = 0, y_sq = 0;  // luminance: the adaptive sampler's noise estimate
};

double luminance(const Spectrum& L) {
    // Rec. 709 weights of the first three channels (the image's RGB).
    return 0.2126 * L[0] + 0.7152 * L[1 % kChannels] + 0.0722 * L[2 % kChannels];
}

// Adaptive sampling's rule: the samples a pixel needs for a relative
// standard error of `noise` on its luminance, from the pilot's mean and
// variance. Dark pixels are held to the error of a 0.05 luminance, so that
// black regions do not run to the cap.
int samples_needed(const PixelSums& pilot, int n, double noise, int cap) {
    const double mean = pilot.y_sum / n;
    const double var = std::max(0.0, (pilot.y_sq - pilot.y_sum * mean) / std::max(1, n - 1));
    const double scale = std::max(std::abs(mean), 0.05) * noise;
    const double need = var / (scale * scale);
    if (!std::isfinite(need) || need >= cap) return cap;
    return std::max(1, int(std::ceil(need)));
}

}  // namespace

RenderResult render(const MaterialTemplate& material, const Environment& env, const RenderSettings& s) {
    if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384)
        throw std::invalid_argument("image size out of range");
    if (s.spp < 1) throw std::invalid_argument("spp must be positive");
    if (s.bsdf_evals < 1) throw std::invalid_argument("bsdf_evals must be positive");
    if (!(s.noise >= 0) || !std::isfinite(s.noise)) throw std::invalid_argument("noise must be a finite number >= 0");
    if (s.noise > 0 && s.pilot_spp < 2) throw std::invalid_argument("pilot_spp must be at least 2");
    std::unique_ptr<tbb::global_control> limit;
    if (s.threads > 0)
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(s.threads));

    const auto t0 = std::chrono::steady_clock::now();
    BSDFOptions opt;
    opt.method = s.method;
    opt.pdf = s.pdf;
    const LayeredBSDF base(Stack(material.base), opt);
    SceneOptions so;
    so.kind = s.scene;
    so.backdrop = s.backdrop;
    so.core_albedo = s.core_albedo;
    so.mesh = s.mesh;
    const Scene scene(so, double(s.width) / double(s.height));
    const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Tracer tracer{scene, env, base, material, s};

    const std::size_t npix = std::size_t(s.width) * std::size_t(s.height);
    const bool adaptive = s.noise > 0;
    RenderResult out;
    out.image = Image(s.width, s.height);
    out.object_radiance = Image(s.width, s.height);
    out.coverage.assign(npix, 0.0f);
    out.samples.assign(npix, std::uint32_t(s.spp));
    std::vector<Spectrum> obj_sum(npix, Spectrum(0.0));
    std::vector<std::uint32_t> obj_hits(npix, 0);

    const int tiles_x = (s.width + kTile - 1) / kTile, tiles_y = (s.height + kTile - 1) / kTile;
    const int tiles = tiles_x * tiles_y, passes = adaptive ? 2 : 1;
    std::atomic<int> done{0};
    std::atomic<std::uint64_t> shading{0}, queries{0}, capped{0};
    std::atomic<bool> finished{false};
    std::thread reporter;
    if (s.progress)
        reporter = std::thread([&] {
            while (!finished.load()) {
                s.progress(double(done.load()) / (passes * tiles), s.progress_user);
                std::this_thread::sleep_for(std::chrono::milliseconds(200));
            }
        });

    auto run_pixel = [&](int x, int y, Rng& rng, int n, Scratch& scratch, TileCounters& tc) {
        PixelSums p;
        for (int i = 0; i < n; ++i) {
            const double fx = (x + rng()) / s.width, fy = (y + rng()) / s.height;
            bool hit_object = false;
            Spectrum L = tracer.trace(scene.camera_ray(fx, fy), rng, scratch, tc, hit_object);
            if (!L.is_finite()) L = Spectrum(0.0);  // never observed; keeps one bad path from an image
            p.sum += L;
            const double Y = luminance(L);
            p.y_sum += Y;
            p.y_sq += Y * Y;
            if (hit_object) {
                p.object_sum += L;
                ++p.hits;
            }
        }
        return p;
    };
    // One pass over the tiles; `pixel` gets (x, y, idx, scratch, counters).
    auto for_each_pixel = [&](auto&& pixel) {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, tiles, 1),
            [&](const tbb::blocked_range<int>& range) {
                Scratch scratch;
                TileCounters tc;
                for (int tile = range.begin(); tile != range.end(); ++tile) {
                    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
                    for (int y = y0; y < std::min(y0 + kTile, s.height); ++y)
                        for (int x = x0; x < std::min(x0 + kTile, s.width); ++x)
                            pixel(x, y, std::size_t(y) * std::size_t(s.width) + std::size_t(x), scratch, tc);
                    ++done;
                }
                shading += tc.shading_points;
                queries += tc.bsdf_queries;
                capped += tc.capped;
            },
            tbb::simple_partitioner());
    };

    std::uint64_t pilot_samples = 0;
    std::size_t converged = npix;
    try {
        if (adaptive) {
            // The pilot: its own streams, so the counts it sets are
            // independent of the samples that the image averages.
            std::vector<std::uint32_t> need(npix);
            const int pilot = std::min(s.pilot_spp, s.spp);
            for_each_pixel([&](int x, int y, std::size_t idx, Scratch& scratch, TileCounters& tc) {
                Rng rng(~s.seed, std::uint64_t(npix) + idx);
                need[idx] = std::uint32_t(samples_needed(run_pixel(x, y, rng, pilot, scratch, tc), pilot, s.noise, s.spp));
            });
            pilot_samples = std::uint64_t(pilot) * npix;
            // Noise varies smoothly across the image, and a pilot can miss a
            // rare bright path: each pixel takes the largest count of its 3x3
            // neighbourhood (still a function of the pilot alone).
            converged = 0;
            for (int y = 0; y < s.height; ++y)
                for (int x = 0; x < s.width; ++x) {
                    std::uint32_t m = 0;
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            const int xx = std::clamp(x + dx, 0, s.width - 1), yy = std::clamp(y + dy, 0, s.height - 1);
                            m = std::max(m, need[std::size_t(yy) * std::size_t(s.width) + std::size_t(xx)]);
                        }
                    const std::size_t idx = std::size_t(y) * std::size_t(s.width) + std::size_t(x);
                    out.samples[idx] = m;
                    if (m < std::uint32_t(s.spp)) ++converged;
                }
        }
        for_each_pixel([&](int x, int y, std::size_t idx, Scratch& scratch, TileCounters& tc) {
            Rng rng(s.seed, idx);
            const int n = int(out.samples[idx]);
            const PixelSums p = run_pixel(x, y, rng, n, scratch, tc);
            out.image.set(x, y, p.sum / double(n));
            out.object_radiance.set(x, y, p.hits ? p.object_sum / double(p.hits) : Spectrum(0.0));
            out.coverage[idx] = float(p.hits) / float(n);
            obj_sum[idx] = p.object_sum;
            obj_hits[idx] = p.hits;
        });
    } catch (...) {
        finished = true;
        if (reporter.joinable()) reporter.join();
        throw;
    }
    finished = true;
    if (reporter.joinable()) reporter.join();
    if (s.progress) s.progress(1.0, s.progress_user);

    RenderStats& st = out.stats;
    // The object's mean radiance: hit-weighted over pixels, each pixel's
    // sums divided by its own count (so adaptive counts do not reweight it).
    Spectrum total(0.0);
    double weight = 0;
    std::uint64_t hits = 0, samples = 0;
    for (std::size_t i = 0; i < npix; ++i) {  // fixed order: deterministic
        total += obj_sum[i] / double(out.samples[i]);
        weight += double(obj_hits[i]) / double(out.samples[i]);
        hits += obj_hits[i];
        samples += out.samples[i];
    }
    st.object_mean = weight > 0 ? total / weight : Spectrum(0.0);
    st.object_samples = hits;
    st.shading_points = shading;
    st.bsdf_queries = queries;
    st.bounce_capped = capped;
    st.setup_seconds = setup;
    st.mean_spp = double(samples) / double(npix);
    st.pilot_samples = pilot_samples;
    st.converged_fraction = double(converged) / double(npix);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.samples_per_second = double(samples + pilot_samples) / std::max(st.seconds, 1e-9);
    return out;
}

}  // namespace strata::preview
