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

    // One camera path; returns its radiance.
    Spectrum trace(Ray ray, Rng& rng, Scratch& scratch, TileCounters& tc, bool& hit_object) const {
        Spectrum L(0.0), beta(1.0);
        double prev_pdf = 0;
        bool prev_delta = true;  // the camera ray is a "delta" sample: no MIS against the environment
        const int cap = settings.max_bounces > 0 ? settings.max_bounces : kSafetyBounces;
        for (int bounce = 0;; ++bounce) {
            const std::optional<Hit> hit = scene.intersect(ray);
            if (bounce == 0) hit_object = hit && hit->object == Hit::Object::Sphere;
            if (!hit) {
                const Spectrum Le = env.eval(ray.d);
                const double w = prev_delta ? 1.0 : power_heuristic(prev_pdf, env.pdf(ray.d));
                L += beta * Le * w;
                break;
            }
            if (bounce >= cap) {
                ++tc.capped;
                break;
            }
            const Vec3 wo_world = -ray.d;
            if (hit->object == Hit::Object::Ground) {
                // One-sided Lambertian ground: NEE + cosine sampling, MIS.
                if (dot(wo_world, hit->n) <= 0) break;
                const double albedo = scene.ground_albedo(hit->p);
                const EnvSample es = env.sample(rng(), rng());
                const double cos_l = dot(es.wi, hit->n);
                if (es.pdf > 0 && cos_l > 0 && !es.L.is_black() && !scene.occluded(spawn(hit->p, hit->n, es.wi))) {
                    const double pb = cos_l * kInvPi;
                    L += beta * es.L * (albedo * kInvPi * cos_l * power_heuristic(es.pdf, pb) / es.pdf);
                }
                const Vec3 d = hit->frame.to_world(sample_cosine_hemisphere(rng(), rng()));
                beta *= albedo;
                prev_pdf = cosine_hemisphere_pdf(dot(d, hit->n));
                prev_delta = false;
                ray = spawn(hit->p, hit->n, d);
            } else {
                if (material.textured()) {
                    material.build(hit->u, hit->v, scratch.desc);
                    if (scratch.local) scratch.local->assign(scratch.desc);
                    else scratch.local.emplace(scratch.desc);
                }
                const LocalBSDF bsdf = base.at(material.textured() ? *scratch.local : base.stack());
                const Vec3 wo = hit->frame.to_local(wo_world);
                ++tc.shading_points;
                // Environment sampling.
                const EnvSample es = env.sample(rng(), rng());
                if (es.pdf > 0 && !es.L.is_black()) {
                    const Vec3 wi = hit->frame.to_local(es.wi);
                    if (wi.z != 0 && !scene.occluded(spawn(hit->p, hit->n, es.wi))) {
                        Spectrum f(0.0);
                        for (int k = 0; k < settings.bsdf_evals; ++k) f += bsdf.eval(wi, wo, rng);
                        f /= double(settings.bsdf_evals);
                        tc.bsdf_queries += std::uint64_t(settings.bsdf_evals);
                        if (!f.is_black()) {
                            const double w = power_heuristic(es.pdf, bsdf.pdf(wo, wi));
                            L += beta * f * es.L * (std::abs(wi.z) * w / es.pdf);
                        }
                    }
                }
                // BSDF sampling continues the path.
                ++tc.bsdf_queries;
                const auto bs = bsdf.sample(wo, rng);
                if (!bs || bs->weight.is_black()) break;
                beta *= bs->weight;
                prev_pdf = bs->pdf;
                prev_delta = bs->delta;
                ray = spawn(hit->p, hit->n, normalize(hit->frame.to_world(bs->wi)));
            }
            if (bounce + 1 >= kRouletteStart) {
                const double q = std::min(1.0, beta.max());
                if (!(q > 0) || rng() >= q) break;
                beta /= q;
            }
        }
        return L;
    }
};

}  // namespace

