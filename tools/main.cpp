// strata: layered BSDFs by position-free Monte Carlo.
#include <cstdio>
#include <exception>

#include "cli_common.h"
#include "strata/material_io.h"

int main(int argc, char** argv) {
    CLI::App app{"strata: layered BSDFs by position-free Monte Carlo (Guo, Hasan, Zhao 2018)"};
    app.set_version_flag("--version", strata::cli::kVersion);
    app.require_subcommand(1);
    strata::cli::register_eval(app);
    strata::cli::register_albedo(app);
    strata::cli::register_sample(app);
    strata::cli::register_pdf(app);
    strata::cli::register_render(app);
    strata::cli::register_sheet(app);
    strata::cli::register_lobe(app);
    strata::cli::register_slice(app);
    strata::cli::register_export(app);
    strata::cli::register_import(app);
    strata::cli::register_bake(app);
    strata::cli::register_normalize(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // CLI11 prints the message (or the help) and has codes of its own
        // (104-114); a usage error is 2, as for every other bad argument.
        return app.exit(e) == 0 ? 0 : 2;
    } catch (const strata::MaterialError& e) {
        std::fprintf(stderr, "strata: %s\n", e.what());
        return 1;
    } catch (const strata::cli::UsageError& e) {
        std::fprintf(stderr, "strata: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
