// libFuzzer target: the material loader on arbitrary text.
//
// Properties: parse_material_text either returns a description or throws a
// MaterialError (any other exception, a crash or a sanitizer report is a
// bug); an accepted description builds a Stack; it round-trips through
// material_to_json unchanged; and a few eval samples on it are finite and
// non-negative.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "strata/estimators.h"
#include "strata/material_io.h"
#include "strata/stack.h"

namespace {
[[noreturn]] void bug(const std::string& what, const std::string& input) {
    std::fprintf(stderr, "material_fuzzer: %s\ninput: %.2000s\n", what.c_str(), input.c_str());
    std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    strata::StackDesc desc;
    try {
        desc = strata::parse_material_text(text, "fuzz.json");
    } catch (const strata::MaterialError& e) {
        const std::string msg = e.what();
        if (msg.rfind("fuzz.json", 0) != 0) bug("message does not name the source: " + msg, text);
        return 0;
    }
    // Accepted: the rest must hold.
    try {
        const strata::Stack stack(desc);
        const nlohmann::json j = strata::material_to_json(desc);
        const strata::StackDesc again = strata::parse_material(j);
        if (strata::material_to_json(again) != j) bug("material_to_json round trip changed the material", text);
        strata::WalkOptions opt;
        opt.safety_cap = 1u << 12;
        strata::Rng rng(size, 1);
        const strata::Vec3 dirs[] = {{0, 0, 1}, {0.6, 0, 0.8}, {0.8, 0, -0.6}, {1, 0, 0}, {-0.6, 0.0, 1e-9}};
        for (const auto& wi : dirs)
            for (const auto& wo : dirs) {
                const strata::Spectrum f = strata::eval_uni(stack, wi, wo, rng, opt);
                for (double v : f)
                    if (!(std::isfinite(v) && v >= 0)) bug("eval_uni gave " + std::to_string(v), text);
            }
    } catch (const std::exception& e) {
        bug(std::string("an accepted material threw ") + e.what(), text);
    }
    return 0;
}
