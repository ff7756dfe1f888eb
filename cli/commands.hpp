#pragma once
// Each subcommand lives in its own file (cmd_<name>.cpp) and registers itself on the CLI11 app;
// its callback runs the command and stores the process exit code.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace labseq::cli {

void addLint(CLI::App& app, int& exitCode);
void addDisasm(CLI::App& app, int& exitCode);
void addState(CLI::App& app, int& exitCode);
void addJournal(CLI::App& app, int& exitCode);
void addDryrun(CLI::App& app, int& exitCode);
void addTeach(CLI::App& app, int& exitCode);
void addVision(CLI::App& app, int& exitCode);
void addServe(CLI::App& app, int& exitCode);
void addRepl(CLI::App& app, int& exitCode);
void addLsp(CLI::App& app, int& exitCode);
void addFmt(CLI::App& app, int& exitCode);

// The roots used when no path is given: the shipped scripts/ and stdlib/ of the current directory.
std::vector<std::string> defaultRoots();
// The journal used when none is given: $LABSEQ_JOURNAL, else ./labseq.journal.
std::string defaultJournal();

}  // namespace labseq::cli
