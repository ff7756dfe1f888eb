#pragma once
#include <iosfwd>

#include "runtime/database.hpp"

namespace labseq::cli {

// The analyses every command runs after compiling (the state-machine checker).
void installAnalyses(Database& db);
// `lint --summary`: each function's REQUIRES and CHANGES, declared or computed from its calls.
void printSummaries(std::ostream& out, const Database& db);

}  // namespace labseq::cli
