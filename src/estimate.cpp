// Parallel Monte Carlo drivers. Work is cut into fixed chunks, each with its
// own PCG stream, and the chunk results are merged in chunk order, so the
// answer depends on the seed alone, never on the thread count.
#include <atomic>
#include <chrono>
#include <mutex>
#include <vector>

#include <tbb/parallel_for.h>

#include "strata/estimators.h"
#include "strata/qmc.h"

namespace strata {

std::string_view method_name(Method m) {
    switch (m) {
        case Method::Uni: return "uni";
        case Method::Bdpt: return "bdpt";
        case Method::BdptNaive: return "bdpt-naive";
    }
    return "uni";
}

std::optional<Method> parse_method(std::string_view name) {
    for (Method m : {Method::Uni, Method::Bdpt, Method::BdptNaive})
        if (method_name(m) == name) return m;
    return std::nullopt;
}

namespace {

constexpr std::uint64_t kChunk = 1024;

// Points per RQMC replicate: a power of two (a whole net) that divides a
// chunk, so replicates never straddle chunks, and small enough to leave at
// least kMinReplicates of them for the standard error.
constexpr std::uint64_t kMinReplicates = 64;
std::uint64_t replicate_size(std::uint64_t samples) {
    std::uint64_t size = 1;
    while (size < kChunk && 2 * size * kMinReplicates <= samples) size *= 2;
    return size;
}

// Running mean and sum of squared deviations (Welford), mergeable (Chan et al.).
struct Moments {
    std::uint64_t n = 0;
    Spectrum mean{0.0}, m2{0.0};
    void add(const Spectrum& x) {
        ++n;
        const Spectrum delta = x - mean;
        mean += delta / double(n);
        m2 += delta * (x - mean);
    }
    void merge(const Moments& o) {
        if (o.n == 0) return;
        const double na = double(n), nb = double(o.n), nt = na + nb;
        const Spectrum delta = o.mean - mean;
        mean += delta * (nb / nt);
        m2 += o.m2 + delta * delta * (na * nb / nt);
        n += o.n;
    }
    Spectrum standard_error() const {
        if (n < 2) return Spectrum(0.0);
        return sqrt(m2 / (double(n) * double(n - 1)));
    }
};

struct ChunkResult {
    // eval: a over the samples, b over the replicates' means (RQMC), with
    // `replicate` the running sum of the current one; albedo: a, b (R, T)
    // and c, d (their delta parts).
    Moments a, b, c, d;
    Spectrum replicate{0.0};
    qmc::ScrambledSequence sequence;
    Diagnostics diag;
};

// Chunks run in parallel batches; each batch's results are folded in chunk
// order into one total, so memory stays bounded (a batch, not one result
// per chunk: a huge sample count must not allocate without bound) and the
// answer is bit-identical to merging every chunk in order.
constexpr std::uint64_t kBatchChunks = 1024;

template <class Body>
std::vector<ChunkResult> run_chunks(const RunOptions& opt, Body body) {
    const std::uint64_t chunks = (opt.samples + kChunk - 1) / kChunk;
    std::vector<ChunkResult> total(1), batch(std::size_t(std::min(chunks, kBatchChunks)));
    std::atomic<std::uint64_t> done{0};
    std::mutex progress_mutex;
    for (std::uint64_t first = 0; first < chunks; first += kBatchChunks) {
        const std::uint64_t count = std::min(kBatchChunks, chunks - first);
        for (std::uint64_t k = 0; k < count; ++k) batch[k] = ChunkResult{};
        tbb::parallel_for(std::uint64_t(0), count, [&](std::uint64_t k) {
            const std::uint64_t c = first + k;
            Rng rng(opt.seed, c);
            const std::uint64_t begin = c * kChunk, end = std::min(opt.samples, begin + kChunk);
            for (std::uint64_t i = begin; i < end; ++i) body(rng, batch[k], i);
            const std::uint64_t finished = ++done;
            if (opt.progress) {
                std::unique_lock lock(progress_mutex, std::try_to_lock);
                if (lock.owns_lock()) opt.progress(double(finished) / double(chunks), opt.progress_user);
            }
        });
        for (std::uint64_t k = 0; k < count; ++k) {
            total[0].a.merge(batch[k].a);
            total[0].b.merge(batch[k].b);
            total[0].c.merge(batch[k].c);
            total[0].d.merge(batch[k].d);
            total[0].diag += batch[k].diag;
        }
    }
    return total;
}

Estimate finish(const Moments& m, const Diagnostics& diag, double seconds) {
    Estimate e;
    e.mean = m.mean;
    e.stderr_ = m.standard_error();
    e.samples = m.n;
    e.seconds = seconds;
    e.diag = diag;
    return e;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Spectrum eval_sample(Method method, const Stack& stack, const Vec3& wi, const Vec3& wo, Rng& rng,
                     const WalkOptions& opt, Diagnostics* diag) {
    switch (method) {
        case Method::Uni: return eval_uni(stack, wi, wo, rng, opt, diag);
        case Method::Bdpt: return eval_bdpt(stack, wi, wo, rng, opt, diag);
        case Method::BdptNaive: return eval_bdpt_naive(stack, wi, wo, rng, opt, diag);
    }
    return Spectrum(0.0);
}

// The answer for a direction that is no direction (NaN, infinite, zero).
static Estimate invalid_estimate(const RunOptions& opt) {
    Estimate e;
    e.samples = opt.samples;
    return e;
}

Estimate estimate_eval(const Stack& stack, const Vec3& wi_in, const Vec3& wo_in, const RunOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    // The walks assume unit directions; NaN or zero ones have f = 0.
    const auto ui = unit_direction(wi_in), uo = unit_direction(wo_in);
    if (!ui || !uo) return invalid_estimate(opt);
    const Vec3 wi = *ui, wo = *uo;
    const std::uint64_t size = replicate_size(opt.samples);
    // Replicates of one point are i.i.d. samples: the stream alone gives the
    // same distribution without the cost of a point per sample.
    const std::uint32_t dims = size > 1 ? std::min(opt.qmc_dims, qmc::kMaxDims) : 0;
    auto results = run_chunks(opt, [&](Rng& rng, ChunkResult& r, std::uint64_t i) {
        double u[qmc::kMaxDims];
        if (dims > 0) {
            if (i % size == 0) r.sequence = qmc::ScrambledSequence(mix64(opt.seed ^ mix64(i / size)), dims);
            r.sequence.fill(std::uint32_t(i % size), u, rng);
            rng.set_prefix(u, dims);
        }
        const Spectrum x = eval_sample(opt.method, stack, wi, wo, rng, opt.walk, &r.diag);
        rng.set_prefix(nullptr, 0);  // a sample that drew fewer values must not pass the rest on
        r.a.add(x);
        r.replicate += x;
        if ((i + 1) % size == 0 || i + 1 == opt.samples) {
            r.b.add(r.replicate / double(i % size + 1));
            r.replicate = Spectrum(0.0);
        }
    });
    Estimate e = finish(results[0].a, results[0].diag, seconds_since(t0));
    // The points of one replicate are not independent: only the spread of
    // the replicates' means measures the error (a replicate of one point is
    // an i.i.d. sample, and then the two agree).
    if (dims > 0) e.stderr_ = results[0].b.standard_error();
    return e;
}

AlbedoEstimate estimate_albedo(const Stack& stack, const Vec3& wi_in, const RunOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto ui = unit_direction(wi_in);
    if (!ui) return {invalid_estimate(opt), invalid_estimate(opt), invalid_estimate(opt), invalid_estimate(opt)};
    const Vec3 wi = *ui;
    auto results = run_chunks(opt, [&](Rng& rng, ChunkResult& r, std::uint64_t) {
        const auto s = scatter_walk(stack, wi, TransportMode::Importance, rng, opt.walk, &r.diag);
        // R is what returns to the side the light came from, whichever side that is.
        const bool back = s && s->w.z * wi.z > 0, through = s && s->w.z * wi.z < 0;
        r.a.add(back ? s->weight : Spectrum(0.0));
        r.b.add(through ? s->weight : Spectrum(0.0));
        r.c.add(back && s->delta ? s->weight : Spectrum(0.0));
        r.d.add(through && s->delta ? s->weight : Spectrum(0.0));
    });
    const ChunkResult& r = results[0];
    const double secs = seconds_since(t0);
    return {finish(r.a, r.diag, secs), finish(r.b, r.diag, secs), finish(r.c, r.diag, secs),
            finish(r.d, r.diag, secs)};
}

}  // namespace strata
