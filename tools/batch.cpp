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
        Query q;
        q.line = number;
        try {
            if (f.size() != 4)
                throw UsageError(fmt::format("{}: expected 4 angles \"theta_i phi_i theta_o phi_o\" in degrees, got {} fields",
                                             where, f.size()));
            const double ti = parse_angle(f[0], where + " theta_i", 0, 180);
            const double pi = parse_angle(f[1], where + " phi_i", -360, 360);
            const double to = parse_angle(f[2], where + " theta_o", 0, 180);
            const double po = parse_angle(f[3], where + " phi_o", -360, 360);
            q.wi = direction_from_degrees(ti, pi);
            q.wo = direction_from_degrees(to, po);
        } catch (const UsageError& e) {
            q.error = e.what();
        }
        out.push_back(std::move(q));
    }
    return out;
}

void run_batch(const std::vector<Query>& queries, const std::function<std::string(std::size_t, const Query&)>& answer) {
    std::vector<std::string> lines(queries.size());
    tbb::parallel_for(std::size_t(0), queries.size(), [&](std::size_t i) {
        const Query& q = queries[i];
        lines[i] = q.error.empty() ? answer(i, q) : nlohmann::json{{"error", q.error}, {"line", q.line}}.dump();
    });
    std::string out;
    for (const auto& l : lines) { out += l; out += '\n'; }
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fflush(stdout);
}

void fail_if_malformed(const std::vector<Query>& queries) {
    std::size_t failed = 0;
    const Query* first = nullptr;
    for (const Query& q : queries)
        if (!q.error.empty() && failed++ == 0) first = &q;
    if (failed)
        throw UsageError(fmt::format("{} of {} --stdin lines were malformed and answered with an error object; "
                                     "the first: {}", failed, queries.size(), first->error));
}

}  // namespace strata::cli
