// strata import: another renderer's layered materials as strata material files
// (Mitsuba 0.6 `multilayered`, the paper's own plugin).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <system_error>

#include <fmt/format.h>

#include "cli_common.h"
#include "strata/material_io.h"
#include "strata/mitsuba.h"

namespace strata::cli {

namespace {
namespace fs = std::filesystem;

struct ImportArgs {
    std::string mitsuba, out_dir;
    bool json = false;
};

std::string read_text(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw MaterialError(fmt::format("{}: is a directory", path));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw MaterialError(fmt::format("{}: cannot read the file", path));
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Every file goes to a temporary name first and is renamed only once all
// are written, so a failure leaves no partial output (files that were there
// before are replaced only on success).
void write_all(const std::vector<std::pair<fs::path, std::string>>& files) {
    std::vector<fs::path> temps;
    auto discard = [&] {
        std::error_code ec;
        for (const auto& t : temps) fs::remove(t, ec);
    };
    for (const auto& [path, text] : files) {
        fs::path tmp = path;
        tmp += ".tmp";
        temps.push_back(tmp);
        std::ofstream out(tmp, std::ios::binary);
        out << text;
        out.close();
        if (!out) {
            discard();
            throw MaterialError(fmt::format("{}: cannot write", tmp.string()));
        }
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
        std::error_code ec;
        fs::rename(temps[i], files[i].first, ec);
        if (ec) {
            discard();
            throw MaterialError(fmt::format("{}: cannot write: {}", files[i].first.string(), ec.message()));
        }
    }
}

void run_import(const ImportArgs& a) {
    if (a.mitsuba.empty()) throw UsageError("import: choose a format (--mitsuba scene.xml)");
    if (a.out_dir.empty()) throw UsageError("import: -o DIR is required (the folder for the material files)");
    std::vector<MitsubaMaterial> materials;
    try {
        materials = import_mitsuba(read_text(a.mitsuba), "");  // the file is named below
    } catch (const ImportError& e) {
        throw MaterialError(fmt::format("{}: {}", a.mitsuba, e.what()));
    }
    // All of them validated: only now touch the output folder.
    const fs::path dir(a.out_dir);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir, ec))
        throw MaterialError(fmt::format("{}: cannot create the output folder", a.out_dir));

    std::vector<std::pair<fs::path, std::string>> files;
    nlohmann::json listed = nlohmann::json::array(), entries = nlohmann::json::array();
    for (const MitsubaMaterial& m : materials) {
        nlohmann::json j = material_to_json(m.desc);
        std::string notes;
        for (const auto& n : m.notes) {
            notes += (notes.empty() ? "" : "; ") + n;
            std::fprintf(stderr, "strata: note: %s: %s\n", a.mitsuba.c_str(), n.c_str());
        }
        j["description"] = fmt::format("imported from {} (Mitsuba 0.6 multilayered){}", a.mitsuba,
                                       notes.empty() ? "" : "; " + notes);
        const fs::path path = dir / (m.name + ".json");
        files.emplace_back(path, j.dump(2) + "\n");
        listed.push_back(path.string());
        entries.push_back({{"id", m.id.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.id)},
                           {"name", m.name},
                           {"file", path.string()}});
    }
    write_all(files);
    if (a.json) {
        std::puts(nlohmann::json{{"files", listed}, {"materials", entries}}.dump().c_str());
        return;
    }
    for (const auto& f : files) fmt::print("{}\n", f.first.string());
}
}  // namespace

void register_import(CLI::App& app) {
    auto args = std::make_shared<ImportArgs>();
    CLI::App* cmd = app.add_subcommand(
        "import", "Convert a Mitsuba 0.6 scene's multilayered BSDFs into material files, or say why not");
    cmd->add_option("--mitsuba", args->mitsuba, "Mitsuba 0.6 scene (XML) with multilayered BSDFs (docs/interchange.md)");
    cmd->add_option("-o,--output", args->out_dir, "Folder for the material files, <id>.json each (created if missing)");
    cmd->add_flag("--json", args->json, "Print {\"files\": [...], \"materials\": [{\"id\", \"name\", \"file\"}]}");
    cmd->callback([args] { run_import(*args); });
}

}  // namespace strata::cli
