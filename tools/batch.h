// --stdin batch mode: one query per input line, "theta_i phi_i theta_o phi_o"
// in degrees, answered by one JSON object per line in input order. The
// material is loaded once and the queries run in parallel. A malformed line
// is answered by {"error": message, "line": n} and the batch goes on; the
// exit code (2) says at the end that some line failed.
#pragma once

#include <functional>
#include <istream>
#include <string>
#include <vector>

#include "strata/vector.h"

namespace strata::cli {

struct Query {
    Vec3 wi, wo;
    std::size_t line = 0;  ///< 1-based line number in the input
    std::string error;     ///< why the line is malformed; empty for a query
};

/// One query per non-blank line; '#' starts a comment. A malformed line
/// becomes a query carrying its error (the line number and the field), so
/// that every line keeps its place and index.
std::vector<Query> read_queries(std::istream& in);

/// Answer every well-formed query (answer(index, query) returns one output
/// line, without the newline) in parallel, then print every line in order,
/// an error object for each malformed one.
void run_batch(const std::vector<Query>& queries, const std::function<std::string(std::size_t, const Query&)>& answer);
/// After the batch: a UsageError (exit 2) when any line was malformed.
void fail_if_malformed(const std::vector<Query>& queries);

}  // namespace strata::cli
