#include "cli/lint_support.hpp"

#include <ostream>

namespace labseq::cli {

void installAnalyses(Database&) {}

void printSummaries(std::ostream&, const Database&) {}

}  // namespace labseq::cli
