// A stand-alone `labseq-dryrun` for testing cli/cmd_dryrun.cpp before the lead wires it into labseq.
#include <CLI/CLI.hpp>

namespace labseq::cli {
void addDryrun(CLI::App& app, int& exitCode);
}

int main(int argc, char** argv) {
  CLI::App app{"labseq (dry run only)"};
  app.require_subcommand(1);
  int exitCode = 0;
  labseq::cli::addDryrun(app, exitCode);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exitCode;
}
