// Shared pieces of the command-line tool: argument parsing, material
// loading with clear errors, JSON and progress output.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "strata/estimators.h"
#include "strata/spectrum.h"
#include "strata/stack.h"
#include "strata/vector.h"

namespace strata::cli {

/// The version string (--version, and the generator in files strata writes).
inline constexpr const char* kVersion = "strata 0.1.0";

/// A usage error: printed as "strata: <message>", exit code 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Parse "THETA[,PHI]" in degrees (theta in [0, 180], phi in [-360, 360]).
Vec3 parse_direction(const std::string& text, const std::string& option);
/// Parse a finite angle in degrees within [lo, hi].
double parse_angle(const std::string& text, const std::string& option, double lo, double hi);
/// Validate a positive count given to an option.
std::uint64_t positive_count(std::int64_t n, const std::string& option);

/// Load and build a stack; errors become UsageError-like MaterialErrors.
Stack load_stack(const std::string& path);
/// --method: "auto" (empty result: choose per stack with choose_method) or an
/// explicit estimator; anything else is a UsageError.
std::optional<Method> method_option(const std::string& name);
/// The estimator for `stack`: the explicit one, or choose_method's pick.
Method resolve_method(const std::optional<Method>& choice, const Stack& stack, double min_gain = kEvalMinGain);

nlohmann::json to_json(const Spectrum& s);
std::string format_spectrum(const Spectrum& s);

/// A progress bar on stderr, shown only when stdout and stderr are terminals,
/// JSON output is off, and the run has lasted over a second.
class Progress {
public:
    explicit Progress(bool enabled);
    ~Progress();
    static void callback(double fraction, void* self);
    void update(double fraction);
    void finish();

private:
    bool enabled_;
    bool drawn_ = false;
    double start_;
};

/// Report diagnostics that mean bias or lost samples (caps, invalid values) on stderr.
void warn_diagnostics(const Diagnostics& d);

/// Register the subcommands (one file each).
void register_eval(CLI::App& app);
void register_albedo(CLI::App& app);
void register_sample(CLI::App& app);
void register_pdf(CLI::App& app);
void register_render(CLI::App& app);
void register_lobe(CLI::App& app);
void register_slice(CLI::App& app);
void register_export(CLI::App& app);
void register_import(CLI::App& app);
void register_bake(CLI::App& app);
void register_normalize(CLI::App& app);
void register_sheet(CLI::App& app);

}  // namespace strata::cli
