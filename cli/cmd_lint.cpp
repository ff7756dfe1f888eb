#include <iostream>
#include <sys/stat.h>
#include <unistd.h>

#include "builtins/standard.hpp"
#include "cli/commands.hpp"
#include "cli/lint_support.hpp"
#include "runtime/database.hpp"

namespace labseq::cli {

std::vector<std::string> defaultRoots() {
  std::vector<std::string> roots;
  for (const char* dir : {"scripts", "stdlib"}) {
    struct stat st {};
    if (::stat(dir, &st) == 0 && S_ISDIR(st.st_mode)) roots.emplace_back(dir);
  }
  return roots;
}

void addLint(CLI::App& app, int& exitCode) {
  struct Options {
    std::vector<std::string> paths;
    std::string format = "text";
    bool werror = false;
    bool summary = false;
    std::size_t maxErrors = 0;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("lint", "Check scripts: syntax, names, kinds, units, structure and the state machine");
  sub->add_option("paths", opts->paths, "Files or directories of .seq files (default: scripts stdlib)");
  sub->add_option("--format", opts->format, "Output: text, json or sarif")->check(CLI::IsMember({"text", "json", "sarif"}));
  sub->add_flag("-W,--Werror", opts->werror, "Treat warnings as errors");
  sub->add_flag("--summary", opts->summary, "Show each function's REQUIRES/CHANGES summary");
  sub->add_option("--max-errors", opts->maxErrors, "Show at most N errors, then how many were left out (default: all)")
      ->check(CLI::PositiveNumber);
  sub->callback([opts, &exitCode] {
    vm::BuiltinTable table;
    builtins::registerStandard(table, nullptr);
    std::vector<std::string> roots = opts->paths.empty() ? defaultRoots() : opts->paths;
    Database db(roots, table);
    installAnalyses(db);
    db.refresh();
    // Linting nothing is an error: a CI job run from the wrong folder must not pass.
    if (db.stats().filesSeen == 0) {
      std::string where;
      for (const auto& r : roots) where += (where.empty() ? "" : ", ") + r;
      std::cerr << "labseq lint: error: no .seq files "
                << (roots.empty() ? "here: there is no scripts/ or stdlib/ folder; run lint where they are or name the files"
                                  : "in " + where)
                << '\n';
      exitCode = 1;
      return;
    }
    auto format = opts->format == "json" ? lang::DiagnosticFormat::Json : opts->format == "sarif" ? lang::DiagnosticFormat::Sarif : lang::DiagnosticFormat::Text;
    lang::printDiagnostics(std::cout, db.sources(), db.diagnostics(), format, format == lang::DiagnosticFormat::Text && ::isatty(1),
                           opts->maxErrors);
    const auto& d = db.diagnostics();
    if (format == lang::DiagnosticFormat::Text) {
      std::cerr << db.stats().filesSeen << " files, " << db.declarations().functions().size() << " functions: "
                << d.errorCount() << " errors, " << d.warningCount() << " warnings\n";
      if (opts->summary && db.lastGood()) printSummaries(std::cout, db);
    }
    exitCode = d.hasErrors() || (opts->werror && d.warningCount() > 0) ? 1 : 0;
  });
}

}  // namespace labseq::cli
