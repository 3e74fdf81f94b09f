// Running the command-line tool from a test: its exit status and stdout.
#pragma once

#include <array>
#include <cstdio>
#include <memory>
#include <string>
#include <sys/wait.h>

namespace strata::test {

struct CliOutput {
    int status;       ///< as pclose returns it (exit_code() for the exit code)
    std::string out;  ///< stdout; stderr passes through to the test log
    int exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
};

/// `strata ARGS` through the shell (quote paths in args).
inline CliOutput run_cli(const std::string& args) {
    const std::string cmd = std::string("'") + STRATA_BINARY + "' " + args;
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
    if (!pipe) return {-1, ""};
    std::string out;
    std::array<char, 4096> buf{};
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe.get())) > 0) out.append(buf.data(), n);
    const int status = pclose(pipe.release());
    return {status, out};
}

}  // namespace strata::test
