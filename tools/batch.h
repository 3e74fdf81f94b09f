// --stdin batch mode: one query per input line, "theta_i phi_i theta_o phi_o"
// in degrees, answered by one JSON object per line in input order. The
// material is loaded once and the queries run in parallel.
#pragma once

#include <functional>
#include <istream>
#include <string>
#include <vector>

#include "strata/vector.h"

namespace strata::cli {

struct Query {
    Vec3 wi, wo;
};

/// Parse every non-blank line; '#' starts a comment. A malformed line is a
/// UsageError naming the line number and the field.
std::vector<Query> read_queries(std::istream& in);

/// Answer every query (answer(index, query) returns one output line, without
/// the newline) in parallel, then print them in order.
void run_batch(const std::vector<Query>& queries, const std::function<std::string(std::size_t, const Query&)>& answer);

}  // namespace strata::cli
