#include "cli/commands.hpp"
#include "cli/huge_heap.hpp"

#include <string_view>

int main(int argc, char** argv) {
  // Short-lived commands read a whole database at once: they gain most from huge pages. serve and
  // repl live long, and a realtime host may mlockall() its memory, which would commit the reserve.
  const std::string_view command = argc > 1 ? argv[1] : "";
  if (command != "serve" && command != "repl") labseq::cli::useHugePageHeap();
  CLI::App app{"labseq: sequence scripts for a mobile lab robot"};
  app.require_subcommand(1);
  int exitCode = 0;
  labseq::cli::addLint(app, exitCode);
  labseq::cli::addDisasm(app, exitCode);
  labseq::cli::addState(app, exitCode);
  labseq::cli::addJournal(app, exitCode);
  labseq::cli::addDryrun(app, exitCode);
  labseq::cli::addTeach(app, exitCode);
  labseq::cli::addVision(app, exitCode);
  labseq::cli::addServe(app, exitCode);
  labseq::cli::addRepl(app, exitCode);
  labseq::cli::addLsp(app, exitCode);
  labseq::cli::addFmt(app, exitCode);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exitCode;
}
