#pragma once
// The embedding API: what a host program (the CLI's dry run, the server, the REPL, or your own)
// uses to run sequence scripts. See docs/embedding.md for a complete example host.
//
//   vm::BuiltinTable table;                 // register the commands (builtins/standard.hpp)
//   auto rt = labseq::Runtime::open({{"scripts", "stdlib"}, "lab.journal"}, table, host, error);
//   rt->start("SampleManagement", {});      // refresh, check, REQUIRES, begin
//   while (rt->run() == vm::RunState::Suspended) { world.tick(); rt->resume(); }
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "runtime/database.hpp"
#include "runtime/journaled_gate.hpp"
#include "runtime/vm/vm.hpp"
#include "runtime/state/state_machine.hpp"

namespace labseq {

struct RuntimeOptions {
  std::vector<std::string> roots;        // script database: directories and files
  std::filesystem::path journal;         // the durable state journal (SQLite); must exist unless createJournal
  vm::Limits limits{};
  bool keepLastGood = false;             // run the last good version when an edit breaks the check
  ChangeDetection changes = ChangeDetection::Watch;  // how edits are found before an invocation
  bool createJournal = false;            // create a new journal (refused if the file exists) instead of opening one
};

class Runtime {
 public:
  static std::unique_ptr<Runtime> open(RuntimeOptions options, const vm::BuiltinTable& builtins, vm::Host& host, std::string& error);

  // Re-reads what changed, checks, loads, parses the arguments and starts the function (nothing
  // has moved yet). False with error() (and diagnostics() for a check failure) if refused.
  bool start(std::string_view function, const std::vector<std::string>& args);
  vm::RunState run();
  vm::RunState resume();
  void abort(std::string_view reason);
  vm::RunState state() const { return vm_.state(); }

  std::string_view error() const { return error_.empty() ? vm_.error() : std::string_view(error_); }
  const lang::Diagnostics& diagnostics() const { return db_.diagnostics(); }
  Database& database() { return db_; }
  vm::Vm& vm() { return vm_; }
  state::StateMachine& stateMachine() { return *machine_; }
  const vm::Program* program() const { return loaded_.get(); }

 private:
  Runtime(RuntimeOptions options, const vm::BuiltinTable& builtins, vm::Host& host);
  vm::RunState checkJournal(vm::RunState state);

  RuntimeOptions options_;
  Database db_;
  std::unique_ptr<state::StateMachine> machine_;
  std::unique_ptr<JournaledGate> gate_;
  vm::Vm vm_;
  std::shared_ptr<const vm::Program> loaded_;
  std::string error_;
};

}  // namespace labseq
