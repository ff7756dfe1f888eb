// Static check of the Table II sequence and all its mutations, on one core.
// Run: build/test/lang/bench_statecheck (from the repository root)
#include <chrono>
#include <cstdio>

#include "builtins/standard.hpp"
#include "lang/statecheck.hpp"
#include "runtime/database.hpp"
#include "test/lang/table2.hpp"

int main() {
  using namespace labseq;
  vm::BuiltinTable table;
  builtins::registerStandard(table, nullptr);
  Database db({"scripts", "stdlib"}, table);
  if (!db.refresh()) {
    std::fprintf(stderr, "the shipped scripts do not lint clean\n");
    return 1;
  }
  const vm::Program& p = *db.program();
  auto all = table2::mutations(2000);
  std::vector<std::vector<uint32_t>> ids;
  for (const auto& calls : all) {
    ids.emplace_back();
    for (const auto& c : calls) ids.back().push_back(static_cast<uint32_t>(p.findFunction(c)));
  }
  lang::StateChecker checker(p);
  double best = 1e9;
  std::size_t failing = 0;
  for (int round = 0; round < 20; ++round) {
    auto t0 = std::chrono::steady_clock::now();
    failing = 0;
    for (const auto& seq : ids) {
      std::vector<lang::CallFinding> findings;
      if (checker.checkCalls(seq, &findings)) ++failing;
    }
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, ms);
  }
  std::printf("static check of Table II + %zu mutations (%zu refused): %.2f ms total (best of 20), %.2f us per sequence\n",
              all.size() - 1, failing, best, best * 1000.0 / static_cast<double>(all.size()));
  return 0;
}
