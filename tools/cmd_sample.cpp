// strata sample: directions wi drawn by the BSDF's sampler for a given wo,
// with their weights, for outside tools.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "cli_common.h"
#include "strata/bsdf.h"

namespace strata::cli {

namespace {
struct SampleArgs {
    std::string material, wo;
    std::int64_t count = 1000;
    std::uint64_t seed = 1;
    bool json = false;
};

constexpr std::uint64_t kChunk = 4096;

void run_sample(const SampleArgs& a) {
    const Vec3 wo = parse_direction(a.wo, "--wo");
    const std::uint64_t count = positive_count(a.count, "--count");
    const LayeredBSDF bsdf(load_stack(a.material));
    // Fixed chunks with their own streams: the output depends on the seed only.
    const std::uint64_t chunks = (count + kChunk - 1) / kChunk;
    std::vector<std::string> text(chunks);
    std::vector<std::uint64_t> kept(chunks, 0);
    tbb::parallel_for(std::uint64_t(0), chunks, [&](std::uint64_t c) {
        Rng rng(a.seed, c);
        std::string& out = text[c];
        for (std::uint64_t i = c * kChunk; i < std::min(count, (c + 1) * kChunk); ++i) {
            const auto s = bsdf.sample(wo, rng);
            if (!s) continue;  // the walk was absorbed: weight 0, no line
            ++kept[c];
            if (a.json) {
                out += nlohmann::ordered_json{{"wi", {s->wi.x, s->wi.y, s->wi.z}}, {"weight", to_json(s->weight)},
                                      {"pdf", s->pdf}, {"delta", s->delta}}
                           .dump();
            } else {
                out += fmt::format("{:.9g} {:.9g} {:.9g}  {}  {:.6g} {}", s->wi.x, s->wi.y, s->wi.z,
                                   format_spectrum(s->weight), s->pdf, s->delta ? "delta" : "-");
            }
            out += '\n';
        }
    });
    std::uint64_t total = 0;
    for (auto k : kept) total += k;
    if (!a.json) std::printf("# wi.x wi.y wi.z  weight(r g b)  pdf  delta|-   (%llu of %llu walks returned a direction;\n"
                             "# absorbed walks have weight 0: estimators divide by %llu)\n",
                             static_cast<unsigned long long>(total), static_cast<unsigned long long>(count),
                             static_cast<unsigned long long>(count));
    for (const auto& t : text) std::fwrite(t.data(), 1, t.size(), stdout);
}
}  // namespace

void register_sample(CLI::App& app) {
    auto args = std::make_shared<SampleArgs>();
    CLI::App* cmd = app.add_subcommand(
        "sample", "Sample directions wi toward the light for a viewer direction wo (weight = f |cos wi| / pdf)");
    cmd->add_option("material", args->material, "Material file (JSON)")->required();
    cmd->add_option("--wo", args->wo, "Direction toward the viewer: THETA[,PHI] in degrees")->required();
    cmd->add_option("--count,-n", args->count, "Number of sampling walks")->capture_default_str();
    cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
    cmd->add_flag("--json", args->json,
                  "One JSON object per line: {\"wi\": [x, y, z], \"weight\": [r, g, b], \"pdf\": p, \"delta\": bool}");
    cmd->callback([args] { run_sample(*args); });
}

}  // namespace strata::cli
