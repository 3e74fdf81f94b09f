#include "batch.h"

#include <cstdio>
#include <sstream>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "cli_common.h"

namespace strata::cli {

std::vector<Query> read_queries(std::istream& in) {
    std::vector<Query> out;
    std::string line;
    for (std::size_t number = 1; std::getline(in, line); ++number) {
        if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        std::istringstream fields(line);
        std::vector<std::string> f;
        for (std::string s; fields >> s;) f.push_back(s);
        if (f.empty()) continue;
        const std::string where = fmt::format("--stdin line {}", number);
        if (f.size() != 4)
            throw UsageError(fmt::format("{}: expected 4 angles \"theta_i phi_i theta_o phi_o\" in degrees, got {} fields",
                                         where, f.size()));
        const double ti = parse_angle(f[0], where + " theta_i", 0, 180);
        const double pi = parse_angle(f[1], where + " phi_i", -360, 360);
        const double to = parse_angle(f[2], where + " theta_o", 0, 180);
        const double po = parse_angle(f[3], where + " phi_o", -360, 360);
        out.push_back({direction_from_degrees(ti, pi), direction_from_degrees(to, po)});
    }
    return out;
}

void run_batch(const std::vector<Query>& queries, const std::function<std::string(std::size_t, const Query&)>& answer) {
    std::vector<std::string> lines(queries.size());
    tbb::parallel_for(std::size_t(0), queries.size(), [&](std::size_t i) { lines[i] = answer(i, queries[i]); });
    std::string out;
    for (const auto& l : lines) { out += l; out += '\n'; }
    std::fwrite(out.data(), 1, out.size(), stdout);
}

}  // namespace strata::cli
