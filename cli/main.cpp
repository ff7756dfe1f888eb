#include "cli/commands.hpp"

int main(int argc, char** argv) {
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exitCode;
}
