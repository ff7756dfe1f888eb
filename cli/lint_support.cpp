#include "cli/lint_support.hpp"

#include <ostream>

#include "lang/statecheck.hpp"

namespace labseq::cli {

void installAnalyses(Database& db) { db.setAnalysis(lang::checkStateMachine); }

void printSummaries(std::ostream& out, const Database& db) {
  const vm::Program& prog = *db.lastGood();
  for (uint32_t i = 0; i < prog.functions.size(); ++i)
    out << prog.functions[i]->name << ": " << lang::formatSummary(prog, lang::summarize(prog, i)) << '\n';
}

}  // namespace labseq::cli
