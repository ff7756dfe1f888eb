#pragma once
// The VM's StateGate over the live state machine and its journal: REQUIRES checked and journaled
// at checkstate, CHANGES committed when the function returns, unknown when it did not.
#include <memory>
#include <string>
#include <vector>

#include "runtime/vm/vm.hpp"
#include "runtime/state/state_machine.hpp"

namespace labseq {

// The journal's attribute schema from the script database's attribute declarations.
Result<state::Schema> schemaOf(const vm::Program& program);

class JournaledGate : public vm::StateGate {
 public:
  explicit JournaledGate(state::StateMachine& machine) : machine_(machine) { active_.reserve(64); }

  bool require(uint32_t function, const vm::Rule& rule, vm::ErrorText& why) override;
  void complete(uint32_t function, const vm::Rule& rule) override;
  void interrupted(uint32_t function, const vm::Rule& rule, std::string_view why) override;

  // The program whose function names and arguments the journal records; set before each invocation.
  void setProgram(const vm::Program* program, std::string arguments) {
    program_ = program;
    arguments_ = std::move(arguments);
    journalError_.clear();
  }
  // A journal write that failed after the function had started: the invocation must stop.
  const std::string& journalError() const { return journalError_; }
  bool aborting = false;  // interrupted() records `aborted` rather than `failed`

 private:
  std::vector<state::Condition> conditions(const std::vector<std::pair<uint16_t, uint16_t>>& list) const;

  state::StateMachine& machine_;
  const vm::Program* program_ = nullptr;
  std::string arguments_;
  std::vector<state::InvocationId> active_;  // one per frame whose checkstate passed
  std::string journalError_;
};

}  // namespace labseq
