#include <unistd.h>

#include "builtins/standard.hpp"
#include "cli/commands.hpp"
#include "cli/lsp_server.hpp"

namespace labseq::cli {

void addLsp(CLI::App& app, int& exitCode) {
  auto roots = std::make_shared<std::vector<std::string>>();
  CLI::App* sub = app.add_subcommand("lsp", "Language server (LSP over stdio) for editors: diagnostics, completion, hover, navigation (docs/lsp.md)");
  sub->add_option("--db", *roots, "A root of the script database (repeatable; default: scripts and stdlib of the workspace)");
  sub->callback([roots, &exitCode] {
    vm::BuiltinTable table;
    builtins::registerStandard(table, nullptr);
    lsp::Server server(*roots, table, STDIN_FILENO, STDOUT_FILENO);
    exitCode = server.run();
  });
}

}  // namespace labseq::cli