RenderResult render(const MaterialTemplate& material, const Environment& env, const RenderSettings& s) {
    if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384)
        throw std::invalid_argument("image size out of range");
    if (s.spp < 1) throw std::invalid_argument("spp must be positive");
    if (s.bsdf_evals < 1) throw std::invalid_argument("bsdf_evals must be positive");
    std::unique_ptr<tbb::global_control> limit;
    if (s.threads > 0)
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(s.threads));

    const auto t0 = std::chrono::steady_clock::now();
    BSDFOptions opt;
    opt.method = s.method;
    opt.pdf = s.pdf;
    const LayeredBSDF base(Stack(material.base), opt);
    const Scene scene(s.scene, double(s.width) / double(s.height));
    const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Tracer tracer{scene, env, base, material, s};

    const std::size_t npix = std::size_t(s.width) * std::size_t(s.height);
    RenderResult out;
    out.image = Image(s.width, s.height);
    out.object_radiance = Image(s.width, s.height);
    out.coverage.assign(npix, 0.0f);
    std::vector<Spectrum> obj_sum(npix, Spectrum(0.0));
    std::vector<std::uint32_t> obj_hits(npix, 0);

    const int tiles_x = (s.width + kTile - 1) / kTile, tiles_y = (s.height + kTile - 1) / kTile;
    const int tiles = tiles_x * tiles_y;
    std::atomic<int> done{0};
    std::atomic<std::uint64_t> shading{0}, queries{0}, capped{0};
    std::atomic<bool> finished{false};
    std::thread reporter;
    if (s.progress)
        reporter = std::thread([&] {
            while (!finished.load()) {
                s.progress(double(done.load()) / tiles, s.progress_user);
                std::this_thread::sleep_for(std::chrono::milliseconds(200));
            }
        });

    try {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, tiles, 1),
            [&](const tbb::blocked_range<int>& range) {
                Scratch scratch;
                TileCounters tc;
                for (int tile = range.begin(); tile != range.end(); ++tile) {
                    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
                    for (int y = y0; y < std::min(y0 + kTile, s.height); ++y)
                        for (int x = x0; x < std::min(x0 + kTile, s.width); ++x) {
                            const std::size_t idx = std::size_t(y) * std::size_t(s.width) + std::size_t(x);
                            Rng rng(s.seed, idx);
                            Spectrum sum(0.0), osum(0.0);
                            std::uint32_t hits = 0;
                            for (int i = 0; i < s.spp; ++i) {
                                const double fx = (x + rng()) / s.width, fy = (y + rng()) / s.height;
                                bool hit_object = false;
                                Spectrum L = tracer.trace(scene.camera_ray(fx, fy), rng, scratch, tc, hit_object);
                                if (!L.is_finite()) L = Spectrum(0.0);  // never observed; keeps one bad path from an image
                                sum += L;
                                if (hit_object) {
                                    osum += L;
                                    ++hits;
                                }
                            }
                            out.image.set(x, y, sum / double(s.spp));
                            out.object_radiance.set(x, y, hits ? osum / double(hits) : Spectrum(0.0));
                            out.coverage[idx] = float(hits) / float(s.spp);
                            obj_sum[idx] = osum;
                            obj_hits[idx] = hits;
                        }
                    ++done;
                }
                shading += tc.shading_points;
                queries += tc.bsdf_queries;
                capped += tc.capped;
            },
            tbb::simple_partitioner());
    } catch (...) {
        finished = true;
        if (reporter.joinable()) reporter.join();
        throw;
    }
    finished = true;
    if (reporter.joinable()) reporter.join();
    if (s.progress) s.progress(1.0, s.progress_user);

    RenderStats& st = out.stats;
    Spectrum total(0.0);
    std::uint64_t hits = 0;
    for (std::size_t i = 0; i < npix; ++i) {  // fixed order: deterministic
        total += obj_sum[i];
        hits += obj_hits[i];
    }
    st.object_mean = hits ? total / double(hits) : Spectrum(0.0);
    st.object_samples = hits;
    st.shading_points = shading;
    st.bsdf_queries = queries;
    st.bounce_capped = capped;
    st.setup_seconds = setup;
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.samples_per_second = double(npix) * s.spp / std::max(st.seconds, 1e-9);
    return out;
}

}  // namespace strata::preview
