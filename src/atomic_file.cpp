#include "strata/atomic_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace strata {

void write_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    if (!target.parent_path().empty() && !fs::is_directory(target.parent_path()))
        throw std::runtime_error(path + ": the folder does not exist");
    // The process id keeps two processes writing one target apart.
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
    try {
        write(tmp);
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw std::runtime_error(path + ": cannot write (" + ec.message() + ")");
    }
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        f.write(bytes.data(), std::streamsize(bytes.size()));
        f.close();
        if (!f) throw std::runtime_error(path + ": cannot write");
    });
}

}  // namespace strata
