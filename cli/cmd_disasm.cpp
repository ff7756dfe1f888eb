#include <iostream>

#include "builtins/standard.hpp"
#include "cli/commands.hpp"
#include "cli/lint_support.hpp"
#include "lang/diagnostics.hpp"
#include "runtime/database.hpp"
#include "runtime/vm/disasm.hpp"

namespace labseq::cli {

void addDisasm(CLI::App& app, int& exitCode) {
  struct Options {
    std::vector<std::string> functions;
    std::vector<std::string> paths;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("disasm", "Show the bytecode of functions");
  sub->add_option("functions", opts->functions, "Functions to show (default: all)");
  sub->add_option("--db", opts->paths, "Script database roots (default: scripts stdlib)");
  sub->callback([opts, &exitCode] {
    vm::BuiltinTable table;
    builtins::registerStandard(table, nullptr);
    Database db(opts->paths.empty() ? defaultRoots() : opts->paths, table);
    installAnalyses(db);
    if (!db.refresh()) {
      lang::printDiagnostics(std::cerr, db.sources(), db.diagnostics(), lang::DiagnosticFormat::Text);
      exitCode = 1;
      return;
    }
    const vm::Program& prog = *db.program();
    exitCode = 0;
    for (const auto& fn : prog.functions) {
      if (!opts->functions.empty() && std::find(opts->functions.begin(), opts->functions.end(), fn->name) == opts->functions.end()) continue;
      vm::disassemble(std::cout, prog, *fn);
    }
    for (const auto& name : opts->functions)
      if (prog.findFunction(name) < 0) {
        std::cerr << "labseq disasm: no function '" << name << "'\n";
        exitCode = 1;
      }
  });
}

}  // namespace labseq::cli
