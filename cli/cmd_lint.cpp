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
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("lint", "Check scripts: syntax, names, kinds, units, structure and the state machine");
  sub->add_option("paths", opts->paths, "Files or directories of .seq files (default: scripts stdlib)");
  sub->add_option("--format", opts->format, "Output: text, json or sarif")->check(CLI::IsMember({"text", "json", "sarif"}));
  sub->add_flag("-W,--Werror", opts->werror, "Treat warnings as errors");
  sub->add_flag("--summary", opts->summary, "Show each function's REQUIRES/CHANGES summary");
  sub->callback([opts, &exitCode] {
    vm::BuiltinTable table;
    builtins::registerStandard(table, nullptr);
    std::vector<std::string> roots = opts->paths.empty() ? defaultRoots() : opts->paths;
    Database db(roots, table);
    installAnalyses(db);
    db.refresh();
    auto format = opts->format == "json" ? lang::DiagnosticFormat::Json : opts->format == "sarif" ? lang::DiagnosticFormat::Sarif : lang::DiagnosticFormat::Text;
    lang::printDiagnostics(std::cout, db.sources(), db.diagnostics(), format, format == lang::DiagnosticFormat::Text && ::isatty(1));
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
